"""The explorer's page: its server over a WebSocket, and the page in a real browser (Debian's
Chromium driven by Playwright, launched by its executable; no browser is downloaded).

The browser tests skip where Playwright or Chromium is missing. Screenshots of each state go to
``$BALLPLATE_EXPLORER_SCREENSHOTS`` (default: pytest's temporary directory).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import shutil
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ballplate

pytest.importorskip("starlette", reason="the explore extra (starlette) is not installed")
uvicorn = pytest.importorskip("uvicorn", reason="the explore extra (uvicorn) is not installed")
ws_client = pytest.importorskip("websockets.sync.client", reason="the explore extra (websockets) is not installed")

from ballplate.explore import server as explore_server  # noqa: E402

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope="module")
def url() -> Iterator[str]:
    config = uvicorn.Config(explore_server.make_app(), host="127.0.0.1", port=0, **explore_server.UVICORN)
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        assert time.monotonic() < deadline, "the server did not start"
        time.sleep(0.02)
    port = server.servers[0].sockets[0].getsockname()[1]
    yield f"127.0.0.1:{port}"
    server.should_exit = True
    thread.join(10)


def connect(url: str, origin: str | None = None) -> Any:
    return ws_client.connect(f"ws://{url}/ws", origin=origin or f"http://{url}", open_timeout=10)


def receive(socket: Any) -> dict[str, Any]:
    message: dict[str, Any] = json.loads(socket.recv(timeout=30))
    return message


def receive_answer(socket: Any) -> dict[str, Any]:
    """The next answer, past the reachable sets sent before the scenes that use them."""
    message = receive(socket)
    while message["kind"] == "reach":
        message = receive(socket)
    return message


def wait_open(count: int) -> None:
    deadline = time.monotonic() + 10
    while len(explore_server.OPEN) != count:
        assert time.monotonic() < deadline, f"{len(explore_server.OPEN)} sockets open, expected {count}"
        time.sleep(0.02)


# --- the server over its WebSocket (no browser) -----------------------------------------------


def test_socket_offers_every_method_of_the_core(url: str) -> None:
    with connect(url) as socket:
        hello = receive(socket)
        assert hello["kind"] == "hello"
        assert hello["methods"] == {m: list(t) for m, t in ballplate.TIMINGS.items()}
        assert hello["defaults"] == json.loads(json.dumps(ballplate.explore.DEFAULTS))


def test_socket_refuses_other_origins(url: str) -> None:
    from websockets.exceptions import InvalidStatus

    for origin in ("http://evil.example", "http://127.0.0.1:1", "null"):
        with pytest.raises(InvalidStatus) as refused:
            connect(url, origin)
        assert refused.value.response.status_code == 403
    with pytest.raises(InvalidStatus):  # no Origin header at all
        ws_client.connect(f"ws://{url}/ws", open_timeout=10)
    port = url.rsplit(":", 1)[1]
    with connect(url, f"http://localhost:{port}") as socket:  # the page's other name
        assert receive(socket)["kind"] == "hello"


def test_bad_parameters_get_messages_not_server_errors(url: str) -> None:
    cases = {
        "radius": (-1, "radius: must be > 0"),
        "n": (0, "n: must be an integer from 1"),
        "method": ("spiral", "method: must be one of"),
        "duration": ("abc", "duration: must be a real number"),
        "max_polar_angle": (3.0, "max_polar_angle: must be in (0, pi/2]"),
        "goal": ([1, "x", 0], "goal"),
        "start": ([0, 0, 0], "start: must be 5 numbers"),
    }
    with connect(url) as socket:
        receive(socket)
        for seq, (name, (value, expected)) in enumerate(cases.items()):
            socket.send(json.dumps({"kind": "scene", "seq": seq, "settings": {name: value}}))
            answer = receive(socket)
            assert answer["seq"] == seq
            assert not answer["scene"]["ok"]
            assert answer["scene"]["kind"] == "invalid"
            assert expected in answer["scene"]["error"], (name, answer["scene"]["error"])
        for text in ("not json", "[1, 2]", json.dumps({"kind": "shutdown"}), json.dumps({"settings": {}})):
            socket.send(text)
            assert receive(socket)["kind"] == "error"
        socket.send(json.dumps({"kind": "frames", "settings": {"radius": 0}}))
        assert "radius" in receive(socket)["frames"]["error"]
        socket.send(json.dumps({"kind": "csv", "settings": "none"}))
        assert "settings: must be a dict" in receive(socket)["error"]
        # The socket still plans after all that.
        socket.send(json.dumps({"kind": "scene", "seq": 99, "settings": {}}))
        assert receive_answer(socket)["scene"]["ok"]
    # A message past the size limit closes its socket (1009, message too big); others go on.
    from websockets.exceptions import ConnectionClosedError

    with connect(url) as socket, connect(url) as other:
        receive(socket), receive(other)
        socket.send("x" * (explore_server.MAX_MESSAGE + 1))
        with pytest.raises(ConnectionClosedError) as closed:
            receive(socket)
        assert closed.value.rcvd.code == 1009
        other.send(json.dumps({"kind": "scene", "seq": 1, "settings": {}}))
        assert receive_answer(other)["scene"]["ok"]


def test_messages_are_coalesced_to_the_latest(url: str) -> None:
    goals = [[0.1 + 0.002 * k, 0.2, 0.3] for k in range(60)]
    with connect(url) as socket:
        receive(socket)
        for seq, goal in enumerate(goals):
            socket.send(json.dumps({"kind": "scene", "seq": seq, "settings": {"goal": goal}}))
        messages = [receive(socket)]
        while messages[-1].get("seq") != len(goals) - 1:
            messages.append(receive(socket))
        answers = [m for m in messages if m["kind"] == "scene"]
        seqs = [a["seq"] for a in answers]
        # A reachable set is sent once, before the first scene of its n; scenes after it say "same".
        assert messages[0]["kind"] == "reach"
        for before, after in itertools.pairwise(messages):
            if after["kind"] == "reach":
                assert before["kind"] == "scene" and before["scene"]["numbers"]["n"] != after["reach"]["n"]
        assert all(a["scene"]["reach"] == "same" for a in answers)
        assert seqs == sorted(seqs)
        assert len(answers) < len(goals)  # some were replaced before they were planned
        assert answers[-1]["scene"]["settings"]["goal"] == goals[-1]


def test_scene_is_the_librarys_plan() -> None:
    settings = {"goal": [0.25, -0.1, 1.0], "n": 5, "method": "circles"}
    scene = ballplate.explore.scene(settings)
    plan = ballplate.plan((0.25, -0.1), 1.0, 5, method="circles", radius=0.2)
    assert scene["plan"] == plan.to_dict()
    end = scene["path"][-1]["points"][-1]
    assert math.dist(end, plan.target) < 1e-6  # 96 RK4 steps a step; a pixel of the view is 1e-3 m
    assert scene["dot"] == pytest.approx([math.hypot(0.25, -0.1) / 0.2, 1.0])
    reach = ballplate.reachable("circles", 1.0, 5)
    assert len(scene["reach"]["bands"]) == len(reach.branch)
    # The goal's dot lies in the band of its branch.
    assert ballplate.reachable_mask(math.hypot(0.25, -0.1), 1.0, "circles", 0.2, 5)
    between = ballplate.explore.scene({"start": [0.1, 0.0, 0.0, 0.0, 0.0], "goal_body": [0.0, 0.2]})
    assert between["kind"] == "between"
    assert between["path"][0]["colour"] == "green"
    expected = ballplate.plan_between((0.1, 0, 0, 0, 0), (0.0, 0.2, *ballplate.explore.DEFAULTS["goal"]), radius=0.2)
    assert between["plan"] == json.loads(json.dumps(expected.to_dict()))


def test_frames_run_the_trajectory() -> None:
    frames = ballplate.explore.frames({"duration": 2.0, "method": "circles", "timing": "rest", "n": 4})
    trajectory = ballplate.plan((0.2, 0.3), math.pi / 6, 4, method="circles", radius=0.2).trajectory(2.0, "rest")
    t = np.array(frames["t"])
    assert t[0] == 0 and t[-1] == 2.0 and len(t) == 4 * ballplate.explore.FRAMES_PER_STEP + 1
    assert np.allclose(frames["contact"], np.c_[trajectory.state(t).u_a, trajectory.state(t).v_a])
    rotations = np.array(frames["rotation"]).reshape(-1, 3, 3)
    assert np.allclose(rotations @ np.swapaxes(rotations, 1, 2), np.eye(3), atol=1e-12)
    # The body's contact point, rotated to the plane, lies below the centre, on the plane.
    contact = np.einsum("kij,kj->ki", rotations, np.array(frames["body"]))
    assert np.allclose(contact, [0, 0, -1], atol=1e-9)


# --- the page in a browser ------------------------------------------------------------------


def chromium() -> str | None:
    found = os.environ.get("BALLPLATE_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    return found if found and Path(found).exists() else None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (pip install playwright)")
    executable = chromium()
    if executable is None:
        pytest.skip("Chromium is not installed (apt-get install chromium)")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=["--no-sandbox", "--disable-gpu"])
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = os.environ.get("BALLPLATE_EXPLORER_SCREENSHOTS")
    out = Path(where) if where else tmp_path_factory.mktemp("explorer")
    out.mkdir(parents=True, exist_ok=True)
    return out


def open_page(browser: Any, url: str) -> Any:
    page = browser.new_page(viewport={"width": 1300, "height": 900}, accept_downloads=True)
    page.goto(f"http://{url}/")
    page.wait_for_selector(".ballplate-explorer[data-ok=true]", timeout=20000)
    return page


def settled(page: Any) -> dict[str, Any]:
    """Wait until the page has the scene of its latest settings; returns that scene."""
    page.wait_for_function("document.getElementById('explorer').ballplate.settled()", timeout=20000)
    scene: dict[str, Any] = page.evaluate("document.getElementById('explorer').ballplate.scene()")
    return scene


def handle_centre(page: Any, selector: str) -> tuple[float, float]:
    box = page.locator(selector).bounding_box()
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def drag(page: Any, selector: str, to: tuple[float, float], steps: int = 12) -> None:
    x, y = handle_centre(page, selector)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(*to, steps=steps)
    page.mouse.up()


def shoot(page: Any, path: Path) -> None:
    """A screenshot of the explorer (the page's heading and margins left out)."""
    page.locator(".ballplate-explorer").screenshot(path=str(path))


def page_numbers(page: Any) -> dict[str, str]:
    cells = page.locator("[data-number]")
    return {cells.nth(i).get_attribute("data-number"): cells.nth(i).inner_text() for i in range(cells.count())}


def check_numbers(page: Any, plan: ballplate.Plan) -> None:
    shown = page_numbers(page)
    assert int(shown["n"]) == plan.n
    for name in ("a", "b", "theta", "max_polar_angle_reached"):
        value = getattr(plan, name)
        assert float(shown[name]) == float(f"{value:.6g}"), (name, shown[name], value)
        assert len(shown[name].replace("-", "").replace(".", "").split("e")[0].lstrip("0")) == 6  # six digits
    assert shown["residual"] == f"{plan.residual:.2e}"
    assert float(shown["time_ms"]) > 0


def svg_point(page: Any, client: tuple[float, float]) -> tuple[float, float]:
    """The plane view's own coordinates of a point on the screen (inside its border)."""
    x, y = page.evaluate(
        """([x, y]) => { const view = document.querySelector('svg.plane');
                         const p = new DOMPoint(x, y).matrixTransform(view.getScreenCTM().inverse());
                         return [p.x, p.y]; }""",
        list(client),
    )
    return x, y


def path_end(page: Any) -> tuple[float, float]:
    points = page.locator("svg.plane g.path polyline").last.get_attribute("points")
    x, y = points.split()[-1].split(",")
    return float(x), float(y)


def goal_of(page: Any) -> list[float]:
    goal: list[float] = json.loads(page.locator(".ballplate-explorer").get_attribute("data-goal"))
    return goal


def set_field(page: Any, setting: str, value: str) -> None:
    field = page.locator(f"input[data-setting='{setting}']")
    field.fill(value)
    field.dispatch_event("change")


def test_page(browser: Any, url: str, shots: Path) -> None:
    page = open_page(browser, url)
    shoot(page, shots / "explorer_opened.png")
    plane = page.locator("svg.plane").bounding_box()
    # Three drags of the goal, each checked against ballplate.plan for the goal the page holds.
    for k, (fx, fy) in enumerate([(0.70, 0.30), (0.35, 0.25), (0.62, 0.62)]):
        to = (plane["x"] + fx * plane["width"], plane["y"] + fy * plane["height"])
        drag(page, ".goal-handle", to)
        scene = settled(page)
        x, y, psi = goal_of(page)
        plan = ballplate.plan((x, y), psi, "auto", method="viviani", radius=0.2)
        assert scene["plan"] == plan.to_dict()
        check_numbers(page, plan)
        assert math.dist(path_end(page), svg_point(page, to)) <= 1.0  # the drawn path ends at the goal
        shoot(page, shots / f"explorer_drag_{k + 1}.png")
    # A contact area limited to a cap: the plan keeps within it, the cap is drawn on the body.
    set_field(page, "max_polar_angle", "1.2")
    scene = settled(page)
    x, y, psi = goal_of(page)
    plan = ballplate.plan((x, y), psi, "auto", method="viviani", radius=0.2, max_polar_angle=1.2)
    assert scene["plan"] == plan.to_dict()
    check_numbers(page, plan)
    assert page.locator("svg.body polyline.cap").count() == 1
    shoot(page, shots / "explorer_cap.png")
    set_field(page, "max_polar_angle", "")
    settled(page)
    # The heading handle turns psi.
    gx, gy = handle_centre(page, ".goal-handle")
    drag(page, ".heading-handle", (gx, gy - 50))
    settled(page)
    assert goal_of(page)[2] == pytest.approx(math.pi / 2, abs=0.05)
    x, y, psi = goal_of(page)
    # Method and n switched.
    page.select_option("select[data-setting=method]", "circles")
    set_field(page, "n", "6")
    scene = settled(page)
    plan = ballplate.plan((x, y), psi, 6, method="circles", radius=0.2)
    assert scene["plan"] == plan.to_dict()
    check_numbers(page, plan)
    timings = page.locator("select[data-setting=timing] option").all_inner_texts()
    assert timings == list(ballplate.TIMINGS["circles"])
    shoot(page, shots / "explorer_circles_n6.png")
    # Play to the end.
    set_field(page, "duration", "1.0")
    settled(page)
    page.click("button[data-action=play]")
    page.wait_for_selector(".ballplate-explorer[data-playing=ended]", timeout=20000)
    frames = 6 * ballplate.explore.FRAMES_PER_STEP + 1  # a frame a second of 30 would be fewer
    assert page.locator(".ballplate-explorer").get_attribute("data-frame") == f"{frames}/{frames}"
    assert page.locator(".status").inner_text() == "t = 1.00 s of 1.00 s"
    shoot(page, shots / "explorer_played.png")
    # Downloads: the plan's JSON equals to_dict(), the trajectory's CSV the library's, PNG and SVG.
    with page.expect_download() as download:
        page.click("button[data-action=json]")
    assert json.loads(Path(download.value.path()).read_text()) == plan.to_dict()
    with page.expect_download() as download:
        page.click("button[data-action=csv]")
    table = np.loadtxt(download.value.path(), delimiter=",", skiprows=1)
    assert np.array_equal(table, plan.trajectory(1.0, "quintic").sample(100.0).table())
    with page.expect_download() as download:
        page.click("button[data-action=png]")
    assert Path(download.value.path()).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with page.expect_download() as download:
        page.click("button[data-action=svg]")
    assert Path(download.value.path()).read_text().startswith("<svg")
    # An infeasible goal: n = 1 and a goal far away; the reason shows, the last plan stays in grey.
    set_field(page, "n", "1")
    settled(page)
    far = (plane["x"] + 0.97 * plane["width"], plane["y"] + 0.03 * plane["height"])
    drag(page, ".goal-handle", far)
    scene = settled(page)
    assert not scene["ok"]
    x, y, psi = goal_of(page)
    with pytest.raises(ballplate.InfeasibleTarget) as reason:
        ballplate.plan((x, y), psi, 1, method="circles", radius=0.2)
    assert page.locator(".message").inner_text() == f"infeasible: {reason.value}"
    assert page.locator("svg.plane g.path polyline").count() == 0
    assert page.locator("svg.plane g.ghost polyline[stroke='#888']").count() > 0
    shoot(page, shots / "explorer_infeasible.png")
    # Another start state: plan_between, its geodesic stages drawn in green.
    set_field(page, "n", "auto")
    set_field(page, "start.0", "0.3")
    scene = settled(page)
    x, y, psi = goal_of(page)
    expected = ballplate.plan_between((0.3, 0, 0, 0, 0), (0, 0, x, y, psi), method="circles", radius=0.2)
    assert scene["kind"] == "between"
    assert scene["plan"] == json.loads(json.dumps(expected.to_dict()))
    assert page.locator("svg.plane g.path polyline").first.get_attribute("stroke") == "green"
    shoot(page, shots / "explorer_between.png")
    set_field(page, "start.0", "0")
    settled(page)
    # Bad parameters typed in: a message on the page, and the page goes on planning.
    set_field(page, "radius", "-1")
    settled(page)
    assert page.locator(".message").inner_text() == "radius: must be > 0, not -1.0"
    set_field(page, "radius", "abc")
    settled(page)
    assert page.locator(".message").inner_text() == "radius: must be a real number, not str"
    set_field(page, "radius", "0.2")
    set_field(page, "n", "auto")
    page.select_option("select[data-setting=method]", "viviani")
    assert settled(page)["ok"]
    assert page.locator(".message").inner_text() == ""
    page.close()


def test_tab_closed_mid_drag_frees_its_socket(browser: Any, url: str) -> None:
    wait_open(0)  # the tabs of the tests before have closed
    page = open_page(browser, url)
    wait_open(1)
    x, y = handle_centre(page, ".goal-handle")
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(30):
        page.mouse.move(x + 3 * k, y + 2 * k)
    page.close()  # mid-drag, the button still down
    wait_open(0)
    # The server goes on serving.
    with connect(url) as socket:
        assert receive(socket)["kind"] == "hello"


def test_cli_serves_on_localhost_only(tmp_path: Path) -> None:
    import socket
    import subprocess
    import sys
    import urllib.request

    command = [sys.executable, "-c", "from ballplate.cli import main; main()", "explore", "--port", "0", "--no-browser"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        assert line.startswith("ballplate explore: http://127.0.0.1:"), line
        address = line.split()[2]
        port = int(address.rstrip("/").rsplit(":", 1)[1])
        with urllib.request.urlopen(address, timeout=10) as response:
            assert b"explorer" in response.read()
        with urllib.request.urlopen(f"{address}static/explorer.js", timeout=10) as response:
            assert b"export function render" in response.read()
        others = {ip for *_, (ip, *_) in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)}
        for ip in sorted(ip for ip in others if not ip.startswith("127.")):
            with pytest.raises(OSError), socket.create_connection((ip, port), timeout=2):
                pass
    finally:
        process.terminate()
        process.wait(10)


def test_cli_refuses_bad_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    from ballplate import cli

    assert cli.main(["explore", "--port", "70000", "--no-browser"]) == 1
    assert capsys.readouterr().err == "ballplate: error: port: must be an integer from 0 to 65535, not 70000\n"
    with pytest.raises(SystemExit) as exit_:
        cli.main(["explore", "--port", "eighty"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1  # one line, no usage block


# The Jupyter widget's front end in the browser: explorer.js with an anywidget-like model whose
# changes go to a ballplate.widgets.Explorer in this process as comm state updates, and whose
# state follows the widget's, as the kernel sends it.
WIDGET_HOST = """
import { render } from "./explorer.js";
const state = JSON.parse(await window.widgetState());
const listeners = {};
let changed = {};
const emit = (name, value) => (listeners[name] || []).forEach((f) => f(value));
const apply = (update) => { for (const [k, v] of Object.entries(update)) { state[k] = v; emit(`change:${k}`); } };
const model = {
  get: (name) => state[name],
  set: (name, value) => { state[name] = value; changed[name] = value; emit(`change:${name}`); },
  on: (name, f) => (listeners[name] = listeners[name] || []).push(f),
  save_changes: async () => {
    const c = changed;
    changed = {};
    apply(JSON.parse(await window.widgetUpdate(JSON.stringify(c))));
  },
  send: async (content) => emit("msg:custom", JSON.parse(await window.widgetCustom(JSON.stringify(content)))),
};
window.widgetPush = apply;
render({ model, el: document.getElementById("explorer") });
"""


def test_widget_front_end(browser: Any, url: str) -> None:
    pytest.importorskip("anywidget", reason="the widgets extra (anywidget) is not installed")
    from ballplate.widgets import Explorer

    explorer = Explorer(method="viviani", n="auto")
    sent: list[Any] = []
    explorer.send = sent.append

    def update(text: str) -> str:  # a state update through the comm, then the state the kernel sends back
        state = json.loads(text)
        explorer._handle_msg(
            {"content": {"data": {"method": "update", "state": state, "buffer_paths": []}}, "buffers": []}
        )
        return json.dumps({"scene": explorer.scene})

    def custom(text: str) -> str:
        explorer._handle_msg({"content": {"data": {"method": "custom", "content": json.loads(text)}}, "buffers": []})
        return json.dumps(sent[-1])

    page = browser.new_page(viewport={"width": 1300, "height": 900})
    page.expose_function(
        "widgetState", lambda: json.dumps({k: getattr(explorer, k) for k in ("settings", "methods", "scene")})
    )
    page.expose_function("widgetUpdate", update)
    page.expose_function("widgetCustom", custom)
    page.route("**/static/page.js", lambda route: route.fulfill(body=WIDGET_HOST, content_type="text/javascript"))
    page.goto(f"http://{url}/")
    page.wait_for_selector(".ballplate-explorer[data-ok=true]", timeout=20000)
    # Setting the goal from Python moves the handle (the kernel sends the new settings and scene).
    explorer.goal = (0.3, -0.1, 1.2)
    page.evaluate("(state) => window.widgetPush(state)", {"settings": explorer.settings, "scene": explorer.scene})
    pixel = page.evaluate("document.getElementById('explorer').ballplate.toPixel([0.3, -0.1])")
    handle = page.locator(".goal-handle")
    assert float(handle.get_attribute("cx")) == pytest.approx(pixel[0]) and float(
        handle.get_attribute("cy")
    ) == pytest.approx(pixel[1])
    assert float(page.locator("[data-number=a]").inner_text()) == float(f"{explorer.plan.a:.6g}")
    # A drag in the browser: explorer.plan follows.
    box = page.locator("svg.plane").bounding_box()
    drag(page, ".goal-handle", (box["x"] + 0.3 * box["width"], box["y"] + 0.3 * box["height"]))
    settled(page)
    x, y, psi = goal_of(page)
    assert explorer.goal == (x, y, psi)
    assert explorer.plan == ballplate.plan((x, y), psi, "auto", radius=0.2)
    check_numbers(page, explorer.plan)
    # Play, answered through the widget's custom messages.
    page.click("button[data-action=play]")
    page.wait_for_selector(".ballplate-explorer[data-playing=ended]", timeout=30000)
    page.close()
