"""Reachable sets: boundary points are feasible just inside and infeasible just outside, by plan."""

import math

import numpy as np
import pytest

import ballplate
from ballplate._checks import METHODS

RADIUS = 0.2


def _target(h_over_r, rng):
    direction = rng.uniform(-math.pi, math.pi)
    h = h_over_r * RADIUS
    return (h * math.cos(direction), h * math.sin(direction))


def _feasible(target, psi, n, method, limit):
    try:
        ballplate.plan(target, psi, n, method=method, radius=RADIUS, max_polar_angle=limit)
    except ballplate.InfeasibleTarget:
        return False
    return True


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("n, limit", [(1, None), (3, None), (8, None), (4, 0.9)])
def test_boundary_points_are_feasible_inside_and_infeasible_outside(method, n, limit):
    rng = np.random.default_rng(n + (0 if limit is None else 100))
    reach = ballplate.reachable(method, RADIUS, n, max_polar_angle=limit)
    assert reach.lower.shape == reach.upper.shape == (len(reach.branch), len(reach.psi))
    checked = 0
    for _ in range(200):
        if checked >= 6:
            break
        k, j = rng.integers(len(reach.branch)), rng.integers(len(reach.psi))
        side = rng.integers(2)
        bound = (reach.lower, reach.upper)[side][k, j]
        if not np.isfinite(bound) or bound < 1e-3:
            continue
        psi = reach.psi[j]
        # Outward is up on the upper bound and down on the lower one. The upper bound of circles
        # without a limit has a = R / sqrt(2): the circle touches the equator, where (40)-(42)
        # grow like 1 / cos v_o near the chart's poles and the verification needs a margin.
        outward = 1.0 if side else -1.0
        margin = 1e-2 if (method, limit, side) == ("circles", None, 1) else 2e-3
        inside, outside = bound * (1 - margin * outward), bound * (1 + 2e-3 * outward)
        if ballplate.reachable_mask(outside * RADIUS, psi, method, RADIUS, n, limit):
            continue  # another branch covers the point: not on the boundary of the union
        assert ballplate.reachable_mask(inside * RADIUS, psi, method, RADIUS, n, limit)
        assert _feasible(_target(inside, rng), psi, n, method, limit), (k, psi, bound, side)
        assert not _feasible(_target(outside, rng), psi, n, method, limit), (k, psi, bound, side)
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("method", METHODS)
def test_the_mask_agrees_with_plan(method):
    rng = np.random.default_rng(3)
    h = rng.uniform(0.0, 3.0, 40)
    psi = rng.uniform(-math.pi, math.pi, 40)
    mask = ballplate.reachable_mask(h * RADIUS, psi, method, RADIUS, 4)
    assert mask.shape == (40,) and mask.any() and not mask.all()
    for hi, pi, mi in zip(h, psi, mask, strict=True):
        assert _feasible(_target(hi, rng), pi, 4, method, None) == mi, (hi, pi)


def test_mask_broadcasts_and_keeps_undefined_points_out():
    mask = ballplate.reachable_mask(np.array([[0.05], [0.1], [np.nan]]), np.array([0.0, 0.1]), "viviani", RADIUS, 2)
    assert mask.shape == (3, 2) and not mask[2].any() and mask[0].all()
    with pytest.raises(ValueError, match=r"^psi_des:"):
        ballplate.reachable_mask(np.zeros(3), np.zeros(2), "viviani", RADIUS, 2)
    with pytest.raises(ValueError, match=r"^n:"):
        ballplate.reachable("viviani", RADIUS, 0)


def test_plot_draws_every_set():
    import matplotlib

    matplotlib.use("Agg")
    from ballplate import plot

    ax = plot.reachable("viviani", RADIUS, ns=(1, 2))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["n = 2", "n = 1"]
    with pytest.raises(ValueError, match=r"^ns:"):
        plot.reachable("viviani", RADIUS, ns=(0,))
