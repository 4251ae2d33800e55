"""Reliability: threads, interrupts, memory bounds and determinism.

Each test measures its protection directly: results from 4 threads against serial ones, the time
from SIGINT to KeyboardInterrupt in a subprocess, peak memory of a subprocess, and fingerprints
of the same calls under other thread counts and the SSE2 fallback.
"""

from __future__ import annotations

import concurrent.futures
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import ballplate
from ballplate.paper import EXAMPLE

PAPER = {m: ballplate.plan(method=m, **EXAMPLE) for m in ("circles", "viviani")}


def run_python(code: str, env: dict | None = None, **kwargs) -> subprocess.CompletedProcess:
    environment = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          env=environment, timeout=300, **kwargs)  # fmt: skip


# -- threads -----------------------------------------------------------------------------------


def _jobs():
    """Work for every entry point that computes: plans, steps over arrays, a map, a trajectory."""
    a, b = np.meshgrid(np.linspace(0.105, 0.19, 23), np.linspace(-0.045, 0.045, 17), indexing="ij")
    trajectory = PAPER["circles"].trajectory(8.0, "quintic")
    t = np.linspace(0.0, 8.0, 3001)
    return [
        lambda: [
            ballplate.plan((0.2, 0.3 - 0.01 * k), math.pi / 6, 4, method=m, radius=0.2).a
            for k in range(3)
            for m in ("circles", "viviani")
        ],
        lambda: ballplate.viviani_step(a, b, 0.2),
        lambda: ballplate.step_map("viviani", 0.2, 48).h,
        lambda: ballplate.circle_step(a * 0.5, b + 0.06, 0.2),
        lambda: trajectory.evaluate(t, 3),
        lambda: ballplate.simulate(PAPER["viviani"], 256).psi,
    ]


def _bits(result) -> bytes:
    return (
        np.concatenate([np.ravel(np.asarray(x, dtype=np.float64)) for x in np.atleast_1d(result)]).tobytes()
        if isinstance(result, tuple)
        else np.asarray(result, dtype=np.float64).tobytes()
    )


def test_four_threads_at_once_give_the_serial_results_to_the_bit():
    jobs = _jobs()
    serial = [_bits(job()) for job in jobs]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        futures = [(i, pool.submit(jobs[i])) for _ in range(4) for i in range(len(jobs))]
        for i, future in futures:
            assert _bits(future.result()) == serial[i], f"job {i}"


def test_the_gil_is_released_while_the_core_computes():
    a = np.full(16384, 0.15)
    b = np.linspace(-0.02, 0.02, a.size)
    ticks, done = [], threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        start = time.perf_counter()
        ballplate.viviani_step(a, b, 0.2, steps=1024)  # one chunk of the core's work
        elapsed = time.perf_counter() - start
    finally:
        done.set()
        ticker.join()
    during = [t for t in ticks if start <= t <= start + elapsed]
    gaps = np.diff([start, *during, start + elapsed])
    assert elapsed > 0.1, "too short a call to tell"
    # With the GIL held the ticker would stop for the whole call.
    assert gaps.max() < 0.5 * elapsed, (gaps.max(), elapsed)


def test_set_num_threads_sizes_the_pool_and_results_do_not_depend_on_it():
    before = ballplate.get_num_threads()
    try:
        results = {}
        for threads in (1, 3):
            ballplate.set_num_threads(threads)
            assert ballplate.get_num_threads() == threads
            results[threads] = ballplate.step_map("viviani", 0.2, 40).h.tobytes()
        assert results[1] == results[3]
    finally:
        ballplate.set_num_threads(before)
    with pytest.raises(ValueError, match=r"^threads:"):
        ballplate.set_num_threads(0)


def test_rayon_num_threads_sizes_the_pool():
    out = run_python("import ballplate; print(ballplate.get_num_threads())", env={"RAYON_NUM_THREADS": "3"})
    assert out.stdout.strip() == "3", out.stderr


# -- interrupts --------------------------------------------------------------------------------


def _interrupt_latency(call: str, prepare: str = "") -> float:
    """Seconds from SIGINT to KeyboardInterrupt in a subprocess 1 s into the core's work of ``call``.

    ``prepare`` is the NumPy work ``call`` does before the core starts (NumPy itself answers Ctrl-C
    only when it returns): it is timed first, and SIGINT waits for twice that time more.
    """
    script = f"""
        import time, numpy as np, ballplate
        start = time.monotonic()
        {prepare}
        print("ready", 2 * (time.monotonic() - start), flush=True)
        try:
            {call}
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
    """
    process = subprocess.Popen([sys.executable, "-c", textwrap.dedent(script)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        ready, prepared = process.stdout.readline().split()
        assert ready == "ready"
        time.sleep(1.0 + float(prepared))
        sent = time.monotonic()
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
    words = out.split()
    assert words[:1] == ["interrupted"], (out, err)
    return float(words[1]) - sent


def test_ctrl_c_interrupts_a_large_step_map_within_half_a_second():
    # step_map's lattice: two arrays of 4096 x 4096.
    lattice = "np.meshgrid(np.arange(4096.0), np.arange(4096.0), indexing='ij')"
    # 1024 RK4 steps a cell (4x the default), so that the map outlasts the signal on a quiet machine.
    latency = _interrupt_latency('ballplate.step_map("viviani", 0.2, grid=4096, steps=1024)', lattice)
    assert latency < 0.5, latency


@pytest.mark.skipif(not hasattr(ballplate, "plan_many"), reason="plan_many (task P) is not on this branch yet")
def test_ctrl_c_interrupts_a_long_plan_many_within_half_a_second():
    call = (
        "import numpy as np; t = np.random.default_rng(1).uniform(0.05, 0.3, (400000, 2)); "
        "ballplate.plan_many(t, np.full(len(t), 0.5), 'auto', method='viviani', radius=0.2)"
    )
    assert _interrupt_latency(call) < 0.5


# -- memory ------------------------------------------------------------------------------------

#: A 64-step circle plan whose circles (a/R = 0.659, b/R = 0.651, near the limit 1/sqrt(2)) pass
#: within 0.14 R of the chart's pole (0, +-R, 0), where (40)-(42) grow like 1 / cos v_o.
POLE_PLAN = dict(target=(15.0, 14.0), psi=3.0, n=64, method="circles", radius=0.2)


def test_the_pole_plan_passes_near_the_pole():
    p = ballplate.plan(**POLE_PLAN)
    body = p.body_curve(np.linspace(0, 2 * math.pi, 4001))
    distance = min(np.linalg.norm(body - [0.0, y, 0.0], axis=1).min() for y in (p.radius, -p.radius)) / p.radius
    assert distance < 0.15, distance


def test_a_pole_plan_trajectory_stays_under_100_mb():
    out = run_python(f"""
        import json, resource, tracemalloc
        import numpy as np, ballplate
        tracemalloc.start()
        p = ballplate.plan(**{POLE_PLAN!r})
        trajectory = p.trajectory(60.0, "quintic")
        samples = trajectory.sample(100.0)
        trajectory.evaluate(np.linspace(0, 60, 20001), 2)
        python_peak = tracemalloc.get_traced_memory()[1]
        # The process's peak: VmHWM of this process image where Linux has it (getrusage's
        # ru_maxrss also counts what the forking pytest process had before exec).
        try:
            with open("/proc/self/status") as status:
                peak = next(int(line.split()[1]) for line in status if line.startswith("VmHWM:")) * 1024
        except OSError:
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        print(json.dumps({{"python": python_peak, "process": peak, "rows": len(samples.t)}}))
    """)
    assert out.returncode == 0, out.stderr
    measured = json.loads(out.stdout)
    assert measured["rows"] == 6001
    assert measured["python"] < 100e6 and measured["process"] < 100e6, measured


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ballplate.step_map("viviani", 0.2, grid=10**6), "grid"),
        (lambda: ballplate.simulate(PAPER["viviani"], samples_per_step=10**9), "samples_per_step"),
        (lambda: ballplate.viviani_step(0.15, 0.01, 0.2, steps=2 * 10**12), "steps"),
        (lambda: PAPER["viviani"].trajectory(8.0).sample(1e15), "rate"),
    ],
)
def test_outputs_too_large_for_memory_are_refused_with_their_size(call, name):
    with pytest.raises(MemoryError, match=rf"^{name}: the result would need \d+ bytes \([\d.]+ GiB\), more than"):
        call()


def test_a_huge_grid_is_refused_before_its_axes_are_made():
    """Grid = 2**31 passes as a count, but its axes alone are 17 GB each, which numpy would fill
    before a check of the map's cells: the refusal comes first, with no memory spent (and so for
    a velocity plot's samples)."""
    out = run_python("""
        import matplotlib; matplotlib.use("Agg")
        import ballplate
        from ballplate import plot
        for call in (lambda: ballplate.step_map("viviani", 0.2, grid=2**31),
                     lambda: plot.admissible_region(0.2, grid=2**31), lambda: plot.step_maps(0.2, grid=2**31),
                     lambda: plot.velocity(ballplate.plan((0.2, 0.3), 0.5, 4).trajectory(8.0), samples=2**40)):
            try:
                call()
            except MemoryError as error:
                assert str(error).startswith(("grid: the result would need", "samples: the result")), error
        with open("/proc/self/status") as status:
            print(next(int(line.split()[1]) for line in status if line.startswith("VmHWM:")) * 1024)
    """)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout) < 500e6, out.stdout


# -- determinism -------------------------------------------------------------------------------

FINGERPRINT = """
    import hashlib, math, numpy as np, ballplate
    from ballplate import _core
    digest = hashlib.sha256()
    for m in ("circles", "viviani"):
        for k in range(4):
            p = ballplate.plan((0.2, 0.3 - 0.02 * k), math.pi / 6 + 0.1 * k, 4 + k, method=m, radius=0.2)
            digest.update(np.array([p.a, p.b, p.theta, p.residual]).tobytes())
            digest.update(p.trajectory(8.0).evaluate(np.linspace(0, 8, 501), 2).tobytes())
    a, b = np.meshgrid(np.linspace(0.1, 0.2, 37), np.linspace(-0.05, 0.05, 29))
    for array in ballplate.viviani_step(a, b, 0.2) + ballplate.viviani_step(a, b, 0.2, steps=100, extrapolate=False):
        digest.update(array.tobytes())
    digest.update(ballplate.step_map("viviani", 0.2, 96).eta.tobytes())
    print(_core.simd(), digest.hexdigest())
"""


def test_results_are_bit_identical_across_runs_threads_and_simd_paths():
    runs = {
        "default": {},
        "again": {},
        "one thread": {"RAYON_NUM_THREADS": "1"},
        "two threads": {"RAYON_NUM_THREADS": "2"},
        "sse2": {"BALLPLATE_SIMD": "baseline"},
        "sse2, one thread": {"BALLPLATE_SIMD": "baseline", "RAYON_NUM_THREADS": "1"},
    }
    prints = {}
    for label, env in runs.items():
        out = run_python(FINGERPRINT, env={"BALLPLATE_SIMD": "", **env})
        assert out.returncode == 0, out.stderr
        prints[label] = out.stdout.split()
    assert prints["sse2"][0] == "baseline"
    assert len({digest for _, digest in prints.values()}) == 1, prints


def test_the_simd_switch_takes_the_fallback():
    lanes = run_python("from ballplate import _core; print(_core.simd())", env={"BALLPLATE_SIMD": ""}).stdout.strip()
    assert lanes in ("avx2", "baseline")
    forced = run_python("from ballplate import _core; print(_core.simd())", env={"BALLPLATE_SIMD": "baseline"})
    assert forced.stdout.strip() == "baseline"
    if lanes == "baseline":
        pytest.skip("this processor has no AVX2: both runs take the fallback")
