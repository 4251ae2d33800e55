"""The fastest execution of a plan under limits: time-optimal path parametrization by reachability
analysis (TOPP-RA, Pham and Pham, IEEE T-RO 2018), computed in the core over the plan's exact jets.

Every limit reduces itself to rows affine in ``(s'', s'^2)`` along the path; the core solves the
two-variable problem of each grid interval exactly (the Euclidean norm too, not a polygon),
imposes every limit at both ends of every interval and the speed along the whole of it,
verifies the profile at twenty points per interval (on the jets interpolated between the exact
ones at the grid points) and adds rows where a limit is exceeded between grid points, until none
is. A jerk limit
is not such a row: the TOPP-RA profile is averaged over a moving window in time, stop to stop, and
slowed down uniformly until every limit holds (:class:`Limits`).

A physical body's limits (the load on the face, no lift-off, no slip) are not rows either: the
dynamic feedforward is a boundary-value problem over the whole motion, its load at an instant
depends on the motion before and after. They are met by slowing the kinematic optimum down
uniformly, by the least factor (found by bisection) for which the feedforward keeps all three
(:meth:`Plan.fastest <ballplate.Plan.fastest>`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TypeVar

import numpy as np

from . import _checks, _core
from .between import CompositePlan, Geodesic
from .dynamics import ActuationLimit, Hemisphere, _body, _feedforward
from .planning import Plan
from .trajectory import CompositeTrajectory, Trajectory, _TimeLaw

#: The norms a plane vector is bounded in.
NORMS = ("euclidean", "box")

#: The limits by name, in the order the core reports them.
LIMIT_NAMES = ("contact_speed", "contact_acceleration", "contact_jerk")

#: The limits on the load's motion on the face, which need a body: its velocity and acceleration
#: (the columns of the feedforward's nodes).
LOAD_LIMITS = {"load_speed": slice(2, 4), "load_acceleration": slice(4, 6)}

#: The fewest grid intervals a smooth piece of the path takes.
MIN_INTERVALS = 2

#: The grid of a fastest execution where none is given: this many intervals at least ...
TIMING_GRID = 1000

#: ... and this many a movement step. A Viviani step's maximum-velocity curve varies along it,
#: and a constant ``s''`` on each interval follows it only as finely as the grid: measured on a
#: plan of 49 steps, the duration is 1.6 % above its limit at 41 intervals a step, 0.45 % at 82,
#: 0.13 % at 163 and 0.04 % at 326; at 20 a step plans of 49-132 steps found no profile at all.
TIMING_GRID_PER_STEP = 250

#: A body's slow-down factor is found to this relative precision (bisection).
SLOW_DOWN_PRECISION = 1e-3

#: The largest slow-down a body's limits may ask for.
MAX_SLOW_DOWN = 2.0**12


@dataclass(frozen=True)
class Limits:
    """Bounds on the motion of the contact point on the plane; ``None`` leaves a limit out.

    Parameters
    ----------
    contact_speed : float, optional
        ``|d u_ca / dt|`` [m/s].
    contact_acceleration : float, optional
        ``|d^2 u_ca / dt^2|`` [m/s^2].
    load_speed : float, optional
        The speed of the load on the body's face [m/s], along the dynamic feedforward: needs a
        ``body`` (:meth:`Plan.fastest <ballplate.Plan.fastest>`).
    load_acceleration : float, optional
        The load's acceleration on the face [m/s^2], as ``load_speed``.
    norm : {"euclidean", "box"}
        ``"euclidean"`` bounds a vector's length; ``"box"`` bounds each axis on its own, as
        toppra's joint limits do.
    contact_jerk : float, optional
        ``|d^3 u_ca / dt^3|`` [m/s^3]. Needs a speed or an acceleration limit beside it. The
        acceleration is then continuous: the motion also stops where the path's curvature jumps
        (a circle plan's junctions).

    Raises
    ------
    ValueError
        A limit that is not a finite number ``> 0``, no limit at all, or an unknown norm; the
        message names the argument.

    Notes
    -----
    What is exact and what is not. Speed rows bound ``s'^2`` alone and acceleration rows are
    affine in ``(s'', s'^2)``: both are solved exactly, the Euclidean norm included (the
    two-variable problem of a grid interval bounds ``s''`` by the roots of a quadratic, with no
    inscribed polygon). What is discretized is the path: ``s''`` is constant on each grid interval,
    every limit is imposed at both ends of every interval, the speed along the whole of it (the
    line tangent to its bound), and the profile is verified at twenty
    points per interval, on the jets interpolated between the exact ones at the grid points
    (two-point Hermite interpolation of degree 7; exact jets at ten points inside an interval that
    bends too much for it), where a limit exceeded between grid points by more than ``1e-7`` gets
    its rows added and the profile is solved again. A jerk limit is met by averaging the TOPP-RA profile over a moving
    window in time (each stop-to-stop section on its own, so the stops stay) and slowing the
    whole down uniformly until every limit holds; the window is chosen to make that the shortest.
    That is not the jerk-limited optimum: :attr:`FastestProfile.unlimited_duration` is the optimum
    without the jerk limit, a lower bound.
    """

    contact_speed: float | None = None
    contact_acceleration: float | None = None
    load_speed: float | None = None
    load_acceleration: float | None = None
    norm: str = "euclidean"
    contact_jerk: float | None = None

    def __post_init__(self) -> None:
        for name in (*LIMIT_NAMES, *LOAD_LIMITS):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _checks.positive(value, name))
        object.__setattr__(self, "norm", _checks.choice(self.norm, "norm", NORMS))
        if all(getattr(self, name) is None for name in LIMIT_NAMES):
            raise ValueError("limits: give at least one limit (contact_speed, contact_acceleration, contact_jerk)")
        if self.contact_speed is None and self.contact_acceleration is None:
            raise ValueError("contact_jerk: needs a contact_speed or contact_acceleration limit beside it")

    def _core_args(self) -> tuple[float | None, float | None, float | None, str]:
        return self.contact_speed, self.contact_acceleration, self.contact_jerk, self.norm


@dataclass(frozen=True)
class FastestProfile:
    """The TOPP-RA profile behind a fastest trajectory.

    Attributes
    ----------
    t : ndarray, shape (N + 1,)
        The times at which the result passes the grid points.
    s : ndarray, shape (N + 1,)
        The path parameter at the grid points: the arc length of the plane path on circle plans
        and geodesic stages; on a Viviani plan ``phi`` times the plane speed ``|du/dphi|`` at its
        start (``|du/ds|`` is continuous along the path, 1 at its start).
    speed : ndarray, shape (N + 1,)
        ``s'`` at the grid points (before a jerk limit's averaging).
    max_speed : ndarray, shape (N + 1,)
        The maximum-velocity curve: the largest ``s'`` the limits allow at each grid point
        (infinite where none bounds it).
    active : tuple of (str or None)
        The limit that sets ``s''`` on the interval starting at each grid point (None where
        reaching the next point's controllable set does, or after a jerk limit's averaging).
    utilization : dict of str to float
        The largest value of each limit over its bound along the result, at twenty points per
        interval (at most ``1 + 1e-7`` holds).
    rounds : int
        How often rows were added where a limit was exceeded between grid points.
    unlimited_duration : float
        The duration of the TOPP-RA profile without the jerk limit (the duration itself without
        one), before a body's slow-down.
    slow_down : float
        The uniform factor by which a body's limits slowed the kinematic optimum down (1 without a
        body, or where the body keeps its limits at full speed); ``t`` and ``speed`` are the
        slowed result's, ``utilization`` too.
    body_limit : str or None
        Where ``slow_down > 1``, the body's limit that a faster execution breaks: ``"face"``,
        ``"lift-off"`` or ``"slip"`` (:class:`~ballplate.ActuationLimit`), or ``"load_speed"``
        or ``"load_acceleration"``.
    """

    s: np.ndarray
    t: np.ndarray
    speed: np.ndarray
    max_speed: np.ndarray
    active: tuple[str | None, ...]
    utilization: dict[str, float]
    rounds: int
    unlimited_duration: float
    slow_down: float = 1.0
    body_limit: str | None = None

    @property
    def binding(self) -> str:
        """The active limit: the body's where it slowed the result down, else the limit used the
        most along the result."""
        if self.body_limit is not None:
            return f"body ({self.body_limit})"
        return max(self.utilization, key=lambda name: self.utilization[name])

    def _slowed(self, factor: float, body_limit: str) -> FastestProfile:
        """The profile of the same motion run ``factor`` times slower."""
        order = {name: k for k, name in enumerate(LIMIT_NAMES, start=1)}
        used = {name: value / factor ** order[name] for name, value in self.utilization.items()}
        return replace(self, t=self.t * factor, speed=self.speed / factor, active=(None,) * len(self.active),
                       utilization=used, slow_down=factor, body_limit=body_limit)  # fmt: skip


def _timing_grid(value: object, steps: int) -> int:
    """The grid asked for, checked; ``None``: the default for a plan of ``steps`` movement steps."""
    if value is None:
        return max(TIMING_GRID, TIMING_GRID_PER_STEP * steps)
    return _checks.count(value, "timing_grid", minimum=MIN_INTERVALS)


def _profile(out: dict[str, object]) -> FastestProfile:
    x = np.asarray(out["x"])
    return FastestProfile(
        s=np.asarray(out["s"]),
        t=np.asarray(out["t"]),
        speed=np.sqrt(x),
        max_speed=np.sqrt(np.asarray(out["mvc"])),
        active=tuple(out["active"]),  # type: ignore[arg-type]
        utilization=dict(out["utilization"]),  # type: ignore[call-overload]
        rounds=int(out["rounds"]),  # type: ignore[call-overload]
        unlimited_duration=float(out["unlimited_duration"]),  # type: ignore[arg-type]
    )


def _law(out: dict[str, np.ndarray], divide: float = 1.0) -> _TimeLaw:
    return _TimeLaw(
        np.asarray(out["knots"]), np.asarray(out["values"]) / divide, np.asarray(out["coefficients"]) / divide
    )


def _slowed_law(law: _TimeLaw, factor: float) -> _TimeLaw:
    """``law`` run ``factor`` times slower: its pieces are polynomials of the normalized time."""
    return _TimeLaw(law.knots * factor, law.values, law.coefficients)


def _slowed(trajectory: Trajectory, factor: float, body_limit: str) -> Trajectory:
    """A fastest trajectory run ``factor`` times slower (every limit then holds with room)."""
    limits, profile = trajectory.limits, trajectory.profile
    assert limits is not None and profile is not None  # a fastest trajectory has both
    return Trajectory._timed(trajectory.plan, _slowed_law(trajectory._law, factor), trajectory._offset,
                             trajectory._gain, trajectory.junctions * factor, limits,
                             profile._slowed(factor, body_limit))  # fmt: skip


_Timed = TypeVar("_Timed", Trajectory, CompositeTrajectory)


def _broken_limit(trajectory: Trajectory | CompositeTrajectory, body: Hemisphere) -> str | None:
    """The body's limit, or the load's, that the dynamic feedforward of ``trajectory`` breaks (the
    load's at the feedforward's nodes), or None."""
    try:
        actuation = _feedforward(trajectory, body)
    except ActuationLimit as limit:
        return limit.reason
    assert actuation._nodes is not None  # the feedforward is its nodes
    loads, limits = actuation._nodes[2], trajectory.limits
    assert limits is not None  # a fastest trajectory has its limits
    for name, columns in LOAD_LIMITS.items():
        bound = getattr(limits, name)
        vectors = loads[:, columns]
        size = np.hypot(vectors[:, 0], vectors[:, 1]) if limits.norm == "euclidean" else np.abs(vectors).max(axis=1)
        if bound is not None and size.max() > bound:
            return name
    return None


def check_body(limits: Limits, body: object) -> Hemisphere | None:
    """``body`` checked against ``limits``: a :class:`~ballplate.Hemisphere` needs a jerk limit, the
    load's limits need a body.

    Parameters
    ----------
    limits : Limits
    body : Hemisphere or None

    Returns
    -------
    Hemisphere or None

    Raises
    ------
    ValueError, TypeError
        The message names the argument.
    """
    if body is None:
        for name in LOAD_LIMITS:
            if getattr(limits, name) is not None:
                raise ValueError(f"{name}: needs a body (the load's motion is the body's feedforward)")
        return None
    body = _body(body)
    if limits.contact_jerk is None:
        raise ValueError("limits: a body needs a contact_jerk limit (the feedforward needs a continuous "
                         "acceleration of the contact point)")  # fmt: skip
    return body


def _within_body(trajectory: _Timed, body: object, slowed: Callable[[float, str], _Timed]) -> _Timed:
    """The least uniform slow-down of ``trajectory`` (by ``slowed``) whose dynamic feedforward on
    ``body`` keeps the load on the face, the normal force positive, the friction ratio within
    the body's friction and the load's limits, to a factor within :data:`SLOW_DOWN_PRECISION`
    (``trajectory`` itself without a body, which the load's limits need). Slowing down brings the
    feedforward towards the quasi-static load, so that one must stay on the face (checked first)."""
    limits = trajectory.limits
    assert limits is not None  # a fastest trajectory has its limits
    body = check_body(limits, body)
    if body is None:
        return trajectory
    trajectory.actuation(body)  # raises ActuationLimit("face") where the quasi-static load leaves the face
    reason = _broken_limit(trajectory, body)
    if reason is None:
        return trajectory
    low, high = 1.0, 2.0
    while (broken := _broken_limit(slowed(high, reason), body)) is not None:
        low, high, reason = high, 2.0 * high, broken
        if high > MAX_SLOW_DOWN:
            raise ValueError(f"body: its limits ({reason}) need more than {MAX_SLOW_DOWN:g} times the duration "
                             "of the kinematic optimum")  # fmt: skip
    while high > low * (1.0 + SLOW_DOWN_PRECISION):
        middle = math.sqrt(low * high)
        broken = _broken_limit(slowed(middle, reason), body)
        if broken is None:
            high = middle
        else:
            low, reason = middle, broken
    return slowed(high, reason)


def fastest_plan(
    plan: Plan, limits: Limits, timing_grid: int | None = None, *, psi: float = 0.0, body: object = None
) -> Trajectory:
    """The fastest trajectory of ``plan``; what :meth:`Plan.fastest <ballplate.Plan.fastest>` returns.

    Parameters
    ----------
    plan : Plan
    limits : Limits
    timing_grid : int, optional
        By default ``max(TIMING_GRID, TIMING_GRID_PER_STEP * plan.n)``.
    psi : float
        The plane path is turned by ``R_z(-psi)`` for the limits, as a stage that starts at
        relative angle ``psi`` sees it.
    body : Hemisphere, optional

    Returns
    -------
    Trajectory
    """
    _arguments(plan, Plan, limits)
    optimum = _kinematic(plan, limits, _timing_grid(timing_grid, plan.n), psi)
    return _within_body(optimum, body, lambda factor, reason: _slowed(optimum, factor, reason))


def _arguments(plan: object, kind: type, limits: object) -> None:
    """Checks the arguments the fastest executions share."""
    if not isinstance(plan, kind):
        raise TypeError(f"plan: must be a {kind.__name__}, not {type(plan).__name__}")
    if not isinstance(limits, Limits):
        raise TypeError(f"limits: must be a Limits, not {type(limits).__name__}")


def _kinematic(plan: Plan, limits: Limits, grid: int, psi: float) -> Trajectory:
    """The TOPP-RA optimum of ``plan`` under the contact limits alone (its path turned by
    ``R_z(-psi)``)."""
    if plan.n == 0:
        raise ValueError("plan: is empty (the target is the start); there is no motion to time")
    out = _core.fastest_plan(plan.method, plan.a, plan.b, plan.theta, plan.radius, plan.n, psi,
                             *limits._core_args(), grid)  # fmt: skip
    offset, scale = np.asarray(out["offset"]), np.asarray(out["scale"])
    profile = _profile(out)
    junctions = profile.t[np.asarray(out["piece_starts"])[1:]]  # where the path's pieces meet
    return Trajectory._timed(plan, _law(out), offset, 1 / scale, junctions, limits, profile)


def fastest_composite(
    plan: CompositePlan, limits: Limits, timing_grid: int | None = None, *, body: object = None
) -> CompositeTrajectory:
    """The fastest trajectory of a composite plan, at rest between its stages; what
    :meth:`CompositePlan.fastest <ballplate.CompositePlan.fastest>` returns.

    Parameters
    ----------
    plan : CompositePlan
    limits : Limits
    timing_grid : int, optional
        The grid of every stage; by default, each stage's own (a geodesic's, as a plan of one
        step's).
    body : Hemisphere, optional
        One slow-down for the whole trajectory.

    Returns
    -------
    CompositeTrajectory
    """
    _arguments(plan, CompositePlan, limits)
    if not plan.stages:
        raise ValueError("plan: has no stages (the start is the goal); there is no motion to time")
    pieces: list[_TimeLaw | Trajectory] = []
    for stage, start in zip(plan.stages, plan.starts, strict=True):
        if isinstance(stage, Geodesic):
            end = stage.end
            velocity = np.array([end.u_a - start.u_a, end.v_a - start.v_a]) / stage.polar_angle
            out = _core.fastest_line(stage.polar_angle, (float(velocity[0]), float(velocity[1])),
                                     *limits._core_args(), _timing_grid(timing_grid, 1))  # fmt: skip
            # The core's s is the arc length, R times the arc angle the stage's law runs on.
            pieces.append(_law(out, divide=float(np.asarray(out["scale"])[0])))
        else:
            pieces.append(_kinematic(stage, limits, _timing_grid(timing_grid, stage.n), float(start.psi)))
    optimum = CompositeTrajectory._timed(plan, tuple(pieces), limits)

    def slowed(factor: float, reason: str) -> CompositeTrajectory:
        stages = tuple(_slowed(p, factor, reason) if isinstance(p, Trajectory) else _slowed_law(p, factor)
                       for p in pieces)  # fmt: skip
        return CompositeTrajectory._timed(plan, stages, limits)

    return _within_body(optimum, body, slowed)


__all__ = ["LIMIT_NAMES", "LOAD_LIMITS", "NORMS", "TIMING_GRID", "TIMING_GRID_PER_STEP", "FastestProfile", "Limits",
           "check_body", "fastest_composite", "fastest_plan"]  # fmt: skip
