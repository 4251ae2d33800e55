"""Thread scaling: a fixed batch of independent plans from 1 and from 2 Python threads at once.

The batch is 96 Viviani and circle plans around the paper's example (R = 0.2, n = 4), 25 times
over (2,400 plans, about 0.2 s on one thread: a batch of 480 took 45 ms, and its 2-thread time
was dominated by the start of each run, 1.3-1.4x where longer batches give 1.8x). Each thread
count plans the whole batch, split into contiguous equal shares, one per thread (a ThreadPoolExecutor, as a user
would, started and warmed before the clock runs, so that thread start-up is not timed); the
timing is the median of repeated runs after a warm-up. The ratio 1-thread time /
2-thread time is printed with its target, 1.6 (2 cores allow 2). Run from the repository root:

    python benches/threads.py [--repeats 9]

Exits non-zero if the ratio is below the target. On a machine whose cores are busy with other
work the ratio says little: run it on an idle one (``uptime`` prints the load).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import math
import os
import statistics
import sys
import time

import ballplate

TARGET_RATIO = 1.6
BATCH = [
    ((0.2 + 0.01 * (k % 8), 0.3 - 0.012 * (k // 8)), math.pi / 6 + 0.02 * k, 4, method)
    for k in range(48)
    for method in ("viviani", "circles")
] * 25


def plan_all(jobs) -> float:
    return max(ballplate.plan(target, psi, n, method=method, radius=0.2).residual for target, psi, n, method in jobs)


def batch_time(pool: concurrent.futures.ThreadPoolExecutor, threads: int) -> float:
    # Contiguous shares, each with the batch's mix of methods (every other plan is a circle plan).
    shares = [BATCH[i * len(BATCH) // threads : (i + 1) * len(BATCH) // threads] for i in range(threads)]
    start = time.perf_counter()
    residual = max(pool.map(plan_all, shares))
    elapsed = time.perf_counter() - start
    assert residual <= 1e-8, residual
    return elapsed


def median_time(threads: int, repeats: int) -> float:
    with concurrent.futures.ThreadPoolExecutor(threads) as pool:
        batch_time(pool, threads)  # warm-up: the threads, the solve's start table, first-level grids
        return statistics.median(batch_time(pool, threads) for _ in range(repeats))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    times = {k: median_time(k, args.repeats) for k in (1, 2)}
    ratio = times[1] / times[2]
    print(
        f"{len(BATCH)} plans, median of {args.repeats}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    for k, t in times.items():
        print(f"  {k} thread{'s' if k > 1 else ' '}: {t * 1e3:8.2f} ms   {t / len(BATCH) * 1e6:7.1f} us a plan")
    print(f"  ratio 1 / 2 threads: {ratio:.2f} (target >= {TARGET_RATIO})")
    return 0 if ratio >= TARGET_RATIO else 1


if __name__ == "__main__":
    sys.exit(main())
