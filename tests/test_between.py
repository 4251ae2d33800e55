"""Plans between two contact states (issue 8, part 1): geodesic, parking, geodesic.

Every plan's residual is checked against ``tests/independent.py``, which integrates (3)-(5) with
SciPy along great-circle arcs and the plan's movement steps and shares nothing with the library.
"""

from __future__ import annotations

import json
import math

import matplotlib
import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

import ballplate
import independent
from ballplate import ContactState, Geodesic, InfeasibleTarget, Plan, plan_between

matplotlib.use("Agg")


def _state(polar: float, azimuth: float, u_a: float, v_a: float, psi: float) -> ContactState:
    """The state whose contact point has this polar angle and azimuth about the south pole: with
    ``c / R = (sin g cos l, sin g sin l, -cos g)`` and (2), ``v_o = asin(sin g sin l)`` and
    ``u_o = atan2(-sin g cos l, cos g)``."""
    v_o = math.asin(math.sin(polar) * math.sin(azimuth))
    u_o = math.atan2(-math.sin(polar) * math.cos(azimuth), math.cos(polar))
    return ContactState(u_o, v_o, u_a, v_a, psi)


#: Polar angles of random states, as fractions of the limit (at least 1 rad): the pole itself,
#: anywhere, and tiny ones, on both sides of 1e-12 rad, below which a geodesic is left out. A plan
#: from 6e-9 rad once missed the independent check by 0.96: `ContactState.polar_angle` rounded such
#: an angle to 0, and with it the stage's direction (`Geodesic.toward_pole`).
polar_fractions = st.just(0.0) | st.floats(0.0, 1.0) | st.floats(1e-14, 1e-6)


def states(radius: float, limit: float):
    return st.builds(
        _state,
        polar_fractions.map(lambda fraction: fraction * limit),
        st.floats(-math.pi, math.pi),
        st.floats(-2 * radius, 2 * radius),
        st.floats(-2 * radius, 2 * radius),
        st.floats(-math.pi, math.pi),
    )


@st.composite
def requests(draw):
    radius = draw(st.sampled_from([0.2, 1.0, 3.0]))
    method = draw(st.sampled_from(["viviani", "circles"]))
    limit = draw(st.sampled_from([None, 1.0]))
    bound = 1.4 if limit is None else limit
    return method, radius, limit, draw(states(radius, bound)), draw(states(radius, bound))


def _turn(angle) -> np.ndarray:
    """An angle difference mod 2 pi, in [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _reaches(composite, goal) -> None:
    assert composite.residual < 1e-8
    assert independent.between_closure(composite) < 1e-8


@settings(max_examples=24, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(requests())
def test_random_states_reach_the_goal_or_are_infeasible_with_a_reason(request):
    """Either the plan reaches the goal (residual < 1e-8, confirmed by the independent integration),
    or plan_between raises InfeasibleTarget naming the parking stage and why; where it names a
    smallest n, that n reaches the goal."""
    method, radius, limit, start, goal = request
    note(f"{method} R={radius} limit={limit} start={start} goal={goal}")
    try:
        composite = plan_between(start, goal, method=method, radius=radius, n=8, max_polar_angle=limit)
    except InfeasibleTarget as error:
        event("infeasible with n = 8")
        message = str(error)
        assert "parking stage" in message
        named = [int(word) for word in message.split("smallest n that reaches it is ")[1:2]]
        if named:
            composite = plan_between(start, goal, method=method, radius=radius, n=named[0], max_polar_angle=limit)
            _reaches(composite, goal)
        return
    event("reaches the goal")
    _reaches(composite, goal)
    assert composite.start == start and composite.goal == goal
    if limit is not None and composite.stages:  # (no stages: start = goal, nothing moves)
        sim = ballplate.simulate(composite, 256)
        polar = np.arccos(np.clip(-sim.body[:, 2] / radius, -1, 1))
        assert polar.max() <= limit + 1e-9


def test_the_paper_example_from_pole_to_pole_is_the_paper_plan():
    """Both states at the pole: the plan is the parking stage alone, the paper's plan (reference
    values of CONVENTIONS.md)."""
    start = ContactState(0.0, 0.0, 0.0, 0.0, 0.0)
    goal = ContactState(0.0, 0.0, 0.2, 0.3, math.pi / 6)
    composite = plan_between(start, goal, method="viviani", radius=0.2, n=4)
    (parking,) = composite.stages
    assert isinstance(parking, Plan)
    assert abs(parking.a - 0.149498926496) < 1e-8 and abs(parking.b - 0.007168909945) < 1e-8
    assert abs(parking.theta + 0.149121459299) < 1e-8
    _reaches(composite, goal)


def test_the_first_stage_ends_where_the_independent_integration_of_its_arc_ends():
    """The closed form of a geodesic stage (the junction after it) against DOP853 along the arc."""
    for radius, start in [
        (0.2, ContactState(0.5, -0.4, 0.1, 0.2, 1.0)),
        (3.0, ContactState(-1.2, 0.3, -1.0, 2.0, -2.5)),
    ]:
        goal = ContactState(0.0, 0.0, 0.4 * radius, -0.3 * radius, 0.5)
        composite = plan_between(start, goal, method="circles", radius=radius, n="auto")
        first = composite.stages[0]
        assert isinstance(first, Geodesic) and first.toward_pole
        curve = independent.great_circle(
            independent.chart_point(start.u_o, start.v_o, radius), np.array([0, 0, -radius])
        )
        u_a, v_a, psi = independent.roll_from([start.u_a, start.v_a, start.psi], [curve], radius)
        end = composite.starts[1]
        assert math.hypot(end.u_a - u_a, end.v_a - v_a) / radius < 1e-10 and abs(end.psi - psi) < 1e-10
        assert end.u_o == 0.0 and end.v_o == 0.0
        # Rolled without slipping: the plane segment is as long as the arc.
        assert abs(math.hypot(end.u_a - start.u_a, end.v_a - start.v_a) - first.length) < 1e-14 * radius
        assert abs(first.polar_angle - start.polar_angle) < 1e-14


def test_out_and_back_needs_no_parking():
    """Goal = start: the two geodesics undo each other and the parking stage is left out."""
    start = ContactState(0.4, -0.3, 0.05, -0.1, 0.7)
    composite = plan_between(start, start, radius=0.2)
    assert [type(s) for s in composite.stages] == [Geodesic, Geodesic]
    assert composite.parking is None
    _reaches(composite, start)


def test_start_at_the_pole_leaves_the_first_stage_out():
    start = ContactState(0.0, 0.0, 0.0, 0.0, 0.0)
    goal = ContactState(0.3, 0.2, 0.1, 0.1, -0.4)
    composite = plan_between(start, goal, method="circles", radius=1.0, n=4)
    assert [type(s) for s in composite.stages] == [Plan, Geodesic]
    _reaches(composite, goal)


def test_a_turn_on_the_spot_is_infeasible_with_its_reason():
    """Pole to pole, the same plane point, another psi: the parking stage is a turn on the spot."""
    with pytest.raises(InfeasibleTarget, match=r"parking stage.*turn on the spot"):
        plan_between((0, 0, 0.1, 0.1, 0.0), (0, 0, 0.1, 0.1, 1.0), radius=0.2)


def test_a_far_goal_is_infeasible_with_small_n_and_names_the_n_that_reaches_it():
    start, goal = (0.2, 0.1, 0.0, 0.0, 0.0), (-0.1, 0.3, 3.0, 1.0, 0.5)
    with pytest.raises(InfeasibleTarget, match="smallest n that reaches it is") as error:
        plan_between(start, goal, method="viviani", radius=0.2, n=1)
    n = int(str(error.value).split("smallest n that reaches it is ")[1].split()[0].rstrip(";."))
    composite = plan_between(start, goal, method="viviani", radius=0.2, n=n)
    _reaches(composite, ContactState(*goal))


@pytest.mark.parametrize(
    ("start", "goal", "limit", "name"),
    [
        ((1.6, 0.0, 0, 0, 0), (0, 0, 0, 0, 0), None, "start"),
        ((0, 0, 0, 0, 0), (0.3, -1.58, 0, 0, 0), None, "goal"),
        ((0.5, 0.5, 0, 0, 0), (0, 0, 0, 0, 0), 0.5, "start"),
        ((0, 0, 0, 0, 0), (0.0, 0.9, 0, 0, 0), 0.8, "goal"),
        ((0, 0, 0, 0, math.nan), (0, 0, 0, 0, 0), None, "start"),
        ((0, 0, 0, 0), (0, 0, 0, 0, 0), None, "start"),
        ((0, 0, 0, 0, 0), (0, 0, 0, 0, 0), 1.7, "max_polar_angle"),
    ],
)
def test_states_outside_the_chart_or_the_limit_raise_naming_the_argument(start, goal, limit, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        plan_between(start, goal, max_polar_angle=limit)


def test_bad_arguments_name_themselves():
    with pytest.raises(TypeError, match=r"^start:"):
        plan_between("pole", (0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match=r"^n:"):
        plan_between((0, 0, 0, 0, 0), (0, 0, 1, 0, 0), n=0)
    with pytest.raises(ValueError, match=r"^radius:"):
        plan_between((0, 0, 0, 0, 0), (0, 0, 1, 0, 0), radius=-1)


@pytest.fixture(scope="module")
def three_stages():
    start = ContactState(0.5, -0.3, -0.1, 0.05, 0.4)
    goal = ContactState(-0.4, 0.6, 0.3, 0.25, -0.8)
    return plan_between(start, goal, method="viviani", radius=0.2, n=4)


def test_simulation_runs_through_every_stage(three_stages):
    c = three_stages
    sim = ballplate.simulate(c, samples_per_step=2048)
    assert list(np.unique(sim.stage)) == [0, 1, 2] and (np.diff(sim.stage) >= 0).all()
    for k, start in enumerate(c.starts):
        i = np.flatnonzero(sim.stage == k)[0]
        assert math.hypot(sim.u_a[i] - start.u_a, sim.v_a[i] - start.v_a) / c.radius < 1e-8
        assert abs(sim.psi[i] - start.psi) < 1e-8 and abs(sim.u_o[i] - start.u_o) < 1e-12
    # psi runs on continuously: the goal's psi is met mod 2 pi.
    end = ContactState(sim.u_o[-1], sim.v_o[-1], sim.u_a[-1], sim.v_a[-1], sim.psi[-1])
    assert math.hypot(end.u_a - c.goal.u_a, end.v_a - c.goal.v_a) / c.radius < 1e-8
    assert abs(_turn(end.psi - c.goal.psi)) < 1e-8 and abs(end.u_o - c.goal.u_o) < 1e-12
    assert np.abs(np.linalg.norm(sim.body, axis=1) - c.radius).max() < 1e-14


def test_trajectory_rests_at_every_junction_and_ends_at_the_goal(three_stages):
    c = three_stages
    tr = c.trajectory(6.0, "quintic")
    assert len(tr.junctions) == 2
    # The time is shared by path length.
    shares = np.diff(np.r_[0.0, tr.junctions, tr.duration]) / tr.duration
    assert np.allclose(shares, c.lengths / c.lengths.sum(), rtol=1e-12)
    for t in tr.junctions:
        for side in (t - 1e-9, t):
            assert np.linalg.norm(tr.evaluate([side], 1)) < 1e-6
    both = tr.state([0.0, tr.duration])
    for k, (got, want) in enumerate(zip(both, zip(c.start, c.goal, strict=True), strict=True)):
        miss = got - np.array(want)
        assert np.abs(_turn(miss) if k == 4 else miss).max() < 1e-8
    # Positions are continuous across the junctions, and velocities are their derivatives.
    t = np.linspace(0.0, tr.duration, 2001)
    position = tr.evaluate(t)
    assert np.abs(np.diff(position, axis=0)).max() < 0.05 * c.radius
    inner = t[1:-1]
    h = 1e-6
    difference = (tr.evaluate(inner + h) - tr.evaluate(inner - h)) / (2 * h)
    near = np.min(np.abs(inner[:, None] - tr.junctions[None, :]), axis=1) > 2 * h
    assert np.abs(difference - tr.evaluate(inner, 1))[near].max() < 1e-6
    # The state's plane point is the evaluated position; NaN outside [0, duration].
    state = tr.state(t)
    assert np.abs(np.column_stack([state.u_a, state.v_a]) - position).max() < 1e-9
    assert np.isnan(tr.evaluate([-1.0])).all() and np.isnan(tr.state([7.0]).psi).all()


def test_to_dict_is_json(three_stages):
    d = json.loads(json.dumps(three_stages.to_dict()))
    assert [s["kind"] for s in d["stages"]] == ["geodesic", "parking", "geodesic"]
    assert d["goal"]["psi"] == three_stages.goal.psi and d["residual"] == three_stages.residual


def test_plots_draw_composite_plans(three_stages):
    from ballplate import plot

    ax = plot.plane_path(three_stages)
    colours = {line.get_color() for line in ax.get_lines()}
    assert {"red", "blue", plot.GEODESIC_COLOUR} <= colours
    ax3 = plot.body_path(three_stages)
    assert ax3.name == "3d"


def test_contact_state_body_is_the_chart():
    s = ContactState(0.3, -0.2, 1.0, 2.0, 0.5)
    assert np.allclose(s.body(2.0), independent.chart_point(0.3, -0.2, 2.0), rtol=0, atol=1e-15)
    assert tuple(s) == (0.3, -0.2, 1.0, 2.0, 0.5)
    assert abs(s.polar_angle - math.acos(math.cos(0.3) * math.cos(-0.2))) < 1e-15


@pytest.mark.parametrize("u_o, v_o", [(6.06e-9, 0.0), (0.0, -3e-12), (2e-9, 2e-9), (1e-300, 0.0)])
def test_a_polar_angle_near_the_pole_keeps_its_digits(u_o, v_o):
    """The angle from the pole of a point a few nanoradians off it is the length of its chart
    coordinates (to first order the chart is flat there), not 0 as arccos of a rounded cosine."""
    state = ContactState(u_o, v_o, 0.0, 0.0, 0.0)
    assert state.polar_angle == pytest.approx(math.hypot(u_o, v_o), rel=1e-12)
    stage = plan_between(state, ContactState(-1.0, 0.0, 0.0, 0.0, 1.0), radius=0.2).stages[0]
    if math.hypot(u_o, v_o) > 1e-12:  # a shorter geodesic is left out
        assert isinstance(stage, Geodesic) and stage.toward_pole
        assert stage.polar_angle == pytest.approx(math.hypot(u_o, v_o), rel=1e-12)
    # Array states agree with scalar ones.
    many = ContactState(np.array([u_o, 0.5]), np.array([v_o, 0.2]), 0.0, 0.0, 0.0)
    assert many.polar_angle[0] == state.polar_angle
    assert many.polar_angle[1] == pytest.approx(math.acos(math.cos(0.5) * math.cos(0.2)), rel=1e-14)
