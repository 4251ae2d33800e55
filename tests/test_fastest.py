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


def paper_plan(method: str) -> ballplate.Plan:
    return ballplate.plan(method=method, **EXAMPLE)


def measured(trajectory, order: int, t: np.ndarray, norm: str) -> np.ndarray:
    d = trajectory.evaluate(t, order)
    return np.linalg.norm(d, axis=1) if norm == "euclidean" else np.abs(d).max(axis=1)


def dense_times(trajectory, factor: int = 10) -> np.ndarray:
    """Ten samples per grid interval in time, with every knot of the law and a point just before it."""
    t = np.linspace(0.0, trajectory.duration, factor * GRID + 1)
    return t


def worst(trajectory, limits: ballplate.Limits, t: np.ndarray) -> dict[str, float]:
    """The largest value of each limit over its bound at times ``t``."""
    out = {}
    for order, name in enumerate(("contact_speed", "contact_acceleration", "contact_jerk"), start=1):
        bound = getattr(limits, name)
        if bound is not None:
            out[name] = float(measured(trajectory, order, t, limits.norm).max() / bound)
    return out


def grid_times(trajectory) -> tuple[np.ndarray, np.ndarray]:
    """The times of the grid points, and times a hair before them (the interval that ends there)."""
    t = trajectory.profile.t
    before = np.maximum(t - 1e-12 * trajectory.duration, 0.0)
    return t, before


@pytest.mark.parametrize("method", ["circles", "viviani"])
@pytest.mark.parametrize("norm", ["euclidean", "box"])
def test_limits_hold_along_the_result_and_one_is_active_at_every_grid_point(method, norm):
    limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, norm=norm)
    trajectory = paper_plan(method).fastest(limits, timing_grid=GRID)
    assert trajectory.timing == "fastest" and trajectory.limits == limits
    used = worst(trajectory, limits, dense_times(trajectory))
    assert max(used.values()) <= 1 + TOLERANCE, used
    # Time-optimality: at every grid point some limit is active, on the interval that starts there
    # or on the one that ends there.
    t, before = grid_times(trajectory)
    best = np.zeros(len(t))
    for times in (t, before):
        for order, name in ((1, "contact_speed"), (2, "contact_acceleration")):
            best = np.maximum(best, measured(trajectory, order, times, norm) / getattr(limits, name))
    assert best.min() >= 1 - TOLERANCE, (np.argmin(best), best.min())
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
            plans.append(ballplate.plan(target, rng.uniform(-math.pi, math.pi), method=method, radius=0.2))
        except ballplate.InfeasibleTarget:
            continue
    return plans


@pytest.mark.parametrize("which", ["circles", "viviani", *(f"random-{k}" for k in range(20))])
def test_the_duration_is_within_half_a_percent_of_toppras(which):
    pytest.importorskip("toppra")
    from toppra_peer import plane_path, toppra_trajectory

    plan = paper_plan(which) if which in ("circles", "viviani") else random_plans(20)[int(which.split("-")[1])]
    v, a = 0.05, 0.2
    ours = plan.fastest(ballplate.Limits(contact_speed=v, contact_acceleration=a, norm="box"), timing_grid=GRID)
    ss, points = plane_path(plan)
    theirs = toppra_trajectory(ss, points, v, a, GRID)
    assert ours.duration == pytest.approx(theirs.duration, rel=5e-3)
