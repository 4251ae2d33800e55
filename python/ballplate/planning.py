"""Plans: n equal movement steps from the origin to a target position and orientation."""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Iterator
from dataclasses import MISSING, asdict, dataclass, fields
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from . import _checks, _core

if TYPE_CHECKING:
    from .dynamics import Hemisphere
    from .fastest import Limits
    from .trajectory import Trajectory

#: RK4 steps per movement step used by the Viviani solve (Richardson-extrapolated with half as
#: many); a plan is verified with twice as many.
SOLVE_STEPS: int = _core.SOLVE_STEPS

#: The largest number of movement steps a plan may have.
MAX_N: int = _core.MAX_N


@dataclass(frozen=True)
class ContactState:
    """A contact state of (3)-(5): ``u_o, v_o`` the contact point in the chart (2) of the body,
    ``u_a, v_a`` the contact point on the plane, ``psi`` the relative angle.

    The fields are floats for one state, or arrays of one shape for many (as
    :meth:`Trajectory.state <ballplate.Trajectory.state>` returns them, NaN where a state is
    undefined). A tuple ``(u_o, v_o, u_a, v_a, psi)`` unpacks from it: ``tuple(state)``.
    """

    u_o: float | np.ndarray
    v_o: float | np.ndarray
    u_a: float | np.ndarray
    v_a: float | np.ndarray
    psi: float | np.ndarray

    def __iter__(self) -> Iterator[float | np.ndarray]:
        return iter((self.u_o, self.v_o, self.u_a, self.v_a, self.psi))

    def body(self, radius: float) -> np.ndarray:
        """The contact point on the body, (2).

        Parameters
        ----------
        radius : float
            Radius ``R`` of the hemisphere.

        Returns
        -------
        ndarray, shape (3,) or (..., 3)
            One point for one state, or one per state for arrays.
        """
        u, v = np.asarray(self.u_o, dtype=float), np.asarray(self.v_o, dtype=float)
        return radius * np.stack([-np.sin(u) * np.cos(v), np.sin(v), -np.cos(u) * np.cos(v)], axis=-1)

    @property
    def polar_angle(self) -> float | np.ndarray:
        """The contact point's angle from the south pole, ``arccos(cos u_o cos v_o)``.

        The core computes it (``geodesic::polar_angle``) as the angle between the body point (2)
        and the pole by ``atan2``, which keeps full relative precision near the pole, where
        ``arccos`` of a cosine rounded to 1 gives 0.
        """
        u_o, v_o = np.broadcast_arrays(np.asarray(self.u_o, dtype=float), np.asarray(self.v_o, dtype=float))
        flat = _core.polar_angles(np.ascontiguousarray(u_o.ravel()), np.ascontiguousarray(v_o.ravel()))
        return flat.reshape(u_o.shape) if u_o.ndim else float(flat[0])

    def to_dict(self) -> dict[str, float]:
        """The state as a JSON-ready dictionary (one state of floats).

        Returns
        -------
        dict
            ``u_o``, ``v_o``, ``u_a``, ``v_a`` and ``psi``.
        """
        return {key: float(value) for key, value in asdict(self).items()}


#: The fields of a plan that describe its movement step (NaN in the empty plan).
_STEP_FIELDS = ("a", "b", "theta", "h_step", "eta_step")


@dataclass(frozen=True)
class Plan:
    """A verified plan: ``n`` repetitions of one movement step.

    Attributes
    ----------
    method : {"circles", "viviani", "triangle", "rectangle"}
        How a movement step is drawn on the body.
    radius : float
        Radius ``R`` of the hemisphere.
    n : int
        Number of movement steps (0 for the empty plan: target at the origin, ``psi`` 0 mod 2 pi).
    target : tuple of float
        Desired contact point ``(x, y)`` on the plane; the maneuver starts at the origin.
    psi : float
        Desired relative angle ``psi_des`` (taken mod 2 pi).
    a, b : float
        Shape of the step: the two circle radii, or the parameters of (34).
    theta : float
        Heading of the step on the body, the angle of the first tangent line (14).
    h_step, eta_step : float
        Displacement ``h(a, b)`` and turn ``eta(a, b)`` of one step, (10)-(11) or (40)-(42).
    residual : float
        ``max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)`` from re-simulating the
        whole maneuver with twice the RK4 steps of the solve (Richardson-extrapolated, as the
        solve is).
    max_polar_angle : float or None
        The limit the plan was asked to keep: every body point within this angle [rad] of the
        south pole (None: the lower hemisphere).
    max_polar_angle_reached : float
        The largest polar angle of the step's body points, from the curve (0 for the empty plan).

    The empty plan has NaN ``a, b, theta, h_step, eta_step``: it has no step.
    """

    method: str
    radius: float
    n: int
    target: tuple[float, float]
    psi: float
    a: float
    b: float
    theta: float
    h_step: float
    eta_step: float
    residual: float
    max_polar_angle: float | None = None
    max_polar_angle_reached: float = 0.0

    def __post_init__(self) -> None:
        # A plan made by hand reaches the core only with the types and domains the core takes.
        checked: dict[str, object] = {
            "method": _checks.method(self.method),
            "radius": _checks.positive(self.radius, "radius"),
            "n": _checks.count(self.n, "n", minimum=0, maximum=MAX_N),  # 0: the empty plan
            "target": _checks.point(self.target, "target"),
        }
        for name in ("psi", "a", "b", "theta", "h_step", "eta_step", "residual"):
            value = getattr(self, name)
            # The empty plan (n = 0) has no step: its shape is undefined, NaN.
            undefined = checked["n"] == 0 and name in _STEP_FIELDS and isinstance(value, float) and math.isnan(value)
            checked[name] = value if undefined else _checks.real(value, name)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def _from_core(cls, **values: Any) -> Plan:
        """A plan of arguments already checked and of the core's results, without
        :meth:`__post_init__`: its checks of a plan made by hand cost as much as the rest of
        :func:`plan`'s Python side, and hold the GIL, which limits planning from many threads."""
        plan = object.__new__(cls)
        for name, default in _PLAN_DEFAULTS.items():
            object.__setattr__(plan, name, values[name] if default is MISSING else values.get(name, default))
        return plan

    @property
    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """The smooth pieces of the movement step: where each starts in the step's ``phi`` and
        its span of ``phi`` (a circle plan: the two circles; a polygon plan: its sides, in
        proportion to their length; a Viviani plan: one piece of ``4 pi``)."""
        spans, _ = _core.pieces(self.method, self.a, self.b, self.radius)
        return np.concatenate([[0.0], np.cumsum(spans)[:-1]]), spans

    @property
    def pieces(self) -> int:
        """The number of smooth pieces of the movement step (:attr:`segments`)."""
        return len(self.segments[1])

    def to_dict(self) -> dict[str, Any]:
        """The plan as a JSON-ready dictionary.

        Returns
        -------
        dict
            The fields by name; ``target`` as a list.
        """
        out = asdict(self)
        out["target"] = list(self.target)
        return out

    def body_curve(self, phi: npt.ArrayLike) -> np.ndarray:
        """Body-frame points ``(len(phi), 3)`` of one movement step, ``phi`` in ``[0, 4 pi]``.

        For circles ``phi`` in ``[0, 2 pi]`` is the circle of radius ``a`` and ``[2 pi, 4 pi]`` the
        circle of radius ``b``; for viviani it is the parameter of (33).

        Parameters
        ----------
        phi : float or array_like
            Parameters of the curve, in ``[0, 4 pi]``.

        Returns
        -------
        ndarray, shape (len(phi), 3)
        """
        phi = np.atleast_1d(_checks.float_array(phi, "phi")).ravel()
        if not np.isfinite(phi).all() or (phi < 0).any() or (phi > 4 * math.pi).any():
            raise ValueError("phi: must be finite and within [0, 4 pi]")
        return _core.body_curve(self.method, self.a, self.b, self.theta, self.radius, np.ascontiguousarray(phi))

    def trajectory(self, duration: float, timing: str | None = None) -> Trajectory:
        """The maneuver in time, from rest at the origin to rest at the target.

        Parameters
        ----------
        duration : float
            The maneuver's duration, ``> 0``.
        timing : {"quintic", "cubic", "rest", "smooth"}, optional
            The time law: one of ``TIMINGS[plan.method]`` ("rest" is not Viviani's; a polygon plan
            has only "rest" and "smooth", which stop at its vertices). By default
            ``DEFAULT_TIMING[plan.method]``: "quintic", or "rest" for a polygon plan. See
            :class:`~ballplate.trajectory.Trajectory` for each law and for how the duration is
            shared between arcs.

        Returns
        -------
        Trajectory

        Raises
        ------
        ValueError
            An invalid duration or timing, or a timing that the plan's method does not have; the
            message names the argument.
        """
        from .trajectory import Trajectory

        return Trajectory(self, duration, timing)

    def fastest(self, limits: Limits, *, body: Hemisphere | None = None, timing_grid: int | None = None) -> Trajectory:
        """The fastest trajectory that keeps every limit: TOPP-RA over the plan's exact jets.

        Parameters
        ----------
        limits : Limits
            Bounds on the contact point's speed, acceleration and jerk on the plane.
        body : Hemisphere, optional
            Also keep this body's limits along the dynamic feedforward: the load on the face, the
            normal force positive and (where the body has a ``friction``) the friction ratio
            within it. The kinematic optimum is slowed down uniformly, by the least factor (to
            ``1e-3``) whose feedforward keeps them (``profile.slow_down``); that is the fastest
            execution among the optimum's uniform slow-downs, not the time-optimum under the
            body's limits (they are not local in ``(s'', s'^2)``: the feedforward's load at an
            instant depends on the whole motion). ``actuation(body, dynamic=True)`` of the result
            exists and executes to the goal. Needs a ``contact_jerk`` limit: the feedforward
            needs a continuous acceleration.
        timing_grid : int, optional
            Grid intervals along the path, ``>= 2`` a smooth piece; the limits hold along the
            whole result, not only at the grid points (see :class:`~ballplate.Limits`). By
            default ``max(TIMING_GRID, TIMING_GRID_PER_STEP * n)`` of
            :mod:`ballplate.fastest`: 1000, and 250 a movement step (a finer grid follows the
            maximum-velocity curve more closely: the duration converges as the grid is refined).

        Returns
        -------
        Trajectory
            Its ``timing`` is ``"fastest"``, ``limits`` the limits and ``profile`` the TOPP-RA
            profile (:class:`~ballplate.fastest.FastestProfile`). At rest at both ends and at
            every corner of the path; a circle plan's junctions (tangent-continuous) are passed
            moving, unless a jerk limit is given (their curvature jumps, so the acceleration
            would). The acceleration jumps at the grid points unless a jerk limit is given.

        Raises
        ------
        ValueError
            ``timing_grid`` too small, or too coarse for the limits along the path (a constant
            ``s''`` on an interval cannot follow them), an empty plan, or limits that leave no
            motion; the message names the argument.
        ActuationLimit
            The quasi-static load leaves the body's face: no slow-down keeps it there.
        TypeError
            ``limits`` is not a :class:`~ballplate.Limits`, or ``body`` not a
            :class:`~ballplate.Hemisphere`.
        """
        from .fastest import fastest_plan

        return fastest_plan(self, limits, timing_grid, body=body)

    def _simulate(self, samples_per_step: int) -> Simulation:
        """The maneuver integrated with ``samples_per_step`` (checked) RK4 steps per movement step."""
        out = _core.simulate(self.method, self.a, self.b, self.theta, self.radius, self.n, samples_per_step)
        return Simulation(**out)


#: Each field of :class:`Plan` and its default (MISSING where it has none).
_PLAN_DEFAULTS = {field.name: field.default for field in fields(Plan)}


@dataclass(frozen=True)
class Simulation:
    """A maneuver integrated through the kinematics (40)-(42), sampled at every RK4 node.

    Attributes
    ----------
    stage : ndarray of int, shape (N,)
        The stage of a :class:`~ballplate.CompositePlan` that each sample lies in (0 throughout for
        a :class:`Plan`); each stage begins with the node that ended the stage before.
    phi : ndarray, shape (N,)
        The stage's own parameter: over movement steps it runs on (``4 pi`` per step), along a
        geodesic it is the arc angle from the stage's start.
    body : ndarray, shape (N, 3)
        The contact point on the body.
    u_o, v_o : ndarray, shape (N,)
        Its chart coordinates (2).
    u_a, v_a : ndarray, shape (N,)
        The contact point on the plane.
    psi : ndarray, shape (N,)
        The relative angle.
    """

    stage: np.ndarray
    phi: np.ndarray
    body: np.ndarray
    u_o: np.ndarray
    v_o: np.ndarray
    u_a: np.ndarray
    v_a: np.ndarray
    psi: np.ndarray


def _polar_limit(value: float | None) -> float:
    """``max_polar_angle`` checked; None is the lower hemisphere, pi / 2."""
    if value is None:
        return math.pi / 2
    limit = _checks.real(value, "max_polar_angle")
    if not 0.0 < limit <= math.pi / 2:
        raise ValueError(f"max_polar_angle: must be in (0, pi/2], not {limit}")
    return limit


def _steps(n: int | str) -> int | None:
    """``n`` checked: an integer from 1 to ``MAX_N``, or None for "auto"."""
    if isinstance(n, str):
        if n != "auto":
            raise ValueError(f"n: must be an integer from 1 to {MAX_N} or 'auto', not {n!r}")
        return None
    return _checks.count(n, "n", maximum=MAX_N)


def plan(
    target: npt.ArrayLike,
    psi: float,
    n: int | Literal["auto"],
    *,
    method: str = "viviani",
    radius: float = 1.0,
    max_polar_angle: float | None = None,
) -> Plan:
    """Plan ``n`` equal movement steps carrying the contact point from the origin (``psi = 0``)
    to ``target`` with relative angle ``psi``.

    Parameters
    ----------
    target : array_like, shape (2,)
        Desired contact point on the plane.
    psi : float
        Desired relative angle, taken mod 2 pi.
    n : int or "auto"
        Number of movement steps, from 1 to ``MAX_N``; "auto" takes the smallest ``n`` in 1..256
        for which an admissible step reaches the target.
    method : {"viviani", "circles", "triangle", "rectangle"}
        Draw each step as a generalized Viviani curve (33)-(34) or as two circles (6)-(11).
    radius : float
        Radius of the hemisphere.
    max_polar_angle : float, optional
        Keep every body point of every step within this angle [rad] of the south pole, in
        ``(0, pi/2]`` (a contact area that is a cap). None: the method's whole region.

    Returns
    -------
    Plan
        The plan, with its residual from re-simulation (at most 1e-8). The target at the origin
        with ``psi`` 0 mod 2 pi gives the empty plan (``n = 0``).

    Raises
    ------
    InfeasibleTarget
        No admissible step reaches the target with this ``n`` (or, with "auto", with any ``n`` up
        to 256); the message says why and names the smallest ``n`` that would, where one exists.
        A turn on the spot (target at the origin, ``psi`` not 0 mod 2 pi) is infeasible for every
        ``n``.
    ValueError, TypeError
        Invalid arguments; the message names the argument.
    """
    method = _checks.method(method)
    target = _checks.point(target, "target")
    psi = _checks.real(psi, "psi")
    steps = _steps(n)
    radius = _checks.positive(radius, "radius")
    limit = _polar_limit(max_polar_angle)
    found = _core.plan(method, target, psi, steps, radius, limit)
    return Plan._from_core(
        method=method,
        radius=radius,
        target=target,
        psi=psi,
        max_polar_angle=None if max_polar_angle is None else limit,
        **found,
    )


@dataclass(frozen=True)
class PlanBatch:
    """Plans of many targets at once, row by row (:func:`plan_many`).

    Attributes
    ----------
    method, radius, max_polar_angle
        As for :func:`plan`, shared by every row.
    targets : ndarray, shape (N, 2)
    psis : ndarray, shape (N,)
    a, b, theta, h_step, eta_step, residual, max_polar_angle_reached : ndarray, shape (N,)
        As the fields of :class:`Plan`; NaN in rows without a plan.
    n : ndarray of int64, shape (N,)
        Steps of each plan; -1 in rows without a plan.
    ok : ndarray of bool, shape (N,)
        Whether the row has a plan.
    reason : tuple of str
        Why a row has no plan, in a few words ("needs n = 7", "no n up to 256", "turn on the
        spot", ...); "" in rows with a plan.

    ``len(batch)`` is N; ``batch[i]`` is the :class:`Plan` of row ``i`` (it raises
    :class:`InfeasibleTarget` with the row's reason if the row has none).
    """

    method: str
    radius: float
    max_polar_angle: float | None
    targets: np.ndarray
    psis: np.ndarray
    a: np.ndarray
    b: np.ndarray
    theta: np.ndarray
    n: np.ndarray
    h_step: np.ndarray
    eta_step: np.ndarray
    residual: np.ndarray
    max_polar_angle_reached: np.ndarray
    ok: np.ndarray
    reason: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.ok)

    def __getitem__(self, i: int) -> Plan:
        i = operator.index(i)
        if not -len(self) <= i < len(self):
            raise IndexError(f"i: row {i} of a batch of {len(self)}")
        if not self.ok[i]:
            raise _core.InfeasibleTarget(f"row {i}: {self.reason[i]}")
        columns = ("a", "b", "theta", "h_step", "eta_step", "residual", "max_polar_angle_reached")
        return Plan._from_core(
            method=self.method,
            radius=self.radius,
            n=int(self.n[i]),
            target=(float(self.targets[i, 0]), float(self.targets[i, 1])),
            psi=float(self.psis[i]),
            max_polar_angle=self.max_polar_angle,
            **{name: float(getattr(self, name)[i]) for name in columns},
        )


#: Rows per call of the core in :func:`plan_many`: progress is reported, and Ctrl-C honoured,
#: between chunks.
CHUNK_ROWS = 2048


def plan_many(
    targets: npt.ArrayLike,
    psis: npt.ArrayLike,
    n: int | npt.ArrayLike | Literal["auto"],
    *,
    method: str = "viviani",
    radius: float = 1.0,
    max_polar_angle: float | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> PlanBatch:
    """Plan every row of ``targets`` and ``psis``, in parallel in the core.

    Parameters
    ----------
    targets : array_like, shape (N, 2)
        Desired contact points.
    psis : array_like, shape (N,)
        Desired relative angles.
    n : int, array_like of int of shape (N,), or "auto"
        Steps of every row, of each row, or the smallest that works for each row.
    method, radius, max_polar_angle
        As for :func:`plan`.
    progress : callable, optional
        Called as ``progress(rows_done, rows)`` after each chunk of :data:`CHUNK_ROWS` rows.

    Returns
    -------
    PlanBatch
        Row ``i`` holds what ``plan(targets[i], psis[i], n[i], ...)`` returns; rows that it would
        raise :class:`InfeasibleTarget` for are marked (``ok`` False, NaN, a ``reason``), not raised.
        A row with a non-finite target or psi is marked as invalid.

    Raises
    ------
    ValueError, TypeError
        Arrays of the wrong shape, an invalid ``n``, method, radius or limit (naming the argument).
    """
    method = _checks.method(method)
    radius = _checks.positive(radius, "radius")
    limit = _polar_limit(max_polar_angle)
    points = np.ascontiguousarray(_checks.float_array(targets, "targets"))
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"targets: must have shape (N, 2), got {points.shape}")
    angles = np.ascontiguousarray(_checks.float_array(psis, "psis"))
    if angles.shape != (len(points),):
        raise ValueError(f"psis: must have shape ({len(points)},), got {angles.shape}")
    if isinstance(n, str):
        _steps(n)
        steps = np.zeros(len(points), dtype=np.int64)
    else:
        given = np.asarray(n)
        if given.dtype == bool or not np.issubdtype(given.dtype, np.integer):
            raise TypeError(f"n: must be an integer, an integer array or 'auto', not {given.dtype}")
        if given.shape not in ((), (len(points),)):
            raise ValueError(f"n: must be an integer or have shape ({len(points)},), got {given.shape}")
        steps = np.require(np.broadcast_to(given, (len(points),)), np.int64, ("C", "A"))
        if steps.size and (steps < 1).any():
            raise ValueError(f"n: must be integers >= 1, got {int(steps.min())}")
    rows = len(points)
    callback = None if progress is None else (lambda done: progress(done, rows))
    out = _core.plan_many(method, points, angles, steps, radius, limit, CHUNK_ROWS, callback)
    return PlanBatch(
        method=method,
        radius=radius,
        max_polar_angle=None if max_polar_angle is None else limit,
        targets=points,
        psis=angles,
        a=out["a"],
        b=out["b"],
        theta=out["theta"],
        n=out["n"],
        h_step=out["h_step"],
        eta_step=out["eta_step"],
        residual=out["residual"],
        max_polar_angle_reached=out["max_polar_angle_reached"],
        ok=out["ok"],
        reason=tuple(out["reason"]),
    )
