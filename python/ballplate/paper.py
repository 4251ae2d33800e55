"""The paper's example (Sections III-A.2 and III-B.3) and its values as the paper reports them."""

from __future__ import annotations

import math
from typing import TypedDict

from .planning import Plan, plan


class Example(TypedDict):
    """The arguments of :func:`~ballplate.plan` that make the paper's example."""

    target: tuple[float, float]
    psi: float
    n: int
    radius: float


#: The example: hemisphere of radius 0.2 m, target (0.2, 0.3) m, psi_des = pi/6, n = 4.
EXAMPLE: Example = {"target": (0.2, 0.3), "psi": math.pi / 6, "n": 4, "radius": 0.2}

#: (a, b, theta) as printed in the paper, to four digits.
PAPER_VALUES = {
    "circles": (0.0846, 0.0751, -1.6410),
    "viviani": (0.1495, 0.0072, -0.1491),
}


def example_plans() -> dict[str, Plan]:
    """The paper's example planned by both methods."""
    return {method: plan(method=method, **EXAMPLE) for method in PAPER_VALUES}


def table(plans: dict[str, Plan]) -> str:
    """The plans beside the paper's values."""
    lines = [
        f"{'method':<8} {'a [m]':>10} {'paper':>7} {'b [m]':>10} {'paper':>7} "
        f"{'theta [rad]':>12} {'paper':>8} {'residual':>10}"
    ]
    for method, p in plans.items():
        pa, pb, pt = PAPER_VALUES[method]
        lines.append(
            f"{method:<8} {p.a:>10.6f} {pa:>7.4f} {p.b:>10.6f} {pb:>7.4f} "
            f"{p.theta:>12.6f} {pt:>8.4f} {p.residual:>10.1e}"
        )
    return "\n".join(lines)
