"""Executing plans under disturbances: ballplate.execute, Disturbance, monte_carlo.

Every effect of a disturbance is checked against a hand computation from the drawn values that the
execution records: the independent integrator of tests/independent.py, rotations and scalings of an
undisturbed step's displacement, and the random walk summed by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import ballplate
import independent
from ballplate import Disturbance, Geodesic, execute, monte_carlo, plot

RADIUS = 0.2
#: The paper's example as a goal: target (0.2, 0.3), psi_des = pi/6, contact point at the pole.
GOAL = (0.0, 0.0, 0.2, 0.3, math.pi / 6)
OFF_POLE = (0.3, -0.2, -0.1, 0.05, 0.4)
OFF_POLE_GOAL = (-0.25, 0.15, 0.2, 0.3, -0.5)
POLE = (0.0, 0.0, 0.0, 0.0, 0.2)


def _units(plan):
    """The movement steps of a plan in order: ``(stage index, repetition)``."""
    out = []
    for k, stage in enumerate(plan.stages):
        out += [(k, j) for j in range(stage.n)] if isinstance(stage, ballplate.Plan) else [(k, 0)]
    return out


def _turn(psi, v):
    """``R_z(-psi) v``: how a step from relative angle ``psi`` sees its displacement at ``psi = 0``."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * v[0] + s * v[1], c * v[1] - s * v[0]])


def _rotate(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _unit_ends(run):
    """The true state (as a row of five) at the start and at the end of every movement step."""
    states = np.column_stack(tuple(run.states))
    units = len(run.unit_plan)
    starts = [states[np.flatnonzero(run.unit == k)[0] - 1] if k else states[0] for k in range(units)]
    ends = [states[np.flatnonzero(run.unit == k)[-1]] for k in range(units)]
    return np.array(starts), np.array(ends)


@pytest.mark.parametrize("feedback", ballplate.FEEDBACKS)
def test_without_disturbance_the_goal_is_reached_along_the_plans_simulation(feedback):
    run = execute(OFF_POLE, OFF_POLE_GOAL, radius=RADIUS, feedback=feedback)
    assert np.abs(run.final_error).max() < 1e-8, run.final_error
    assert run.stop == ("plan_done" if feedback == "none" else "tolerance")
    plan = run.plans[0]
    units = _units(plan)
    assert [type(s).__name__ for s in plan.stages] == ["Geodesic", "Plan", "Geodesic"]
    assert len(run.unit_plan) == len(units)
    assert run.steps == len(units)
    # The plan's simulation, its nodes at every 20th of the control ticks' phi (100 Hz, 4 pi / s).
    samples = 2000
    sim = ballplate.simulate(plan, samples)
    truth = np.column_stack(tuple(run.states))
    checked = 0
    for row in range(1, len(run.time)):
        stage_index, repetition = units[run.unit[row]]
        stage, phi = plan.stages[stage_index], run.phi[row]
        if isinstance(stage, ballplate.Geodesic):  # the closed form of the stage
            expected = np.array(tuple(stage.states(min(phi, stage.polar_angle)))).ravel()
        else:
            nodes = np.flatnonzero(sim.stage == stage_index)
            node = nodes[round((4 * math.pi * repetition + phi) / (4 * math.pi / samples))]
            expected = np.array([sim.u_o[node], sim.v_o[node], sim.u_a[node], sim.v_a[node], sim.psi[node]])
        got = truth[row]
        assert np.abs(got[2:4] - expected[2:4]).max() / RADIUS < 1e-9, (row, got, expected)
        assert np.abs(got[[0, 1, 4]] - expected[[0, 1, 4]]).max() < 1e-9, (row, got, expected)
        checked += 1
    assert checked == len(run.time) - 1 > 150


def test_feedback_plans_keep_the_remaining_steps_without_disturbance():
    run = execute(OFF_POLE, OFF_POLE_GOAL, radius=RADIUS, feedback="step")
    first = run.plans[0].parking
    later = [p.parking for p in run.plans[1:] if p.parking is not None]
    assert first.n == 2 and [p.n for p in later] == [2, 1]
    assert all(abs(p.a - first.a) < 1e-9 and abs(p.b - first.b) < 1e-9 for p in later)


def test_the_draws_are_reproducible_from_the_seed():
    d = Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, noise=0.01, measurement=1e-4, seed=12345)
    a = execute(OFF_POLE, GOAL, radius=RADIUS, disturbance=d)
    b = execute(OFF_POLE, GOAL, radius=RADIUS, disturbance=d)
    for name in ("time", "phi", "noise", "speed_gains", "headings", "slips", "final_error"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(np.array(tuple(a.states)), np.array(tuple(b.states)))
    other = execute(OFF_POLE, GOAL, radius=RADIUS, disturbance=Disturbance(**{**d.__dict__, "seed": 54321}))
    assert not np.array_equal(a.final_error, other.final_error)
    # The same seed draws the same standard normals, scaled: half the deviations, half the draws.
    half = execute(OFF_POLE, GOAL, radius=RADIUS, feedback="none",
                   disturbance=Disturbance(speed_gain=0.025, heading=0.01, slip=0.01, seed=12345))  # fmt: skip
    full = execute(OFF_POLE, GOAL, radius=RADIUS, feedback="none",
                   disturbance=Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=12345))  # fmt: skip
    np.testing.assert_allclose(2 * half.speed_gains, full.speed_gains, rtol=1e-15)
    np.testing.assert_allclose(2 * half.slips, full.slips, rtol=1e-15)
    # Monte Carlo's run 0 is execute; its runs do not depend on the number of threads.
    many = monte_carlo(OFF_POLE, GOAL, d, runs=4, radius=RADIUS)
    np.testing.assert_array_equal(many.final_errors[0], a.final_error)
    threads = ballplate.get_num_threads()
    try:
        ballplate.set_num_threads(1)
        single = monte_carlo(OFF_POLE, GOAL, d, runs=4, radius=RADIUS)
    finally:
        ballplate.set_num_threads(threads)
    np.testing.assert_array_equal(single.final_errors, many.final_errors)
    assert len({tuple(e) for e in many.final_errors}) == 4


def _open_loop_from_the_pole(**kinds):
    """An open-loop run of the paper's four steps from the pole, with one kind of disturbance."""
    return execute(POLE, (0.0, 0.0, 0.2, 0.3, 0.2 + math.pi / 6), radius=RADIUS, feedback="none",
                   disturbance=Disturbance(seed=2024, **kinds))  # fmt: skip


def _one_step(plan):
    """The displacement of one of the plan's steps from the origin at psi = 0, and its psi change."""
    sim = ballplate.simulate(plan, 1024)
    node = np.flatnonzero(np.isclose(sim.phi, 4 * math.pi))[0]
    return np.array([sim.u_a[node], sim.v_a[node]]), sim.psi[node]


def test_heading_turns_each_steps_displacement_by_the_drawn_angle():
    run = _open_loop_from_the_pole(heading=0.05)
    step = run.plans[0].parking
    assert len(run.plans[0].stages) == 1 and run.steps == step.n >= 2
    displacement, eta = _one_step(step)
    starts, ends = _unit_ends(run)
    assert np.abs(run.headings).min() > 1e-4
    for k in range(len(run.unit_plan)):
        expected = _rotate(run.headings[k], _turn(starts[k, 4], displacement))
        assert np.abs(ends[k, 2:4] - starts[k, 2:4] - expected).max() < 1e-10, k
        assert abs(ends[k, 4] - starts[k, 4] - eta) < 1e-10
        assert np.hypot(*ends[k, :2]) < 1e-9  # a turned step still ends at the pole


def test_slip_loses_the_drawn_fraction_of_each_steps_displacement():
    run = _open_loop_from_the_pole(slip=0.05)
    displacement, eta = _one_step(run.plans[0].parking)
    starts, ends = _unit_ends(run)
    for k in range(len(run.unit_plan)):
        expected = (1 - run.slips[k]) * _turn(starts[k, 4], displacement)
        assert np.abs(ends[k, 2:4] - starts[k, 2:4] - expected).max() < 1e-10, k
        assert abs(ends[k, 4] - starts[k, 4] - eta) < 1e-10  # psi rolls on


def test_speed_gain_ends_each_step_early_or_late_on_its_curve():
    run = _open_loop_from_the_pole(speed_gain=0.05)
    p = run.plans[0].parking
    starts, ends = _unit_ends(run)
    curve = independent.viviani(p.a, p.b, RADIUS, p.theta)
    for k in range(2):  # the first step from the pole, the second from where the first ended
        g = run.speed_gains[k]
        assert abs(g) > 1e-4
        span = 4 * math.pi * (1 + g)
        # Independently: (3)-(5) along the commanded curve, continued to (1 + g) 4 pi; the second
        # step starts off the pole, so its curve is moved by the offset there and put back on the sphere.
        offset = independent.chart_point(starts[k, 0], starts[k, 1], RADIUS) - curve(0.0)

        def moved(phi, offset=offset, span=span):
            u = curve(phi * span / (4 * math.pi)) + offset
            return RADIUS * u / np.sqrt(u @ u)

        u_a, v_a, psi = independent.roll_from(starts[k, 2:], [(moved, 4 * math.pi)], RADIUS)
        assert max(abs(u_a - ends[k, 2]), abs(v_a - ends[k, 3])) / RADIUS < 1e-9 and abs(psi - ends[k, 4]) < 1e-9
        body = moved(4 * math.pi)
        np.testing.assert_allclose(independent.chart_point(ends[k, 0], ends[k, 1], RADIUS), body, atol=1e-12)
        if k == 0:  # off the pole by the curve's continuation (or its missing end)
            assert np.linalg.norm(body - curve(4 * math.pi * g)) < 1e-12


def test_noise_is_a_random_walk_of_the_body_velocity():
    sigma = 0.02
    run = _open_loop_from_the_pole(noise=sigma)
    p = run.plans[0].parking
    curve = independent.viviani(p.a, p.b, RADIUS, p.theta)
    rows = np.flatnonzero(run.unit == 0)
    dt = np.diff(np.r_[0.0, run.time[rows]])
    # In the first step the offset q is the walk summed by hand, from q = 0 at the pole.
    q = np.cumsum(run.noise[rows] * dt[:, None], axis=0)
    for j, row in enumerate(rows):
        u = curve(run.phi[row]) + q[j]
        expected = RADIUS * u / np.linalg.norm(u)
        got = independent.chart_point(run.states.u_o[row], run.states.v_o[row], RADIUS)
        assert np.linalg.norm(got - expected) < 1e-12, j
    # Its steps are N(0, (sigma R)^2) on each axis, one per tick (100 Hz, 100 ticks a step).
    steps = np.diff(np.vstack([np.zeros(3), run.noise[1:]]), axis=0)
    assert len(steps) == 100 * p.n >= 200
    assert abs(steps.std() / (sigma * RADIUS) - 1) < 0.12 and abs(steps.mean()) < 0.2 * sigma * RADIUS


def test_measurement_noise_is_on_the_measured_state_only():
    sigma = 1e-3
    d = Disturbance(measurement=sigma, seed=5)
    run = execute(OFF_POLE, GOAL, radius=RADIUS, feedback="rate", max_steps=5, disturbance=d)
    true = np.column_stack(tuple(run.states))
    rows = np.searchsorted(run.time, run.measured_time)
    np.testing.assert_array_equal(run.time[rows], run.measured_time)
    error = np.column_stack(tuple(run.measured)) - true[rows]
    error[:, 2:4] /= RADIUS
    assert len(error) > 300
    assert np.all(np.abs(error.std(axis=0) / sigma - 1) < 0.15), error.std(axis=0)
    assert np.all(np.abs(error.mean(axis=0)) < 0.2 * sigma)
    assert run.stop == "max_steps"  # a tolerance of 1e-6 is below the measurement noise
    # The first plan is made from the measured start, not the true one.
    first = np.array(tuple(run.plans[0].start))
    np.testing.assert_array_equal(first, np.column_stack(tuple(run.measured))[0])
    assert np.abs(first - np.array(OFF_POLE)).max() > 1e-4


def _random_start(rng):
    u_o, v_o, u_a, v_a = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)
    return (u_o, v_o, u_a, v_a, rng.uniform(-math.pi, math.pi))


_RANDOM_START = _random_start(np.random.default_rng(20261214))
_BENCH_DISTURBANCE = Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=99)


@pytest.fixture(scope="module")
def closed_loop():
    """Step feedback from the benchmark's random start, 100 runs (shared by the tests below)."""
    return monte_carlo(_RANDOM_START, GOAL, _BENCH_DISTURBANCE, runs=100, feedback="step", radius=RADIUS)


def test_replanning_after_every_step_beats_open_loop_tenfold(closed_loop):
    open_loop = monte_carlo(_RANDOM_START, GOAL, _BENCH_DISTURBANCE, runs=100, feedback="none", radius=RADIUS)
    closed = closed_loop
    open_median, closed_median = np.median(open_loop.position_errors), np.median(closed.position_errors)
    assert closed_median * 10 <= open_median, (open_median, closed_median)
    assert open_median > 1e-2  # five per cent of the motion, uncorrected
    assert set(open_loop.stops) == {"plan_done"}


def test_replanning_without_measurement_noise_ends_within_a_thousandth_of_r(closed_loop):
    assert np.median(closed_loop.position_errors) < 1e-3
    assert set(closed_loop.stops) <= {"settled", "max_steps"}


def test_no_run_ends_on_a_correction_it_had_no_steps_left_to_finish():
    # A speed gain ends a parking step off the pole, so a correction is the step and the geodesics
    # that chase the pole after it, each ending off the pole by a few per cent of its length: one
    # started without the steps left for the whole chase would end the run off the pole.
    stops = []
    for seed in range(12):
        d = Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=seed)
        run = execute(_RANDOM_START, GOAL, radius=RADIUS, disturbance=d)
        last = run.plans[run.unit_plan[-1]].stages[run.unit_stage[-1]]
        assert isinstance(last, Geodesic), (seed, run.stop, last)
        stops.append(run.stop)
        if run.stop == "settled":  # the chase done: within the tolerance of the pole
            assert math.hypot(run.final_error[0], run.final_error[1]) < 1.001e-6, (seed, run.final_error)
    assert set(stops) <= {"settled", "max_steps"} and stops.count("max_steps") <= 1, stops


def test_the_default_budget_holds_a_long_first_plan_and_its_chases_of_the_pole():
    # The first plan from this start has 12 parking steps. A 5 % gain ends each off the pole, and
    # geodesics chase the pole from there (issue 19): a budget of the plan's units and 48 more
    # ended the run inside the plan, a median 0.2 R from the goal.
    start = _random_start(np.random.default_rng(3))
    d = Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=99)
    runs = monte_carlo(start, GOAL, d, runs=6, feedback="step", radius=RADIUS)
    first = execute(start, GOAL, radius=RADIUS, disturbance=d).plans[0]
    assert first.parking.n == 12 and len(first.stages) == 2  # a geodesic to the pole, the steps
    assert runs.steps.max() > 12 + 1 + 48  # the old budget would have cut a run short
    # The plan done, the corrections leave about the floor of 1e-4 R, far below the 0.2 R of a
    # plan cut short (a parking step moves the plane by about 0.03 R).
    assert np.all(runs.position_errors < 2e-3), runs.position_errors
    assert runs.stops.count("max_steps") <= 1, runs.stops


def test_disturbance_arguments_are_checked_by_name():
    for name in ("speed_gain", "heading", "slip", "noise", "measurement"):
        with pytest.raises(ValueError, match=name):
            Disturbance(**{name: -0.1})
        with pytest.raises(ValueError, match=name):
            Disturbance(**{name: math.nan})
        with pytest.raises(TypeError, match=name):
            Disturbance(**{name: "0.1"})
    with pytest.raises(ValueError, match="seed"):
        Disturbance(seed=-1)
    with pytest.raises(ValueError, match="seed"):
        Disturbance(seed=2**64)
    with pytest.raises(TypeError, match="seed"):
        Disturbance(seed=1.5)
    with pytest.raises(AttributeError):
        Disturbance().slip = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "error", "name"),
    [
        ({"feedback": "loop"}, ValueError, "feedback"),
        ({"rate": 0.0}, ValueError, "rate"),
        ({"tolerance": -1.0}, ValueError, "tolerance"),
        ({"max_steps": 0}, ValueError, "max_steps"),
        ({"disturbance": 0.1}, TypeError, "disturbance"),
        ({"method": "spiral"}, ValueError, "method"),
        ({"radius": -1.0}, ValueError, "radius"),
    ],
)
def test_execute_names_bad_arguments(kwargs, error, name):
    with pytest.raises(error, match=name):
        execute(OFF_POLE, GOAL, **kwargs)


def test_bad_states_and_runs_are_named():
    with pytest.raises(ValueError, match="start"):
        execute((2.0, 0.0, 0.0, 0.0, 0.0), GOAL)
    with pytest.raises(ValueError, match="goal"):
        execute(OFF_POLE, (0.0, 0.0, math.inf, 0.0, 0.0))
    with pytest.raises(ValueError, match="runs"):
        monte_carlo(OFF_POLE, GOAL, Disturbance(), runs=0)
    with pytest.raises(TypeError, match="disturbance"):
        monte_carlo(OFF_POLE, GOAL, None)  # type: ignore[arg-type]


def test_max_steps_stops_the_feedback_modes():
    run = execute(OFF_POLE, GOAL, radius=RADIUS, max_steps=2, disturbance=Disturbance(measurement=1e-3, seed=1))
    assert run.stop == "max_steps" and run.steps == 2


def test_plots_return_their_axes(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=3)
    run = execute(OFF_POLE, GOAL, radius=RADIUS, disturbance=d)
    ax = plot.execution(run)
    assert len(ax.lines) >= 4
    results = [monte_carlo(OFF_POLE, GOAL, d, runs=4, feedback=f, radius=RADIUS) for f in ("none", "step")]
    _, axes = plt.subplots()
    assert plot.final_errors(results, ax=axes) is axes
    assert [t.get_text().split("\n")[0] for t in axes.get_xticklabels()] == ["none", "step"]
    with pytest.raises(TypeError, match="execution"):
        plot.execution(run.plans[0])
    with pytest.raises(TypeError, match="results"):
        plot.final_errors([])
    plt.close("all")


def test_open_loop_also_stops_after_max_steps():
    """max_steps caps every mode: open loop stops after them too, before the plan's end."""
    full = execute(OFF_POLE, OFF_POLE_GOAL, radius=RADIUS, feedback="none")
    assert full.stop == "plan_done" and full.steps > 2
    cut = execute(OFF_POLE, OFF_POLE_GOAL, radius=RADIUS, feedback="none", max_steps=2)
    assert cut.stop == "max_steps" and cut.steps == 2
    # The same true path as far as it goes.
    shared = np.searchsorted(full.time, cut.time[-1], side="right")
    np.testing.assert_array_equal(cut.states.u_a, full.states.u_a[:shared])


def test_a_speed_gain_beyond_one_is_refused():
    """A speed gain's standard deviation above 1 runs steps backwards as often as forwards (and
    2**31 once ran a fuzzed step for minutes): refused by name, in Python and in the core."""
    with pytest.raises(ValueError, match=r"^speed_gain: must be at most 1"):
        Disturbance(speed_gain=1.5)
    assert Disturbance(speed_gain=1.0).speed_gain == 1.0
