"""One movement step over arrays: closed forms, symmetries, NaN outside the admissible region."""

import math

import numpy as np
import pytest

import ballplate
import independent


def test_circle_step_broadcasts_and_is_nan_off_the_hemisphere():
    a = np.array([[0.02], [0.08], [0.2]])
    b = np.array([0.01, 0.05, 0.075, 0.15])
    h, eta = ballplate.circle_step(a, b, 0.2)
    assert h.shape == eta.shape == (3, 4)
    limit = 0.2 / math.sqrt(2)
    off = (a >= limit) | (b >= limit)
    assert np.isnan(h[off]).all() and np.isfinite(h[~off]).all()
    assert np.isnan(ballplate.circle_step(-0.01, 0.05, 0.2)[0])


def test_circle_step_matches_independent_integration():
    a, b, radius = 0.0846, 0.0751, 0.2
    h, eta = ballplate.circle_step(a, b, radius)
    u_a, v_a, psi = independent.roll("circles", a, b, radius, 0.0, 1)
    assert h == pytest.approx(math.hypot(u_a, v_a), abs=1e-11)
    assert eta == pytest.approx(psi, abs=1e-11)


def test_viviani_step_reference_values(reference):
    for ref in reference["viviani_steps"]:
        h, eta = ballplate.viviani_step(ref["a"], ref["b"], ref["radius"], steps=2000)
        assert h / ref["radius"] == pytest.approx(ref["h_over_R"], abs=1e-10)
        assert eta == pytest.approx(ref["eta"], abs=1e-10)


def test_viviani_step_matches_independent_integration():
    a, b, radius = 0.7, 0.05, 1.0
    h, eta = ballplate.viviani_step(a, b, radius, steps=2000)
    u_a, v_a, psi = independent.roll("viviani", a, b, radius, 0.0, 1)
    assert h == pytest.approx(math.hypot(u_a, v_a), abs=1e-10)
    assert eta == pytest.approx(psi, abs=1e-10)


def test_viviani_step_symmetries():
    a = np.linspace(0.56, 0.94, 9)[:, None]
    b = np.linspace(0.01, 0.2, 7)[None, :]
    h_plus, eta_plus = ballplate.viviani_step(a, b, 1.0)
    h_minus, eta_minus = ballplate.viviani_step(a, -b, 1.0)
    assert np.array_equal(np.isnan(h_plus), np.isnan(h_minus))
    ok = ~np.isnan(h_plus)
    assert ok.sum() > 20
    assert np.allclose(h_plus[ok], h_minus[ok], atol=1e-13)
    assert np.allclose(eta_plus[ok], -eta_minus[ok], atol=1e-13)


def test_viviani_step_is_nan_outside_the_admissible_region():
    a, b = np.meshgrid(np.linspace(0.3, 1.1, 41), np.linspace(-0.4, 0.4, 41), indexing="ij")
    mask = ballplate.viviani_admissible(a, b, 1.0)
    h, eta = ballplate.viviani_step(a, b, 1.0, steps=64)
    assert np.array_equal(np.isnan(h), ~mask) and np.array_equal(np.isnan(eta), ~mask)
    # (35)-(37) written out independently.
    eq35 = (0.5 < a) & (a < 1) & (abs(b) < 1 - a) & (abs(b) < a - 0.5)
    eq36 = 3 * b + 2 * a - 4 * b**2 - 6 * a * b - 2 * a**2 > 0
    eq37 = 3 * b - 2 * a + 4 * b**2 - 6 * a * b + 2 * a**2 < 0
    assert np.array_equal(mask, eq35 & eq36 & eq37)
    assert ballplate.viviani_admissible(0.15, 0.01, 0.2) and not ballplate.viviani_admissible(0.15, 0.06, 0.2)


def test_scalars_in_scalars_out():
    h, eta = ballplate.viviani_step(0.15, 0.01, 0.2)
    assert isinstance(h, float) and isinstance(eta, float)


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_step_map_grid(method):
    m = ballplate.step_map(method, radius=0.2, grid=16, steps=128)
    assert m.a.shape == m.b.shape == m.h.shape == m.eta.shape == (16, 16)
    assert np.all(np.diff(m.a[:, 0]) > 0) and np.all(np.diff(m.b[0, :]) > 0)
    finite = np.isfinite(m.h)
    assert finite.any()
    if method == "viviani":
        assert np.array_equal(finite, ballplate.viviani_admissible(m.a, m.b, 0.2))
    else:
        assert finite.all()


@pytest.mark.parametrize(
    "call, error, name",
    [
        (lambda: ballplate.viviani_step(0.15, 0.01, 0.0), ValueError, "radius"),
        (lambda: ballplate.viviani_step(0.15, 0.01, 0.2, steps=0), ValueError, "steps"),
        (lambda: ballplate.viviani_step("a", 0.01, 0.2), TypeError, "a"),
        (lambda: ballplate.circle_step(0.1, 0.1, -2), ValueError, "radius"),
        (lambda: ballplate.step_map("ovals"), ValueError, "method"),
        (lambda: ballplate.step_map("viviani", grid=1), ValueError, "grid"),
    ],
)
def test_bad_arguments(call, error, name):
    with pytest.raises(error, match=rf"^{name}:"):
        call()


def test_mismatched_shapes_are_an_error():
    with pytest.raises(ValueError):
        ballplate.viviani_step(np.zeros(3), np.zeros(4), 1.0)
