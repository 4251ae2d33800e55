"""The geodesic polygon families (issue 17): their plans in time stop at every vertex, under every
time law they have and in the fastest execution, and every feature takes them.

Vertices come from ``independent.polygon_vertices`` (the polygon's geometry), not from the code
under test.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ballplate
import independent
from ballplate._checks import CORNERED, METHODS
from ballplate.paper import EXAMPLE
from test_cli import run as cli_run

POLYGONS = ("triangle", "rectangle")

#: The paper's example brought within what n equal polygon steps reach (below pi R sin(pi / 12) =
#: 0.16 m for triangles, 1.82 R sin(pi / 12) = 0.094 m for rectangles, at R = 0.2).
NEAR = dict(target=(0.04, 0.06), psi=math.pi / 6, n=4, radius=0.2)

LIMITS = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2)


def near_plan(method: str) -> ballplate.Plan:
    return ballplate.plan(method=method, **NEAR)


def vertex_distance(plan: ballplate.Plan, state) -> np.ndarray:
    """The distance [m] of each contact point of ``state`` to the nearest vertex of the plan's
    polygon on the body."""
    vertices = plan.radius * np.array(
        independent.polygon_vertices(plan.method, plan.a, plan.b, plan.radius, plan.theta)
    )
    points = np.array([independent.chart_point(u, v, plan.radius) for u, v in zip(state.u_o, state.v_o, strict=True)])
    return np.linalg.norm(points[:, None, :] - vertices[None, :, :], axis=2).min(axis=1)


def test_the_registry_names_the_polygon_families_and_their_corners():
    assert set(POLYGONS) <= set(METHODS) and set(CORNERED) == set(POLYGONS)
    with pytest.raises(ValueError, match=r"^method: .*'triangle'.*'rectangle'"):
        ballplate.plan((0.04, 0.06), 0.5, 4, method="square", radius=0.2)


@pytest.mark.parametrize("method", POLYGONS)
def test_a_polygon_plan_has_only_the_laws_at_rest_at_its_vertices(method):
    assert ballplate.TIMINGS[method] == ("rest", "smooth")
    plan = near_plan(method)
    for timing in ("cubic", "quintic"):
        with pytest.raises(ValueError, match=rf"^timing: {method} plans have \('rest', 'smooth'\), not '{timing}'"):
            plan.trajectory(10.0, timing)
    # Unless told, a polygon plan's trajectory takes the minimum-jerk law, which rests at every
    # vertex; a smooth family's keeps the paper's quintic.
    assert plan.trajectory(10.0).timing == ballplate.DEFAULT_TIMING[method] == "rest"
    continuity = plan.trajectory(10.0).continuity()
    assert np.all(continuity.speed <= 1e-12 * continuity.scale[1])
    assert ballplate.plan(**EXAMPLE).trajectory(10.0).timing == "quintic"


@pytest.mark.parametrize("timing", ["rest", "smooth"])
@pytest.mark.parametrize("method", POLYGONS)
def test_every_time_law_of_a_polygon_comes_to_rest_at_every_vertex(method, timing):
    plan = near_plan(method)
    sides = len(independent.pieces(method, plan.a, plan.b, plan.radius, plan.theta))
    trajectory = plan.trajectory(20.0, timing)
    continuity = trajectory.continuity()
    # A junction between every two sides and every two steps: each is a vertex, where the contact
    # point rests (to the rounding of the speed's scale).
    assert len(trajectory.junctions) == plan.n * sides - 1
    assert np.all(continuity.speed <= 1e-12 * continuity.scale[1]), continuity.speed
    assert vertex_distance(plan, trajectory.state(trajectory.junctions)).max() < 1e-9
    # Between the vertices it moves; it ends at rest on the target.
    middle = 0.5 * (trajectory.junctions[:-1] + trajectory.junctions[1:])
    assert np.linalg.norm(trajectory.evaluate(middle, 1), axis=1).min() > 0
    end = trajectory.evaluate([trajectory.duration])[0]
    assert np.hypot(*(end - np.array(NEAR["target"]))) < 1e-8


@pytest.mark.parametrize("method", POLYGONS)
def test_the_fastest_trajectory_rests_at_every_vertex_and_keeps_its_limits(method):
    plan = near_plan(method)
    trajectory = plan.fastest(LIMITS, timing_grid=400)
    t = np.linspace(0.0, trajectory.duration, 20_001)
    for order, name in ((1, "contact_speed"), (2, "contact_acceleration")):
        used = np.linalg.norm(trajectory.evaluate(t, order), axis=1).max() / getattr(LIMITS, name)
        assert used <= 1 + 1e-6, (name, used)
    # The times where the contact point is at a vertex: every junction of the pieces, and there
    # the speed is 0.
    sides = len(independent.pieces(method, plan.a, plan.b, plan.radius, plan.theta))
    assert len(trajectory.junctions) == plan.n * sides - 1
    assert vertex_distance(plan, trajectory.state(trajectory.junctions)).max() < 1e-9
    speed = np.linalg.norm(trajectory.evaluate(trajectory.junctions, 1), axis=1)
    assert speed.max() <= 1e-9 * LIMITS.contact_speed, speed
    assert np.linalg.norm(trajectory.evaluate([0.0, trajectory.duration], 1)) < 1e-12
    end = trajectory.evaluate([trajectory.duration])[0]
    assert np.hypot(*(end - np.array(NEAR["target"]))) < 1e-8


@pytest.mark.parametrize("method", POLYGONS)
def test_the_step_map_is_the_independent_step(method):
    maps = ballplate.step_map(method, 0.2, grid=8)
    inside = np.flatnonzero(np.isfinite(maps.h.ravel()))
    assert len(inside) > 8
    for cell in inside[:: max(1, len(inside) // 6)]:
        a, b = maps.a.ravel()[cell], maps.b.ravel()[cell]
        u_a, v_a, psi = independent.roll(method, a, b, 0.2, 0.0, 1)
        assert maps.h.ravel()[cell] == pytest.approx(math.hypot(u_a, v_a), abs=1e-9)
        assert maps.eta.ravel()[cell] == pytest.approx(psi, abs=1e-9)


@pytest.mark.parametrize("method", POLYGONS)
def test_simulate_plan_between_and_the_body_curve_take_a_polygon(method):
    plan = near_plan(method)
    sim = ballplate.simulate(plan, samples_per_step=256)
    assert (sim.u_a[-1], sim.v_a[-1]) == pytest.approx(NEAR["target"], abs=1e-8)
    # Every side gets an RK4 step of its own, however short (a rectangle's short side is a 70th
    # of its perimeter here), and the samples add up; fewer steps than sides are refused.
    sides = len(plan.segments[1])
    assert ballplate.simulate(plan, samples_per_step=sides).phi.shape == (plan.n * sides + 1,)
    with pytest.raises(ValueError, match=r"^samples_per_step:"):
        ballplate.simulate(plan, samples_per_step=sides - 1)
    # The body curve through phi in [0, 4 pi] is the polygon's sides: at the pieces' starts, its
    # vertices.
    starts, _ = plan.segments
    body = plan.body_curve(starts)
    vertices = plan.radius * np.array(independent.polygon_vertices(method, plan.a, plan.b, plan.radius, plan.theta))
    assert np.allclose(body, vertices, atol=1e-14)
    start = ballplate.ContactState(0.1, -0.05, 0.0, 0.0, 0.2)
    goal = ballplate.ContactState(-0.1, 0.05, 0.05, 0.03, -0.3)
    composite = ballplate.plan_between(start, goal, method=method, radius=0.2)
    assert composite.residual < 1e-8 and independent.between_closure(composite) < 1e-8


@pytest.mark.parametrize("method", POLYGONS)
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(radius=-0.2), "radius"),
        (dict(radius=float("nan")), "radius"),
        (dict(n=0), "n"),
        (dict(psi=float("inf")), "psi"),
        (dict(max_polar_angle=2.0), "max_polar_angle"),
        (dict(target=(0.1,)), "target"),
    ],
)
def test_bad_input_to_a_polygon_plan_names_the_argument(method, kwargs, name):
    request = {**NEAR, **kwargs}
    with pytest.raises((ValueError, TypeError), match=rf"^{name}:"):
        ballplate.plan(method=method, **request)


@pytest.mark.parametrize("method", POLYGONS)
def test_execute_the_actuation_the_animation_dask_and_the_cli_take_a_polygon(method, tmp_path):
    start = ballplate.ContactState(0.1, -0.05, 0.0, 0.0, 0.2)
    goal = ballplate.ContactState(-0.1, 0.05, 0.05, 0.03, -0.3)
    assert ballplate.execute(start, goal, method=method, radius=0.2).position_error < 1e-9
    # The quasi-static and the dynamic load paths of a plan the load can hold (within the body's
    # own polar limit: the load stays on the face).
    body = ballplate.Hemisphere(0.2, 1.0, 1.0)
    plan = ballplate.plan(
        (0.01, 0.015), math.pi / 6, "auto", method=method, radius=0.2, max_polar_angle=body.max_polar_angle
    )
    trajectory = plan.trajectory(40.0, "rest")
    for dynamic in (False, True):
        actuation = trajectory.actuation(body, dynamic=dynamic)
        assert np.isfinite(actuation.evaluate(np.linspace(actuation.start, actuation.end, 101))).all()
    from ballplate.animate import animate

    pytest.importorskip("matplotlib")
    assert animate(near_plan(method), tmp_path / "roll.gif", frames_per_step=3).stat().st_size > 0
    from ballplate import plot

    plot.plane_path(near_plan(method))
    plot.body_path(near_plan(method))
    plot.velocity(near_plan(method).trajectory(20.0, "smooth"))
    plot.reachable(method, 0.2, ns=(1, 2))
    out = cli_run("plan", "--method", method, "--target", "0.04", "0.06", "--psi", str(math.pi / 6), "--n", "4",
                  "--radius", "0.2", "--json")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["method"] == method
    dask = pytest.importorskip("ballplate.dask")
    lazy = dask.step_map(method, 0.2, grid=16, chunks=8).compute()
    eager = ballplate.step_map(method, 0.2, grid=16)
    assert np.array_equal(lazy.h, eager.h, equal_nan=True) and np.array_equal(lazy.eta, eager.eta, equal_nan=True)
