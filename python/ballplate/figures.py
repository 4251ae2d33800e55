"""The paper's figures, laid out as in the paper, from the library's own computations."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

from . import plot
from .between import plan_between
from .paper import EXAMPLE, PAPER_VALUES
from .planning import Plan

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .between import CompositePlan

#: Length of the maneuver in Fig. 6 [s]; the paper does not give one.
FIG6_DURATION = 8.0
#: Timings of Fig. 6, left and right: 3rd and 5th order polynomials of phi.
FIG6_TIMINGS = ("cubic", "quintic")
#: The shapes (a/R, b/R) of Fig. 7: the symmetric curve (33) and an asymmetric one (34).
FIG7_SHAPES = ((0.75, 0.0), (0.75, 0.15))

#: The numbers of steps whose reachable sets are drawn.
REACHABLE_NS = (1, 2, 4, 8)


class BetweenExample(TypedDict):
    """The arguments of :func:`~ballplate.plan_between` that make the README's three-stage plan."""

    start: tuple[float, float, float, float, float]
    goal: tuple[float, float, float, float, float]
    method: str
    radius: float
    n: int


#: The three-stage plan of the README's figure: R = 0.2, viviani parking in n = 4 steps between
#: two states (u_o, v_o, u_a, v_a, psi) off the pole.
BETWEEN_EXAMPLE: BetweenExample = {
    "start": (0.5, -0.3, -0.1, 0.05, 0.4),
    "goal": (-0.4, 0.6, 0.3, 0.25, -0.8),
    "method": "viviani",
    "radius": 0.2,
    "n": 4,
}

_DPI = 100


def _figure(width: float, height: float) -> Figure:
    fig: Figure = plot._pyplot().figure(figsize=(width, height), layout="constrained")
    return fig


def circle_figure(a: float, radius: float) -> Figure:
    """Fig. 3: a circle of radius ``a`` on the sphere (left) and its arc on the plane (right)."""
    fig = _figure(9.0, 4.2)
    plot.circle_body(a, radius, ax=fig.add_subplot(1, 2, 1, projection="3d"))
    plot.circle_plane(a, radius, ax=fig.add_subplot(1, 2, 2))
    return fig


def plan_figure(plan: Plan) -> Figure:
    """Figs. 5 and 10: the contact point on the plane (left) and on the sphere (right)."""
    fig = _figure(9.0, 4.2)
    plot.plane_path(plan, ax=fig.add_subplot(1, 2, 1))
    plot.body_path(plan, ax=fig.add_subplot(1, 2, 2, projection="3d"))
    fig.suptitle(
        f"{plan.method}: a = {plan.a:.4f} m, b = {plan.b:.4f} m, $\\theta$ = {plan.theta:.4f} rad", fontsize=10
    )
    return fig


def between_figure(composite: CompositePlan) -> Figure:
    """A plan between two contact states: geodesic (green), parking (red, blue), geodesic, on the
    plane (left) and on the sphere (right)."""
    fig = _figure(9.0, 4.2)
    plot.plane_path(composite, ax=fig.add_subplot(1, 2, 1))
    plot.body_path(composite, ax=fig.add_subplot(1, 2, 2, projection="3d"))
    start, goal = composite.start, composite.goal
    fig.suptitle(
        f"{composite.method}, from $(u_o, v_o, \\psi)$ = ({start.u_o:g}, {start.v_o:g}, {start.psi:g}) "
        f"to ({goal.u_o:g}, {goal.v_o:g}, {goal.psi:g}); residual {composite.residual:.1e}",
        fontsize=10,
    )
    return fig


def velocity_figure(plan: Plan, duration: float = FIG6_DURATION) -> Figure:
    """Fig. 6: the contact point's velocity under 3rd (left) and 5th (right) order timing.

    Needs ``plan.trajectory(duration, timing=...)`` (issue 3); ``plan`` is anything that has it.
    """
    fig = _figure(10.0, 3.8)
    for column, timing in enumerate(FIG6_TIMINGS, start=1):
        ax = plot.velocity(plan.trajectory(duration, timing=timing), ax=fig.add_subplot(1, 2, column))
        ax.set_title(f"{timing} timing", fontsize=10)
    return fig


def viviani_figure(radius: float) -> Figure:
    """Fig. 7: the symmetric and an asymmetric Viviani curve with their projections."""
    fig = _figure(9.0, 4.4)
    for column, (a, b) in enumerate(FIG7_SHAPES, start=1):
        ax = plot.viviani_curves(radius, (a * radius, b * radius), ax=fig.add_subplot(1, 2, column, projection="3d"))
        ax.set_title(f"a/R = {a:g}, b/R = {b:g}", fontsize=10)
    return fig


def admissible_figure(radius: float) -> Figure:
    """Fig. 8: the admissible area of ``(a, b)``."""
    fig = _figure(6.0, 3.8)
    plot.admissible_region(radius, ax=fig.add_subplot())
    return fig


def step_maps_figure(radius: float) -> Figure:
    """Fig. 9: ``h/R`` (top left) and ``eta`` (top right) and their contour lines (bottom)."""
    fig = _figure(9.0, 8.0)
    grid = fig.add_gridspec(2, 2, height_ratios=(1.0, 1.1))
    plot.step_surface(radius, "h", ax=fig.add_subplot(grid[0, 0], projection="3d"))
    plot.step_surface(radius, "eta", ax=fig.add_subplot(grid[0, 1], projection="3d"))
    plot.step_maps(radius, ax=fig.add_subplot(grid[1, :]))
    return fig


def reachable_figure(radius: float) -> Figure:
    """Beyond the paper: the reachable sets of 1, 2, 4 and 8 steps of each method."""
    fig = _figure(10.0, 4.0)
    for column, method in enumerate(("circles", "viviani"), start=1):
        plot.reachable(method, radius, ns=REACHABLE_NS, ax=fig.add_subplot(1, 2, column))
    return fig


def write_paper_figures(
    out: str | os.PathLike[str], plans: dict[str, Plan], progress: Callable[[str], object] = print
) -> list[Path]:
    """Write the paper's figures and ``summary.json`` of ``plans`` into directory ``out``.

    Parameters
    ----------
    out : str or Path
        Created if missing.
    plans : dict
        The example planned by each method, ``paper.example_plans()``.
    progress : callable
        Called with one line per file.

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    radius = EXAMPLE["radius"]
    circles, viviani = plans["circles"], plans["viviani"]
    makers: dict[str, Callable[[], Figure]] = {
        "fig3_circle.png": lambda: circle_figure(circles.a, radius),
        "fig5_circles_plan.png": lambda: plan_figure(circles),
        "fig6_velocity.png": lambda: velocity_figure(circles),
        "fig7_viviani_curves.png": lambda: viviani_figure(radius),
        "fig8_admissible.png": lambda: admissible_figure(radius),
        "fig9_step_maps.png": lambda: step_maps_figure(radius),
        "fig10_viviani_plan.png": lambda: plan_figure(viviani),
        "reachable_sets.png": lambda: reachable_figure(radius),
        "between_plan.png": lambda: between_figure(plan_between(**BETWEEN_EXAMPLE)),
    }
    written = []
    for name, make in makers.items():
        fig = make()
        fig.savefig(out / name, dpi=_DPI, bbox_inches="tight", pad_inches=0.15)
        plot._pyplot().close(fig)
        written.append(out / name)
        progress(f"wrote {out / name}")
    paper = {m: dict(zip(("a", "b", "theta"), values, strict=True)) for m, values in PAPER_VALUES.items()}
    summary = {"example": EXAMPLE, "paper": paper, "plans": {m: p.to_dict() for m, p in plans.items()}}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    written.append(out / "summary.json")
    progress(f"wrote {out / 'summary.json'}")
    return written
