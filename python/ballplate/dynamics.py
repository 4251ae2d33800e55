"""From plan to motion: the hemisphere of the paper's Fig. 1, the load that drives it, and its
dynamics.

A robot, reduced to its centre of mass (the *load*), sits on the flat face of the hemisphere and
moves; the hemisphere rolls so that the contact point stays under the total centre of mass. This
module gives the body (:class:`Hemisphere`), the load's path that holds a trajectory's contact
point in equilibrium or makes the dynamics follow it exactly (:class:`Actuation`, from
:meth:`Trajectory.actuation <ballplate.Trajectory.actuation>`), the equations of motion integrated
in the core (:func:`roll_dynamics`), and what the dynamics do to a quasi-static plan
(:func:`dynamic_error`). The derivation is on the docs' theory page.

Frames: the body frame is the frame of (2), centred at the sphere's centre, the face the disc
``z = 0``; the load's ``(x, y)`` are its coordinates on the face. At the pole with ``psi = 0`` the
body's axes are the plane's, ``z`` up.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass, field

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .between import CompositePlan
from .planning import ContactState, Plan
from .trajectory import CompositeTrajectory, Trajectory

#: The columns of :meth:`Actuation.to_csv`, in order: the load's position on the face, its
#: velocity and its acceleration.
ACTUATION_COLUMNS = ("t", "x", "y", "dx", "dy", "d2x", "d2y")

#: Samples of a trajectory's contact point checked against the face when its quasi-static
#: actuation is made (with the junctions).
FACE_CHECKS = 20001

#: The feedforward's grid: ``duration / FEEDFORWARD_NODES`` at most, and at most
#: ``FEEDFORWARD_RESOLUTION / lambda``, with ``lambda`` the tails' decay rate.
FEEDFORWARD_NODES = 2000
FEEDFORWARD_RESOLUTION = 0.02

#: Bytes a sample of the dynamics takes (its loads at the node and midpoint, the trajectory
#: behind them, the outputs).
_SAMPLE_BYTES = 2048


class ActuationLimit(ValueError):
    """The body cannot execute an actuation.

    Attributes
    ----------
    time : float
        The time of the first sample where it fails (NaN if the failure has no time).
    reason : str
        ``"face"`` (the load would leave the face), ``"lift-off"`` (the normal force would fall
        to 0), ``"slip"`` (the friction ratio would exceed the body's friction) or
        ``"convergence"`` (the feedforward's Newton iteration does not converge).
    """

    def __init__(self, message: str, time: float, reason: str) -> None:
        super().__init__(message)
        self.time = time
        self.reason = reason


@dataclass(frozen=True)
class Hemisphere:
    """A hemisphere rolling on its spherical side, carrying a point load on its flat face.

    By default a solid homogeneous hemisphere: its centre of mass ``3R/8`` from the centre towards
    the pole, its inertia about that point ``diag(83/320, 83/320, 2/5) M R^2``.

    Parameters
    ----------
    radius : float
        The sphere's radius ``R`` [m], ``> 0``.
    mass : float
        The hemisphere's mass ``M`` [kg], ``> 0``.
    load_mass : float
        The load's mass ``m`` [kg], ``> 0``.
    load_height : float
        The load's height ``h >= 0`` above the face [m].
    face_radius : float, optional
        The radius of the face the load moves on; ``None``: ``radius``.
    friction : float, optional
        The Coulomb coefficient at the contact, ``> 0``; ``None``: no limit.
    gravity : float
        [m/s^2], ``> 0``.
    center_of_mass : sequence of 3 floats, optional
        The body's centre of mass in the body frame, for a body whose rolling surface is the same
        sphere but whose mass is distributed otherwise; ``None``: ``(0, 0, -3R/8)``.
    inertia : array_like, shape (3, 3), optional
        The body's inertia about its centre of mass, body frame, symmetric positive definite;
        ``None``: the solid hemisphere's.

    Attributes
    ----------
    max_polar_angle : float
        The largest polar angle of the contact point that the load holds in equilibrium while it
        stays on the face, in every direction: ``tan P = m rho / (3 M R / 8 - m h)`` at the rim
        ``rho`` for the default body (in general ``(m rho - M |(g_x, g_y)|) / -(m h + M g_z)``).
        Pass it as ``max_polar_angle=`` to the planners: their plans are then ones the load can
        hold.

    Raises
    ------
    ValueError
        A mass, radius, gravity or friction that is not a finite number ``> 0``, a negative load
        height, an inertia that is not symmetric positive definite, or a total centre of mass that
        is not below the sphere's centre (the body would be unstable); the message names the
        argument.
    """

    radius: float
    mass: float
    load_mass: float
    _: KW_ONLY
    load_height: float = 0.0
    face_radius: float | None = None
    friction: float | None = None
    gravity: float = 9.81
    center_of_mass: tuple[float, float, float] | None = None
    inertia: tuple[tuple[float, float, float], ...] | None = None
    max_polar_angle: float = field(init=False, compare=False)

    def __post_init__(self) -> None:
        names = ("radius", "mass", "load_mass", "load_height", "gravity")
        scalars = {name: _checks.real(getattr(self, name), name) for name in names}
        optional = {
            name: None if getattr(self, name) is None else _checks.real(getattr(self, name), name)
            for name in ("face_radius", "friction")
        }
        com = self.center_of_mass
        com_checked = None if com is None else _checks.finite_numbers(com, "center_of_mass", ("x", "y", "z"))
        inertia = None
        if self.inertia is not None:
            matrix = _checks.float_array(self.inertia, "inertia")
            if matrix.shape != (3, 3) or not np.isfinite(matrix).all():
                raise ValueError(f"inertia: must be a finite 3x3 matrix, got shape {matrix.shape}")
            inertia = tuple(tuple(float(x) for x in row) for row in matrix)
        args = (scalars["radius"], scalars["mass"], scalars["load_mass"], scalars["load_height"],
                optional["face_radius"], optional["friction"], scalars["gravity"], com_checked, inertia)  # fmt: skip
        resolved = _core.hemisphere(args)
        for name, value in scalars.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "friction", optional["friction"])
        object.__setattr__(self, "face_radius", float(resolved["face_radius"]))
        object.__setattr__(self, "center_of_mass", tuple(float(x) for x in resolved["center_of_mass"]))
        object.__setattr__(self, "inertia", tuple(tuple(float(x) for x in row) for row in resolved["inertia"]))
        object.__setattr__(self, "max_polar_angle", float(resolved["max_polar_angle"]))

    @property
    def total_mass(self) -> float:
        """``M + m``."""
        return self.mass + self.load_mass

    def _args(self) -> _core._Body:
        return (self.radius, self.mass, self.load_mass, self.load_height, self.face_radius, self.friction,
                self.gravity, self.center_of_mass, self.inertia)  # fmt: skip


def _body(value: object) -> Hemisphere:
    if not isinstance(value, Hemisphere):
        raise TypeError(f"body: must be a Hemisphere, not {type(value).__name__}")
    return value


def equilibrium_load(body: Hemisphere, u_o: npt.ArrayLike, v_o: npt.ArrayLike) -> np.ndarray:
    """The load position on the face that holds the contact point ``(u_o, v_o)`` in equilibrium.

    The total centre of mass then lies on the contact normal, the line from the contact point
    through the sphere's centre, below the centre.

    Parameters
    ----------
    body : Hemisphere
    u_o, v_o : array_like
        The contact point in the chart (2); they broadcast together.

    Returns
    -------
    ndarray, shape (..., 2)
        The load's ``(x, y)`` on the face, body frame. A point beyond ``body.max_polar_angle`` has
        its position off the face (``|(x, y)| > body.face_radius``); NaN off the lower hemisphere.
    """
    body = _body(body)
    u, v = np.broadcast_arrays(_checks.float_array(u_o, "u_o"), _checks.float_array(v_o, "v_o"))
    flat = _core.equilibrium_load(body._args(), np.ascontiguousarray(u.ravel()), np.ascontiguousarray(v.ravel()))
    result: np.ndarray = flat.reshape(*u.shape, 2)
    return result


def _state_table(state: ContactState) -> np.ndarray:
    return np.ascontiguousarray(np.column_stack([np.asarray(x, dtype=float) for x in state]))


def _start_state(trajectory: Trajectory | CompositeTrajectory) -> ContactState:
    if isinstance(trajectory, CompositeTrajectory):
        return trajectory.plan.start
    return ContactState(0.0, 0.0, 0.0, 0.0, 0.0)


#: Quintic Hermite basis on [0, 1]: coefficients of s^0..s^5 for p0, h v0, h^2 a0, p1, h v1, h^2 a1.
_HERMITE = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1, 0.5],
])  # fmt: skip


def _hermite(t0: float, step: float, nodes: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The quintic Hermite interpolant of ``nodes`` ``(M, 6)`` (position, velocity, acceleration
    at ``t0 + i step``) at times ``t`` inside the grid: ``(len(t), 6)``."""
    i = np.clip(np.floor((t - t0) / step).astype(np.int64), 0, len(nodes) - 2)
    s = (t - t0) / step - i
    a, b = nodes[i], nodes[i + 1]
    out = np.zeros((len(t), 6))
    powers = np.arange(6)
    scales = np.array([1, step, step**2])
    with np.errstate(over="ignore", invalid="ignore"):  # velocities near the largest float: inf, then NaN
        for k in range(3):  # the k-th derivative of the basis at s
            factors = np.array([math.perm(p, k) for p in powers], dtype=float)
            basis = (_HERMITE * factors) @ (s[None, :] ** np.maximum(powers - k, 0)[:, None])  # (6, N)
            for side, values in ((0, a), (3, b)):
                for j in range(3):
                    out[:, 2 * k : 2 * k + 2] += (basis[side + j] * scales[j])[:, None] * values[:, 2 * j : 2 * j + 2]
            out[:, 2 * k : 2 * k + 2] /= step**k
    return out


@dataclass(frozen=True)
class ActuationSamples:
    """An actuation sampled at a rate: times ``t`` from its start, and ``derivatives[:, k]`` the
    load's position (k = 0), velocity (1) and acceleration (2) on the face, ``(N, 3, 2)``."""

    rate: float
    t: np.ndarray
    derivatives: np.ndarray

    def table(self) -> np.ndarray:
        """The samples as one array.

        Returns
        -------
        ndarray, shape (N, 7)
            Columns ``ACTUATION_COLUMNS``: the time, then the position, velocity and
            acceleration's ``x`` and ``y``.
        """
        return np.column_stack([self.t, self.derivatives.reshape(len(self.t), 6)])


@dataclass(frozen=True)
class Actuation:
    """The load's path on the face as a function of time, with its velocity and acceleration.

    Build it with :meth:`Trajectory.actuation <ballplate.Trajectory.actuation>` (or the same method
    of :class:`~ballplate.CompositeTrajectory`).

    Attributes
    ----------
    body : Hemisphere
        The body it was made for.
    start, end : float
        Its time span: ``0`` and the trajectory's duration for the quasi-static actuation; before
        0 and after the duration for the dynamic feedforward, whose tails there are within
        ``1e-9 R`` of the rest equilibria.
    dynamic : bool
        Whether it is the dynamic feedforward (else the quasi-static equilibrium load).
    trajectory : Trajectory or CompositeTrajectory or None
        The trajectory it actuates (None for one made from samples).
    """

    body: Hemisphere
    start: float
    end: float
    dynamic: bool = False
    trajectory: Trajectory | CompositeTrajectory | None = field(default=None, repr=False)
    _nodes: tuple[float, float, np.ndarray] | None = field(default=None, repr=False, compare=False)

    def _jets(self, t: np.ndarray) -> np.ndarray:
        """Position, velocity and acceleration ``(len(t), 6)`` at times inside ``[start, end]``."""
        if self._nodes is not None:
            return _hermite(*self._nodes, t)
        trajectory = self.trajectory
        assert trajectory is not None  # an actuation is made from a trajectory or from nodes
        states = _state_table(trajectory.state(t))
        velocity = np.ascontiguousarray(trajectory.evaluate(t, 1))
        acceleration = np.ascontiguousarray(trajectory.evaluate(t, 2))
        jets: np.ndarray = _core.equilibrium_load_jets(self.body._args(), states, velocity, acceleration)
        return jets

    def _defined(self, t: npt.ArrayLike) -> np.ndarray:
        t = np.atleast_1d(_checks.float_array(t, "t")).ravel()
        valid = np.isfinite(t) & (t >= self.start) & (t <= self.end)
        out = np.full((len(t), 6), np.nan)
        if valid.any():
            out[valid] = self._jets(t[valid])
        return out

    def evaluate(self, t: npt.ArrayLike, k: int = 0) -> np.ndarray:
        """The load's position on the face, or its velocity or acceleration.

        The quasi-static actuation's come from the trajectory's jets (the chain rule of the
        equilibrium through the contact point's motion on the body), not from finite differences;
        the feedforward's from its solution's nodes, by quintic Hermite interpolation.

        Parameters
        ----------
        t : array_like
            Times.
        k : int
            0 for the position, 1 for the velocity, 2 for the acceleration.

        Returns
        -------
        ndarray, shape (len(t), 2)
            The load's ``(x, y)`` in the body frame (or their derivatives); NaN outside
            ``[start, end]``.

        Raises
        ------
        ValueError
            ``k`` is not 0, 1 or 2.
        """
        k = _checks.count(k, "k", minimum=0, maximum=2)
        return self._defined(t)[:, 2 * k : 2 * k + 2]

    def sample(self, rate: float) -> ActuationSamples:
        """The actuation at a control rate.

        Parameters
        ----------
        rate : float
            Samples per second, ``> 0``.

        Returns
        -------
        ActuationSamples
            At ``t = start + i / rate`` up to ``end``.

        Raises
        ------
        ValueError
            ``rate`` is not a finite number ``> 0``.
        MemoryError
            The samples would not fit in memory.
        """
        rate = _checks.positive(rate, "rate")
        samples = (self.end - self.start) * rate * (1 + 1e-12)
        _checks.fits("rate", math.floor(min(samples, 2.0**63)) + 1, _SAMPLE_BYTES)
        t = np.minimum(self.start + np.arange(math.floor(samples) + 1) / rate, self.end)
        return ActuationSamples(rate=rate, t=t, derivatives=self._defined(t).reshape(len(t), 3, 2))

    def to_csv(self, path: str | os.PathLike[str], rate: float) -> int:
        """Write :meth:`sample` ``(rate)`` to a CSV file, columns ``ACTUATION_COLUMNS``.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        rate : float
            Samples per second, ``> 0``.

        Returns
        -------
        int
            The number of rows written below the header.
        """
        table = self.sample(rate).table()
        np.savetxt(path, table, delimiter=",", header=",".join(ACTUATION_COLUMNS), comments="", fmt="%.17g")
        return len(table)


def _limit(message: str, time: float, reason: str) -> ActuationLimit:
    return ActuationLimit(message, time, reason)


def _quasi_static(trajectory: Trajectory | CompositeTrajectory, body: Hemisphere) -> Actuation:
    """The equilibrium load along the trajectory; refused where the contact point goes beyond what
    the load can hold (checked on ``FACE_CHECKS`` times and the junctions)."""
    duration = trajectory.duration
    t = np.union1d(np.linspace(0.0, duration, FACE_CHECKS), trajectory.junctions)
    s = trajectory.state(t)
    load = equilibrium_load(body, s.u_o, s.v_o)
    off = ~(np.hypot(load[:, 0], load[:, 1]) <= body.face_radius)
    if off.any():
        when = float(t[np.argmax(off)])
        message = (f"at t = {when:.6f} s the contact point is beyond what the load can hold from the face "
                   f"(polar angle {float(np.asarray(s.polar_angle)[np.argmax(off)]):.4f} rad; the body's "
                   f"max_polar_angle is {body.max_polar_angle:.4f})")  # fmt: skip
        raise _limit(message, when, "face")
    return Actuation(body, 0.0, duration, False, trajectory)


def _feedforward(trajectory: Trajectory | CompositeTrajectory, body: Hemisphere) -> Actuation:
    """The stable inversion of the dynamics along the trajectory, solved in the core."""
    duration = trajectory.duration
    rates = [_core.tail_rate(body._args(), tuple(_state_table(trajectory.state([t]))[0])) for t in (0.0, duration)]
    rate = min(rates)
    nodes = math.ceil(max(FEEDFORWARD_NODES, duration * rate / FEEDFORWARD_RESOLUTION))
    _checks.fits("duration", nodes + 1, _SAMPLE_BYTES)
    step = duration / nodes
    t = np.minimum(np.arange(nodes + 1) * step, duration)
    states = _state_table(trajectory.state(t))
    velocity = np.ascontiguousarray(trajectory.evaluate(t, 1))
    acceleration = np.ascontiguousarray(trajectory.evaluate(t, 2))
    out = _core.feedforward(body._args(), step, states, velocity, acceleration)
    if "limit" in out:
        raise _limit(str(out["message"]), float(out["time"]), str(out["limit"]))
    loads = out["loads"]
    t0 = float(out["t0"])
    return Actuation(body, t0, t0 + (len(loads) - 1) * step, True, trajectory, (t0, step, loads))


def _actuation(trajectory: Trajectory | CompositeTrajectory, body: object, dynamic: object) -> Actuation:
    """What :meth:`Trajectory.actuation` returns."""
    body = _body(body)
    if _checks.flag(dynamic, "dynamic"):
        return _feedforward(trajectory, body)
    return _quasi_static(trajectory, body)


def _from_samples(body: Hemisphere, load: object) -> Actuation:
    """An actuation from arrays ``(t, positions, velocities, accelerations)``: equally spaced times,
    interpolated by quintic Hermite."""
    if not isinstance(load, (tuple, list)) or len(load) != 4:
        raise TypeError("load: must be an Actuation or (times, positions, velocities, accelerations)")
    t = np.atleast_1d(_checks.float_array(load[0], "load")).ravel()
    columns = [_checks.float_array(x, "load") for x in load[1:]]
    if len(t) < 2 or not np.isfinite(t).all():
        raise ValueError("load: needs at least 2 finite times")
    if any(c.shape != (len(t), 2) for c in columns):
        raise ValueError(f"load: positions, velocities and accelerations must each have shape ({len(t)}, 2)")
    if not all(np.isfinite(c).all() for c in columns):
        raise ValueError("load: positions, velocities and accelerations must be finite")
    if not (np.hypot(*columns[0].T) <= body.face_radius).all():
        raise ValueError(f"load: every position must lie on the face, within {body.face_radius:g} of its centre")
    step = (t[-1] - t[0]) / (len(t) - 1)
    if not step > 0 or not np.allclose(np.diff(t), step, rtol=1e-9, atol=0):
        raise ValueError("load: the times must be increasing and equally spaced")
    nodes = np.ascontiguousarray(np.column_stack(columns))
    return Actuation(body, float(t[0]), float(t[-1]), False, None, (float(t[0]), float(step), nodes))


@dataclass(frozen=True)
class DynamicSimulation:
    """The body's motion under an actuation, from the equations of motion (RK4 in the core).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times, equally spaced.
    state : ContactState
        Of arrays: the contact state at each time.
    final : ContactState
        The last state.
    angular_velocity : ndarray, shape (N, 3)
        The body's angular velocity, plane frame; its vertical component is 0 by the model (no
        spin).
    load : ndarray, shape (N, 2)
        The load's position on the face.
    normal_force : ndarray, shape (N,)
        The plane's normal force on the body.
    tangential_force : ndarray, shape (N, 2)
        The tangential (friction) force, plane frame.
    torsion : ndarray, shape (N,)
        The torsional torque about the vertical that keeps the spin 0.
    friction_ratio : ndarray, shape (N,)
        ``|F_t| / F_n``; NaN where ``F_n <= 0``.
    lift_off, slip : ndarray
        The times when the normal force falls to 0 or below, or the friction ratio first exceeds
        ``body.friction`` (each onset).
    rim : float or None
        When the contact point reached the rim (polar angle ``pi/2``, where the face meets the
        plane and the model ends): every later sample is NaN.
    rocking : float
        The amplitude [rad] of the rocking left at the end with the load held there: the largest
        tilt of the total centre of mass from below the centre that the energy allows (exact for
        rocking in a vertical plane). Nothing damps it.
    """

    t: np.ndarray
    state: ContactState
    final: ContactState
    angular_velocity: np.ndarray
    load: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    torsion: np.ndarray
    friction_ratio: np.ndarray
    lift_off: np.ndarray
    slip: np.ndarray
    rim: float | None
    rocking: float

    def miss(self, goal: ContactState, radius: float) -> np.ndarray:
        """The final state's miss against a goal, in the units of :attr:`DynamicError.miss`.

        Parameters
        ----------
        goal : ContactState
            Of scalars or of one-element arrays, e.g. ``trajectory.state([duration])``.
        radius : float
            The body's radius ``R``, which scales the position misses.

        Returns
        -------
        ndarray, shape (5,)
            ``|u_o - goal|``, ``|v_o - goal|`` [rad], ``|u_a - goal| / R``, ``|v_a - goal| / R``
            and ``|psi - psi_goal|`` (mod ``2 pi``) [rad].
        """
        if not isinstance(goal, ContactState):
            raise TypeError(f"goal: must be a ContactState, not {type(goal).__name__}")
        return _miss(self.final, goal, _checks.positive(radius, "radius"))


def roll_dynamics(
    body: Hemisphere,
    load: Actuation | Sequence[npt.ArrayLike],
    start: ContactState | None = None,
    *,
    duration: float | None = None,
    rate: float = 1000.0,
) -> DynamicSimulation:
    """Integrate the hemisphere's equations of motion under a load's path (RK4, in the core).

    The body rolls without slipping and without spinning about the vertical; the load moves on
    the face along its path, and its reaction on the body, inertia included, drives it.

    Parameters
    ----------
    body : Hemisphere
    load : Actuation or (times, positions, velocities, accelerations)
        The load's path: an :class:`Actuation`, or arrays of equally spaced times ``(N,)`` and the
        load's ``(x, y)`` on the face with their velocities and accelerations ``(N, 2)``
        (interpolated between the times by quintic Hermite).
    start : ContactState, optional
        The contact state at the load's start, at rest; default the pole at the origin with
        ``psi = 0``.
    duration : float, optional
        How long to simulate, ``> 0``; default the load's span. Past its end the load is held.
    rate : float
        RK4 steps per second at least, ``> 0``: the step divides the span exactly.

    Returns
    -------
    DynamicSimulation

    Raises
    ------
    ValueError
        An invalid argument; the message names it.
    """
    body = _body(body)
    actuation = load if isinstance(load, Actuation) else _from_samples(body, load)
    state = ContactState(0.0, 0.0, 0.0, 0.0, 0.0) if start is None else start
    if not isinstance(state, ContactState):
        raise TypeError(f"start: must be a ContactState, not {type(state).__name__}")
    start_tuple = _checks.finite_numbers(tuple(state), "start", ("u_o", "v_o", "u_a", "v_a", "psi"))
    rate = _checks.positive(rate, "rate")
    span = actuation.end - actuation.start if duration is None else _checks.positive(duration, "duration")
    steps = max(1, math.ceil(span * rate * (1 - 1e-12)))
    _checks.fits("duration" if duration is not None else "rate", 2 * steps + 1, _SAMPLE_BYTES)
    step = span / steps
    t = actuation.start + np.arange(2 * steps + 1) * (step / 2)
    inside = t <= actuation.end
    loads = np.empty((len(t), 6))
    loads[inside] = actuation._jets(t[inside])
    if not inside.all():  # held still at its end
        loads[~inside] = np.concatenate([actuation._jets(np.array([actuation.end]))[0, :2], np.zeros(4)])
    out = _core.roll_dynamics(body._args(), start_tuple, (0.0, 0.0), actuation.start, step, np.ascontiguousarray(loads))
    states = out["states"]
    omega = np.column_stack([out["angular_velocity"], np.zeros(len(states))])
    omega[np.isnan(omega[:, 0]), 2] = np.nan
    force = out["force"]
    rim = out["rim"]
    return DynamicSimulation(
        t=out["t"],
        state=ContactState(*states.T),
        final=ContactState(*(float(x) for x in states[-1])),
        angular_velocity=omega,
        load=loads[::2, :2],
        normal_force=force[:, 2],
        tangential_force=force[:, :2],
        torsion=out["torsion"],
        friction_ratio=out["friction_ratio"],
        lift_off=out["lift_off"],
        slip=out["slip"],
        rim=None if rim is None else float(rim),
        rocking=float(out["rocking"]),
    )


@dataclass(frozen=True)
class DynamicError:
    """What the dynamics do to a plan's quasi-static actuation, for each duration.

    Attributes
    ----------
    durations : ndarray, shape (D,)
    miss : ndarray, shape (D, 5)
        The final miss of the executed motion against the trajectory's end, in the contact state's
        order: ``|u_o - goal|``, ``|v_o - goal|`` [rad], ``|u_a - goal| / R``,
        ``|v_a - goal| / R``, and ``|psi - psi_goal|`` (mod ``2 pi``) [rad]; NaN where the body
        reached its rim.
    rocking : ndarray, shape (D,)
        The amplitude [rad] of the rocking left after the end (:attr:`DynamicSimulation.rocking`).
    rim : ndarray, shape (D,)
        When the contact point reached the rim, NaN where it did not.
    largest : ndarray, shape (D,)
        The largest of the five misses (a property).
    threshold : float
        The quasi-static threshold (a property).
    """

    durations: np.ndarray
    miss: np.ndarray
    rocking: np.ndarray
    rim: np.ndarray

    @property
    def largest(self) -> np.ndarray:
        """The largest of the five misses at each duration: shape (D,)."""
        largest: np.ndarray = self.miss.max(axis=1)
        return largest

    @property
    def threshold(self) -> float:
        """The quasi-static threshold among the durations: the shortest one past which the largest
        miss falls at least as fast as ``1 / T`` (``miss * T`` never grows from one duration to the
        next longer one, and the body never reaches its rim); NaN if the longest two durations
        do not."""
        order = np.argsort(self.durations)
        durations, largest = self.durations[order], self.largest[order]
        scaled = largest * durations  # miss * T: non-increasing where the miss falls as 1 / T or faster
        first = len(durations) - 1
        while first > 0 and np.isfinite(scaled[first - 1]) and scaled[first] <= scaled[first - 1]:
            first -= 1
        if first == len(durations) - 1 or not np.isfinite(scaled[-1]):
            return math.nan
        return float(durations[first])


def _miss(final: ContactState, goal: ContactState, radius: float) -> np.ndarray:
    f, g = [np.array([float(np.asarray(x).ravel()[0]) for x in s]) for s in (final, goal)]
    turn = (f[4] - g[4] + math.pi) % (2 * math.pi) - math.pi
    miss: np.ndarray = np.abs([f[0] - g[0], f[1] - g[1], (f[2] - g[2]) / radius, (f[3] - g[3]) / radius, turn])
    return miss


def dynamic_error(
    plan: Plan | CompositePlan,
    body: Hemisphere,
    durations: npt.ArrayLike,
    timing: str | None = None,
    *,
    rate: float = 1000.0,
) -> DynamicError:
    """The final miss of a plan's quasi-static actuation executed by the dynamics.

    For each duration the plan's trajectory is actuated by the equilibrium load
    (:meth:`Trajectory.actuation <ballplate.Trajectory.actuation>`) and the body's motion is
    integrated (:func:`roll_dynamics`); the miss is taken at the trajectory's end, when the load
    stops.

    Parameters
    ----------
    plan : Plan or CompositePlan
    body : Hemisphere
    durations : array_like, shape (D,)
        Durations [s], each ``> 0``.
    timing : str, optional
        The time law (:class:`~ballplate.Trajectory`; by default the method's ``DEFAULT_TIMING``).
    rate : float
        RK4 steps per second (:func:`roll_dynamics`).

    Returns
    -------
    DynamicError

    Raises
    ------
    ValueError
        A duration that is not a finite number ``> 0``, or another invalid argument.
    ActuationLimit
        The plan's contact point goes beyond what the load can hold.
    """
    body = _body(body)
    if not isinstance(plan, (Plan, CompositePlan)):
        raise TypeError(f"plan: must be a Plan or a CompositePlan, not {type(plan).__name__}")
    values = np.atleast_1d(_checks.float_array(durations, "durations")).ravel()
    if values.size == 0 or not (np.isfinite(values).all() and (values > 0).all()):
        raise ValueError(f"durations: must be one or more finite numbers > 0, got {values.tolist()[:8]}")
    rate = _checks.positive(rate, "rate")
    start = plan.start if isinstance(plan, CompositePlan) else None
    rows, rocking, rim = [], [], []
    for duration in values:
        trajectory = plan.trajectory(float(duration), timing)
        sim = roll_dynamics(body, trajectory.actuation(body), start, rate=rate)
        rows.append(sim.miss(trajectory.state([float(duration)]), body.radius))
        rocking.append(sim.rocking)
        rim.append(np.nan if sim.rim is None else sim.rim)
    return DynamicError(durations=values, miss=np.array(rows).reshape(len(values), 5), rocking=np.array(rocking),
                        rim=np.array(rim))  # fmt: skip
