"""ballplate.dask: the same fixed work on a LocalCluster of 1 and of 2 worker processes, against
calling the core directly on the same chunks in this process.

Work (R = 0.2):
  - plans: a fixed batch of Viviani plans (targets in [-0.6, 0.6]^2, angles in [-1.2, 1.2],
    n from 1 to 6, some rows infeasible), 16,000 rows in chunks of 1,000;
  - map: the Viviani step map of a 1536 x 1536 grid in 384 x 384 chunks;
  - tiny: the circle map of a 256 x 256 grid in 16 x 16 chunks (256 chunks of almost no work),
    which isolates the fixed cost of a task.

Every worker is single-threaded with the core's rayon pool at one thread, and so is this process
(RAYON_NUM_THREADS=1), so "direct" is the single-core cost of the chunks' core calls and a
worker process is one core. Times are medians of repeats after a warm-up; the result is
gathered to the client in each. Prints the scaling (1 worker / 2 workers) and the overhead per
chunk ((1 worker - direct) / chunks). Run from the repository root:

    python benches/dask_scaling.py [--repeats 5]

Exits non-zero if a dask result differs from the direct one or the scaling of the plans or the
map is below 1.7x. The machine's load average is printed: on a shared machine scaling is only
meaningful when the load is below the core count.
"""

from __future__ import annotations

import os

os.environ["RAYON_NUM_THREADS"] = "1"  # before the core's thread pool exists

import argparse
import statistics
import sys
import time

import numpy as np
from distributed import Client

import ballplate.dask as bd
from ballplate import SOLVE_STEPS
from ballplate.dask import _map_block, _plan_block
from ballplate.steps import lattice

R = 0.2
PLANS, PLAN_CHUNK = 16000, 1000
MAP_GRID, MAP_CHUNK = 1536, 384
TINY_GRID, TINY_CHUNK = 256, 16
SCALING = 1.7


def rows(count: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.6, 0.6, (count, 2)), rng.uniform(-1.2, 1.2, count), rng.integers(1, 7, count)


def median_time(fn, repeats: int):
    fn()  # warm-up: imports, the start table, the workers' first task
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def map_direct(method: str, grid: int, chunk: int):
    """The core on each chunk of the map, one after the other, in this process."""
    method, radius, a_axis, b_axis = lattice(method, R, grid, SOLVE_STEPS, True, cell_bytes=0)
    blocks = [
        [
            _map_block(
                a_axis[i : i + chunk],
                b_axis[j : j + chunk],
                method=method,
                radius=radius,
                steps=SOLVE_STEPS,
                extrapolate=True,
            )
            for j in range(0, grid, chunk)
        ]
        for i in range(0, grid, chunk)
    ]
    return np.block(blocks)


def plans_direct():
    targets, psis, ns = rows(PLANS)
    block = np.vstack((targets.T, psis, ns))
    return np.concatenate(
        [
            _plan_block(block[:, i : i + PLAN_CHUNK], method="viviani", radius=R, max_polar_angle=None, auto=False)
            for i in range(0, PLANS, PLAN_CHUNK)
        ],
        axis=1,
    )


def plans_dask(client: Client):
    targets, psis, ns = rows(PLANS)
    batch = bd.plan_many(targets, psis, ns, method="viviani", radius=R, chunks=PLAN_CHUNK)
    return np.stack(client.gather(client.compute([getattr(batch, name).astype(float) for name in bd._COLUMNS])))


def map_dask(client: Client, method: str, grid: int, chunk: int):
    m = bd.step_map(method, R, grid, chunks=chunk)
    return np.stack(client.gather(client.compute([m.h, m.eta])))


WORK = {
    # name: (chunks, direct, on a client)
    "plans": (PLANS // PLAN_CHUNK, plans_direct, plans_dask),
    "map": (
        (MAP_GRID // MAP_CHUNK) ** 2,
        lambda: map_direct("viviani", MAP_GRID, MAP_CHUNK),
        lambda c: map_dask(c, "viviani", MAP_GRID, MAP_CHUNK),
    ),
    "tiny": (
        (TINY_GRID // TINY_CHUNK) ** 2,
        lambda: map_direct("circles", TINY_GRID, TINY_CHUNK),
        lambda c: map_dask(c, "circles", TINY_GRID, TINY_CHUNK),
    ),
}


def bits(x):
    return np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    repeats = parser.parse_args().repeats
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; medians of {repeats}")
    direct = {name: median_time(fn, repeats) for name, (_, fn, _) in WORK.items()}
    on = {}
    for workers in (1, 2):
        with bd.local_cluster(workers) as cluster, Client(cluster) as client:
            on[workers] = {name: median_time(lambda: fn(client), repeats) for name, (_, _, fn) in WORK.items()}
    failed = False
    print(
        f"{'work':<6} {'chunks':>6} {'direct':>10} {'1 worker':>10} {'2 workers':>10} {'scaling':>8}"
        f" {'overhead/chunk':>15}"
    )
    for name, (chunks, _, _) in WORK.items():
        (t0, out0), (t1, out1), (t2, out2) = direct[name], on[1][name], on[2][name]
        same = np.array_equal(bits(out0), bits(out1)) and np.array_equal(bits(out0), bits(out2))
        scaling = t1 / t2
        print(
            f"{name:<6} {chunks:>6} {t0 * 1e3:>8.1f}ms {t1 * 1e3:>8.1f}ms {t2 * 1e3:>8.1f}ms {scaling:>7.2f}x "
            f"{(t1 - t0) / chunks * 1e3:>12.2f} ms" + ("" if same else "  RESULTS DIFFER")
        )
        failed |= not same or (name != "tiny" and scaling < SCALING)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    print(f"scaling target: >= {SCALING}x for plans and map: {'FAILED' if failed else 'ok'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
