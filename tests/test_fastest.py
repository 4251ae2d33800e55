"""The fastest execution (issue 16): TOPP-RA in the core, checked along the result in Python.

Every check here samples the returned trajectory itself through its public API (the core's
phi-derivatives chained with the time law in Python), not the core's own verification.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import ballplate
from ballplate.paper import EXAMPLE

#: The relative tolerance of the issue's bar.
TOLERANCE = 1e-6

GRID = 1000

#: Grid intervals a movement step at least, where the durations are compared with toppra's.
GRID_PER_STEP = 250


def paper_plan(method: str) -> ballplate.Plan:
    return ballplate.plan(method=method, **EXAMPLE)


def measured(trajectory, order: int, t: np.ndarray, norm: str) -> np.ndarray:
    d = trajectory.evaluate(t, order)
    return np.linalg.norm(d, axis=1) if norm == "euclidean" else np.abs(d).max(axis=1)


def dense_times(trajectory, factor: int = 10) -> np.ndarray:
    """``factor`` samples per grid interval of the trajectory's profile, evenly in time."""
    return np.linspace(0.0, trajectory.duration, factor * (len(trajectory.profile.s) - 1) + 1)


def worst(trajectory, limits: ballplate.Limits, t: np.ndarray) -> dict[str, float]:
    """The largest value of each limit over its bound at times ``t``."""
    out = {}
    for order, name in enumerate(("contact_speed", "contact_acceleration", "contact_jerk"), start=1):
        bound = getattr(limits, name)
        if bound is not None:
            out[name] = float(measured(trajectory, order, t, limits.norm).max() / bound)
    return out


def least_activity(trajectory, limits: ballplate.Limits) -> float:
    """Time-optimality: the least, over the grid intervals, of the largest value of a limit over
    its bound. The acceleration s'' chosen at every grid point, constant over the interval that
    starts there (or over each of the two arcs of an interval that switches from accelerating to
    braking), must make some limit active on that interval. Sampled 41 times an interval; where
    that finds none active, at the switch (a knot of the time law, where the speed peaks in a
    kink that no sampling need hit), and 401 times in the interval, then three times 401 times
    between the neighbours of the largest sample found so far (a limit that touches its bound at
    one point, as a chord tangent to it does, is found so to (1/400)^4 of the interval; a largest
    value that the zoom misses only makes the activity smaller)."""
    t, norm = trajectory.profile.t, limits.norm

    def used_at(times: np.ndarray) -> np.ndarray:
        best = np.zeros(times.shape)
        for order, name in ((1, "contact_speed"), (2, "contact_acceleration")):
            used = measured(trajectory, order, times.ravel(), norm).reshape(times.shape) / getattr(limits, name)
            best = np.maximum(best, used)
        return best

    best = used_at(t[:-1, None] + np.diff(t)[:, None] * np.linspace(0.0, 1.0 - 1e-9, 41)).max(axis=-1)
    idle = np.flatnonzero(best < 1 - TOLERANCE)
    knots = trajectory._law.knots
    for i in idle:
        inside = knots[(knots > t[i]) & (knots < t[i + 1])]
        best[i] = max(best[i], *used_at(np.concatenate([inside, np.nextafter(inside, 0)])), 0.0)
    start, end = t[idle], np.nextafter(t[idle + 1], 0)
    for _ in range(4):
        times = start[:, None] + (end - start)[:, None] * np.linspace(0.0, 1.0, 401)
        used = used_at(times)
        peak = used.argmax(axis=-1)
        best[idle] = np.maximum(best[idle], used.max(axis=-1))
        rows = np.arange(len(idle))
        start, end = times[rows, np.maximum(peak - 1, 0)], times[rows, np.minimum(peak + 1, 400)]
    return float(best.min())


@pytest.mark.parametrize("method", ["circles", "viviani"])
@pytest.mark.parametrize("norm", ["euclidean", "box"])
def test_limits_hold_along_the_result_and_one_is_active_at_every_grid_point(method, norm):
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm=norm)
    trajectory = paper_plan(method).fastest(limits, timing_grid=GRID)
    assert trajectory.timing == "fastest" and trajectory.limits == limits
    used = worst(trajectory, limits, dense_times(trajectory))
    assert max(used.values()) <= 1 + TOLERANCE, used
    assert least_activity(trajectory, limits) >= 1 - TOLERANCE
    # The maneuver still ends at rest at the plan's target.
    end = trajectory.evaluate([trajectory.duration])[0]
    assert np.hypot(*(end - np.array(EXAMPLE["target"]))) < 1e-8
    assert np.linalg.norm(trajectory.evaluate([0.0, trajectory.duration], 1)) < 1e-12


def test_a_circle_plan_passes_its_junctions_moving_with_continuous_velocity():
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2)
    trajectory = paper_plan("circles").fastest(limits, timing_grid=GRID)
    continuity = trajectory.continuity()
    assert len(continuity.junctions) == 7
    assert continuity.relative[:2].max() < 1e-9
    assert continuity.speed.min() > 0.01
    # With a jerk limit the acceleration is continuous: the motion stops where the curvature jumps.
    jerk_limited = paper_plan("circles").fastest(ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2,
                                                                  contact_jerk=1.0), timing_grid=GRID)  # fmt: skip
    rests = jerk_limited.continuity()
    assert len(rests.junctions) == 7 and rests.speed.max() < 1e-12
    # No jump: at the junctions the acceleration is continuous (0 at rest on both sides), and
    # between samples it changes by at most the jerk limit's worth.
    assert rests.relative[2] < 1e-9, rests.relative
    t = np.linspace(0.0, jerk_limited.duration, 20001)
    change = np.linalg.norm(np.diff(jerk_limited.evaluate(t, 2), axis=0), axis=1) / np.diff(t)
    assert change.max() <= 1.0 * (1 + TOLERANCE), change.max()


def test_a_jerk_limit_holds_and_is_active():
    plan = paper_plan("viviani")
    base = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2)
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, contact_jerk=1.0)
    optimum = plan.fastest(base, timing_grid=GRID)
    trajectory = plan.fastest(limits, timing_grid=GRID)
    assert trajectory.profile.unlimited_duration == pytest.approx(optimum.duration, rel=1e-12)
    assert optimum.duration < trajectory.duration < 1.5 * optimum.duration
    # The jerk jumps at the law's knots: sample both sides of every knot besides ten times the grid.
    knots = trajectory._law.knots
    t = np.union1d(dense_times(trajectory), np.concatenate([knots, np.maximum(knots - 1e-12 * knots[-1], 0)]))
    used = worst(trajectory, limits, t)
    assert max(used.values()) <= 1 + TOLERANCE, used
    assert used["contact_jerk"] >= 1 - TOLERANCE, used
    end = trajectory.evaluate([trajectory.duration])[0]
    assert np.hypot(*(end - np.array(EXAMPLE["target"]))) < 1e-8


def test_a_composite_plan_rests_between_its_stages_and_keeps_the_limits():
    start = ballplate.ContactState(0.3, -0.2, 0.0, 0.0, 0.0)
    goal = ballplate.ContactState(-0.1, 0.25, 0.4, -0.3, 1.0)
    plan = ballplate.plan_between(start, goal, method="viviani", radius=0.2)
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm="box")
    trajectory = plan.fastest(limits, timing_grid=400)
    assert len(trajectory.junctions) == len(plan.stages) - 1
    assert np.abs(trajectory.evaluate(trajectory.junctions, 1)).max() < 1e-12
    t = np.linspace(0.0, trajectory.duration, 10_001)
    for order, name in ((1, "contact_speed"), (2, "contact_acceleration")):
        assert measured(trajectory, order, t, "box").max() <= getattr(limits, name) * (1 + TOLERANCE)
    end = trajectory.state([trajectory.duration])
    miss = np.hypot(end.u_a[0] - goal.u_a, end.v_a[0] - goal.v_a) / plan.radius
    assert miss < 1e-7


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_with_a_body_the_feedforward_keeps_its_limits_and_the_dynamics_reach_the_goal(method):
    # A solid hemisphere of 1 kg with a 1 kg load, slippery enough that friction binds.
    body = ballplate.Hemisphere(0.2, 1.0, 1.0, friction=0.05)
    limits = ballplate.Limits(contact_speed=0.5, contact_acceleration=5.0, contact_jerk=20.0)
    plan = paper_plan(method)
    optimum = plan.fastest(limits, timing_grid=400)
    # The kinematic optimum is too fast for the body.
    with pytest.raises(ballplate.ActuationLimit):
        optimum.actuation(body, dynamic=True)
    trajectory = plan.fastest(limits, body=body, timing_grid=400)
    profile = trajectory.profile
    assert profile.slow_down > 1 and profile.body_limit in ("face", "lift-off", "slip")
    assert trajectory.duration == pytest.approx(optimum.duration * profile.slow_down, rel=1e-12)
    # Every kinematic limit still holds along the slowed result.
    used = worst(trajectory, limits, np.linspace(0.0, trajectory.duration, 4001))
    assert max(used.values()) <= 1 + TOLERANCE, used
    act = trajectory.actuation(body, dynamic=True)
    sim = ballplate.roll_dynamics(body, act)
    assert sim.slip.sum() == 0 and sim.lift_off.sum() == 0 and sim.rim is None
    assert np.nanmax(sim.friction_ratio) <= body.friction
    # The contact point on the plane within 1e-6 R of the goal; the angles (the contact point on
    # the body and psi) within 1e-5 rad (measured: 1.7e-6 on the circle plan, 9.4e-7 on Viviani's).
    miss = sim.miss(trajectory.state([trajectory.duration]), body.radius)
    assert miss[2:4].max() < 1e-6 and miss.max() < 1e-5, miss
    # The least slow-down: 0.2 % faster, the feedforward breaks the body's limit.
    quicker = ballplate.fastest._slowed(optimum, profile.slow_down / (1 + 2e-3), "")
    with pytest.raises(ballplate.ActuationLimit):
        quicker.actuation(body, dynamic=True)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"contact_speed": -1.0}, "contact_speed"),
        ({"contact_speed": 0.0}, "contact_speed"),
        ({"contact_acceleration": math.nan}, "contact_acceleration"),
        ({"contact_speed": math.inf}, "contact_speed"),
        ({"contact_speed": 1.0, "contact_jerk": -2.0}, "contact_jerk"),
        ({"contact_jerk": 2.0}, "contact_jerk"),
        ({}, "limits"),
        ({"contact_speed": 1.0, "norm": "max"}, "norm"),
    ],
)
def test_bad_limits_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        ballplate.Limits(**kwargs)


@pytest.mark.parametrize(("grid", "name"), [(1, "timing_grid"), (3, "timing_grid"), (0, "timing_grid")])
def test_too_small_a_grid_names_the_argument(grid, name):
    # The circle plan of n = 4 steps has 8 smooth pieces, each of at least 2 intervals.
    with pytest.raises(ValueError, match=f"^{name}:"):
        paper_plan("circles").fastest(ballplate.Limits(contact_speed=1.0), timing_grid=grid)


def test_the_default_grid_resolves_a_long_viviani_plan():
    # A plan of 49 Viviani steps under a contact limit, which the old default of 1000 intervals (20
    # a step) does not resolve.
    plan = ballplate.plan((0.11085066153247371, -0.1090456465754132), 2.1448926885772, "auto", method="viviani",
                          radius=0.2, max_polar_angle=1.0)  # fmt: skip
    assert plan.n == 49
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2)
    trajectory = plan.fastest(limits)
    assert len(trajectory.profile.s) - 1 == ballplate.fastest.TIMING_GRID_PER_STEP * plan.n
    # Converged: doubling the grid changes the duration by less than 0.1 %.
    finer = plan.fastest(limits, timing_grid=2 * ballplate.fastest.TIMING_GRID_PER_STEP * plan.n)
    assert finer.duration <= trajectory.duration < 1.001 * finer.duration
    t = np.linspace(0.0, trajectory.duration, 200_001)
    assert max(worst(trajectory, limits, t).values()) <= 1 + TOLERANCE
    # On the old default, a constant s'' per interval barely follows the limits: the result is
    # refused, or kept within the limits but far from converged (on the edge between the two).
    try:
        coarse = plan.fastest(limits, timing_grid=1000)
    except ValueError as error:
        assert str(error).startswith("timing_grid: a constant s'' on each interval cannot follow")
    else:
        assert coarse.duration > 1.1 * trajectory.duration
        t = np.linspace(0.0, coarse.duration, 200_001)
        assert max(worst(coarse, limits, t).values()) <= 1 + TOLERANCE


def test_the_limits_hold_next_to_a_switch_on_a_coarse_grid():
    # The long Viviani plan on 2000 intervals (about 41 a step): intervals that switch from
    # accelerating to braking, where the verification fitted its parabolas through samples on
    # both sides of the switch and missed the acceleration's peak next to it (3.7e-5 over the
    # bound on the accelerating arc, the speed's 1.4e-5 on another).
    plan = ballplate.plan((0.11085066153247371, -0.1090456465754132), 2.1448926885772, "auto", method="viviani",
                          radius=0.2, max_polar_angle=1.0)  # fmt: skip
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm="box")
    trajectory = plan.fastest(limits, timing_grid=2000)
    assert max(worst(trajectory, limits, dense_times(trajectory, factor=100)).values()) <= 1 + TOLERANCE


@pytest.mark.parametrize(
    ("target", "psi", "per_step"),
    [
        # A switch 0.034 of the way into its interval: an arc too short for three samples.
        ((0.08030020665523807, -0.08310702541177728), -2.5505093756597654, 100),
        # A circle of radius 0.011 R, sharply bent on 40 intervals a step: the samples on both
        # sides of the acceleration's peak were 1.2e-3 below its bound, the peak 6.8e-4 above.
        ((0.057654027010453635, 0.005327148954958449), -3.0030127854466633, 40),
    ],
)
def test_the_limits_hold_where_the_samples_are_sparse(target, psi, per_step):
    plan = ballplate.plan(target, psi, n="auto", method="circles", radius=0.2)
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm="box")
    trajectory = plan.fastest(limits, timing_grid=per_step * plan.n)
    assert max(worst(trajectory, limits, dense_times(trajectory, factor=100)).values()) <= 1 + TOLERANCE


def test_a_jerk_limited_law_keeps_its_limits_between_its_samples():
    # A random circle plan under a jerk limit, where the jerk-limited law's slow-down, found on 11
    # samples a piece of the law, missed the jerk's peaks between them by 4.3e-5.
    plan = ballplate.plan((-0.1261072232691962, -0.26640574482611823), 2.8630571343094067, n="auto",
                          method="circles", radius=0.2)  # fmt: skip
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, contact_jerk=1.0)
    trajectory = plan.fastest(limits)
    assert max(worst(trajectory, limits, dense_times(trajectory, factor=20)).values()) <= 1 + TOLERANCE


def test_the_limits_must_be_limits():
    with pytest.raises(TypeError, match=r"^limits:"):
        paper_plan("viviani").fastest({"contact_speed": 1.0})  # type: ignore[arg-type]


# -- the peer ---------------------------------------------------------------------------------


def random_plans(count: int, seed: int = 16) -> list[ballplate.Plan]:
    rng = np.random.default_rng(seed)
    plans = []
    while len(plans) < count:
        method = ("circles", "viviani")[len(plans) % 2]
        target = rng.uniform(-0.6, 0.6, 2)
        try:
            plans.append(ballplate.plan(target, rng.uniform(-math.pi, math.pi), n="auto", method=method, radius=0.2))
        except ballplate.InfeasibleTarget:
            continue
    return plans


@pytest.mark.parametrize("which", range(20))
def test_a_limit_is_active_at_every_grid_point_of_random_plans(which):
    # In the box norm, whose maximum-velocity curve has kinks where the binding axis changes:
    # the hardest for the switches (measured before they kept their own arcs' rows: 2 % below
    # the limits on 43 intervals of random-1, 29 Viviani steps; 3 % on 64 of random-13).
    plan = random_plans(20)[which]
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm="box")
    trajectory = plan.fastest(limits)
    assert max(worst(trajectory, limits, dense_times(trajectory)).values()) <= 1 + TOLERANCE
    assert least_activity(trajectory, limits) >= 1 - TOLERANCE


@pytest.mark.parametrize("which", ["circles", "viviani", *(f"random-{k}" for k in range(20))])
def test_the_duration_is_within_half_a_percent_of_toppras(which):
    pytest.importorskip("toppra")
    from toppra_peer import plane_path, toppra_trajectory

    plan = paper_plan(which) if which in ("circles", "viviani") else random_plans(20)[int(which.split("-")[1])]
    v, a = 0.05, 0.2
    # A grid fine enough for the path: far targets take up to 35 steps, and on 1000 intervals
    # toppra's own result then breaks the limits between its grid points (measured on random-1,
    # 29 Viviani steps: speed by 30 %, acceleration by 325 %, and 4 % shorter than ours, which
    # keeps them; on 4000 intervals 0.85 % and 40 %, the durations within 0.5 %).
    grid = max(GRID, GRID_PER_STEP * plan.n)
    ours = plan.fastest(ballplate.Limits(contact_speed=v, contact_acceleration=a, norm="box"), timing_grid=grid)
    ss, points = plane_path(plan)
    theirs = toppra_trajectory(ss, points, v, a, grid)
    assert ours.duration == pytest.approx(theirs.duration, rel=5e-3)
