"""plan_many against a Python loop over plan, on the same 10,000 random targets.

The targets mix feasible and infeasible rows (70 % within about 1.2 R, the rest up to 12 R;
any direction and psi_des; n = 4; the Viviani method at R = 0.2). The loop is what a user would
write: ``plan`` per row, catching InfeasibleTarget. Both produce the same rows (checked). Prints
plans per second of each and the ratio; on 2 cores it should be >= 1.7. Run from the repository
root:

    python benches/batch.py [--rows N]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

import ballplate

R = 0.2
TARGET_RATIO = 1.7


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10_000)
    args = parser.parse_args()
    rng = np.random.default_rng(8)
    rows = args.rows
    distance = np.where(rng.random(rows) < 0.7, rng.uniform(0.0, 1.2, rows), rng.uniform(1.2, 12.0, rows))
    direction = rng.uniform(-math.pi, math.pi, rows)
    targets = R * distance[:, None] * np.stack([np.cos(direction), np.sin(direction)], axis=1)
    psis = rng.uniform(-math.pi, math.pi, rows)
    ballplate.plan((0.2, 0.3), math.pi / 6, 4, radius=R)  # warm-up: tables

    start = time.perf_counter()
    batch = ballplate.plan_many(targets, psis, 4, radius=R)
    many = time.perf_counter() - start

    start = time.perf_counter()
    loop = []
    for target, psi in zip(targets, psis, strict=True):
        try:
            loop.append(ballplate.plan(target, psi, 4, radius=R).a)
        except ballplate.InfeasibleTarget:
            loop.append(math.nan)
    looped = time.perf_counter() - start

    same = np.array_equal(np.array(loop), batch.a, equal_nan=True)
    ratio = looped / many
    good = same and ratio >= TARGET_RATIO
    print(f"{rows} targets ({int(batch.ok.sum())} feasible), {os.cpu_count()} cores")
    print(f"  plan_many        {rows / many:10.0f} plans/s  ({many:.2f} s)")
    print(f"  loop over plan   {rows / looped:10.0f} plans/s  ({looped:.2f} s)")
    print(f"  ratio {ratio:.2f}x (target >= {TARGET_RATIO}x), same rows: {same}  {'ok' if good else 'FAIL'}")
    return 0 if good else 1


if __name__ == "__main__":
    sys.exit(main())
