"""The explorer's page: Starlette with uvicorn, bound to 127.0.0.1, and one WebSocket per tab.

A tab sends its settings as they change; the server keeps only the latest that it has not yet
planned (a later message replaces an earlier one), so a fast drag never queues work, and plans it
in a worker thread. Each answer carries the ``seq`` of the message it answers. Closing the tab
ends its tasks. The WebSocket refuses an ``Origin`` other than the page's own.
"""

from __future__ import annotations

import asyncio
import json
import threading
import webbrowser
from typing import Any

from starlette.applications import Starlette
from starlette.responses import FileResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from . import DEFAULTS, STATIC, frames, methods, scene, trajectory_csv

#: The only host the server binds to.
HOST = "127.0.0.1"

#: The largest message a tab may send [bytes]; uvicorn closes the socket of a larger one (1009).
MAX_MESSAGE = 65536

#: uvicorn's settings: quiet, a bound on a message's size, and no compression (on localhost it
#: costs more time than it saves).
UVICORN: dict[str, Any] = {"log_level": "warning", "ws_max_size": MAX_MESSAGE, "ws_per_message_deflate": False}

#: The WebSocket close code of a refused origin or a malformed message (policy violation).
POLICY_VIOLATION = 1008


def _dumps(value: Any) -> str:
    return json.dumps(value, allow_nan=False)


async def _index(_request: Any) -> Response:
    return FileResponse(STATIC / "index.html", media_type="text/html")


def _allowed(websocket: WebSocket, origins: tuple[str, ...] | None) -> bool:
    origin = websocket.headers.get("origin")
    if origins is not None:
        return origin in origins
    port = websocket.url.port
    return origin in (f"http://{HOST}:{port}", f"http://localhost:{port}")


#: The sockets open now, each with its worker task: a closed tab leaves this set.
OPEN: set[WebSocket] = set()

#: The kinds of message a tab sends.
KINDS = ("scene", "frames", "csv")


def answer(message: dict[str, Any]) -> dict[str, Any]:
    """The answer to one message of a front end (``kind`` one of :data:`KINDS`, ``settings``):
    a scene, frames or a CSV, or the message of what went wrong; never an exception."""
    kind, settings = message.get("kind"), message.get("settings")
    try:
        if kind == "scene":
            return {"kind": "scene", "scene": scene(settings)}  # type: ignore[arg-type]
        if kind == "frames":
            return {"kind": "frames", "frames": frames(settings)}  # type: ignore[arg-type]
        return {"kind": "csv", "ok": True, "csv": trajectory_csv(settings)}  # type: ignore[arg-type]
    except Exception as error:  # an infeasible or invalid plan, or no memory: its message, on the page
        failed = {"ok": False, "kind": "invalid", "error": f"{type(error).__name__}: {error}", "settings": None}
        return {"kind": kind, "scene": failed, "frames": failed, "ok": False, "error": failed["error"]}


async def _socket(websocket: WebSocket, origins: tuple[str, ...] | None) -> None:
    if not _allowed(websocket, origins):
        await websocket.close(code=POLICY_VIOLATION)  # before accept: the handshake gets 403
        return
    await websocket.accept()
    await websocket.send_text(_dumps({"kind": "hello", "methods": methods(), "defaults": DEFAULTS}))
    latest: dict[str, Any] = {}  # kind -> the newest message of that kind not yet answered
    ready = asyncio.Event()
    sent_reach: list[str] = []  # the reachable set the tab has, by its JSON text

    async def send_scene(reply: dict[str, Any]) -> None:
        # The reachable set changes only with the method, n and the limit: it is sent when it
        # changes, as its own message, and a scene says the tab has it already ("reach": "same").
        scene = reply["scene"]
        if scene.get("reach") is not None:
            text = _dumps(scene["reach"])
            if sent_reach != [text]:
                await websocket.send_text(f'{{"kind": "reach", "reach": {text}}}')
                sent_reach[:] = [text]
            reply = {**reply, "scene": {**scene, "reach": "same"}}
        await websocket.send_text(_dumps(reply))

    async def work() -> None:
        while True:
            await ready.wait()
            ready.clear()
            while latest:
                kind = next(iter(latest))
                message = latest.pop(kind)
                reply = await asyncio.to_thread(answer, message)
                reply["seq"] = message.get("seq")
                if reply["kind"] == "scene":
                    await send_scene(reply)
                else:
                    await websocket.send_text(_dumps(reply))

    worker = asyncio.create_task(work())
    OPEN.add(websocket)
    try:
        while True:
            text = await websocket.receive_text()
            try:
                message = json.loads(text)
                if not isinstance(message, dict) or message.get("kind") not in KINDS:
                    raise ValueError(f"message: must be a JSON object with a kind in {KINDS}")
            except ValueError as error:
                await websocket.send_text(_dumps({"kind": "error", "error": str(error)}))
                continue
            latest.pop(message["kind"], None)  # the newer message replaces an older one, at the back
            latest[message["kind"]] = message
            ready.set()
    except (WebSocketDisconnect, RuntimeError):
        pass  # the tab closed (a send after close raises RuntimeError in the worker too)
    finally:
        OPEN.discard(websocket)
        worker.cancel()
        await asyncio.gather(worker, return_exceptions=True)


def make_app(allowed_origins: tuple[str, ...] | None = None) -> Starlette:
    """The application; see :func:`ballplate.explore.app`."""
    origins = None if allowed_origins is None else tuple(allowed_origins)

    async def socket(websocket: WebSocket) -> None:
        await _socket(websocket, origins)

    return Starlette(
        routes=[
            Route("/", _index),
            WebSocketRoute("/ws", socket),
            Mount("/static", StaticFiles(directory=STATIC), name="static"),
        ]
    )


def run(port: int, open_browser: bool) -> None:
    """Serve on ``HOST:port`` until interrupted; see :func:`ballplate.explore.serve`."""
    import uvicorn

    config = uvicorn.Config(make_app(), host=HOST, port=port, **UVICORN)
    server = uvicorn.Server(config)

    def announce() -> None:
        while not server.started:
            if server.should_exit:
                return
            threading.Event().wait(0.05)
        bound = server.servers[0].sockets[0].getsockname()[1]
        url = f"http://{HOST}:{bound}/"
        print(f"ballplate explore: {url} (Ctrl-C stops)", flush=True)
        if open_browser:
            webbrowser.open(url)

    threading.Thread(target=announce, daemon=True).start()
    server.run()
