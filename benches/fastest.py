"""ballplate's fastest execution against toppra, on the same work, in one process.

Work: the fastest trajectory of the paper's two plans (R = 0.2, target (0.2, 0.3), psi_des = pi/6,
n = 4) under the same box limits (contact speed 0.05 m/s and acceleration 0.2 m/s^2 per plane
axis) on a grid of 1000 intervals:
  - toppra: SplineInterpolator through the plan's simulated plane path (every RK4 node, by chord
    length; the path is given, not timed), JointVelocityConstraint and JointAccelerationConstraint,
    TOPPRA with ParametrizeConstAccel, compute_trajectory;
  - ballplate: Plan.fastest (which also integrates the plan's maneuver and verifies the limits
    at ten points per interval).

Every timing is a median of repeated calls after a warm-up call. The durations are compared
(within 0.5 %). Run from the repository root:

    python benches/fastest.py

Exits non-zero if a duration differs by more or the median ratio is below its target (30x).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import ballplate
from ballplate.paper import EXAMPLE

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from toppra_peer import plane_path, toppra_trajectory

SPEED, ACCELERATION, GRID = 0.05, 0.2, 1000
TARGET_RATIO = 30.0


def median_time(work, repeats: int) -> float:
    work()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    limits = ballplate.Limits(contact_speed=SPEED, contact_acceleration=ACCELERATION, norm="box")
    failed = False
    print(
        f"{'plan':<8} {'toppra [ms]':>12} {'ballplate [ms]':>15} {'ratio':>7} {'T toppra [s]':>13} {'T ours [s]':>11}"
    )
    for method in ("circles", "viviani"):
        plan = ballplate.plan(method=method, **EXAMPLE)
        ss, points = plane_path(plan)
        theirs = median_time(lambda: toppra_trajectory(ss, points, SPEED, ACCELERATION, GRID), args.repeats)
        ours = median_time(lambda: plan.fastest(limits, timing_grid=GRID), args.repeats)
        t_theirs = toppra_trajectory(ss, points, SPEED, ACCELERATION, GRID).duration
        t_ours = plan.fastest(limits, timing_grid=GRID).duration
        ratio = theirs / ours
        print(f"{method:<8} {theirs * 1e3:>12.2f} {ours * 1e3:>15.2f} {ratio:>6.1f}x {t_theirs:>13.5f} {t_ours:>11.5f}")
        if abs(t_ours / t_theirs - 1) > 5e-3:
            print(f"  durations differ by {abs(t_ours / t_theirs - 1):.2%}", file=sys.stderr)
            failed = True
        if ratio < TARGET_RATIO:
            print(f"  ratio {ratio:.1f}x below the target {TARGET_RATIO:.0f}x", file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
