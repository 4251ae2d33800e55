"""The explorer's latency: from a drag event to the frame that shows its plan, in the browser.

The page (``ballplate explore``, in a process of its own) in Debian's Chromium driven by
Playwright. Two measurements, over the same page:

* 200 drags, one at a time: the goal is held and moved once, and the page times the move's
  event (``event.timeStamp``) to the animation frame after the new plan is drawn. This is the
  whole round trip: the WebSocket, ``ballplate.explore.scene`` (the plan, its simulation for the
  path, the reachable set when ``n`` changes) and the redraw.
* A drag of 100 events a second for 3 seconds: events coalesce to the latest, so the latency of
  each drawn frame stays bounded instead of growing with a queue. Prints the frames drawn, and the
  median and 95th percentile of the latency of the events that a frame answered.

Run from the repository root (needs the explore-test extra and ``apt-get install chromium``):

    python benches/explorer.py

Exits non-zero if the median latency of the 200 drags exceeds 50 ms.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time

from playwright.sync_api import sync_playwright

BAR_MS = 50.0


def serve() -> tuple[subprocess.Popen[str], str]:
    """``ballplate explore`` in a process of its own, as a user runs it; its URL."""
    command = [sys.executable, "-c", "from ballplate.cli import main; main()", "explore", "--port", "0", "--no-browser"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    assert process.stdout is not None
    return process, process.stdout.readline().split()[2]


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drags", type=int, default=200)
    parser.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = parser.parse_args()
    server, url = serve()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=args.chromium, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1300, "height": 900})
        page.goto(url)
        page.wait_for_selector(".ballplate-explorer[data-ok=true]")
        box = page.locator(".goal-handle").bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        latencies = "document.getElementById('explorer').ballplate.latencies"
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(args.drags):  # a small circle of goals around the paper's example
            done = page.evaluate(f"{latencies}.length")
            dx, dy = 30 * ((k % 20) / 10 - 1), 15 * ((k // 20) % 2)
            page.mouse.move(x + dx, y + dy)
            page.wait_for_function(f"{latencies}.length > {done}")
        single = page.evaluate(latencies)[: args.drags]
        phases = page.evaluate("document.getElementById('explorer').ballplate.phases")[: args.drags]
        page.evaluate(f"{latencies}.length = 0")
        drawn = "Number(document.querySelector('.ballplate-explorer').dataset.drawn)"
        before = page.evaluate(drawn)
        # 100 events a second for 3 seconds.
        began = time.perf_counter()
        for k in range(300):
            page.mouse.move(x + 40 * ((k % 50) / 25 - 1), y + 20 * ((k // 50) % 2))
            time.sleep(max(0.0, began + (k + 1) / 100 - time.perf_counter()))
        page.wait_for_timeout(500)
        page.mouse.up()
        stream = page.evaluate(latencies)
        frames = page.evaluate(drawn) - before
        browser.close()
    server.terminate()
    server.wait(10)
    median, p95 = statistics.median(single), percentile(single, 0.95)
    print(f"{len(single)} drags, drag event to redrawn frame: median {median:.1f} ms, 95th percentile {p95:.1f} ms")
    round_trip, drawing, frame = (statistics.median(p[i] for p in phases) for i in range(3))
    print(
        f"  medians of its parts: event to the plan's arrival (socket, planning, JSON) {round_trip:.1f} ms, "
        f"drawing {drawing:.1f} ms, waiting for the frame {frame:.1f} ms"
    )
    print(
        f"100 events/s for 3 s: 300 events, {frames} plans drawn for them; latency of the events "
        f"answered: median {statistics.median(stream):.1f} ms, 95th percentile {percentile(stream, 0.95):.1f} ms, "
        f"max {max(stream):.1f} ms"
    )
    if median > BAR_MS:
        print(f"median {median:.1f} ms exceeds the bar of {BAR_MS:g} ms", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
