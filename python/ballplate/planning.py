"""Plans: n equal movement steps from the origin to a target position and orientation."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import _checks, _core

if TYPE_CHECKING:
    from .trajectory import Trajectory

#: RK4 steps per movement step used by the Viviani solve (Richardson-extrapolated with half as
#: many); a plan is verified with twice as many.
SOLVE_STEPS: int = _core.SOLVE_STEPS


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

    def __iter__(self):
        return iter((self.u_o, self.v_o, self.u_a, self.v_a, self.psi))

    def body(self, radius: float) -> np.ndarray:
        """The contact point on the body of radius ``radius``, (2): shape ``(3,)`` for one state,
        ``(..., 3)`` for arrays."""
        u, v = np.asarray(self.u_o, dtype=float), np.asarray(self.v_o, dtype=float)
        return radius * np.stack([-np.sin(u) * np.cos(v), np.sin(v), -np.cos(u) * np.cos(v)], axis=-1)

    @property
    def polar_angle(self) -> float | np.ndarray:
        """The contact point's angle from the south pole, ``arccos(cos u_o cos v_o)``."""
        return np.arccos(np.clip(np.cos(self.u_o) * np.cos(self.v_o), -1.0, 1.0))

    def to_dict(self) -> dict:
        """The state as a JSON-ready dictionary (one state of floats)."""
        return {key: float(value) for key, value in asdict(self).items()}


@dataclass(frozen=True)
class Plan:
    """A verified plan: ``n`` repetitions of one movement step.

    Attributes
    ----------
    method : {"circles", "viviani"}
        How a movement step is drawn on the body.
    radius : float
        Radius ``R`` of the hemisphere.
    n : int
        Number of movement steps.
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

    def to_dict(self) -> dict:
        """The plan as a JSON-ready dictionary."""
        out = asdict(self)
        out["target"] = list(self.target)
        return out

    def body_curve(self, phi: np.ndarray | float) -> np.ndarray:
        """Body-frame points ``(len(phi), 3)`` of one movement step, ``phi`` in ``[0, 4 pi]``.

        For circles ``phi`` in ``[0, 2 pi]`` is the circle of radius ``a`` and ``[2 pi, 4 pi]`` the
        circle of radius ``b``; for viviani it is the parameter of (33).
        """
        phi = np.atleast_1d(_checks.float_array(phi, "phi")).ravel()
        if not np.isfinite(phi).all() or (phi < 0).any() or (phi > 4 * math.pi).any():
            raise ValueError("phi: must be finite and within [0, 4 pi]")
        return _core.body_curve(self.method, self.a, self.b, self.theta, self.radius, np.ascontiguousarray(phi))

    def trajectory(self, duration: float, timing: str = "quintic") -> Trajectory:
        """The maneuver in time, from rest at the origin to rest at the target.

        Parameters
        ----------
        duration : float
            The maneuver's duration, ``> 0``.
        timing : {"quintic", "cubic", "rest", "smooth"}
            The time law; "rest" is for circle plans only. See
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


@dataclass(frozen=True)
class Simulation:
    """A maneuver integrated through the kinematics (40)-(42), sampled at every RK4 node.

    ``stage`` numbers the stages of a :class:`~ballplate.CompositePlan` (0 throughout for a
    :class:`Plan`); ``phi`` is the stage's own parameter: over movement steps it runs on (``4 pi``
    per step), along a geodesic it is the arc angle from the stage's start. Each stage begins with
    the node that ended the stage before. ``body`` is the contact point on the body ``(N, 3)``,
    ``u_o, v_o`` its chart coordinates (2); ``u_a, v_a`` the contact point on the plane; ``psi`` the
    relative angle.
    """

    stage: np.ndarray
    phi: np.ndarray
    body: np.ndarray
    u_o: np.ndarray
    v_o: np.ndarray
    u_a: np.ndarray
    v_a: np.ndarray
    psi: np.ndarray


def plan(target, psi, n, *, method: str = "viviani", radius: float = 1.0) -> Plan:
    """Plan ``n`` equal movement steps carrying the contact point from the origin (``psi = 0``)
    to ``target`` with relative angle ``psi``.

    Parameters
    ----------
    target : array_like, shape (2,)
        Desired contact point on the plane.
    psi : float
        Desired relative angle, taken mod 2 pi.
    n : int
        Number of movement steps, ``n >= 1``.
    method : {"viviani", "circles"}
        Draw each step as a generalized Viviani curve (33)-(34) or as two circles (6)-(11).
    radius : float
        Radius of the hemisphere.

    Returns
    -------
    Plan
        The plan, with its residual from re-simulation (at most 1e-8).

    Raises
    ------
    InfeasibleTarget
        No admissible step reaches the target with this ``n``; the message names the smallest ``n``
        that would, where one exists.
    ValueError, TypeError
        Invalid arguments; the message names the argument.
    """
    method = _checks.method(method)
    target = _checks.point(target, "target")
    psi = _checks.real(psi, "psi")
    n = _checks.count(n, "n")
    radius = _checks.positive(radius, "radius")
    found = _core.plan(method, target, psi, n, radius)
    return Plan(method=method, radius=radius, n=n, target=target, psi=psi, **found)


def simulate(plan, samples_per_step: int = 512) -> Simulation:
    """Integrate the whole maneuver of ``plan`` through the kinematics (40)-(42).

    Parameters
    ----------
    plan : Plan or CompositePlan
        A composite plan is integrated through every stage in order, each from where the one
        before ended.
    samples_per_step : int
        RK4 steps per movement step (shared between the two circles of a circle step) and per
        geodesic stage; every node is returned, ``n * samples_per_step + 1`` samples for a plan.
    """
    from .between import CompositePlan

    samples = _checks.count(samples_per_step, "samples_per_step", minimum=2)
    if isinstance(plan, CompositePlan):
        return Simulation(**plan._simulate(samples))
    if not isinstance(plan, Plan):
        raise TypeError(f"plan: must be a Plan or a CompositePlan, not {type(plan).__name__}")
    out = _core.simulate(plan.method, plan.a, plan.b, plan.theta, plan.radius, plan.n, samples)
    return Simulation(**out)
