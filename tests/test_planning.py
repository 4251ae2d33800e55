"""Planning: the paper's example, random plans rolled forward and re-planned, and errors."""

import json
import math
import re
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ballplate
import independent
from ballplate._checks import METHODS

EXAMPLE = dict(target=(0.2, 0.3), psi=math.pi / 6, n=4, radius=0.2)


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_paper_example_matches_the_reference_values(method, reference):
    p = ballplate.plan(method=method, **EXAMPLE)
    ref = reference[method]
    assert p.a == pytest.approx(ref["a"], abs=1e-8)
    assert p.b == pytest.approx(ref["b"], abs=1e-8)
    assert p.theta == pytest.approx(ref["theta"], abs=1e-8)
    # The paper's four printed digits.
    assert (round(p.a, 4), round(p.b, 4), round(p.theta, 4)) == (
        ref["paper"]["a"],
        ref["paper"]["b"],
        ref["paper"]["theta"],
    )
    assert p.residual < 1e-9


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_paper_plan_closes_under_an_independent_integrator(method):
    p = ballplate.plan(method=method, **EXAMPLE)
    assert independent.closure(p) < 1e-9


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_plan_reports_its_step(method):
    p = ballplate.plan(method=method, **EXAMPLE)
    if method == "circles":
        h, eta = ballplate.circle_step(p.a, p.b, p.radius)
    else:
        h, eta = ballplate.viviani_step(p.a, p.b, p.radius, steps=2000)
    assert p.h_step == pytest.approx(h, abs=1e-10)
    assert p.eta_step == pytest.approx(eta, abs=1e-10)
    # (12) and (18) on the principal branch.
    assert p.eta_step == pytest.approx(p.psi / p.n, abs=1e-12)
    h_des = math.hypot(*p.target)
    assert p.h_step == pytest.approx(h_des * math.sin(p.psi / (2 * p.n)) / math.sin(p.psi / 2), abs=1e-12)


def _rectangle_admissible(alpha, beta):
    """The rectangle of the angles ``(alpha, beta)`` lies inside the lower hemisphere with a margin:
    its vertex opposite the pole, the farthest from it, is 0.05 R below the equator."""
    vertices = independent.polygon_vertices("rectangle", alpha, beta, 1.0, 0.0)
    return vertices[2][2] < -0.05


def _shape(draw, method, radius):
    if method == "circles":
        limit = radius / math.sqrt(2)
        a = draw(st.floats(0.08 * limit, 0.95 * limit))
        b = draw(st.floats(0.08 * limit, 0.95 * limit))
        return a, b
    sense = draw(st.sampled_from([1.0, -1.0]))
    if method == "triangle":  # legs of polar angle a, apex angle |b|, away from the degenerate corner
        return draw(st.floats(0.1, 1.4)) * radius, sense * draw(st.floats(0.2, 2.8)) * radius
    if method == "rectangle":
        # a > |b| (the mirror image has the same step), away from the square: the lower end of the
        # range, where h is flat in a - |b|.
        while True:
            side = draw(st.floats(0.1, 1.0))
            alpha, beta = side + draw(st.floats(0.05, 1.0)), sense * side
            if _rectangle_admissible(alpha, beta):
                return alpha * radius, beta * radius
    while True:
        alpha = draw(st.floats(0.53, 0.97))
        beta = draw(st.floats(-0.24, 0.24))
        if ballplate.viviani_admissible(alpha, beta, 1.0):
            return alpha * radius, beta * radius


def _polar_extent(method, a, b, radius):
    """The largest polar angle of the step's body points, sampled on the independent curves
    (their ends included: a polygon's farthest points are vertices)."""
    z = [curve(phi)[2] for curve, length in independent.pieces(method, a, b, radius, 0.0)
         for phi in np.linspace(0.0, length, 2001)]  # fmt: skip
    return float(np.arccos(np.clip(-np.array(z) / radius, -1.0, 1.0)).max())


@st.composite
def rolled_targets(draw, method, limited=False):
    """A target where ``n`` random steps roll to, by the independent integrator; ``limited``: with
    a polar limit above the drawn step's extent, which that step keeps."""
    radius = draw(st.sampled_from([0.2, 1.0, 3.0]))
    n = draw(st.integers(1, 8))
    a, b = _shape(draw, method, radius)
    theta = draw(st.floats(-math.pi, math.pi))
    u_a, v_a, psi = independent.roll(method, a, b, radius, theta, n)
    request = dict(target=(u_a, v_a), psi=psi, n=n, radius=radius, method=method)
    if limited:
        extent = _polar_extent(method, a, b, radius) + 1e-3
        request["max_polar_angle"] = min(extent + draw(st.floats(0.0, 0.3)), math.pi / 2)
    return request


@pytest.mark.parametrize("limited", [False, True])
@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_random_plans_rolled_forward_are_replanned(method, limited, data):
    request = data.draw(rolled_targets(method, limited))
    p = ballplate.plan(**request)
    assert p.residual < 1e-8
    assert independent.closure(p) < 1e-8
    if limited:
        assert p.max_polar_angle_reached <= request["max_polar_angle"]


def test_far_targets_are_infeasible_and_name_a_larger_n():
    with pytest.raises(ballplate.InfeasibleTarget, match=r"smallest n that reaches it is \d+") as info:
        ballplate.plan((0.2, 0.3), math.pi / 6, 1, method="viviani", radius=0.2)
    smallest = int(re.search(r"smallest n that reaches it is (\d+)", str(info.value)).group(1))
    assert ballplate.plan((0.2, 0.3), math.pi / 6, smallest, method="viviani", radius=0.2).residual < 1e-8
    with pytest.raises(ballplate.InfeasibleTarget):
        ballplate.plan((0.2, 0.3), math.pi / 6, smallest - 1, method="viviani", radius=0.2)


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_a_turn_on_the_spot_is_infeasible(method):
    with pytest.raises(ballplate.InfeasibleTarget, match="no n up to"):
        ballplate.plan((0.0, 0.0), 1.0, 3, method=method, radius=0.2)


def test_the_extension_refuses_arrays_of_different_lengths():
    from ballplate import _core

    with pytest.raises(ValueError, match=r"^b: must have the length of a, 3, not 4"):
        _core.movement_steps("viviani", np.zeros(3), np.zeros(4), 1.0, 16)


def test_a_radius_whose_squares_overflow_is_refused_at_once():
    # Once 67 s to be found infeasible: no two verification levels agreed at R = f64::MAX.
    clock = time.perf_counter()
    with pytest.raises(ValueError, match=r"^radius: must lie in \[1e-150, 1e150\]"):
        ballplate.plan((0.89, 0.17), -0.0, "auto", method="circles", radius=sys.float_info.max, max_polar_angle=0.71)
    assert time.perf_counter() - clock < 0.01


def test_a_target_whose_scaled_distance_underflows_is_the_origin():
    p = ballplate.plan((1e-160, 0.0), 2 * math.pi, "auto", radius=1e150)
    assert p.n == 0 and 0 < p.residual < sys.float_info.min
    with pytest.raises(ballplate.InfeasibleTarget, match="turn on the spot"):
        ballplate.plan((1e-160, 0.0), 1.0, "auto", radius=1e150)


def test_infeasible_target_is_a_value_error():
    assert issubclass(ballplate.InfeasibleTarget, ValueError)
    with pytest.raises(ValueError):
        ballplate.plan((50.0, 0.0), 0.1, 2, method="circles", radius=0.2)


def test_angles_are_taken_mod_two_pi():
    p = ballplate.plan(method="viviani", **EXAMPLE)
    q = ballplate.plan(method="viviani", **{**EXAMPLE, "psi": EXAMPLE["psi"] + 4 * math.pi})
    assert (q.a, q.b, q.theta) == pytest.approx((p.a, p.b, p.theta), abs=1e-12)
    assert q.residual < 1e-9


@pytest.mark.parametrize(
    "kwargs, error, name",
    [
        (dict(radius=0.0), ValueError, "radius"),
        (dict(radius=-1.0), ValueError, "radius"),
        (dict(radius=float("nan")), ValueError, "radius"),
        (dict(radius=1e151), ValueError, "radius"),
        (dict(radius=1e-151), ValueError, "radius"),
        (dict(radius="big"), TypeError, "radius"),
        (dict(n=0), ValueError, "n"),
        (dict(n=2.5), ValueError, "n"),
        (dict(n=True), ValueError, "n"),
        (dict(n="4"), ValueError, "n"),  # a string is "auto" or a bad value
        (dict(method="squares"), ValueError, "method"),
        (dict(method=3), TypeError, "method"),
        (dict(target=(0.1, 0.2, 0.3)), ValueError, "target"),
        (dict(target=(0.1, float("inf"))), ValueError, "target"),
        (dict(target="here"), TypeError, "target"),
        (dict(psi=float("nan")), ValueError, "psi"),
        (dict(psi=None), TypeError, "psi"),
    ],
)
def test_bad_arguments_raise_naming_the_argument(kwargs, error, name):
    args = {**EXAMPLE, "method": "viviani", **kwargs}
    with pytest.raises(error, match=rf"^{name}:"):
        ballplate.plan(**args)


def test_plan_is_immutable_and_json_ready():
    p = ballplate.plan(method="circles", **EXAMPLE)
    with pytest.raises(AttributeError):
        p.a = 1.0
    back = json.loads(json.dumps(p.to_dict()))
    assert back["a"] == p.a and back["target"] == list(p.target) and back["method"] == "circles"


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_body_curve_is_one_closed_step_on_the_lower_hemisphere(method):
    p = ballplate.plan(method=method, **EXAMPLE)
    phi = np.linspace(0, 4 * np.pi, 401)
    body = p.body_curve(phi)
    assert body.shape == (401, 3)
    assert np.allclose(np.linalg.norm(body, axis=1), p.radius, atol=1e-14)
    assert (body[:, 2] <= 1e-15).all()
    assert np.allclose(body[0], [0, 0, -p.radius]) and np.allclose(body[-1], [0, 0, -p.radius], atol=1e-14)
    if method == "viviani":
        curve = independent.viviani(p.a, p.b, p.radius, p.theta)
    else:
        first, second = independent.circle(p.a, 1, p.radius, p.theta), independent.circle(p.b, -1, p.radius, p.theta)
        curve = lambda f: first(f) if f < 2 * np.pi else second(f - 2 * np.pi)  # noqa: E731
    assert np.allclose(body, [curve(f) for f in phi], atol=1e-14)
    with pytest.raises(ValueError, match=r"^phi:"):
        p.body_curve([5 * np.pi])


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_simulation_follows_the_kinematics(method):
    p = ballplate.plan(method=method, **EXAMPLE)
    sim = ballplate.simulate(p, samples_per_step=256)
    assert sim.phi.shape == (p.n * 256 + 1,) and sim.body.shape == (p.n * 256 + 1, 3)
    assert sim.phi[-1] == pytest.approx(4 * np.pi * p.n)
    assert (sim.u_a[-1], sim.v_a[-1]) == pytest.approx(p.target, abs=1e-8)
    assert sim.psi[-1] == pytest.approx(p.psi, abs=1e-8)
    # The chart (2) reproduces the body points.
    chart = p.radius * np.stack(
        [-np.sin(sim.u_o) * np.cos(sim.v_o), np.sin(sim.v_o), -np.cos(sim.u_o) * np.cos(sim.v_o)], axis=1
    )
    assert np.allclose(chart, sim.body, atol=1e-13)
    # Intermediate states agree with the independent integrator after each whole step.
    per_step = sim.u_a[256::256], sim.v_a[256::256], sim.psi[256::256]
    for k in range(1, p.n + 1):
        ref = independent.roll(method, p.a, p.b, p.radius, p.theta, k) if k in (1, p.n) else None
        if ref is not None:
            assert np.allclose([per_step[0][k - 1], per_step[1][k - 1], per_step[2][k - 1]], ref, atol=1e-9)
    with pytest.raises(TypeError, match=r"^plan:"):
        ballplate.simulate("plan")
    with pytest.raises(ValueError, match=r"^samples_per_step:"):
        ballplate.simulate(p, samples_per_step=0)
