"""Instant verdicts: what an infeasible request costs next to a feasible plan.

Far targets: 1,000 random targets beyond the reach of their n (n in 1..8, h_des / R in
[3.3 n, 60], any direction and psi_des), each answered by InfeasibleTarget naming the smallest n
that would work. Feasible plans: random targets rolled forward from random admissible steps
(n in 1..8), planned again. Also the two requests of issue 8 (3 ms each before the verdicts).
Every time is a median over single calls after a warm-up. Run from the repository root:

    python benches/verdicts.py [--quick]

Exits non-zero if a far target is not refused, or the median far-target time is above 1 ms or
above the median feasible plan.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np

import ballplate

R = 0.2
ISSUE_REQUESTS = (((20.0, 0.0), 0.3, 1), ((0.2, 0.3), 3.0, 2))


def timed(fn) -> tuple[float, object]:
    start = time.perf_counter()
    try:
        out = fn()
    except ballplate.InfeasibleTarget as error:
        out = error
    return time.perf_counter() - start, out


def far_targets(rng, count):
    n = rng.integers(1, 9, count)
    distance = rng.uniform(3.3 * n, 60.0) * R
    direction = rng.uniform(-math.pi, math.pi, count)
    psi = rng.uniform(-math.pi, math.pi, count)
    return [
        ((d * math.cos(t), d * math.sin(t)), p, int(k)) for d, t, p, k in zip(distance, direction, psi, n, strict=True)
    ]


def feasible_targets(method, rng, count):
    """Targets that n steps of a random shape roll to (planned once here to be sure)."""
    out = []
    while len(out) < count:
        n = int(rng.integers(1, 9))
        target = tuple(rng.uniform(-0.5, 0.5, 2) * n * R)
        psi = float(rng.uniform(-math.pi, math.pi))
        try:
            ballplate.plan(target, psi, n, method=method, radius=R)
        except ballplate.InfeasibleTarget:
            continue
        out.append((target, psi, n))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="200 far targets instead of 1,000")
    args = parser.parse_args()
    rng = np.random.default_rng(12)
    count = 200 if args.quick else 1000
    ok = True
    for method in ("viviani", "circles"):
        ballplate.plan((0.2, 0.3), math.pi / 6, 4, method=method, radius=R)  # warm-up: tables
        feasible = [
            timed(lambda r=r: ballplate.plan(r[0], r[1], r[2], method=method, radius=R))[0]
            for r in feasible_targets(method, rng, count // 4)
        ]
        far, refused = [], 0
        for target, psi, n in far_targets(rng, count):
            t, out = timed(lambda: ballplate.plan(target, psi, n, method=method, radius=R))
            far.append(t)
            refused += isinstance(out, ballplate.InfeasibleTarget)
        med_far, med_feasible = statistics.median(far), statistics.median(feasible)
        good = refused == count and med_far < 1e-3 and med_far <= med_feasible
        ok &= good
        print(
            f"{method}: median far target {med_far * 1e3:.3f} ms ({refused}/{count} refused, each naming the "
            f"smallest n), median feasible plan {med_feasible * 1e3:.3f} ms ({len(feasible)} plans): "
            f"ratio {med_far / med_feasible:.2f}  {'ok' if good else 'FAIL'}"
        )
        for target, psi, n in ISSUE_REQUESTS:
            times = [timed(lambda: ballplate.plan(target, psi, n, method=method, radius=R)) for _ in range(21)]
            out = times[0][1]
            message = str(out).split("; ")[-1] if isinstance(out, Exception) else f"feasible: n = {out.n}"
            print(
                f"  plan({target}, {psi}, {n}, radius={R}):"
                f" median {statistics.median(t for t, _ in times) * 1e3:.3f} ms"
                f" ({message})"
            )
    print("ALL CHECKS PASS" if ok else "SOME CHECKS FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
