"""The planners side by side: every step family planned to one target, measured by one library.

The paper argues against its predecessors on smoothness: planners built on geodesic polygons must
stop the motion at every vertex, circles and Viviani curves need not. :func:`compare` measures
what that buys for one target under given limits. Nothing in it names a family: every fact of a
row comes from the plan and trajectory API (:func:`~ballplate.plan`, :func:`~ballplate.simulate`,
:data:`~ballplate.TIMINGS`, :meth:`Trajectory.continuity <ballplate.Trajectory.continuity>`,
:meth:`Plan.fastest <ballplate.Plan.fastest>`), so that a family added to the registry is
compared as it stands.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .between import simulate
from .dynamics import Hemisphere
from .fastest import Limits, check_body
from .planning import Plan, _polar_limit, _steps, plan
from .trajectory import TIMINGS

if TYPE_CHECKING:
    from .trajectory import Trajectory

#: RK4 steps per movement step of the simulation that measures the path lengths (the lengths are
#: Richardson-extrapolated from its nodes and every other node).
LENGTH_SAMPLES = 1024

#: The limits that time a plan for its stops where ``compare`` is given none: a contact speed
#: limit alone. Its value does not matter: the fastest execution under speed and acceleration
#: limits rests exactly where the path has a corner.
STOP_LIMITS = Limits(contact_speed=1.0)


@dataclass(frozen=True)
class ComparisonRow:
    """One method of a :class:`Comparison`.

    Attributes
    ----------
    method : str
    n : int or None
        Movement steps of the plan; None where the method does not reach the target.
    a, b, theta, residual : float
        The plan's shape, heading and residual (:class:`~ballplate.Plan`); NaN without a plan.
    max_polar_angle_reached : float
        The largest polar angle [rad] of the body curve (NaN without a plan).
    body_length, plane_length : float
        The length [m] of the contact point's path on the body and on the plane, over the whole
        maneuver, from its simulation (:func:`~ballplate.simulate`). Rolling without slipping
        makes the two equal.
    stops : int or None
        The times inside the maneuver where its fastest execution comes to rest
        (:attr:`Continuity.stops <ballplate.Continuity.stops>`): under the comparison's limits,
        or without them under :data:`STOP_LIMITS`, which rest where the path has a corner and
        nowhere else. A jerk limit also stops the motion where the path's curvature jumps.
    continuity_order : int or None
        The highest continuity order (:attr:`Continuity.order <ballplate.Continuity.order>`) of
        the method's time laws (:data:`~ballplate.TIMINGS`) over the plan.
    smoothest_timing : str or None
        The first time law that reaches it.
    duration : float or None
        The minimum duration [s] under the comparison's limits (and body): the fastest execution
        (:meth:`Plan.fastest <ballplate.Plan.fastest>`). None without limits, or where the
        fastest execution fails (the reason says why).
    planning_time : float
        The median wall time [s] of the repeated calls of :func:`~ballplate.plan` (to the refusal
        where the method does not reach the target).
    reason : str
        Where the method does not reach the target, the :class:`~ballplate.InfeasibleTarget`
        message; where the fastest execution fails (the body cannot execute the plan,
        :class:`~ballplate.ActuationLimit`, or a grid too coarse for the limits along the
        path), "fastest: " and its message; else "".
    plan : Plan or None
        The plan (not in :meth:`to_dict`).
    fastest : Trajectory or None
        Its fastest execution under the comparison's limits (not in :meth:`to_dict`).
    """

    method: str
    n: int | None
    a: float
    b: float
    theta: float
    residual: float
    max_polar_angle_reached: float
    body_length: float
    plane_length: float
    stops: int | None
    continuity_order: int | None
    smoothest_timing: str | None
    duration: float | None
    planning_time: float
    reason: str
    plan: Plan | None = field(default=None, repr=False, compare=False)
    fastest: Trajectory | None = field(default=None, repr=False, compare=False)

    @property
    def ok(self) -> bool:
        """Whether the method reaches the target."""
        return self.plan is not None

    def to_dict(self) -> dict[str, Any]:
        """The row as a JSON-ready dictionary: every attribute but ``plan`` and ``fastest``, NaN
        as None.

        Returns
        -------
        dict
        """
        out = {key: value for key, value in asdict(self).items() if key not in ("plan", "fastest")}
        return {key: None if isinstance(value, float) and math.isnan(value) else value for key, value in out.items()}


#: The columns of :meth:`Comparison.__str__`: attribute, heading, format.
_COLUMNS = (
    ("method", "method", "{}"),
    ("n", "n", "{}"),
    ("a", "a", "{:.6f}"),
    ("b", "b", "{:.6f}"),
    ("theta", "theta", "{:.4f}"),
    ("residual", "residual", "{:.1e}"),
    ("max_polar_angle_reached", "polar [rad]", "{:.4f}"),
    ("body_length", "body [m]", "{:.4f}"),
    ("plane_length", "plane [m]", "{:.4f}"),
    ("stops", "stops", "{}"),
    ("continuity_order", "C^k (law)", "{}"),
    ("duration", "T min [s]", "{:.3f}"),
    ("planning_time", "plan [ms]", "{:.2f}"),
)


@dataclass(frozen=True)
class Comparison:
    """The methods planned to one target, side by side (:func:`compare`).

    Attributes
    ----------
    target : tuple of float
    psi : float
    radius : float
    n : int or "auto"
    max_polar_angle : float or None
    limits : Limits or None
    rows : tuple of ComparisonRow
        One per method, in the order asked for.

    ``comparison["viviani"]`` is the row of a method; ``str(comparison)`` a table of the rows
    with the reasons below it.
    """

    target: tuple[float, float]
    psi: float
    radius: float
    n: int | Literal["auto"]
    max_polar_angle: float | None
    limits: Limits | None
    rows: tuple[ComparisonRow, ...]

    def __getitem__(self, method: str) -> ComparisonRow:
        for row in self.rows:
            if row.method == method:
                return row
        raise KeyError(f"method: {method!r} is not compared here (the methods are {self.methods})")

    @property
    def methods(self) -> tuple[str, ...]:
        """The methods compared, in order."""
        return tuple(row.method for row in self.rows)

    def to_dict(self) -> dict[str, Any]:
        """The comparison as a JSON-ready dictionary.

        Returns
        -------
        dict
            ``target``, ``psi``, ``radius``, ``n``, ``max_polar_angle``, ``limits`` (a dictionary
            or None) and ``rows`` (:meth:`ComparisonRow.to_dict` of each).
        """
        return {
            "target": list(self.target),
            "psi": self.psi,
            "radius": self.radius,
            "n": self.n,
            "max_polar_angle": self.max_polar_angle,
            "limits": None if self.limits is None else asdict(self.limits),
            "rows": [row.to_dict() for row in self.rows],
        }

    def __str__(self) -> str:
        def cell(row: ComparisonRow, name: str, form: str) -> str:
            value = getattr(row, name)
            if value is None or (isinstance(value, float) and math.isnan(value)):
                return "-"
            if name == "planning_time":
                value *= 1e3
            if name == "continuity_order":
                return f"{value} ({row.smoothest_timing})"
            return form.format(value)

        table = [[heading for _, heading, _ in _COLUMNS]]
        table += [[cell(row, name, form) for name, _, form in _COLUMNS] for row in self.rows]
        widths = [max(len(line[k]) for line in table) for k in range(len(_COLUMNS))]
        lines = ["  ".join(text.ljust(w) if k == 0 else text.rjust(w) for k, (text, w) in
                           enumerate(zip(line, widths, strict=True))) for line in table]  # fmt: skip
        limits = "no limits" if self.limits is None else "limits " + ", ".join(
            f"{name} {value:g}" for name, value in asdict(self.limits).items() if isinstance(value, float)
        ) + f" ({self.limits.norm})"  # fmt: skip
        contact = "lower hemisphere" if self.max_polar_angle is None else f"max_polar_angle {self.max_polar_angle:g}"
        head = (f"R = {self.radius:g}, target ({self.target[0]:g}, {self.target[1]:g}), psi = {self.psi:.6g}, "
                f"n = {self.n}, {contact}, {limits}")  # fmt: skip
        notes = [f"{row.method}: {row.reason}" for row in self.rows if row.reason]
        return "\n".join([head, *lines, *notes])


def _methods(value: object) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(f"methods: must be a sequence of method names, not {type(value).__name__}")
    names = tuple(_checks.choice(name, "methods", _checks.METHODS) for name in value)
    if not names:
        raise ValueError(f"methods: give at least one of {_checks.METHODS}")
    if len(set(names)) < len(names):
        raise ValueError(f"methods: names a method twice, {names}")
    return names


def _lengths(planned: Plan) -> tuple[float, float]:
    """The lengths of the contact point's paths on the body and on the plane: polylines through
    the simulation's nodes and through every other node, Richardson-extrapolated."""
    sim = simulate(planned, LENGTH_SAMPLES)

    def length(points: np.ndarray) -> float:
        fine, coarse = (float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) for p in (points, points[::2]))
        return (4.0 * fine - coarse) / 3.0

    return length(sim.body), length(np.column_stack([sim.u_a, sim.v_a]))


def _smoothest(planned: Plan) -> tuple[int, str]:
    """The highest continuity order of the method's time laws and the first law that reaches it."""
    timings = TIMINGS[planned.method]
    orders = [planned.trajectory(1.0, timing).continuity().order for timing in timings]
    best = int(np.argmax(orders))
    return orders[best], timings[best]


def _timed(planned: Plan, limits: Limits | None, body: Hemisphere | None) -> tuple[Trajectory, int]:
    """The fastest execution under ``limits`` (under :data:`STOP_LIMITS` without them) and its
    number of stops."""
    fastest = planned.fastest(STOP_LIMITS if limits is None else limits, body=body)
    return fastest, len(fastest.continuity().stops)


def _row(method: str, arguments: dict[str, Any], limits: Limits | None, body: Hemisphere | None,
         repeats: int) -> ComparisonRow:  # fmt: skip
    times, planned, reason = [], None, ""
    for _ in range(repeats):
        start = time.perf_counter()
        try:
            planned = plan(method=method, **arguments)
        except _core.InfeasibleTarget as error:
            reason = str(error)
        times.append(time.perf_counter() - start)
    planning_time = statistics.median(times)
    nan = math.nan
    if planned is None:
        return ComparisonRow(method, None, nan, nan, nan, nan, nan, nan, nan, None, None, None, None,
                             planning_time, reason)  # fmt: skip
    body_length, plane_length = _lengths(planned) if planned.n else (0.0, 0.0)
    order, timing, stops, fastest, duration = None, None, None, None, None
    if planned.n:
        order, timing = _smoothest(planned)
        try:
            fastest, stops = _timed(planned, limits, body)
        except ValueError as error:  # the arguments are checked: the limits or the body cannot time this plan
            reason = f"fastest: {error}"
        if limits is None:
            fastest = None
        elif fastest is not None:
            duration = fastest.duration
    return ComparisonRow(method, planned.n, planned.a, planned.b, planned.theta, planned.residual,
                         planned.max_polar_angle_reached, body_length, plane_length, stops, order, timing,
                         duration, planning_time, reason, planned, fastest)  # fmt: skip


def compare(
    target: npt.ArrayLike,
    psi_des: float,
    *,
    radius: float,
    methods: Sequence[str] = _checks.METHODS,
    n: int | Literal["auto"] = "auto",
    max_polar_angle: float | None = None,
    limits: Limits | None = None,
    body: Hemisphere | None = None,
    repeats: int = 5,
) -> Comparison:
    """Plan every method to one target and measure the plans side by side.

    Parameters
    ----------
    target, psi_des, radius
        As ``target``, ``psi`` and ``radius`` of :func:`~ballplate.plan`: the contact point
        ``(x, y)`` to reach, the relative angle (mod 2 pi) and the hemisphere's radius.
    methods : sequence of str
        The methods to compare, each once; every registered method by default.
    n : int or "auto"
        Movement steps of every plan, or the smallest ``n`` that works for each method.
    max_polar_angle : float, optional
        The contact limit every plan keeps (:func:`~ballplate.plan`).
    limits : Limits, optional
        The limits of the fastest executions, whose durations the rows report; without them the
        rows have no duration.
    body : Hemisphere, optional
        Also keep this body's limits along the fastest executions (needs ``limits`` with a
        ``contact_jerk``; :meth:`Plan.fastest <ballplate.Plan.fastest>`).
    repeats : int
        Calls of :func:`~ballplate.plan` per method, whose median time is the planning time.

    Returns
    -------
    Comparison
        One row per method; a method that does not reach the target has a row with its reason,
        not an exception.

    Raises
    ------
    ValueError, TypeError
        Invalid arguments; the message names the argument.
    """
    names = _methods(methods)
    arguments: dict[str, Any] = {
        "target": _checks.point(target, "target"),
        "psi": _checks.real(psi_des, "psi_des"),
        "radius": _checks.positive(radius, "radius"),
        "n": n,
        "max_polar_angle": max_polar_angle,
    }
    steps = _steps(n)
    limit = _polar_limit(max_polar_angle)
    if limits is not None and not isinstance(limits, Limits):
        raise TypeError(f"limits: must be a Limits or None, not {type(limits).__name__}")
    if limits is None and body is not None:
        raise ValueError("body: needs limits (the body's limits hold along the fastest execution)")
    body = None if limits is None else check_body(limits, body)
    repeats = _checks.count(repeats, "repeats", maximum=1000)
    rows = tuple(_row(name, arguments, limits, body, repeats) for name in names)
    return Comparison(target=arguments["target"], psi=arguments["psi"], radius=arguments["radius"],
                      n="auto" if steps is None else steps, max_polar_angle=None if max_polar_angle is None else limit,
                      limits=limits, rows=rows)  # fmt: skip


__all__ = ["LENGTH_SAMPLES", "STOP_LIMITS", "Comparison", "ComparisonRow",
           "compare"]  # fmt: skip
