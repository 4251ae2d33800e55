// The ballplate explorer's front end: anywidget's contract, `render({ model, el })`.
//
// The model (the Jupyter widget's, or the page's own over a WebSocket, page.js) holds:
//   "methods"  : {method: [timing, ...]}, every method the core has (ballplate.TIMINGS);
//   "settings" : what the user chose (method, radius, n, max_polar_angle, timing, duration,
//                goal [x, y, psi], goal_body [u_o, v_o], start [u_o, v_o, u_a, v_a, psi]);
//   "scene"    : what the host planned for them (ballplate.explore.scene), with a "serial".
// The front end sets "settings" and calls save_changes(); the host answers with "scene". At most
// one change is in flight: changes made meanwhile are coalesced to the latest, sent when the
// answer arrives. Frames for the play button and the CSV are asked for by model.send({kind}),
// answered by a "msg:custom" message.

const SVG = "http://www.w3.org/2000/svg";
const PLANE = 480; // the plane view's side [px]
const BODY = 360; // the hemisphere view's side [px]
const REACH_W = 360;
const REACH_H = 240;
const HEADING = 44; // the heading handle's distance from the goal [px]

function svg(tag, attrs = {}, parent = null) {
  const node = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function html(tag, attrs = {}, parent = null, text = null) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== null) node.textContent = text;
  if (parent) parent.appendChild(node);
  return node;
}

const fmt = (x, digits = 6) => (x === null || x === undefined ? "NaN" : Number(x).toPrecision(digits));
const pts = (list) => list.map(([x, y]) => `${x.toFixed(2)},${y.toFixed(2)}`).join(" ");

// A value typed in a text field: a number where it reads as one, null where empty, else the text
// itself (the host's checks name the setting it is bad for).
function parsed(text) {
  const t = text.trim();
  if (t === "") return null;
  const x = Number(t);
  return Number.isFinite(x) ? x : t;
}

// --- 3-D: an orthographic camera turned by azimuth and elevation ------------------------------
function camera(az, el) {
  const ca = Math.cos(az), sa = Math.sin(az), ce = Math.cos(el), se = Math.sin(el);
  // Screen right, screen up and the direction towards the viewer, in world coordinates.
  const right = [-sa, ca, 0];
  const up = [-se * ca, -se * sa, ce];
  const toward = [ce * ca, ce * sa, se];
  return (p) => [
    p[0] * right[0] + p[1] * right[1] + p[2] * right[2],
    p[0] * up[0] + p[1] * up[1] + p[2] * up[2],
    p[0] * toward[0] + p[1] * toward[1] + p[2] * toward[2],
  ];
}

const rotate = (m, p) => [
  m[0] * p[0] + m[1] * p[1] + m[2] * p[2],
  m[3] * p[0] + m[4] * p[1] + m[5] * p[2],
  m[6] * p[0] + m[7] * p[1] + m[8] * p[2],
];

// Lines of the lower hemisphere (unit radius): meridians, parallels and the rim z = 0.
function hemisphereLines() {
  const lines = [];
  for (let k = 0; k < 12; k++) {
    const az = (k * Math.PI) / 6;
    const line = [];
    for (let j = 0; j <= 24; j++) {
      const polar = (j * Math.PI) / 48;
      line.push([Math.sin(polar) * Math.cos(az), Math.sin(polar) * Math.sin(az), -Math.cos(polar)]);
    }
    lines.push(line);
  }
  for (const polar of [Math.PI / 8, Math.PI / 4, (3 * Math.PI) / 8, Math.PI / 2]) lines.push(ring(polar));
  return lines;
}

function ring(polar) {
  const line = [];
  for (let j = 0; j <= 72; j++) {
    const az = (j * Math.PI) / 36;
    line.push([Math.sin(polar) * Math.cos(az), Math.sin(polar) * Math.sin(az), -Math.cos(polar)]);
  }
  return line;
}

const HEMISPHERE = hemisphereLines();

export function render({ model, el }) {
  const root = html("div", { class: "ballplate-explorer" }, el);
  const style = html("style", {}, root);
  style.textContent = `
    .ballplate-explorer { font: 13px system-ui, sans-serif; color: #222; }
    .ballplate-explorer .row { display: flex; flex-wrap: wrap; gap: 10px; align-items: flex-start; }
    .ballplate-explorer svg { background: #fff; border: 1px solid #ccc; touch-action: none; }
    .ballplate-explorer label { margin-right: 8px; white-space: nowrap; }
    .ballplate-explorer input[type=text] { width: 5.5em; }
    .ballplate-explorer .numbers td { padding: 0 8px 0 0; font-variant-numeric: tabular-nums; }
    .ballplate-explorer .message { min-height: 1.4em; color: #a00; font-weight: 600; }
    .ballplate-explorer .handle { cursor: grab; }
  `;

  // --- controls -------------------------------------------------------------------------------
  const controls = html("div", { class: "row controls" }, root);
  const field = (name, label, attrs = {}) => {
    const l = html("label", {}, controls, `${label} `);
    return html("input", { type: "text", "data-setting": name, ...attrs }, l);
  };
  const methodLabel = html("label", {}, controls, "method ");
  const method = html("select", { "data-setting": "method" }, methodLabel);
  const radius = field("radius", "R");
  const n = field("n", "n");
  const limit = field("max_polar_angle", "max polar angle", { placeholder: "none" });
  const timingLabel = html("label", {}, controls, "timing ");
  const timing = html("select", { "data-setting": "timing" }, timingLabel);
  const duration = field("duration", "duration [s]");
  const goalFields = ["x", "y", "psi"].map((name, i) => field(`goal.${i}`, `goal ${name}`));
  const goalBodyFields = ["u_o", "v_o"].map((name, i) => field(`goal_body.${i}`, `goal ${name}`));
  const startFields = ["u_o", "v_o", "u_a", "v_a", "psi"].map((name, i) => field(`start.${i}`, `start ${name}`));

  const buttons = html("div", { class: "row buttons" }, root);
  const play = html("button", { "data-action": "play" }, buttons, "play");
  const downloads = {};
  for (const [action, text] of [["json", "plan JSON"], ["csv", "trajectory CSV"], ["png", "view PNG"], ["svg", "view SVG"]]) {
    downloads[action] = html("button", { "data-action": action }, buttons, text);
  }
  const status = html("span", { class: "status" }, buttons, "");
  const message = html("div", { class: "message", role: "status" }, root);

  // --- views ----------------------------------------------------------------------------------
  const views = html("div", { class: "row views" }, root);
  const plane = svg("svg", { width: PLANE, height: PLANE, class: "plane", viewBox: `0 0 ${PLANE} ${PLANE}` }, views);
  const body = svg("svg", { width: BODY, height: BODY, class: "body", viewBox: `0 0 ${BODY} ${BODY}` }, views);
  const side = html("div", {}, views);
  const reach = svg("svg", { width: REACH_W, height: REACH_H, class: "reach", viewBox: `0 0 ${REACH_W} ${REACH_H}` }, side);
  const numbers = html("table", { class: "numbers" }, side);
  const numberCells = {};
  for (const [key, label] of [["n", "n"], ["a", "a"], ["b", "b"], ["theta", "theta [rad]"], ["residual", "residual"],
    ["max_polar_angle_reached", "max polar angle reached [rad]"], ["time_ms", "planning time [ms]"]]) {
    const tr = html("tr", {}, numbers);
    html("td", {}, tr, label);
    numberCells[key] = html("td", { "data-number": key }, tr, "");
  }

  // The plane view's layers, bottom to top.
  const grid = svg("g", { class: "grid" }, plane);
  const ghost = svg("g", { class: "ghost", opacity: "0.35" }, plane);
  const path = svg("g", { class: "path" }, plane);
  const trace = svg("polyline", { class: "trace", fill: "none", stroke: "#000", "stroke-width": 2 }, plane);
  const startDot = svg("circle", { r: 4, fill: "#000" }, plane);
  const headingLine = svg("line", { stroke: "#444", "stroke-width": 1.5 }, plane);
  const goalHandle = svg("circle", { r: 7, fill: "#fc0", stroke: "#000", class: "handle goal-handle" }, plane);
  const headingHandle = svg("circle", { r: 5, fill: "#fff", stroke: "#000", class: "handle heading-handle" }, plane);
  const contactDot = svg("circle", { r: 4, fill: "#0a0", visibility: "hidden" }, plane);

  // --- state ----------------------------------------------------------------------------------
  let settings = { ...model.get("settings") };
  let scene = null; // the scene shown
  let feasible = null; // the last feasible scene, drawn in grey while the current one is not
  let inFlight = false;
  let pending = null;
  let extent = 3 * settings.radius; // half the plane view's width, in the plane's units
  let az = -2.2, elev = -0.5; // the hemisphere view's camera
  let playing = null; // {frames, start, k} while the play button animates
  let dragStarted = []; // performance.now() of drag events not yet drawn
  const latencies = [];
  const phases = [];
  // For tests and benchmarks: whether the scene shown answers the latest change.
  const settled = () => !inFlight && !pending && scene !== null;
  el.ballplate = { latencies, phases, settings: () => settings, scene: () => scene, settled, toPixel, toPlane };

  function toPixel([x, y]) {
    const s = PLANE / (2 * extent);
    return [PLANE / 2 + x * s, PLANE / 2 - y * s];
  }
  function toPlane([px, py]) {
    const s = PLANE / (2 * extent);
    return [(px - PLANE / 2) / s, (PLANE / 2 - py) / s];
  }

  // --- sending --------------------------------------------------------------------------------
  function change(update) {
    settings = { ...settings, ...update };
    if (inFlight) {
      pending = settings;
      return;
    }
    send(settings);
  }
  function send(value) {
    inFlight = true;
    pending = null;
    model.set("settings", value);
    model.save_changes();
  }

  model.on("change:scene", () => {
    const arrived = performance.now();
    inFlight = false;
    if (pending) send(pending);
    scene = model.get("scene");
    if (scene && scene.ok) feasible = scene;
    draw();
    const asked = dragStarted;
    dragStarted = [];
    root.dataset.drawn = String(Number(root.dataset.drawn || 0) + 1); // scenes drawn
    const drawn = performance.now();
    if (asked.length) requestAnimationFrame(() => {
      const now = performance.now();
      for (const t of asked) latencies.push(now - t);
      // The last event's time to the answer's arrival, the drawing, the wait for the frame.
      phases.push([arrived - asked[asked.length - 1], drawn - arrived, now - drawn]);
    });
  });
  model.on("change:settings", () => {
    // A change from the host (explorer.goal = ... in Python) moves the handle.
    const incoming = model.get("settings");
    if (JSON.stringify(incoming) !== JSON.stringify(settings) && !inFlight) {
      settings = { ...incoming };
      fill();
    }
  });
  model.on("msg:custom", (msg) => {
    if (msg.kind === "frames") startPlaying(msg.frames);
    else if (msg.kind === "csv") {
      if (msg.ok) save(new Blob([msg.csv], { type: "text/csv" }), "trajectory.csv");
      else showMessage(msg.error, "invalid");
    }
  });

  // --- controls in and out ---------------------------------------------------------------------
  function fill() {
    const methods = model.get("methods");
    method.replaceChildren(...Object.keys(methods).map((m) => html("option", { value: m }, null, m)));
    method.value = settings.method;
    const timings = methods[settings.method] || [];
    timing.replaceChildren(...timings.map((t) => html("option", { value: t }, null, t)));
    timing.value = settings.timing;
    radius.value = String(settings.radius);
    n.value = String(settings.n);
    limit.value = settings.max_polar_angle === null ? "" : String(settings.max_polar_angle);
    duration.value = String(settings.duration);
    goalFields.forEach((f, i) => (f.value = String(settings.goal[i])));
    goalBodyFields.forEach((f, i) => (f.value = String(settings.goal_body[i])));
    startFields.forEach((f, i) => (f.value = String(settings.start[i])));
    drawHandles();
  }
  method.addEventListener("change", () => {
    const timings = model.get("methods")[method.value] || [];
    const next = timings.includes(settings.timing) ? settings.timing : timings[0];
    change({ method: method.value, timing: next });
    fill();
  });
  timing.addEventListener("change", () => change({ timing: timing.value }));
  radius.addEventListener("change", () => {
    const r = parsed(radius.value);
    if (typeof r === "number" && r > 0) extent *= r / (typeof settings.radius === "number" && settings.radius > 0 ? settings.radius : r);
    change({ radius: r });
  });
  n.addEventListener("change", () => change({ n: n.value.trim() === "auto" ? "auto" : parsed(n.value) }));
  limit.addEventListener("change", () => change({ max_polar_angle: parsed(limit.value) }));
  duration.addEventListener("change", () => change({ duration: parsed(duration.value) }));
  const vector = (key, list) => list.forEach((f) => f.addEventListener("change", () => change({ [key]: list.map((g) => parsed(g.value)) })));
  vector("goal", goalFields);
  vector("goal_body", goalBodyFields);
  vector("start", startFields);

  // --- dragging the goal and its heading ---------------------------------------------------------
  let dragging = null;
  function pointer(event) { // client coordinates to the view's own, through its screen transform
    const p = new DOMPoint(event.clientX, event.clientY).matrixTransform(plane.getScreenCTM().inverse());
    return [p.x, p.y];
  }
  goalHandle.addEventListener("pointerdown", (e) => { dragging = "goal"; plane.setPointerCapture(e.pointerId); e.preventDefault(); });
  headingHandle.addEventListener("pointerdown", (e) => { dragging = "heading"; plane.setPointerCapture(e.pointerId); e.preventDefault(); });
  plane.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    dragStarted.push(e.timeStamp);
    const [x, y] = toPlane(pointer(e));
    const goal = [...settings.goal];
    if (dragging === "goal") { goal[0] = x; goal[1] = y; }
    else goal[2] = Math.atan2(y - goal[1], x - goal[0]);
    change({ goal });
    goalFields.forEach((f, i) => (f.value = String(goal[i])));
    drawHandles();
  });
  const stop = () => (dragging = null);
  plane.addEventListener("pointerup", stop);
  plane.addEventListener("pointercancel", stop);
  plane.addEventListener("wheel", (e) => {
    e.preventDefault();
    extent *= Math.exp(e.deltaY * 0.001);
    draw();
  });

  // Turning the hemisphere view.
  let turning = null;
  body.addEventListener("pointerdown", (e) => { turning = [e.clientX, e.clientY, az, elev]; body.setPointerCapture(e.pointerId); });
  body.addEventListener("pointermove", (e) => {
    if (!turning) return;
    az = turning[2] - (e.clientX - turning[0]) * 0.01;
    elev = Math.max(-1.5, Math.min(1.5, turning[3] + (e.clientY - turning[1]) * 0.01));
    drawBody();
  });
  body.addEventListener("pointerup", () => (turning = null));

  // --- drawing ---------------------------------------------------------------------------------
  function showMessage(text, kind) {
    message.textContent = text || "";
    message.dataset.kind = kind || "";
  }

  function draw() {
    if (!playing) { // the trace of a finished play belongs to the plan it played
      trace.setAttribute("points", "");
      contactDot.setAttribute("visibility", "hidden");
    }
    drawGrid();
    if (scene && !scene.ok) showMessage(scene.kind === "infeasible" ? `infeasible: ${scene.error}` : scene.error, scene.kind);
    else showMessage("", "");
    const current = scene && scene.ok ? scene : null;
    path.replaceChildren();
    ghost.replaceChildren();
    if (current) for (const piece of current.path) drawPiece(path, piece, piece.colour);
    else if (feasible) for (const piece of feasible.path) drawPiece(ghost, piece, "#888");
    for (const [key, cell] of Object.entries(numberCells)) {
      const shown = current || feasible;
      const x = shown ? shown.numbers[key] : null;
      cell.textContent = !shown ? "" : key === "n" ? String(x) : key === "residual" ? (x === null ? "NaN" : Number(x).toExponential(2))
        : key === "time_ms" ? Number(x).toFixed(3) : fmt(x);
      cell.style.color = current ? "" : "#888";
    }
    root.dataset.goal = JSON.stringify(settings.goal);
    root.dataset.ok = String(Boolean(current));
    drawHandles();
    drawBody();
    drawReach(current || feasible, !current);
  }

  function drawPiece(layer, piece, colour) {
    svg("polyline", { points: pts(piece.points.map(toPixel)), fill: "none", stroke: colour, "stroke-width": 1.6, class: "piece" }, layer);
  }

  let gridExtent = null;
  function drawGrid() {
    if (gridExtent === extent) return;
    gridExtent = extent;
    grid.replaceChildren();
    const step = Math.pow(10, Math.floor(Math.log10(extent)));
    for (let v = -Math.ceil(extent / step) * step; v <= extent; v += step) {
      const [px] = toPixel([v, 0]);
      const [, py] = toPixel([0, v]);
      const axis = Math.abs(v) < step / 2;
      svg("line", { x1: px, y1: 0, x2: px, y2: PLANE, stroke: axis ? "#999" : "#eee" }, grid);
      svg("line", { x1: 0, y1: py, x2: PLANE, y2: py, stroke: axis ? "#999" : "#eee" }, grid);
    }
    const t = svg("text", { x: 6, y: PLANE - 6, fill: "#666" }, grid);
    t.textContent = `plane (u_a, v_a); grid ${step.toPrecision(1)}`;
  }

  function drawHandles() {
    const goal = settings.goal.map(Number);
    if (!goal.every(Number.isFinite)) return;
    const [gx, gy] = toPixel(goal);
    const hx = gx + HEADING * Math.cos(goal[2]), hy = gy - HEADING * Math.sin(goal[2]);
    goalHandle.setAttribute("cx", gx); goalHandle.setAttribute("cy", gy);
    headingHandle.setAttribute("cx", hx); headingHandle.setAttribute("cy", hy);
    headingLine.setAttribute("x1", gx); headingLine.setAttribute("y1", gy);
    headingLine.setAttribute("x2", hx); headingLine.setAttribute("y2", hy);
    const start = (settings.start || [0, 0, 0, 0, 0]).map(Number);
    const [sx, sy] = toPixel([start[2] || 0, start[3] || 0]);
    startDot.setAttribute("cx", sx); startDot.setAttribute("cy", sy);
  }

  function polyline3(layer, project, points, attrs) {
    const screen = points.map(project);
    const scale = BODY * 0.36;
    svg("polyline", { points: pts(screen.map(([x, y]) => [BODY / 2 + x * scale, BODY / 2 - y * scale])), fill: "none", ...attrs }, layer);
  }

  // The hemisphere: in its own frame, or (while playing) rolled to the frame's contact state.
  function drawBody() {
    body.replaceChildren();
    const shown = scene && scene.ok ? scene : feasible;
    const project = camera(az, elev);
    const R = Number(settings.radius) || 1;
    let place = (p) => p;
    let eye = project;
    if (playing) {
      const f = playing.frames, k = playing.k;
      const m = f.rotation[k];
      const centre = [f.contact[k][0] / R, f.contact[k][1] / R, 1];
      place = (p) => { const q = rotate(m, p); return [q[0] + centre[0], q[1] + centre[1], q[2] + centre[2]]; };
      const view = camera(az, 0.55);
      eye = (p) => view([(p[0] - centre[0]) / 1.6, (p[1] - centre[1]) / 1.6, (p[2] - 1) / 1.6]);
      const floor = [];
      for (let i = -3; i <= 3; i++) {
        floor.push([[centre[0] - 3, Math.round(centre[1]) + i, 0], [centre[0] + 3, Math.round(centre[1]) + i, 0]]);
        floor.push([[Math.round(centre[0]) + i, centre[1] - 3, 0], [Math.round(centre[0]) + i, centre[1] + 3, 0]]);
      }
      for (const line of floor) polyline3(body, eye, line, { stroke: "#ddd" });
      const traced = f.contact.slice(0, k + 1).map(([x, y]) => [x / R, y / R, 0]);
      polyline3(body, eye, traced, { stroke: "#000", "stroke-width": 2, class: "trace3" });
    }
    for (const line of HEMISPHERE) polyline3(body, eye, line.map(place), { stroke: "#c9b28f", "stroke-width": 0.8 });
    const cap = settings.max_polar_angle;
    if (typeof cap === "number" && cap > 0 && cap <= Math.PI / 2) {
      polyline3(body, eye, ring(cap).map(place), { stroke: "#7a4", "stroke-width": 2, class: "cap" });
    }
    if (shown) for (const piece of shown.body) {
      polyline3(body, eye, piece.points.map(place), { stroke: shown === scene ? piece.colour : "#888", "stroke-width": 1.8 });
    }
    const label = svg("text", { x: 6, y: BODY - 6, fill: "#666" }, body);
    label.textContent = playing ? `rolling: t = ${playing.frames.t[playing.k].toFixed(2)} s` : "body (drag to turn)";
  }

  function drawReach(shown, grey) {
    reach.replaceChildren();
    const pad = 28;
    const data = shown && shown.reach;
    let top = 1;
    if (data) for (const band of data.bands) for (const u of band.upper) if (u !== null && u > top) top = u;
    if (shown && shown.dot) top = Math.max(top, shown.dot[0]);
    top *= 1.05;
    const X = (psi) => pad + ((psi + Math.PI) / (2 * Math.PI)) * (REACH_W - pad - 6);
    const Y = (h) => REACH_H - pad - (h / top) * (REACH_H - pad - 8);
    svg("rect", { x: pad, y: 8, width: REACH_W - pad - 6, height: REACH_H - pad - 8, fill: "none", stroke: "#999" }, reach);
    const label = svg("text", { x: pad, y: REACH_H - 8, fill: "#666" }, reach);
    label.textContent = data ? `reachable set, n = ${data.n}: h/R (0 to ${top.toPrecision(3)}) against psi` : "reachable set";
    if (data) for (const band of data.bands) {
      let run = [];
      const flush = () => {
        if (run.length > 1) {
          const poly = run.map((i) => [X(data.psi[i]), Y(band.upper[i])]).concat(run.slice().reverse().map((i) => [X(data.psi[i]), Y(band.lower[i])]));
          svg("polygon", { points: pts(poly), fill: grey ? "#bbb" : "#6a9fd4", "fill-opacity": 0.5, stroke: "none" }, reach);
        }
        run = [];
      };
      band.upper.forEach((u, i) => (u === null || band.lower[i] === null ? flush() : run.push(i)));
      flush();
    }
    if (shown && shown.dot) svg("circle", { cx: X(shown.dot[1]), cy: Y(shown.dot[0]), r: 4, fill: grey ? "#888" : "#d00", class: "dot" }, reach);
  }

  // --- playing ---------------------------------------------------------------------------------
  play.addEventListener("click", () => {
    root.dataset.playing = "loading";
    model.send({ kind: "frames", settings });
  });
  function startPlaying(frames) {
    if (!frames.ok) { showMessage(frames.error, frames.kind); root.dataset.playing = "false"; return; }
    playing = { frames, start: performance.now(), k: 0 };
    root.dataset.playing = "true";
    contactDot.setAttribute("visibility", "visible");
    const step = () => {
      if (!playing) return;
      const t = (performance.now() - playing.start) / 1000;
      const f = playing.frames;
      while (playing.k < f.t.length - 1 && f.t[playing.k + 1] <= t) playing.k++;
      const k = playing.k;
      trace.setAttribute("points", pts(f.contact.slice(0, k + 1).map(toPixel)));
      const [cx, cy] = toPixel(f.contact[k]);
      contactDot.setAttribute("cx", cx); contactDot.setAttribute("cy", cy);
      status.textContent = `t = ${f.t[k].toFixed(2)} s of ${f.t[f.t.length - 1].toFixed(2)} s`;
      root.dataset.frame = `${k + 1}/${f.t.length}`;
      drawBody();
      if (k < f.t.length - 1) requestAnimationFrame(step);
      else { root.dataset.playing = "ended"; playing = null; }
    };
    requestAnimationFrame(step);
  }

  // --- downloads -------------------------------------------------------------------------------
  function save(blob, name) {
    const a = html("a", { href: URL.createObjectURL(blob), download: name });
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }
  function viewSvg() {
    const width = PLANE + BODY + REACH_W + 20, height = PLANE;
    const out = svg("svg", { xmlns: SVG, width, height, viewBox: `0 0 ${width} ${height}` });
    svg("rect", { width, height, fill: "#fff" }, out);
    let x = 0;
    for (const view of [plane, body, reach]) {
      const g = svg("g", { transform: `translate(${x},0)` }, out);
      for (const child of view.childNodes) g.appendChild(child.cloneNode(true));
      x += Number(view.getAttribute("width")) + 10;
    }
    return new XMLSerializer().serializeToString(out);
  }
  downloads.json.addEventListener("click", () => {
    const shown = scene && scene.ok ? scene : feasible;
    if (shown) save(new Blob([JSON.stringify(shown.plan, null, 1)], { type: "application/json" }), "plan.json");
  });
  downloads.csv.addEventListener("click", () => model.send({ kind: "csv", settings }));
  downloads.svg.addEventListener("click", () => save(new Blob([viewSvg()], { type: "image/svg+xml" }), "explorer.svg"));
  downloads.png.addEventListener("click", () => {
    const image = new Image();
    const url = URL.createObjectURL(new Blob([viewSvg()], { type: "image/svg+xml" }));
    image.onload = () => {
      const canvas = html("canvas", { width: image.width, height: image.height });
      canvas.getContext("2d").drawImage(image, 0, 0);
      URL.revokeObjectURL(url);
      canvas.toBlob((blob) => save(blob, "explorer.png"), "image/png");
    };
    image.src = url;
  });

  fill();
  scene = model.get("scene");
  if (scene && scene.ok) feasible = scene;
  draw();
  return () => { playing = null; root.remove(); };
}

export default { render };
