"""Executing plans under disturbances: open loop against replanning after every movement step.

The paper's example as the goal (R = 0.2, target (0.2, 0.3), psi_des = pi/6), a random start,
speed_gain = 0.05, heading = 0.02, slip = 0.02 and no measurement noise, over 100 runs each
(``monte_carlo``, in parallel in the core). Prints the median final position error of both modes
and their ratio, the planning time per replan (median over the runs of each run's mean), and for
``feedback="rate"`` at 100 Hz the ratio of simulated to wall-clock time (median over executions).
Then the random starts of seeds 0-19 (``_random_start(default_rng(seed))``), step feedback under the
same disturbance: each start's median final position error and the share of its runs that stop at
``max_steps``. Run from the repository root:

    python benches/execution.py [--quick]

Exits non-zero if step feedback is not 10x better than open loop, rate feedback at 100 Hz is not
faster than real time, a start's median final error exceeds 2.5e-4 R, or more than 2 % of the
runs over all starts stop at ``max_steps``.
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
GOAL = (0.0, 0.0, 0.2, 0.3, math.pi / 6)
#: The bars of the random starts: each start's median final error / R, the share of all runs
#: that stop at max_steps.
MEDIAN_BAR, MAX_STEPS_BAR = 2.5e-4, 0.02


def _random_start(rng: np.random.Generator) -> tuple[float, float, float, float, float]:
    """A start state: the contact point within 0.4 rad of the pole in each chart coordinate, the
    plane point within 0.3 m of the origin, any psi."""
    return (rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
            rng.uniform(-math.pi, math.pi))  # fmt: skip


def random_starts(runs: int, disturbance: ballplate.Disturbance) -> bool:
    """Step feedback from the starts of seeds 0-19: whether both bars hold."""
    print(f"step feedback from the random starts of seeds 0-19, {runs} runs each:")
    medians, stopped = [], 0
    for seed in range(20):
        start = _random_start(np.random.default_rng(seed))
        r = ballplate.monte_carlo(start, GOAL, disturbance, runs, feedback="step", radius=R)
        medians.append(float(np.median(r.position_errors)))
        at_limit = r.stops.count("max_steps")
        stopped += at_limit
        print(f"  seed {seed:2d}: median final error / R {medians[-1]:.2e}, max_steps {at_limit}/{runs}, "
              f"steps run {r.steps.min()}-{r.steps.max()}")  # fmt: skip
    share = stopped / (20 * runs)
    print(f"  worst median {max(medians):.2e} (bar {MEDIAN_BAR:.1e}), max_steps share {100 * share:.1f} % "
          f"(bar {100 * MAX_STEPS_BAR:.0f} %)")  # fmt: skip
    return max(medians) <= MEDIAN_BAR and share <= MAX_STEPS_BAR


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs")
    args = parser.parse_args()
    runs, executions = (20, 3) if args.quick else (100, 7)
    start = _random_start(np.random.default_rng(20261214))
    d = ballplate.Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=99)
    print(f"{runs} runs from {tuple(round(x, 3) for x in start)} to the paper's example, "
          "speed_gain 0.05, heading 0.02, slip 0.02, measurement 0")  # fmt: skip
    results = {f: ballplate.monte_carlo(start, GOAL, d, runs, feedback=f, radius=R) for f in ("none", "step")}
    medians = {f: float(np.median(r.position_errors)) for f, r in results.items()}
    for f, r in results.items():
        per_plan = np.median(r.planning_times / r.plans)
        print(f"  feedback {f:>4}: median final error / R {medians[f]:.3e}, median steps {np.median(r.steps):.0f}, "
              f"median plans {np.median(r.plans):.0f}, planning time per plan {1e3 * per_plan:.3f} ms")  # fmt: skip
    ratio = medians["none"] / medians["step"]
    print(f"  open loop / step feedback: {ratio:.1f}x")
    real_time = []
    for k in range(executions):
        dk = ballplate.Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=k)
        clock = time.perf_counter()
        run = ballplate.execute(start, GOAL, radius=R, disturbance=dk, feedback="rate", rate=100.0)
        wall = time.perf_counter() - clock
        real_time.append(run.duration / wall)
        if k == 0:
            print(f"  rate 100 Hz: {len(run.plans)} plans over {run.duration:.2f} s simulated, "
                  f"{1e3 * np.median(run.planning_times):.3f} ms per plan (median)")  # fmt: skip
    speed = statistics.median(real_time)
    print(f"  rate 100 Hz: simulated / wall-clock time {speed:.1f} (median of {executions} executions)")
    starts_hold = random_starts(runs, d)
    return 0 if ratio >= 10 and speed > 1 and starts_hold else 1


if __name__ == "__main__":
    sys.exit(main())
