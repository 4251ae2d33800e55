"""Plots of plans and movement steps after the paper's figures (matplotlib, ``ballplate[plot]``).

Every function draws on ``ax`` or, when it is None, on a new figure, and returns the axes; none
calls ``plt.show()``. As in the paper, the first half-step of a movement step is red and the second
blue. matplotlib is imported only when a function is called.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from types import ModuleType
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np

from . import _checks, _core
from .between import CompositePlan, simulate
from .comparison import Comparison
from .dynamics import Actuation, DynamicError, Hemisphere
from .execution import Execution, MonteCarlo
from .fastest import Limits
from .planning import Plan
from .reach import reachable as reachable_set
from .steps import step_map, viviani_admissible

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from .planning import Simulation
    from .trajectory import Trajectory

#: Colours of the first and second half-step of a movement step (Figs. 5, 6, 10).
HALF_STEP_COLOURS = ("red", "blue")

#: Colour of a geodesic stage of a composite plan.
GEODESIC_COLOUR = "green"

_TWO_PI = 2.0 * math.pi
_STEP_SAMPLES = 512
#: Bytes a cell of the admissible region's plot takes: its coordinates, the mask, the mesh's arrays.
_REGION_CELL_BYTES = 96
#: Bytes a sample of the velocity plot takes: its time, the trajectory's derivatives there, the lines.
_VELOCITY_SAMPLE_BYTES = 512


def _pyplot() -> ModuleType:
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:
        raise ImportError('ballplate.plot needs matplotlib: pip install "ballplate[plot]"') from error
    return plt


@overload
def _axes(ax: Axes | None, three_d: Literal[False] = False) -> Axes: ...
@overload
def _axes(ax: Axes3D | None, three_d: Literal[True]) -> Axes3D: ...
def _axes(ax: Any, three_d: bool = False) -> Any:
    """``ax`` checked, or the axes of a new figure."""
    if ax is None:
        plt = _pyplot()
        return plt.figure().add_subplot(projection="3d" if three_d else None)
    if three_d and getattr(ax, "name", None) != "3d":
        raise TypeError("ax: must be a 3-D axes (projection='3d')")
    if not hasattr(ax, "plot"):
        raise TypeError(f"ax: must be matplotlib axes, not {type(ax).__name__}")
    return ax


def _plan(value: object) -> Plan | CompositePlan:
    if not isinstance(value, (Plan, CompositePlan)):
        raise TypeError(f"plan: must be a Plan or a CompositePlan, not {type(value).__name__}")
    return value


def _pieces(plan: Plan | CompositePlan, sim: Simulation) -> Iterator[tuple[slice, str]]:
    """Runs of samples drawn in one colour, as ``(slice, colour)``: the half-steps of movement
    steps (red, blue) and the geodesic stages of a composite plan (green)."""
    stages = plan.stages if hasattr(plan, "stages") else (plan,)
    for k, stage in enumerate(stages):
        rows = np.flatnonzero(sim.stage == k)
        if not isinstance(stage, Plan):
            yield slice(rows[0], rows[-1] + 1), GEODESIC_COLOUR
            continue
        for piece, colour in _half_steps(_first_half(sim.phi[rows])):
            yield slice(rows[0] + piece.start, rows[0] + piece.stop), colour


def _half_steps(first_half: np.ndarray) -> Iterator[tuple[slice, str]]:
    """Runs of samples in one half-step, as ``(slice, colour)``.

    ``first_half`` is a boolean array, True in the first half-step of a movement step. Each run is
    stretched by one sample into the next so that the drawn pieces join; a last run of one sample
    (a phase that wrapped to 0 at the very end) is then already drawn and left out.
    """
    first_half = np.asarray(first_half, dtype=bool)
    cuts = np.flatnonzero(first_half[1:] != first_half[:-1]) + 1
    if cuts.size and cuts[-1] == first_half.size - 1:
        cuts = cuts[:-1]
    starts, stops = np.r_[0, cuts], np.r_[cuts, first_half.size]
    for start, stop in zip(starts, stops, strict=True):
        yield slice(start, min(stop + 1, first_half.size)), HALF_STEP_COLOURS[0 if first_half[start] else 1]


def _first_half(phi: np.ndarray) -> np.ndarray:
    """True where ``phi`` (running on, 4 pi per step) is in a first half-step; a node on a boundary
    belongs to the half-step it ends."""
    half = np.maximum(np.ceil(phi / _TWO_PI), 1.0)
    first: np.ndarray = half % 2 == 1
    return first


def _hemisphere(ax: Axes3D, radius: float, resolution: int = 24) -> None:
    """The lower hemisphere ``z < 0`` of the body (2), light and translucent."""
    u, v = np.meshgrid(
        np.linspace(-math.pi / 2, math.pi / 2, resolution), np.linspace(-math.pi / 2, math.pi / 2, resolution)
    )
    x, y, z = radius * np.array([-np.sin(u) * np.cos(v), np.sin(v), -np.cos(u) * np.cos(v)])  # (2)
    ax.plot_surface(x, y, z, color="0.8", alpha=0.2, rcount=12, ccount=12, linewidth=0.3, edgecolor="0.65", shade=False)
    _body_box(ax, radius)


def _body_box(ax: Axes3D, radius: float) -> None:
    """Equal-aspect axes around the lower hemisphere, with few ticks."""
    ax.set(xlim=(-radius, radius), ylim=(-radius, radius), zlim=(-radius, 0.0))
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    ax.set_box_aspect((2, 2, 1), zoom=0.9)
    ax.locator_params(nbins=4)


def plane_path(plan: Plan | CompositePlan, ax: Axes | None = None) -> Axes:
    """The contact point on the plane over the whole maneuver (Figs. 5 and 10, left).

    Parameters
    ----------
    plan : Plan or CompositePlan
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        With one line per half-step (first red, second blue) and per geodesic stage (green), the
        start and the target marked.
    """
    plan = _plan(plan)
    ax = _axes(ax)
    sim = simulate(plan, _STEP_SAMPLES)
    for piece, colour in _pieces(plan, sim):
        ax.plot(sim.u_a[piece], sim.v_a[piece], color=colour, linewidth=1.2)
    start, target = ((0.0, 0.0), plan.target) if isinstance(plan, Plan) else (
        (plan.start.u_a, plan.start.v_a), (plan.goal.u_a, plan.goal.v_a))  # fmt: skip
    ax.plot(*start, "ko", markersize=4, label="start")
    ax.plot(*target, "k*", markersize=9, label="target")
    ax.set(xlabel="$u_a$ [m]", ylabel="$v_a$ [m]", aspect="equal")
    ax.grid(True, linewidth=0.3)
    return ax


def body_path(plan: Plan | CompositePlan, ax: Axes3D | None = None) -> Axes3D:
    """The contact point on the hemisphere over the whole maneuver (Figs. 5 and 10, right).

    Parameters
    ----------
    plan : Plan or CompositePlan
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        A 3-D axes.

    Returns
    -------
    Axes3D
        The hemisphere and one line per half-step (first red, second blue) and per geodesic
        stage (green).
    """
    plan = _plan(plan)
    ax = _axes(ax, three_d=True)
    sim = simulate(plan, _STEP_SAMPLES)
    _hemisphere(ax, plan.radius)
    for piece, colour in _pieces(plan, sim):
        ax.plot(*sim.body[piece].T, color=colour, linewidth=1.2)
    ax.view_init(elev=-50, azim=-60)
    return ax


def velocity(trajectory: Trajectory, ax: Axes | None = None, samples: int = 2000) -> Axes:
    """The velocity of the contact point on the plane as a function of time (Fig. 6).

    Parameters
    ----------
    trajectory : Trajectory
        From ``Plan.trajectory``: anything with ``duration``, ``junctions``, ``evaluate(t, order)``
        and ``phase(t)``.
    ax : matplotlib.axes.Axes, optional
    samples : int
        Times sampled, besides the junctions.

    Returns
    -------
    matplotlib.axes.Axes
        ``u_a'(t)`` solid and ``v_a'(t)`` dotted, first half-step red, second blue.
    """
    for name in ("duration", "junctions", "evaluate", "phase"):
        if not hasattr(trajectory, name):
            raise TypeError(f"trajectory: has no {name!r}; expected a Plan.trajectory(...) result")
    samples = _checks.count(samples, "samples", minimum=2)
    _checks.fits("samples", samples, _VELOCITY_SAMPLE_BYTES)
    ax = _axes(ax)
    t = np.union1d(np.linspace(0.0, trajectory.duration, samples), np.asarray(trajectory.junctions, dtype=float))
    rate = np.asarray(trajectory.evaluate(t, 1))
    first_half = np.asarray(trajectory.phase(t)) < _TWO_PI
    for piece, colour in _half_steps(first_half):
        ax.plot(t[piece], rate[piece, 0], color=colour, linestyle="-", linewidth=1.2)
        ax.plot(t[piece], rate[piece, 1], color=colour, linestyle=":", linewidth=1.5)
    ax.set(xlabel="t [s]", ylabel="$\\dot u_a$ (solid), $\\dot v_a$ (dotted) [m/s]", xlim=(0.0, trajectory.duration))
    ax.grid(True, linewidth=0.3)
    return ax


def _viviani_curve(a: float, b: float, radius: float, samples: int = 400) -> np.ndarray:
    """Points ``(samples, 3)`` of the generalized Viviani curve (33)-(34), heading 0."""
    if not viviani_admissible(a, b, radius):
        raise ValueError(
            f"shapes: (a, b) = ({a:g}, {b:g}) is outside the admissible region (35)-(37) for R = {radius:g}"
        )
    phi = np.linspace(0.0, 4.0 * math.pi, samples)
    return _core.body_curve("viviani", a, b, 0.0, radius, phi)


def viviani_curves(radius: float, *shapes: tuple[float, float], ax: Axes3D | None = None) -> Axes3D:
    """Generalized Viviani curves (33)-(34) in red and their projections on the coordinate planes
    in grey (Fig. 7).

    Parameters
    ----------
    radius : float
        Radius ``R`` of the hemisphere.
    *shapes : (a, b)
        The curves' parameters (34), each inside the admissible region (35)-(37); ``b = 0`` is
        the symmetric curve (33).
    ax : mpl_toolkits.mplot3d.Axes3D, optional

    Returns
    -------
    Axes3D
    """
    radius = _checks.positive(radius, "radius")
    if not shapes:
        raise ValueError("shapes: give at least one (a, b)")
    curves = [_viviani_curve(*_checks.point(shape, "shapes"), radius) for shape in shapes]
    ax = _axes(ax, three_d=True)
    # The projections lie on the walls at the back of the box x = -R, y = R and on the floor z = 0.
    walls = {0: -radius, 1: radius, 2: 0.0}
    for curve in curves:
        ax.plot(*curve.T, color="red", linewidth=1.5)
        for axis, wall in walls.items():
            projection = curve.copy()
            projection[:, axis] = wall
            ax.plot(*projection.T, color="0.45", linewidth=0.8)
    _body_box(ax, radius)
    ax.view_init(elev=25, azim=-55)
    return ax


def admissible_region(radius: float = 1.0, ax: Axes | None = None, grid: int = 400) -> Axes:
    """The admissible region (35)-(37) of the generalized Viviani curve in the ``(a/R, b/R)``
    plane (Fig. 8).

    Parameters
    ----------
    radius : float
        Radius ``R`` of the hemisphere; the region scales with it.
    ax : matplotlib.axes.Axes, optional
    grid : int
        Cells per side of the filled area.

    Returns
    -------
    matplotlib.axes.Axes
        The lines of (35) light green, the hyperbolae (36)-(37) dark green, the area filled.
    """
    radius = _checks.positive(radius, "radius")
    grid = _checks.count(grid, "grid", minimum=2)
    _checks.fits("grid", grid * grid, _REGION_CELL_BYTES)
    ax = _axes(ax)
    a_lim, b_lim = (0.45, 1.05), (-0.3, 0.3)
    a, b = np.meshgrid(np.linspace(*a_lim, grid), np.linspace(*b_lim, grid), indexing="ij")
    inside = viviani_admissible(a * radius, b * radius, radius)
    ax.pcolormesh(
        a, b, np.ma.masked_where(~inside, inside.astype(float)), cmap="Greens", vmin=0.0, vmax=4.0, shading="nearest"
    )
    # (35): a/R = 1/2 and 1, |b/R| = 1 - a/R and a/R - 1/2.
    light, dark = "yellowgreen", "darkgreen"
    ax.axvline(0.5, color=light, label="(35)")
    ax.axvline(1.0, color=light)
    line = np.array(a_lim)
    for sign in (1.0, -1.0):
        ax.plot(line, sign * (1.0 - line), color=light)
        ax.plot(line, sign * (line - 0.5), color=light)
    # (36)-(37): the hyperbolic lines where the curvature at the east and west points vanishes.
    eq36 = 3 * b + 2 * a - 4 * b**2 - 6 * a * b - 2 * a**2
    eq37 = 3 * b - 2 * a + 4 * b**2 - 6 * a * b + 2 * a**2
    ax.contour(a, b, eq36, levels=[0.0], colors=dark)
    ax.contour(a, b, eq37, levels=[0.0], colors=dark)
    ax.plot([], [], color=dark, label="(36), (37)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set(xlim=a_lim, ylim=b_lim, xlabel="$a/R$", ylabel="$b/R$", aspect="equal")
    return ax


def step_surface(radius: float = 1.0, quantity: str = "h", ax: Axes3D | None = None, grid: int = 64) -> Axes3D:
    """``h(a, b)/R`` or ``eta(a, b)`` of a Viviani step as a surface over ``(a/R, b/R)``
    (Fig. 9, top); NaN (not drawn) outside the admissible region.

    Parameters
    ----------
    radius : float
    quantity : {"h", "eta"}
    ax : mpl_toolkits.mplot3d.Axes3D, optional
    grid : int
        Lattice cells per side (``ballplate.step_map``).

    Returns
    -------
    Axes3D
    """
    quantity = _checks.choice(quantity, "quantity", ("h", "eta"))
    maps = step_map("viviani", radius, _checks.count(grid, "grid", minimum=2))
    ax = _axes(ax, three_d=True)
    values, label, colour = (
        (maps.h / maps.radius, "$h/R$", "blue") if quantity == "h" else (maps.eta, "$\\eta$ [rad]", "red")
    )
    ax.plot_surface(
        maps.a / maps.radius, maps.b / maps.radius, values, color=colour, alpha=0.6, linewidth=0.2, edgecolor="0.3"
    )
    ax.set(xlabel="$a/R$", ylabel="$b/R$", zlabel=label)
    ax.view_init(elev=25, azim=-65)
    return ax


def step_maps(radius: float = 1.0, ax: Axes | None = None, grid: int = 128, levels: int = 12) -> Axes:
    """Contour lines of ``h(a, b)/R`` (blue) and ``eta(a, b)`` (red) of a Viviani step over
    ``(a/R, b/R)`` (Fig. 9, bottom): a level line of each crosses one of the other once.

    Parameters
    ----------
    radius : float
    ax : matplotlib.axes.Axes, optional
    grid : int
        Lattice cells per side (``ballplate.step_map``).
    levels : int
        Contour levels of each map.

    Returns
    -------
    matplotlib.axes.Axes
    """
    maps = step_map("viviani", radius, _checks.count(grid, "grid", minimum=2))
    levels = _checks.count(levels, "levels")
    ax = _axes(ax)
    a, b = maps.a / maps.radius, maps.b / maps.radius
    h = ax.contour(a, b, maps.h / maps.radius, levels=levels, colors="blue", linewidths=0.8)
    eta = ax.contour(a, b, maps.eta, levels=levels, colors="red", linewidths=0.8, negative_linestyles="solid")
    ax.clabel(h, fontsize=6, fmt="%.2f")
    ax.clabel(eta, fontsize=6, fmt="%.2f")
    ax.set(xlabel="$a/R$", ylabel="$b/R$", xlim=(0.5, 1.0), ylim=(-0.25, 0.25), aspect="equal")
    return ax


def _circle(a: float, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One circle of radius ``a`` on the body, heading 0, integrated through (40)-(42): the first
    half of a two-circle step."""
    out = _core.simulate("circles", a, a, 0.0, radius, 1, _STEP_SAMPLES)
    first = out["phi"] <= _TWO_PI
    return out["body"][first], out["u_a"][first], out["v_a"][first]


def _circle_args(a: float, radius: float) -> tuple[float, float]:
    radius = _checks.positive(radius, "radius")
    a = _checks.positive(a, "a")
    if a >= radius / math.sqrt(2.0):
        raise ValueError(
            f"a: must be < R / sqrt(2) = {radius / math.sqrt(2.0):g} to stay on the lower hemisphere, not {a:g}"
        )
    return a, radius


def circle_body(a: float, radius: float = 1.0, ax: Axes3D | None = None) -> Axes3D:
    """A circle of radius ``a`` through the south pole of the hemisphere (Fig. 3, left).

    Parameters
    ----------
    a : float
        Radius of the circle, ``0 < a < R / sqrt(2)``.
    radius : float
        Radius ``R`` of the hemisphere.
    ax : mpl_toolkits.mplot3d.Axes3D, optional

    Returns
    -------
    Axes3D
    """
    a, radius = _circle_args(a, radius)
    ax = _axes(ax, three_d=True)
    body, _, _ = _circle(a, radius)
    _hemisphere(ax, radius)
    ax.plot(*body.T, color="red", linewidth=1.5)
    ax.plot([0.0], [0.0], [-radius], "ko", markersize=3)
    ax.view_init(elev=-50, azim=-60)
    return ax


def circle_plane(a: float, radius: float = 1.0, ax: Axes | None = None) -> Axes:
    """The arc that a circle of radius ``a`` on the body traces on the plane (Fig. 3, right):
    radius ``r(a)`` (6), central angle ``zeta(a)`` (7), chord ``h(a)`` (8).

    Parameters
    ----------
    a : float
        Radius of the circle on the body, ``0 < a < R / sqrt(2)``.
    radius : float
        Radius ``R`` of the hemisphere.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        The integrated arc in red, its centre, the radii to its ends and its chord.
    """
    a, radius = _circle_args(a, radius)
    ax = _axes(ax)
    _, u_a, v_a = _circle(a, radius)
    r = a / math.sqrt(1.0 - (a / radius) ** 2)  # (6)
    zeta = _TWO_PI * math.sqrt(1.0 - (a / radius) ** 2)  # (7)
    ax.plot(u_a, v_a, color="red", linewidth=1.5)
    # The arc turns left from the heading x, about the centre (0, r).
    ax.plot([u_a[0], 0.0, u_a[-1]], [v_a[0], r, v_a[-1]], color="0.4", linewidth=0.8)
    ax.plot([u_a[0], u_a[-1]], [v_a[0], v_a[-1]], "k--", linewidth=0.8)
    ax.plot(0.0, r, "k+")
    ax.annotate(
        f"$r(a)$ = {r:.4f} m",
        (0.5 * u_a[-1], 0.5 * (r + v_a[-1])),
        xytext=(4, 0),
        textcoords="offset points",
        fontsize=8,
    )
    ax.annotate(
        f"$h(a)$ = {math.hypot(u_a[-1], v_a[-1]):.4f} m",
        (0.5 * u_a[-1], 0.5 * v_a[-1]),
        xytext=(0, -6),
        textcoords="offset points",
        fontsize=8,
        ha="center",
        va="top",
    )
    ax.set_title(f"$\\zeta(a)$ = {zeta:.4f} rad", fontsize=9)
    ax.set(xlabel="$u_a$ [m]", ylabel="$v_a$ [m]", aspect="equal")
    ax.grid(True, linewidth=0.3)
    return ax


def reachable(
    method: str,
    radius: float = 1.0,
    ns: int | Sequence[int] = (1, 2, 4, 8),
    max_polar_angle: float | None = None,
    ax: Axes | None = None,
) -> Axes:
    """The reachable sets of ``n`` steps for each ``n`` of ``ns`` in the ``(psi_des, h_des/R)``
    plane (:func:`ballplate.reachable`).

    Parameters
    ----------
    method : {"viviani", "circles", "triangle", "rectangle"}
    radius : float
        Radius of the hemisphere (the sets in ``h_des / R`` do not depend on it).
    ns : sequence of int
        The numbers of steps, one filled set each (the larger drawn first).
    max_polar_angle : float, optional
        As for :func:`ballplate.plan`.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        Each set filled, branch by branch of (12), and outlined.
    """
    counts = [_checks.count(n, "ns") for n in np.atleast_1d(ns).tolist()]
    if not counts:
        raise ValueError("ns: must hold at least one number of steps")
    ax = _axes(ax)
    colours = _pyplot().get_cmap("viridis")(np.linspace(0.15, 0.85, len(counts)))
    for n, colour in sorted(zip(counts, colours, strict=True), key=lambda pair: -pair[0]):
        reach = reachable_set(method, radius, n, max_polar_angle)
        for k, (lower, upper) in enumerate(zip(reach.lower, reach.upper, strict=True)):
            label = f"n = {n}" if k == 0 else None
            ax.fill_between(reach.psi, lower, upper, color=colour, alpha=0.55, linewidth=0, label=label)
            ax.plot(reach.psi, upper, color=colour, linewidth=0.8)
            ax.plot(reach.psi, lower, color=colour, linewidth=0.8)
    limit = "" if max_polar_angle is None else f", polar angle $\\leq$ {max_polar_angle:.3g} rad"
    ax.set(xlim=(-math.pi, math.pi), xlabel=r"$\psi_{des}$ [rad]", ylabel=r"$h_{des}/R$", title=f"{method}{limit}")
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper right", fontsize=8)
    return ax


def execution(execution: Execution, ax: Axes | None = None) -> Axes:
    """The planned and the true plane paths of an :class:`~ballplate.Execution`.

    Parameters
    ----------
    execution : Execution
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        With the first plan's plane path (dashed), the later plans' (faint, at most 50 of them),
        the true path (solid), the measured states (dots), the start and the goal marked.
    """
    if not isinstance(execution, Execution):
        raise TypeError(f"execution: must be an Execution, not {type(execution).__name__}")
    ax = _axes(ax)
    for k, plan in enumerate(execution.plans[:51]):
        if not plan.stages:
            continue
        sim = simulate(plan, 128)
        first = dict(color="0.35", linestyle="--", linewidth=1.0, label="first plan")
        replan = dict(color="tab:orange", linewidth=0.6, alpha=0.35, label="replans" if k == 1 else None)
        style: dict[str, Any] = first if k == 0 else replan
        ax.plot(sim.u_a, sim.v_a, **style)
    true = execution.states
    ax.plot(true.u_a, true.v_a, color="tab:blue", linewidth=1.4, label=f"true ({execution.feedback})")
    ax.plot(execution.measured.u_a, execution.measured.v_a, ".", color="tab:blue", markersize=3, label="measured")
    ax.plot(execution.start.u_a, execution.start.v_a, "ko", markersize=4, label="start")
    ax.plot(execution.goal.u_a, execution.goal.v_a, "k*", markersize=9, label="goal")
    ax.set(xlabel="$u_a$ [m]", ylabel="$v_a$ [m]", aspect="equal")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small")
    return ax


def final_errors(results: Sequence[MonteCarlo], ax: Axes | None = None) -> Axes:
    """The distributions of the final position errors of Monte Carlo results side by side
    (open against closed loop, for instance), on a log scale.

    Parameters
    ----------
    results : MonteCarlo or sequence of MonteCarlo
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        One box per result (whiskers at the 5th and 95th percentiles) over its runs' points,
        labelled by the feedback mode and the median.
    """
    results = (results,) if isinstance(results, MonteCarlo) else tuple(results)
    if not results or not all(isinstance(r, MonteCarlo) for r in results):
        raise TypeError("results: must be a MonteCarlo or a non-empty sequence of MonteCarlo")
    ax = _axes(ax)
    floor = np.finfo(float).tiny
    errors = [np.maximum(r.position_errors, floor) for r in results]
    ax.boxplot(errors, whis=(5, 95), showfliers=False)
    for k, e in enumerate(errors, start=1):
        jitter = k + 0.08 * np.sin(np.arange(e.size) * 2.399)  # a fixed spread, no randomness
        ax.plot(jitter, e, ".", color="tab:blue", alpha=0.4, markersize=3)
    labels = [f"{r.feedback}\nmedian {np.median(e):.1e}" for r, e in zip(results, errors, strict=True)]
    ax.set_xticks(range(1, len(results) + 1), labels)
    ax.set_yscale("log")
    ax.set(ylabel="final position error / R")
    ax.grid(True, axis="y", linewidth=0.3)
    return ax


def speed_profile(trajectory: Trajectory, limits: Limits | None = None, ax: Axes | None = None) -> Axes:
    """The speed profile of a fastest trajectory: ``s'`` against ``s``, with the maximum-velocity
    curve of ``limits``, as toppra's users plot it.

    Parameters
    ----------
    trajectory : Trajectory
        From :meth:`Plan.fastest <ballplate.Plan.fastest>`.
    limits : Limits, optional
        Whose maximum-velocity curve to draw; the trajectory's own limits where None (others are
        computed on the same grid).
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        ``s'`` (the path parameter ``s`` of :class:`~ballplate.fastest.FastestProfile`) solid, the
        maximum-velocity curve dashed, the grid points where each limit sets ``s''`` as dots.
    """
    profile = getattr(trajectory, "profile", None)
    if profile is None:
        raise TypeError("trajectory: must be a Plan.fastest(...) result (it has no TOPP-RA profile)")
    if limits is None:
        limits = trajectory.limits
    if not isinstance(limits, Limits):
        raise TypeError(f"limits: must be a Limits, not {type(limits).__name__}")
    if limits != trajectory.limits:
        profile = trajectory.plan.fastest(limits, timing_grid=len(profile.s) - 1).profile
        assert profile is not None  # a fastest trajectory has its profile
    ax = _axes(ax)
    law = trajectory._law
    t = np.linspace(0.0, trajectory.duration, 10 * len(profile.s))
    values = law.derivatives(t, law.piece(t))
    ax.plot(values[0], values[1], color="black", linewidth=1.2, label="$\\dot s$")
    finite = np.isfinite(profile.max_speed)
    ax.plot(profile.s[finite], profile.max_speed[finite], color="grey", linestyle="--", linewidth=1.0,
            label="maximum-velocity curve")  # fmt: skip
    for name, colour in zip(("contact_speed", "contact_acceleration"), ("tab:red", "tab:blue"), strict=True):
        at = np.array([a == name for a in profile.active])
        if at.any():
            ax.plot(profile.s[at], profile.speed[at], ".", color=colour, markersize=2.5, label=f"{name} active")
    top = float(np.max(values[1], initial=0.0))
    ax.set(xlabel="s", ylabel="$\\dot s$", xlim=(0.0, float(profile.s[-1])), ylim=(0.0, 1.3 * top if top > 0 else 1.0))
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return ax


def actuation(
    actuation: Actuation, body: Hemisphere | None = None, ax: Axes | None = None, samples: int = 2000
) -> Axes:
    """The load's path on the face disc, coloured by time.

    Parameters
    ----------
    actuation : Actuation
    body : Hemisphere, optional
        Whose face is drawn; default the actuation's.
    ax : matplotlib.axes.Axes, optional
    samples : int
        Times sampled over the actuation's span.

    Returns
    -------
    matplotlib.axes.Axes
        With the face's rim, the load's path (colour: time, with a colour bar) and its start.
    """
    if not isinstance(actuation, Actuation):
        raise TypeError(f"actuation: must be an Actuation, not {type(actuation).__name__}")
    body = actuation.body if body is None else body
    if not isinstance(body, Hemisphere):
        raise TypeError(f"body: must be a Hemisphere, not {type(body).__name__}")
    samples = _checks.count(samples, "samples", minimum=2, maximum=10**7)
    ax = _axes(ax)
    rim = np.linspace(0.0, _TWO_PI, 361)
    face = body.face_radius
    ax.plot(face * np.cos(rim), face * np.sin(rim), color="0.4", linewidth=1.0, label="face rim")
    t = np.linspace(actuation.start, actuation.end, samples)
    load = actuation.evaluate(t)
    points = ax.scatter(load[:, 0], load[:, 1], c=t, s=2, cmap="viridis")
    ax.plot(load[0, 0], load[0, 1], "ko", markersize=4, label="start")
    ax.figure.colorbar(points, ax=ax, label="t [s]")
    kind = "dynamic feedforward" if actuation.dynamic else "quasi-static"
    ax.set(xlabel="load $x$ on the face [m]", ylabel="load $y$ [m]", aspect="equal", title=f"load path, {kind}")
    ax.legend(fontsize="small", loc="upper right")
    return ax


def dynamic_error(result: DynamicError, ax: Axes | None = None) -> Axes:
    """The final miss of a quasi-static actuation against the duration, on log axes.

    Parameters
    ----------
    result : DynamicError
        From :func:`ballplate.dynamic_error`.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        With the largest of the five misses, the position miss ``|u_ca - goal| / R``, the rocking
        amplitude left after the end [rad], a ``1 / T`` line through the longest duration's miss,
        and the quasi-static threshold (:attr:`DynamicError.threshold`).
    """
    if not isinstance(result, DynamicError):
        raise TypeError(f"result: must be a DynamicError, not {type(result).__name__}")
    ax = _axes(ax)
    T = result.durations
    ax.loglog(T, result.largest, "o-", color="tab:red", label="largest miss (5 coordinates)")
    ax.loglog(T, np.hypot(result.miss[:, 2], result.miss[:, 3]), "s--", color="tab:blue", markersize=4,
              label=r"$|u_{ca} - goal| / R$")  # fmt: skip
    ax.loglog(T, result.rocking, "^:", color="tab:green", markersize=4, label="rocking left [rad]")
    finite = np.isfinite(result.largest)
    if finite.any():
        last = np.flatnonzero(finite)[-1]
        ax.loglog(T, result.largest[last] * T[last] / T, color="0.6", linewidth=0.8, label="$1/T$")
    if np.isfinite(result.threshold):
        ax.axvline(result.threshold, color="0.3", linestyle="-.", linewidth=0.8,
                   label=f"quasi-static threshold {result.threshold:g} s")  # fmt: skip
    # The durations as plain numbers (the span is often under two decades: no 10^k labels).
    ax.set_xticks(T, [f"{t:g}" for t in T])
    ax.xaxis.set_minor_formatter("")
    ax.set(xlabel="duration $T$ [s]", ylabel="miss", title="quasi-static actuation under the dynamics")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize="small")
    return ax


def compare(comparison: Comparison, ax: Sequence[Axes] | None = None, samples: int = 2000) -> list[Axes]:
    """The methods of a comparison side by side: the plane path of each, and the speed profiles
    of their fastest executions on one axis.

    Parameters
    ----------
    comparison : Comparison
        From :func:`ballplate.compare`.
    ax : sequence of matplotlib.axes.Axes, optional
        One axes per row of the comparison for its plane path, and one more for the speed
        profiles; default the axes of a new figure, in one row.
    samples : int
        Times sampled along each fastest execution, besides its junctions.

    Returns
    -------
    list of matplotlib.axes.Axes
        The plane paths (:func:`plane_path`; a method that does not reach the target says so),
        then the speed ``|d u_ca / dt|`` of every fastest execution against time, one line per
        method (empty where the comparison has no limits).
    """
    if not isinstance(comparison, Comparison):
        raise TypeError(f"comparison: must be a Comparison, not {type(comparison).__name__}")
    samples = _checks.count(samples, "samples", minimum=2)
    _checks.fits("samples", samples * len(comparison.rows), _VELOCITY_SAMPLE_BYTES)
    panels = len(comparison.rows) + 1
    if ax is None:
        figure = _pyplot().figure(figsize=(3.6 * panels, 3.6), layout="constrained")
        axes = [figure.add_subplot(1, panels, k + 1) for k in range(panels)]
    else:
        ax = list(ax.ravel()) if isinstance(ax, np.ndarray) else ax  # as pyplot.subplots gives them
        if isinstance(ax, str) or not isinstance(ax, Sequence) or len(ax) != panels:
            raise TypeError(f"ax: must be a sequence of {panels} axes (one per method and one for the speeds)")
        axes = [_axes(a) for a in ax]
    *paths, speeds = axes
    for row, panel in zip(comparison.rows, paths, strict=True):
        if row.plan is None or row.plan.n == 0:
            panel.text(0.5, 0.5, "no plan" if row.plan is None else "no motion", ha="center", va="center",
                       transform=panel.transAxes)  # fmt: skip
            panel.set(title=row.method, xticks=[], yticks=[])
            continue
        plane_path(row.plan, ax=panel)
        timed = "" if row.duration is None else f", {row.duration:.3g} s"
        panel.set_title(f"{row.method}: n = {row.n}, {row.stops} stops{timed}", fontsize="medium")
    for row in comparison.rows:
        if row.fastest is not None:
            trajectory = row.fastest
            t = np.union1d(np.linspace(0.0, trajectory.duration, samples), trajectory.junctions)
            speed = np.linalg.norm(trajectory.evaluate(t, 1), axis=1)
            speeds.plot(t, speed, linewidth=1.0, label=f"{row.method} ({trajectory.duration:.3g} s)")
    speeds.set(xlabel="t [s]", ylabel="contact speed [m/s]", title="fastest executions")
    speeds.grid(True, linewidth=0.3)
    if speeds.lines:
        speeds.legend(fontsize="small")
    return axes
