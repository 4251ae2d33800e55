"""Plans between any two contact states: a geodesic to the south pole, the paper's parallel
parking, a geodesic to the goal (the three-stage strategy of the paper's footnote 1)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .planning import ContactState, Plan, Simulation, _polar_limit, _steps

if TYPE_CHECKING:
    from .dynamics import Hemisphere
    from .fastest import Limits
    from .trajectory import CompositeTrajectory


def contact_state(value: object, name: str) -> ContactState:
    """``value`` as a :class:`ContactState` of five finite floats; errors name ``name``."""
    if isinstance(value, ContactState):
        value = tuple(value)
    return ContactState(*_checks.finite_numbers(value, name, ("u_o", "v_o", "u_a", "v_a", "psi")))


@dataclass(frozen=True)
class Geodesic:
    """A geodesic stage: the contact point rolls along the great-circle arc between a body point
    and the south pole, which the plane sees as a straight segment of the same length.

    Attributes
    ----------
    radius : float
        Radius ``R`` of the hemisphere.
    start, end : ContactState
        The planned states at the stage's ends (closed form); one of them has its contact point at
        the pole.
    """

    radius: float
    start: ContactState
    end: ContactState

    @property
    def toward_pole(self) -> bool:
        """Whether the stage runs from its body point to the pole."""
        return bool(self.end.polar_angle < self.start.polar_angle)

    @property
    def point(self) -> tuple[float, float]:
        """``(u_o, v_o)`` of the stage's end away from the pole."""
        off = self.start if self.toward_pole else self.end
        return float(off.u_o), float(off.v_o)

    @property
    def polar_angle(self) -> float:
        """The arc angle of the stage: the polar angle of its body point."""
        return float(max(self.start.polar_angle, self.end.polar_angle))

    @property
    def length(self) -> float:
        """The stage's length on the body and on the plane, ``R`` times its arc angle."""
        return self.radius * self.polar_angle

    def states(self, phi: npt.ArrayLike) -> ContactState:
        """The contact states at the stage's arc angles ``phi`` (in ``[0, polar_angle]``), closed form.

        Parameters
        ----------
        phi : float or array_like
            Arc angles from the stage's start, in ``[0, polar_angle]``.

        Returns
        -------
        ContactState
            Of arrays of ``len(phi)``.
        """
        phi = np.ascontiguousarray(np.atleast_1d(_checks.float_array(phi, "phi")).ravel())
        if not np.isfinite(phi).all() or (phi < 0).any() or (phi > self.polar_angle).any():
            raise ValueError("phi: must be finite and within [0, polar_angle]")
        s = self.start
        out = _core.geodesic_states(
            *self.point, self.toward_pole, self.radius, (float(s.u_a), float(s.v_a), float(s.psi)), phi
        )
        return ContactState(out["u_o"], out["v_o"], out["u_a"], out["v_a"], out["psi"])

    def to_dict(self) -> dict[str, Any]:
        """The stage as a JSON-ready dictionary.

        Returns
        -------
        dict
            ``kind`` ("geodesic"), ``radius``, ``start``, ``end`` and ``length``.
        """
        return {"kind": "geodesic", "radius": self.radius, "start": self.start.to_dict(), "end": self.end.to_dict(),
                "length": self.length}  # fmt: skip


@dataclass(frozen=True)
class CompositePlan:
    """A verified plan from one contact state to another, in up to three stages: the
    :class:`Geodesic` from the start's contact point to the south pole, the paper's parking
    maneuver (a :class:`Plan` from the origin, carried to where the first stage ends), and the
    geodesic from the pole to the goal's contact point. A stage of zero length is left out.

    Attributes
    ----------
    method : {"circles", "viviani", "triangle", "rectangle"}
    radius : float
    start, goal : ContactState
    stages : tuple of Geodesic or Plan
        In order. The parking :class:`Plan` is the paper's maneuver from the origin to its
        ``target`` with ``psi``; it starts at the state ``(p, psi_0)`` where the stage before ends,
        which moves its plane path by ``p`` and turns it by ``R_z(-psi_0)`` (the plane symmetry
        of (3)-(5)).
    starts : tuple of ContactState
        The planned state at the start of each stage.
    residual : float
        The end-to-end re-simulation through every stage against all five goal coordinates:
        ``max(|u_ca - goal| / R, |u_o - goal|, |v_o - goal|, |psi - psi_goal| mod 2 pi)``, at most
        1e-8.
    max_polar_angle : float or None
        The limit the plan was made under, if any.
    """

    method: str
    radius: float
    start: ContactState
    goal: ContactState
    stages: tuple[Geodesic | Plan, ...]
    starts: tuple[ContactState, ...]
    residual: float
    max_polar_angle: float | None = None

    @property
    def parking(self) -> Plan | None:
        """The parking stage, or None where it is left out."""
        return next((s for s in self.stages if isinstance(s, Plan)), None)

    @property
    def lengths(self) -> np.ndarray:
        """The length of the contact point's path in every stage (the same on the body and on the
        plane): a geodesic's ``R`` times its arc angle, a parking stage's from 4096 points a step."""
        return np.array([_length(stage) for stage in self.stages])

    def to_dict(self) -> dict[str, Any]:
        """The plan as a JSON-ready dictionary.

        Returns
        -------
        dict
            The plan's fields, with each stage as its own dictionary.
        """
        stages = [s.to_dict() if isinstance(s, Geodesic) else {"kind": "parking", **s.to_dict()} for s in self.stages]
        return {
            "method": self.method,
            "radius": self.radius,
            "start": self.start.to_dict(),
            "goal": self.goal.to_dict(),
            "stages": stages,
            "residual": self.residual,
            "max_polar_angle": self.max_polar_angle,
        }

    def trajectory(self, duration: float, timing: str | None = None) -> CompositeTrajectory:
        """The plan in time: at rest at every stage junction, the duration shared between the
        stages in proportion to their path lengths.

        Parameters
        ----------
        duration : float
            ``> 0``.
        timing : str, optional
            The time law of every stage, one of the parking method's (``TIMINGS``; by default
            ``DEFAULT_TIMING``'s): the parking
            stage's trajectory is :meth:`Plan.trajectory`, and a geodesic stage runs its arc by
            the same law over its one piece.

        Returns
        -------
        CompositeTrajectory
        """
        from .trajectory import CompositeTrajectory

        return CompositeTrajectory(self, duration, timing)

    def fastest(
        self, limits: Limits, *, body: Hemisphere | None = None, timing_grid: int | None = None
    ) -> CompositeTrajectory:
        """The fastest trajectory that keeps every limit, stage by stage, at rest between stages.

        Parameters
        ----------
        limits : Limits
        body : Hemisphere, optional
            Also keep this body's limits, as :meth:`Plan.fastest <ballplate.Plan.fastest>` does,
            with one slow-down factor for the whole trajectory.
        timing_grid : int, optional
            Grid intervals along each stage, ``>= 2``; by default each stage's as
            :meth:`Plan.fastest <ballplate.Plan.fastest>` chooses it.

        Returns
        -------
        CompositeTrajectory
            Its ``timing`` is ``"fastest"``; each stage is timed as :meth:`Plan.fastest
            <ballplate.Plan.fastest>` times a plan (the parking stage's limits seen in the plane's
            axes, as the stage is turned), a geodesic stage along its straight segment.

        Raises
        ------
        ValueError
            As :meth:`Plan.fastest <ballplate.Plan.fastest>`.
        """
        from .fastest import fastest_composite

        return fastest_composite(self, limits, timing_grid, body=body)

    def _simulate(self, samples_per_step: int) -> Simulation:
        """Every stage integrated in order, each from where the one before ended, with
        ``samples_per_step`` (checked) RK4 steps per movement step and per geodesic stage."""
        first = last = parking = None
        for stage in self.stages:
            if isinstance(stage, Plan):
                parking = (stage.method, stage.a, stage.b, stage.theta, stage.n)
            elif stage.toward_pole:
                first = stage.point
            else:
                last = stage.point
        out = _core.simulate_between(self.radius, _floats(self.start), first, parking, last, samples_per_step)
        return Simulation(**out)


def simulate(plan: Plan | CompositePlan, samples_per_step: int = 512) -> Simulation:
    """Integrate the whole maneuver of ``plan`` through the kinematics (40)-(42).

    Parameters
    ----------
    plan : Plan or CompositePlan
        A composite plan is integrated through every stage in order, each from where the one
        before ended.
    samples_per_step : int
        RK4 steps per movement step (shared between its smooth pieces, the two circles of a circle
        step or the sides of a polygon, in proportion to their span of ``phi``; at least one a
        piece) and per geodesic stage; every node is returned, ``n * samples_per_step + 1``
        samples for a plan.

    Returns
    -------
    Simulation

    Raises
    ------
    MemoryError
        The samples would not fit in the memory available; the message gives the size they need.
    """
    samples = _checks.count(samples_per_step, "samples_per_step", minimum=2)
    if not isinstance(plan, (Plan, CompositePlan)):
        raise TypeError(f"plan: must be a Plan or a CompositePlan, not {type(plan).__name__}")
    steps = [plan] if isinstance(plan, Plan) else [stage for stage in plan.stages if isinstance(stage, Plan)]
    pieces = max((step.pieces for step in steps), default=1)
    if samples < pieces:
        raise ValueError(
            f"samples_per_step: must be at least {pieces}, one RK4 step a piece of the step, not {samples}"
        )
    return plan._simulate(samples)


def _floats(state: ContactState) -> tuple[float, float, float, float, float]:
    """The five fields of one state, as the core takes them."""
    u_o, v_o, u_a, v_a, psi = (float(x) for x in state)
    return u_o, v_o, u_a, v_a, psi


def _length(stage: Geodesic | Plan) -> float:
    if isinstance(stage, Geodesic):
        return stage.length
    phi = np.linspace(0.0, 4 * math.pi, 4097)
    points = stage.body_curve(phi)
    return stage.n * float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def plan_between(
    start: ContactState | npt.ArrayLike,
    goal: ContactState | npt.ArrayLike,
    *,
    method: str = "viviani",
    radius: float = 1.0,
    n: int | Literal["auto"] = "auto",
    max_polar_angle: float | None = None,
) -> CompositePlan:
    """Plan from the contact state ``start`` to ``goal``.

    Three stages: roll along the geodesic (great-circle arc) from the start's contact point to the
    south pole; the paper's parallel parking, its target and ``psi_des`` corrected for what the
    geodesics do to the plane state; roll along the geodesic from the pole to the goal's contact
    point. Each geodesic's plane segment and ``psi`` change are closed forms of (3)-(5)
    (``src/geodesic.rs``); the whole is re-simulated stage after stage for its residual.

    Parameters
    ----------
    start, goal : ContactState or array_like, shape (5,)
        ``(u_o, v_o, u_a, v_a, psi)``, the contact point in the chart (2) of the lower
        hemisphere (``|u_o|, |v_o| < pi/2``, polar angle ``arccos(cos u_o cos v_o) < pi/2``).
    method : {"viviani", "circles", "triangle", "rectangle"}
        The parking stage's movement steps.
    radius : float
        Radius of the hemisphere.
    n : int or "auto"
        The parking stage's number of movement steps, ``n >= 1``, or "auto" for the smallest that
        works (in 1..256).
    max_polar_angle : float, optional
        In ``(0, pi/2]``: ``start`` and ``goal`` must lie within this angle of the pole, and so
        must every body point of the parking stage (the geodesics stay within it by themselves).

    Returns
    -------
    CompositePlan
        With its residual from re-simulation (at most 1e-8).

    Raises
    ------
    InfeasibleTarget
        No admissible parking stage with this ``n`` (under ``max_polar_angle``) exists; the message
        says why and names the smallest ``n`` that would do, where one exists.
    ValueError, TypeError
        Invalid arguments, among them a start or goal outside the chart or beyond
        ``max_polar_angle``; the message names the argument.
    """
    method = _checks.method(method)
    start, goal = contact_state(start, "start"), contact_state(goal, "goal")
    radius = _checks.positive(radius, "radius")
    steps = _steps(n)
    limit = _polar_limit(max_polar_angle)
    found = _core.plan_between(method, _floats(start), _floats(goal), steps, radius, limit)
    return _composite(found, method, radius, start, goal, None if max_polar_angle is None else limit)


def _composite(
    found: _core._BetweenFields, method: str, radius: float, start: ContactState, goal: ContactState,
    max_polar_angle: float | None,
) -> CompositePlan:  # fmt: skip
    """The :class:`CompositePlan` of the core's answer ``found`` for the checked arguments."""
    junctions = [ContactState(*state) for state in found["junctions"]]
    stages: list[Geodesic | Plan] = []
    if found["first"]:
        stages.append(Geodesic(radius, junctions[len(stages)], junctions[len(stages) + 1]))
    parking = found["parking"]
    if parking is not None:  # n, the step, target (a tuple), psi, residual, max_polar_angle_reached
        stages.append(Plan._from_core(method=method, radius=radius, max_polar_angle=max_polar_angle, **parking))
    if found["last"]:
        stages.append(Geodesic(radius, junctions[len(stages)], junctions[len(stages) + 1]))
    return CompositePlan(
        method=method, radius=radius, start=start, goal=goal, stages=tuple(stages),
        starts=tuple(junctions[: len(stages)]), residual=found["residual"], max_polar_angle=max_polar_angle,
    )  # fmt: skip
