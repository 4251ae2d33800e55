// The page's host of explorer.js: a model with anywidget's interface (get, set, on, save_changes,
// send) whose changes travel over a WebSocket to ballplate's server, which plans them.

import { render } from "./explorer.js";

function connect() {
  const socket = new WebSocket(`ws://${location.host}/ws`);
  const state = {};
  const listeners = {};
  let seq = 0;
  let reach = null;
  const emit = (name, value) => (listeners[name] || []).forEach((f) => f(value));
  const model = {
    get: (name) => state[name],
    set: (name, value) => { state[name] = value; },
    on: (name, callback) => { (listeners[name] = listeners[name] || []).push(callback); },
    off: (name, callback) => { listeners[name] = (listeners[name] || []).filter((f) => f !== callback); },
    save_changes: () => socket.send(JSON.stringify({ kind: "scene", seq: ++seq, settings: state.settings })),
    send: (content) => socket.send(JSON.stringify({ seq: ++seq, ...content })),
  };
  const el = document.getElementById("explorer");
  socket.addEventListener("message", (event) => {
    const msg = JSON.parse(event.data);
    if (msg.kind === "hello") {
      state.methods = msg.methods;
      state.settings = msg.defaults;
      state.scene = null;
      render({ model, el });
      model.save_changes();
    } else if (msg.kind === "reach") {
      reach = msg.reach; // the reachable set of the scenes that follow, sent when it changes
    } else if (msg.kind === "scene") {
      const scene = msg.scene.reach === "same" ? { ...msg.scene, reach } : msg.scene;
      state.scene = { ...scene, serial: msg.seq };
      emit("change:scene");
    } else if (msg.kind === "error") {
      el.dataset.socketError = msg.error;
    } else {
      emit("msg:custom", msg);
    }
  });
  socket.addEventListener("close", () => {
    document.body.dataset.socket = "closed";
  });
  socket.addEventListener("open", () => {
    document.body.dataset.socket = "open";
  });
}

connect();
