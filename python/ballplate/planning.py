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

#: The largest number of movement steps a plan may have.
MAX_N: int = _core.MAX_N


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

    def __post_init__(self):
        # A plan made by hand reaches the core only with the types and domains the core takes.
        checked = {
            "method": _checks.method(self.method),
            "radius": _checks.positive(self.radius, "radius"),
            "n": _checks.count(self.n, "n", maximum=MAX_N),
            "target": _checks.point(self.target, "target"),
        }
        for name in ("psi", "a", "b", "theta", "h_step", "eta_step", "residual"):
            checked[name] = _checks.real(getattr(self, name), name)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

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

    ``phi`` runs on over the steps (``4 pi`` per step); ``body`` is the contact point on the body
    ``(N, 3)``, ``u_o, v_o`` its chart coordinates (2); ``u_a, v_a`` the contact point on the plane;
    ``psi`` the relative angle.
    """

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
        Number of movement steps, from 1 to ``MAX_N``.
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
    n = _checks.count(n, "n", maximum=MAX_N)
    radius = _checks.positive(radius, "radius")
    found = _core.plan(method, target, psi, n, radius)
    return Plan(method=method, radius=radius, n=n, target=target, psi=psi, **found)


def simulate(plan: Plan, samples_per_step: int = 512) -> Simulation:
    """Integrate the whole maneuver of ``plan`` through the kinematics.

    Parameters
    ----------
    plan : Plan
    samples_per_step : int
        RK4 steps per movement step (shared between the two circles of a circle step); every
        node is returned, ``n * samples_per_step + 1`` samples in all.

    Returns
    -------
    Simulation

    Raises
    ------
    MemoryError
        The samples would not fit in the memory available; the message gives the size they need.
    """
    if not isinstance(plan, Plan):
        raise TypeError(f"plan: must be a Plan, not {type(plan).__name__}")
    samples = _checks.count(samples_per_step, "samples_per_step", minimum=2)
    out = _core.simulate(plan.method, plan.a, plan.b, plan.theta, plan.radius, plan.n, samples)
    return Simulation(**out)
