"""Executing plans under disturbances: the true system rolled through (3)-(5) while the rolling is
a little off, the state measured with noise, and :func:`plan_between` made again from the
measured state (closed-loop replanning); Monte Carlo over many runs in the core, in parallel."""

from __future__ import annotations

import math
import operator
import secrets
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .between import CompositePlan, _composite, _floats, contact_state
from .planning import ContactState

#: The feedback modes of :func:`execute`.
FEEDBACKS = ("none", "step", "rate")
#: The rate of a unit's curve parameter ``phi`` in simulated time: a movement step lasts a second.
PHI_RATE = _core.PHI_RATE
#: The largest standard deviation of the speed gain.
MAX_SPEED_GAIN = _core.MAX_SPEED_GAIN
#: The largest control rate :func:`execute` takes, ticks per second (the core checks it).
MAX_RATE = _core.MAX_RATE
_SEED_LIMIT = 2**64


@dataclass(frozen=True)
class Disturbance:
    """The disturbances of an execution, each the standard deviation of zero-mean Gaussian draws.

    Drawn once per unit (a geodesic stage, or one repetition of the parking step):

    - ``speed_gain``: the body curve is run at ``1 + g`` times the commanded rate, so the contact
      point arrives early or late in ``phi``: a step ends at ``phi = (1 + g) L`` of its curve
      (continued beyond its end) instead of ``L``;
    - ``heading``: the commanded body curve is turned by the drawn angle about the contact normal
      at its start, counterclockwise seen from the plane: a step from the south pole then has
      ``theta + delta``, and its plane displacement turns by ``delta``;
    - ``slip``: the plane velocity (3)-(4) is ``1 - s`` times the rolling one, so the contact point
      on the plane loses the fraction ``s`` of its displacement while ``psi`` (5) rolls on.

    Drawn per control tick (``1 / rate`` seconds of :func:`execute`):

    - ``noise``: a random walk ``w`` of the contact point's body velocity, a step of standard
      deviation ``noise * R`` per second on each body axis at every tick; the true contact point
      is ``R (c + q) / |c + q|``, ``c`` the commanded curve and ``q`` the integral of ``w``.

    Drawn per measurement (after every movement step, and at every tick with ``feedback="rate"``):

    - ``measurement``: noise on each of the five measured coordinates (times ``R`` for
      ``u_a, v_a``).

    The draws are standard normals from one ChaCha8 stream per run of ``seed``, taken in a fixed
    order whatever the standard deviations: the same seed draws the same numbers, scaled.

    Parameters
    ----------
    speed_gain, heading, slip, noise, measurement : float
        ``>= 0``; ``heading`` in radians, the others relative (``noise`` and ``measurement`` per
        ``R`` for lengths); ``speed_gain`` at most ``MAX_SPEED_GAIN`` (1).
    seed : int, optional
        In ``[0, 2**64)``; None draws one from the operating system for each :func:`execute`.
    """

    speed_gain: float = 0.0
    heading: float = 0.0
    slip: float = 0.0
    noise: float = 0.0
    measurement: float = 0.0
    seed: int | None = None

    def __post_init__(self) -> None:
        for name in ("speed_gain", "heading", "slip", "noise", "measurement"):
            value = _checks.real(getattr(self, name), name)
            if value < 0:
                raise ValueError(f"{name}: must be >= 0, not {value}")
            if name == "speed_gain" and value > MAX_SPEED_GAIN:
                raise ValueError(f"speed_gain: must be at most {MAX_SPEED_GAIN:g}, not {value}")
            object.__setattr__(self, name, value)
        if self.seed is not None:
            if isinstance(self.seed, (bool, np.bool_)):
                raise TypeError("seed: must be an integer or None, not bool")
            try:
                seed = operator.index(self.seed)
            except TypeError:
                raise TypeError(f"seed: must be an integer or None, not {type(self.seed).__name__}") from None
            if not 0 <= seed < _SEED_LIMIT:
                raise ValueError(f"seed: must be an integer in [0, 2**64), not {seed}")
            object.__setattr__(self, "seed", seed)

    def _core(self, seed: int) -> tuple[float, float, float, float, float, int]:
        return (self.speed_gain, self.heading, self.slip, self.noise, self.measurement, seed)

    def _seed(self) -> int:
        return secrets.randbits(64) if self.seed is None else self.seed


@dataclass(frozen=True)
class Execution:
    """An execution of plans from ``start`` to ``goal`` under a :class:`Disturbance`.

    Attributes
    ----------
    method : str
    radius : float
    start, goal : ContactState
    disturbance : Disturbance
    seed : int
        The seed the draws came from.
    feedback : {"none", "step", "rate"}
    rate : float
        Control ticks per second.
    time : ndarray, shape (N,)
        Simulated seconds of every recorded true state: time 0 and the end of every control tick.
    states : ContactState
        The true states at ``time``, of arrays.
    unit, phi : ndarray, shape (N,)
        The movement step being run at each true state (index into ``unit_plan``) and the true
        ``phi`` of its curve.
    noise : ndarray, shape (N, 3)
        The random walk ``w`` of the body velocity in each tick, per second.
    measured_time : ndarray, shape (M,)
    measured : ContactState
        The measured states, of arrays: at time 0, after every movement step and (with
        ``feedback="rate"``) at every tick.
    plans : tuple of CompositePlan
        Every plan made, in order; each planned from its own ``start``: the measured state, or
        (``feedback="rate"`` inside a movement step) the state predicted at the step's end.
    plan_times : ndarray
        When each plan was made, simulated seconds.
    planning_times : ndarray
        The wall-clock seconds the planner took for each plan.
    unit_plan, unit_stage, unit_repetition : ndarray of int
        For every unit run (a geodesic stage, or one repetition of the parking step): its plan,
        the stage of the plan, and the repetition of the parking step (0 for a geodesic stage).
    unit_start : ndarray
        When each unit began, simulated seconds.
    speed_gains, headings, slips : ndarray
        The disturbances drawn for each unit.
    steps : int
        The movement steps run (units: geodesic stages and repetitions of the parking step).
    final_error : ndarray, shape (5,)
        The true state minus the goal at the end, ``(u_o, v_o, u_a, v_a, psi)``, ``psi`` wrapped
        to ``(-pi, pi]``.
    stop : {"tolerance", "max_steps", "settled", "plan_done", "replan_failed"}
        Why it stopped: the measured state came within ``tolerance`` of the goal, ``max_steps``
        movement steps ran, no correction was worth making (``"settled"``: the measured miss is
        within three standard deviations of the measurement, or below what going on with the
        steps left is expected to end with; see :func:`execute`), the open-loop plan ended, or
        no plan from the measured state exists (``stop_detail`` then gives the planner's reason).
    stop_detail : str
    """

    method: str
    radius: float
    start: ContactState
    goal: ContactState
    disturbance: Disturbance
    seed: int
    feedback: str
    rate: float
    time: np.ndarray = field(repr=False)
    states: ContactState = field(repr=False)
    unit: np.ndarray = field(repr=False)
    phi: np.ndarray = field(repr=False)
    noise: np.ndarray = field(repr=False)
    measured_time: np.ndarray = field(repr=False)
    measured: ContactState = field(repr=False)
    plans: tuple[CompositePlan, ...] = field(repr=False)
    plan_times: np.ndarray = field(repr=False)
    planning_times: np.ndarray = field(repr=False)
    unit_plan: np.ndarray = field(repr=False)
    unit_stage: np.ndarray = field(repr=False)
    unit_repetition: np.ndarray = field(repr=False)
    unit_start: np.ndarray = field(repr=False)
    speed_gains: np.ndarray = field(repr=False)
    headings: np.ndarray = field(repr=False)
    slips: np.ndarray = field(repr=False)
    steps: int
    final_error: np.ndarray
    stop: str
    stop_detail: str = ""

    @property
    def duration(self) -> float:
        """The simulated seconds of the execution."""
        return float(self.time[-1])

    @property
    def position_error(self) -> float:
        """The final distance from the goal on the plane, over ``R``."""
        return float(math.hypot(self.final_error[2], self.final_error[3]) / self.radius)

    @property
    def planning_time(self) -> float:
        """The wall-clock seconds spent planning, in all."""
        return float(self.planning_times.sum())


@dataclass(frozen=True)
class MonteCarlo:
    """The final errors of many runs of :func:`execute` (run ``k`` on stream ``k`` of the seed).

    Attributes
    ----------
    feedback : str
    disturbance : Disturbance
    seed : int
    radius : float
    final_errors : ndarray, shape (runs, 5)
        Each run's true final state minus the goal, as :attr:`Execution.final_error`.
    stops : tuple of str
        Each run's :attr:`Execution.stop`.
    steps, plans : ndarray of int
        Each run's movement steps and plans made.
    planning_times : ndarray
        Each run's wall-clock seconds of planning.
    durations : ndarray
        Each run's simulated seconds.
    """

    feedback: str
    disturbance: Disturbance
    seed: int
    radius: float
    final_errors: np.ndarray = field(repr=False)
    stops: tuple[str, ...] = field(repr=False)
    steps: np.ndarray = field(repr=False)
    plans: np.ndarray = field(repr=False)
    planning_times: np.ndarray = field(repr=False)
    durations: np.ndarray = field(repr=False)

    @property
    def position_errors(self) -> np.ndarray:
        """Each run's final distance from the goal on the plane, over ``R``."""
        errors: np.ndarray = np.hypot(self.final_errors[:, 2], self.final_errors[:, 3]) / self.radius
        return errors

    @property
    def time_per_plan(self) -> float:
        """Wall-clock seconds of planning per plan made, over all runs."""
        return float(self.planning_times.sum() / self.plans.sum())

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary.

        Returns
        -------
        dict
            ``feedback``, ``runs``, the median and 90th percentile of the position errors, the
            stop reasons counted, the mean movement steps and the planning time per plan.
        """
        errors = self.position_errors
        reasons, counts = np.unique(np.array(self.stops), return_counts=True)
        return {
            "feedback": self.feedback,
            "runs": len(errors),
            "median_position_error": float(np.median(errors)),
            "p90_position_error": float(np.percentile(errors, 90)),
            "stops": {str(r): int(c) for r, c in zip(reasons, counts, strict=True)},
            "mean_steps": float(self.steps.mean()),
            "seconds_per_plan": self.time_per_plan,
        }


def _arguments(
    start: object,
    goal: object,
    method: str,
    radius: float,
    disturbance: Disturbance | None,
    feedback: str,
    rate: float | None,
    tolerance: float,
    max_steps: int | None,
) -> tuple[str, ContactState, ContactState, float, Disturbance, str, float, float, int | None]:
    method = _checks.method(method)
    start, goal = contact_state(start, "start"), contact_state(goal, "goal")
    radius = _checks.positive(radius, "radius")
    if disturbance is None:
        disturbance = Disturbance()
    elif not isinstance(disturbance, Disturbance):
        raise TypeError(f"disturbance: must be a Disturbance or None, not {type(disturbance).__name__}")
    feedback = _checks.choice(feedback, "feedback", FEEDBACKS)
    rate = 100.0 if rate is None else _checks.positive(rate, "rate")
    tolerance = _checks.positive(tolerance, "tolerance")
    max_steps = None if max_steps is None else _checks.count(max_steps, "max_steps")
    return method, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps


def execute(
    start: ContactState | npt.ArrayLike,
    goal: ContactState | npt.ArrayLike,
    *,
    method: str = "viviani",
    radius: float = 1.0,
    disturbance: Disturbance | None = None,
    feedback: str = "step",
    rate: float | None = None,
    tolerance: float = 1e-6,
    max_steps: int | None = None,
) -> Execution:
    """Execute plans from the contact state ``start`` to ``goal`` under ``disturbance``.

    The true system is rolled through (3)-(5) movement step by movement step (a geodesic stage,
    or one repetition of the parking step), each running its commanded body curve at
    ``PHI_RATE`` (a parking step lasts one simulated second), with the disturbances of
    :class:`Disturbance`. The first plan is :func:`plan_between` from the measured start.

    Parameters
    ----------
    start, goal : ContactState or array_like, shape (5,)
        As for :func:`plan_between`.
    method : {"viviani", "circles", "triangle", "rectangle"}
    radius : float
    disturbance : Disturbance, optional
        None: no disturbance.
    feedback : {"step", "none", "rate"}
        ``"none"`` follows the first plan open loop. ``"step"`` plans again from the measured
        state after every movement step, keeping the parking steps that remain where it can;
        after the first plan's last step it corrects the miss with one parking step at a time.
        A correction is made only where the measured miss exceeds what stopping optimally is
        expected to end with, given the corrections the steps left allow and the miss each is
        predicted to leave under ``disturbance`` (a speed gain ends a step off the pole, and the
        slip and heading of the geodesic back leave a miss that falls only as the cube root of
        the one corrected): it never starts a correction it has no steps left to finish, and stops
        (``"settled"``) where going on is not expected to improve the miss. A measured contact
        point within ``tolerance`` (or three standard deviations of the measurement) of the pole
        is planned from the pole. ``"rate"`` also plans at every control tick inside a movement step, from the
        state predicted at the step's end (the commanded rest of the step rolled from the
        measured state); the next steps are that plan's.
    rate : float, optional
        Control ticks per second, at most ``MAX_RATE`` (default 100): the noise's random walk and, with
        ``feedback="rate"``, the replanning. Ticks start afresh with every movement step.
    tolerance : float
        The feedback modes stop once the measured state is within this of the goal: positions
        over ``R``, ``u_o, v_o`` and ``psi`` (mod 2 pi) in radians, as a plan's residual.
    max_steps : int, optional
        Stop after this many movement steps; default: the ones the first plan is expected to
        take under ``disturbance`` and 48 more. Every arrival at the pole under a speed gain or
        heading error misses it, and the execution chases the pole with geodesics until one ends
        within the resolution (about four after each parking step at a 5 % gain): the expected
        steps count them, after each parking step and each geodesic to the pole, as does the rule
        that a correction is started only where the steps left hold what it is expected to take.

    Returns
    -------
    Execution

    Raises
    ------
    InfeasibleTarget
        No first plan exists.
    ValueError, TypeError
        Invalid arguments, named.
    """
    method, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps = _arguments(
        start, goal, method, radius, disturbance, feedback, rate, tolerance, max_steps)  # fmt: skip
    seed = disturbance._seed()
    out = _core.execute(method, _floats(start), _floats(goal), radius, disturbance._core(seed), feedback, rate,
                        tolerance, max_steps)  # fmt: skip
    limits = [None if p["max_polar_angle"] >= math.pi / 2 else p["max_polar_angle"] for p in out["plans"]]
    plans = tuple(_composite(p, method, radius, ContactState(*p["start"]), goal, limit)
                  for p, limit in zip(out["plans"], limits, strict=True))  # fmt: skip
    states = ContactState(*out["states"].T)
    return Execution(
        method=method, radius=radius, start=start, goal=goal, disturbance=disturbance, seed=seed, feedback=feedback,
        rate=rate, time=out["time"], states=states, unit=out["unit"], phi=out["phi"], noise=out["noise"],
        measured_time=out["measured_time"], measured=ContactState(*out["measured"].T), plans=plans,
        plan_times=np.array([p["time"] for p in out["plans"]]),
        planning_times=np.array([p["seconds"] for p in out["plans"]]),
        unit_plan=out["unit_plan"], unit_stage=out["unit_stage"], unit_repetition=out["unit_repetition"],
        unit_start=out["unit_start_time"], speed_gains=out["speed_gain"], headings=out["heading"], slips=out["slip"],
        steps=out["steps"], final_error=out["final_error"], stop=out["stop"], stop_detail=out["stop_detail"],
    )  # fmt: skip


def monte_carlo(
    start: ContactState | npt.ArrayLike,
    goal: ContactState | npt.ArrayLike,
    disturbance: Disturbance,
    runs: int = 100,
    *,
    feedback: str = "step",
    method: str = "viviani",
    radius: float = 1.0,
    rate: float | None = None,
    tolerance: float = 1e-6,
    max_steps: int | None = None,
) -> MonteCarlo:
    """``runs`` executions of :func:`execute` in parallel in the core (the interpreter released).

    Run ``k`` draws from stream ``k`` of the seed, so the results do not depend on the number of
    threads, and run 0 is :func:`execute` with the same arguments.

    Parameters
    ----------
    start, goal : ContactState or array_like, shape (5,)
    disturbance : Disturbance
        With ``seed=None``, one seed is drawn for all runs.
    runs : int
        ``>= 1``.
    feedback, method, radius, rate, tolerance, max_steps
        As for :func:`execute`.

    Returns
    -------
    MonteCarlo

    Raises
    ------
    InfeasibleTarget
        No first plan exists.
    ValueError, TypeError
        Invalid arguments, named.
    """
    if not isinstance(disturbance, Disturbance):
        raise TypeError(f"disturbance: must be a Disturbance, not {type(disturbance).__name__}")
    runs = _checks.count(runs, "runs", maximum=1_000_000)
    method, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps = _arguments(
        start, goal, method, radius, disturbance, feedback, rate, tolerance, max_steps)  # fmt: skip
    seed = disturbance._seed()
    out = _core.monte_carlo(method, _floats(start), _floats(goal), radius, disturbance._core(seed), feedback, rate,
                            tolerance, max_steps, runs)  # fmt: skip
    return MonteCarlo(
        feedback=feedback, disturbance=disturbance, seed=seed, radius=radius, final_errors=out["final_errors"],
        stops=tuple(out["stop"]), steps=out["steps"], plans=out["plans"], planning_times=out["planning_seconds"],
        durations=out["duration"],
    )  # fmt: skip
