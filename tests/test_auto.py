"""n = "auto", the polar limit, and the instant verdicts on infeasible requests."""

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ballplate
import independent
from ballplate._checks import METHODS
from test_planning import rolled_targets

SMALLEST = re.compile(r"smallest n that reaches it is (\d+)")


def _polar_angles(sim, radius):
    """Polar angles of the simulated body points, from the south pole."""
    return np.arccos(np.clip(-sim.body[:, 2] / radius, -1.0, 1.0))


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_auto_returns_the_smallest_feasible_n(method, data):
    # Feasible by construction: the target is where n random steps roll to.
    request = data.draw(rolled_targets(method))
    rolled_n = request.pop("n")
    p = ballplate.plan(n="auto", **request)
    assert 1 <= p.n <= rolled_n
    assert p.residual < 1e-8 and independent.closure(p) < 1e-8
    if p.n > 1:
        with pytest.raises(ballplate.InfeasibleTarget, match=f"smallest n that reaches it is {p.n}"):
            ballplate.plan(n=p.n - 1, **request)


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    radius=st.sampled_from([0.2, 1.0, 3.0]),
    distance=st.floats(0.1, 3.0),
    direction=st.floats(-math.pi, math.pi),
    psi=st.floats(-math.pi, math.pi),
    limit=st.floats(0.35, math.pi / 2),
)
def test_a_polar_limit_holds_at_every_simulated_body_point(method, radius, distance, direction, psi, limit):
    target = (distance * radius * math.cos(direction), distance * radius * math.sin(direction))
    try:
        p = ballplate.plan(target, psi, "auto", method=method, radius=radius, max_polar_angle=limit)
    except ballplate.InfeasibleTarget as error:
        # Only "no n up to 256" may stop auto; the image must then be too small for this target.
        assert "no n up to 256" in str(error)
        return
    assert p.max_polar_angle == limit and p.max_polar_angle_reached <= limit
    angles = _polar_angles(ballplate.simulate(p, samples_per_step=1024), radius)
    assert angles.max() <= limit + 1e-12
    # The curve's largest polar angle is where the samples peak (to the sampling's resolution).
    assert angles.max() == pytest.approx(p.max_polar_angle_reached, abs=2e-5)
    assert p.residual < 1e-8 and independent.closure(p) < 1e-8
    if p.n > 1:
        with pytest.raises(ballplate.InfeasibleTarget):
            ballplate.plan(target, psi, p.n - 1, method=method, radius=radius, max_polar_angle=limit)


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_a_tighter_limit_needs_more_steps(method):
    free = ballplate.plan((0.2, 0.3), math.pi / 6, "auto", method=method, radius=0.2)
    limited = ballplate.plan((0.2, 0.3), math.pi / 6, "auto", method=method, radius=0.2, max_polar_angle=0.6)
    assert limited.n > free.n and limited.max_polar_angle_reached <= 0.6 < free.max_polar_angle_reached


@pytest.mark.parametrize("method", ["circles", "viviani"])
@pytest.mark.parametrize(("target", "psi"), [((1e-5, 0.0), 1e-5), ((1e-4, 2e-4), 1e-4), ((0.0, 1e-3), 1e-3)])
def test_a_limit_the_free_plan_keeps_within_changes_nothing_reachable(method, target, psi):
    """Small corrections under a polar limit that the unlimited plan's curve already keeps: the
    same n must work (the viviani solve once had no start within 0.2 rad of the pole and called
    such targets infeasible), and any looser limit too."""
    free = ballplate.plan(target, psi, "auto", method=method, radius=0.2)
    for slack in (1.0, 1.5):
        limit = min(slack * free.max_polar_angle_reached + 1e-9, math.pi / 2)
        p = ballplate.plan(target, psi, free.n, method=method, radius=0.2, max_polar_angle=limit)
        assert p.max_polar_angle_reached <= limit
        assert independent.closure(p) < 1e-9


@pytest.mark.parametrize(
    "method, target, psi, n",
    [
        # The two requests of issue 8, then a turn too large for one step of either method.
        (method, *request)
        for method in ("circles", "viviani")
        for request in [
            ((20.0, 0.0), 0.3, 1),
            ((0.2, 0.3), 3.0, 2 if method == "viviani" else 1),
            ((0.5, -0.4), -2.0, 1),
        ]
    ],
)
def test_an_infeasible_request_names_the_smallest_n(method, target, psi, n):
    with pytest.raises(ballplate.InfeasibleTarget) as info:
        ballplate.plan(target, psi, n, method=method, radius=0.2)
    smallest = int(SMALLEST.search(str(info.value)).group(1))
    assert ballplate.plan(target, psi, "auto", method=method, radius=0.2).n == smallest
    assert ballplate.plan(target, psi, smallest, method=method, radius=0.2).residual < 1e-8
    if smallest - 1 not in (0, n):
        with pytest.raises(ballplate.InfeasibleTarget):
            ballplate.plan(target, psi, smallest - 1, method=method, radius=0.2)


@pytest.mark.parametrize("method", METHODS)
def test_beyond_every_n_the_error_says_how_far_one_step_goes(method):
    with pytest.raises(ballplate.InfeasibleTarget, match="no n up to 256") as info:
        ballplate.plan((200.0, 0.0), 0.3, "auto", method=method, radius=0.2)
    assert "one step moves at most h / R" in str(info.value)
    with pytest.raises(ballplate.InfeasibleTarget, match=r"max_polar_angle = 0.2"):
        ballplate.plan((1.0, 0.0), 0.0, "auto", method=method, radius=0.2, max_polar_angle=0.2)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("n", ["auto", 1, 5])
def test_no_motion_is_the_empty_plan(method, n):
    for psi in (0.0, 2 * math.pi, -4 * math.pi):
        p = ballplate.plan((0.0, 0.0), psi, n, method=method, radius=0.2)
        assert p.n == 0 and p.residual == 0.0 and p.max_polar_angle_reached == 0.0
        assert math.isnan(p.a) and math.isnan(p.h_step)
    with pytest.raises(ballplate.InfeasibleTarget, match="turn on the spot"):
        ballplate.plan((0.0, 0.0), 1.0, n, method=method, radius=0.2)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(max_polar_angle=0.0), ValueError),
        (dict(max_polar_angle=-0.1), ValueError),
        (dict(max_polar_angle=1.6), ValueError),
        (dict(max_polar_angle=float("nan")), ValueError),
        (dict(max_polar_angle="wide"), TypeError),
    ],
)
@pytest.mark.parametrize("method", METHODS)
def test_bad_limits_raise_naming_the_argument(kwargs, error, method):
    with pytest.raises(error, match=r"^max_polar_angle:"):
        ballplate.plan((0.2, 0.3), 0.5, 4, radius=0.2, method=method, **kwargs)


@pytest.mark.parametrize("n", ["many", "Auto", None])
@pytest.mark.parametrize("method", METHODS)
def test_bad_n_raises_naming_the_argument(n, method):
    with pytest.raises((ValueError, TypeError), match=r"^n:"):
        ballplate.plan((0.2, 0.3), 0.5, n, radius=0.2, method=method)
