"""The step families over many targets: minimum durations, steps and contact area (issue 17).

Work: random targets (x, y, psi_des) on a hemisphere of R = 0.2 m, (x, y) uniform in a disc of
3 R about the start and psi_des uniform in [-pi, pi), kept where every family reaches them with
n = "auto" (n <= 256) under the contact limit max_polar_angle = 1 rad (plan_many). Each kept
target is compared (ballplate.compare, n = "auto") under Euclidean limits on the contact point of
0.05 m/s and 0.2 m/s^2. Printed per family:
  - the median and the 90 % quantile of the minimum duration over Viviani's, target by target;
  - the median n;
  - the median contact area used: the spherical cap of the largest polar angle the plan reaches,
    as a fraction of the lower hemisphere (1 - cos of the angle);
  - the fraction of targets reached with n <= 8.
Also writes a figure: the minimum duration against the target's distance, every target a dot and
the median in bins of the distance a line, one colour per family (log scale). Run from the repository root:

    python benches/compare.py [--targets 1000] [--figure docs/figures/compare/durations.png]
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import ballplate
from ballplate._checks import METHODS

RADIUS, MAX_POLAR_ANGLE, SPEED, ACCELERATION = 0.2, 1.0, 0.05, 0.2
REACH = 3 * RADIUS
DISTANCE_BINS = 12


def targets_every_family_reaches(count: int, methods: tuple[str, ...], seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``count`` random targets and angles that every method plans with n = "auto"."""
    rng = np.random.default_rng(seed)
    kept_targets, kept_psis = np.empty((0, 2)), np.empty(0)
    while len(kept_psis) < count:
        r, angle = REACH * np.sqrt(rng.random(2 * count)), rng.uniform(-math.pi, math.pi, 2 * count)
        targets = np.column_stack([r * np.cos(angle), r * np.sin(angle)])
        psis = rng.uniform(-math.pi, math.pi, 2 * count)
        ok = np.ones(len(psis), dtype=bool)
        for method in methods:
            ok &= ballplate.plan_many(targets, psis, "auto", method=method, radius=RADIUS,
                                      max_polar_angle=MAX_POLAR_ANGLE).ok  # fmt: skip
        kept_targets, kept_psis = np.vstack([kept_targets, targets[ok]]), np.concatenate([kept_psis, psis[ok]])
    return kept_targets[:count], kept_psis[:count]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=1000)
    parser.add_argument("--methods", nargs="+", default=list(METHODS), help="must include viviani")
    parser.add_argument("--seed", type=int, default=17)
    parser.add_argument("--figure", default=None, help="image file of the durations against the distance")
    args = parser.parse_args()
    methods = tuple(args.methods)
    if "viviani" not in methods:
        parser.error("--methods: the durations are relative to viviani's")
    limits = ballplate.Limits(contact_speed=SPEED, contact_acceleration=ACCELERATION)
    targets, psis = targets_every_family_reaches(args.targets, methods, args.seed)
    columns = {m: {"duration": [], "n": [], "area": []} for m in methods}
    timed = []  # whether every family's fastest execution exists, target by target
    for target, psi in zip(targets, psis, strict=True):
        comparison = ballplate.compare(target, psi, radius=RADIUS, methods=methods, max_polar_angle=MAX_POLAR_ANGLE,
                                       limits=limits, repeats=1)  # fmt: skip
        for row in comparison.rows:
            if not row.ok:  # plan_many reached it: the same planner must
                print(f"{row.method} does not reach {target.tolist()}, {psi!r}: {row.reason}", file=sys.stderr)
                return 1
            if row.reason:
                print(f"{row.method}, target {target.tolist()}, psi {psi!r}: {row.reason}", file=sys.stderr)
            columns[row.method]["duration"].append(math.nan if row.duration is None else row.duration)
            columns[row.method]["n"].append(row.n)
            columns[row.method]["area"].append(1.0 - math.cos(row.max_polar_angle_reached))
        timed.append(all(row.duration is not None for row in comparison.rows))
    kept = np.array(timed)
    data = {m: {k: np.array(v, dtype=float)[kept] for k, v in c.items()} for m, c in columns.items()}
    targets = targets[kept]
    print(f"{len(psis)} targets within {REACH:g} m, psi_des uniform; R = {RADIUS:g} m, max_polar_angle "
          f"{MAX_POLAR_ANGLE:g} rad; Euclidean limits {SPEED:g} m/s, {ACCELERATION:g} m/s^2; n = auto")  # fmt: skip
    if not kept.all():
        print(f"  {int((~kept).sum())} targets left out: a fastest execution failed on them (reasons on stderr)")
    print(f"{'family':<10} {'T / T_viviani median':>21} {'90 %':>7} {'median n':>9} {'median cap':>11} "
          f"{'n <= 8':>7}")  # fmt: skip
    for method in methods:
        d = data[method]
        ratio = d["duration"] / data["viviani"]["duration"]
        print(f"{method:<10} {np.median(ratio):>21.3f} {np.quantile(ratio, 0.9):>7.3f} {np.median(d['n']):>9g} "
              f"{np.median(d['area']):>11.3f} {np.mean(d['n'] <= 8):>7.1%}")  # fmt: skip
    if args.figure is not None:
        write_figure(args.figure, np.hypot(targets[:, 0], targets[:, 1]), data)
        print(f"the durations against the distance to {args.figure}")
    return 0


def write_figure(path: str, distance: np.ndarray, data: dict[str, dict[str, np.ndarray]]) -> None:
    """The minimum duration of every target against its distance (dots) and its median in bins of
    the distance (lines), one colour per family."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = np.linspace(0.0, REACH, DISTANCE_BINS + 1)
    which = np.clip(np.digitize(distance, edges) - 1, 0, DISTANCE_BINS - 1)
    middles = 0.5 * (edges[1:] + edges[:-1])
    figure, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for method, d in data.items():
        (dots,) = ax.plot(distance, d["duration"], ".", markersize=2, alpha=0.25)
        medians = np.array([np.median(d["duration"][which == k]) if (which == k).any() else np.nan
                            for k in range(DISTANCE_BINS)])  # fmt: skip
        ax.plot(middles, medians, "o-", markersize=3, color=dots.get_color(), label=f"{method} (median in the bin)")
    ax.set(xlabel="target distance [m]", ylabel="minimum duration [s]", yscale="log",
           title=f"fastest, {SPEED:g} m/s, {ACCELERATION:g} m/s$^2$, polar angle <= {MAX_POLAR_ANGLE:g}")  # fmt: skip
    ax.grid(True, linewidth=0.3)
    ax.legend()
    figure.savefig(path, dpi=120)
    plt.close(figure)


if __name__ == "__main__":
    sys.exit(main())
