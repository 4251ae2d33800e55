"""Time-domain trajectories (issue 3), checked against independent computations: finite
differences for the derivatives, the closed-form plane arcs (6)-(7) of a circle plan and a finely
integrated maneuver for the positions, CONVENTIONS.md's junction formulas for the jumps."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import ballplate
import independent
from ballplate.cli import main
from ballplate.paper import EXAMPLE
from ballplate.trajectory import CSV_COLUMNS, smooth_step

DURATION = 8.0


@functools.cache
def paper_plan(method: str) -> ballplate.Plan:
    return ballplate.plan(method=method, **EXAMPLE)


@functools.cache
def trajectory(method: str, timing: str, duration: float = DURATION) -> ballplate.Trajectory:
    return paper_plan(method).trajectory(duration, timing)


@functools.cache
def peaks(method: str, timing: str) -> np.ndarray:
    """The largest |d^k u_ca / dt^k|, k = 0..4, on a fine grid."""
    tr = trajectory(method, timing)
    t = np.linspace(0, tr.duration, 20001)
    return np.array([np.linalg.norm(tr.evaluate(t, k), axis=1).max() for k in range(5)])


def plane_arcs(plan: ballplate.Plan) -> list[tuple[np.ndarray, float, float, float]]:
    """The 2 n arcs of a circle plan in closed form: (centre, radius, start angle, signed turn).

    Arc a turns left by zeta(a) on a circle of radius r(a) (6)-(7), arc b right by zeta(b); the
    first starts at the origin with heading theta (CONVENTIONS.md).
    """
    arcs, start, heading = [], np.zeros(2), plan.theta
    for _ in range(plan.n):
        for radius, side in ((plan.a, 1.0), (plan.b, -1.0)):
            root = math.sqrt(1 - (radius / plan.radius) ** 2)
            r, turn = radius / root, side * 2 * math.pi * root
            normal = side * np.array([-math.sin(heading), math.cos(heading)])
            centre = start + r * normal
            angle = math.atan2(*(start - centre)[::-1])
            arcs.append((centre, r, angle, turn))
            heading += turn
            start = centre + r * np.array([math.cos(angle + turn), math.sin(angle + turn)])
    return arcs


def nearest_arc(points: np.ndarray, arcs, margin: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point to the nearest of the arcs' circles, among arcs whose angular span
    (widened by ``margin`` rad, for the quintic's overshoot) holds the point, and the forward unit
    tangent of that arc there."""
    best, tangent = np.full(len(points), np.inf), np.full((len(points), 2), np.nan)
    for centre, r, angle, turn in arcs:
        offset = points - centre
        along = np.mod((np.arctan2(offset[:, 1], offset[:, 0]) - angle) * np.sign(turn) + margin, 2 * np.pi)
        distance = np.where(along <= abs(turn) + 2 * margin, np.abs(np.linalg.norm(offset, axis=1) - r), np.inf)
        closer = distance < best
        best = np.where(closer, distance, best)
        tangent[closer] = np.sign(turn) * np.column_stack([-offset[closer, 1], offset[closer, 0]]) / r
    return best, tangent


@functools.cache
def fine_path(method: str) -> tuple[np.ndarray, cKDTree]:
    sim = ballplate.simulate(paper_plan(method), samples_per_step=1 << 15)
    path = np.column_stack([sim.u_a, sim.v_a])
    return path, cKDTree(path)


def distance_to_path(points: np.ndarray, method: str) -> np.ndarray:
    """An upper bound of each point's distance to the finely simulated plane path: the distance to
    the segments next to its 4 nearest nodes."""
    path, tree = fine_path(method)
    _, nearest = tree.query(points, k=4)
    best = np.full(len(points), np.inf)
    for i in nearest.T:
        for j in (np.maximum(i - 1, 0), i):
            a, b = path[j], path[np.minimum(j + 1, len(path) - 1)]
            ab = b - a
            w = np.clip(np.sum((points - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0, 1)
            best = np.minimum(best, np.linalg.norm(points - a - w[:, None] * ab, axis=1))
    return best


def away_from_junctions(tr: ballplate.Trajectory, t: float, gap: float) -> bool:
    return bool(np.all(np.abs(tr.junctions - t) > gap)) and gap < t < tr.duration - gap


def one_sided(tr: ballplate.Trajectory, order: int, eps: float) -> np.ndarray:
    """|d^order u(t_c + eps) - d^order u(t_c - eps)| at every junction, from evaluate alone."""
    t = tr.junctions
    return np.linalg.norm(tr.evaluate(t + eps, order) - tr.evaluate(t - eps, order), axis=1)


# -- derivatives --------------------------------------------------------------------------------

FD_STEP = 1e-4


def check_finite_differences(method: str, timing: str, fraction: float) -> None:
    tr = trajectory(method, timing)
    t = fraction * tr.duration
    if not away_from_junctions(tr, t, 3 * FD_STEP):
        return
    floor = 1e-3 * peaks(method, timing)
    stencil = t + FD_STEP * np.array([-2, -1, 1, 2])
    for k in range(1, 5):
        # The central difference of fourth order: near a stop the jerk is large beside the speed,
        # and the smooth step is steep near its flat ends.
        values = tr.evaluate(stencil, k - 1)
        difference = (values[0] - 8 * values[1] + 8 * values[2] - values[3]) / (12 * FD_STEP)
        analytic = tr.evaluate([t], k)[0]
        error = np.linalg.norm(difference - analytic) / max(np.linalg.norm(analytic), floor[k])
        assert error < 1e-5, f"{method} {timing} t = {t}, order {k}: relative error {error:.2e}"


@settings(max_examples=60, deadline=None)
@given(timing=st.sampled_from(ballplate.TIMINGS["circles"]), fraction=st.floats(0.0, 1.0))
def test_circle_derivatives_are_finite_differences_of_the_order_below(timing, fraction):
    check_finite_differences("circles", timing, fraction)


@settings(max_examples=60, deadline=None)
@given(timing=st.sampled_from(ballplate.TIMINGS["viviani"]), fraction=st.floats(0.0, 1.0))
def test_viviani_derivatives_are_finite_differences_of_the_order_below(timing, fraction):
    check_finite_differences("viviani", timing, fraction)


def test_smooth_step_derivatives_are_finite_differences():
    tau = np.linspace(0.002, 0.998, 501)
    h = 1e-6
    values, ahead, behind = smooth_step(tau), smooth_step(tau + h), smooth_step(tau - h)
    for k in range(1, 5):
        difference = (ahead[k - 1] - behind[k - 1]) / (2 * h)
        assert np.max(np.abs(difference - values[k])) < 1e-6 * np.max(np.abs(values[k]))
    flat = smooth_step(np.array([-1.0, 0.0, 1e-4, 1 - 1e-4, 1.0, 2.0]))
    assert flat[0].tolist() == [0, 0, 0, 1, 1, 1] and not flat[1:].any()


# -- positions ----------------------------------------------------------------------------------


@pytest.mark.parametrize("timing", ballplate.TIMINGS["circles"])
def test_circle_positions_lie_on_the_closed_form_arcs(timing):
    tr = trajectory("circles", timing)
    points = tr.evaluate(np.linspace(0, tr.duration, 3001), 0)
    assert nearest_arc(points, plane_arcs(tr.plan))[0].max() < 1e-10


#: The rest-to-rest laws of a Viviani plan on tau = t / duration, written out (CONVENTIONS.md).
VIVIANI_LAWS = {
    "cubic": lambda tau: 3 * tau**2 - 2 * tau**3,
    "quintic": lambda tau: 10 * tau**3 - 15 * tau**4 + 6 * tau**5,
    "smooth": lambda tau: 1 / (1 + np.exp(1 / tau - 1 / (1 - tau))),
}


@pytest.mark.parametrize("timing", ballplate.TIMINGS["viviani"])
def test_viviani_states_are_an_independent_integration_at_the_law_phi(timing):
    # SciPy's DOP853 on (3)-(5) (tests/independent.py), at phi(t) = 4 pi n law(t / duration).
    tr = trajectory("viviani", timing)
    p = tr.plan
    (step,) = independent.pieces(p.method, p.a, p.b, p.radius, p.theta)
    solutions = independent.solve(p.method, p.a, p.b, p.radius, p.theta, p.n, dense=True)
    t = np.linspace(0, tr.duration, 201)[1:-1]
    phi = 4 * np.pi * p.n * VIVIANI_LAWS[timing](t / tr.duration)
    k = np.minimum(phi // (4 * np.pi), p.n - 1).astype(int)
    local = phi - 4 * np.pi * k
    expected = np.array([solutions[j].sol(f) for j, f in zip(k, local, strict=True)])
    state = tr.state(t)
    assert np.abs(state.u_a - expected[:, 0]).max() < 1e-9 * p.radius
    assert np.abs(state.v_a - expected[:, 1]).max() < 1e-9 * p.radius
    assert np.abs(state.psi - expected[:, 2]).max() < 1e-9
    assert np.abs(state.body(p.radius) - np.array([step[0](f) for f in local])).max() < 1e-12
    turn = np.mod(tr.phase(t) - phi, 4 * np.pi)
    assert np.minimum(turn, 4 * np.pi - turn).max() < 1e-9


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_positions_lie_on_the_simulated_path(method):
    for timing in ballplate.TIMINGS[method]:
        tr = trajectory(method, timing)
        points = tr.evaluate(np.linspace(0, tr.duration, 2001), 0)
        assert distance_to_path(points, method).max() < 1e-7, timing


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_the_maneuver_goes_from_the_origin_to_the_target_at_rest(method):
    for timing in ballplate.TIMINGS[method]:
        tr = trajectory(method, timing)
        start, end = tr.state([0.0]), tr.state([tr.duration])
        assert start.u_a[0] == start.v_a[0] == start.psi[0] == 0.0
        miss = math.hypot(end.u_a[0] - EXAMPLE["target"][0], end.v_a[0] - EXAMPLE["target"][1]) / EXAMPLE["radius"]
        turn = abs(math.remainder(end.psi[0] - EXAMPLE["psi"], 2 * math.pi))
        assert max(miss, turn) < 1e-8, timing
        assert max(abs(end.u_o[0]), abs(end.v_o[0]), abs(start.u_o[0]), abs(start.v_o[0])) < 1e-12
        # At rest at both ends; all but the cubic also with zero acceleration.
        for k in (1,) if timing == "cubic" else (1, 2):
            ends = np.linalg.norm(tr.evaluate([0.0, tr.duration], k), axis=1)
            assert ends.max() < 1e-12 * peaks(method, timing)[k], (timing, k)


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_the_body_point_is_the_step_curve_at_the_phase(method):
    for timing in ballplate.TIMINGS[method]:
        tr = trajectory(method, timing)
        t = np.linspace(0, tr.duration, 777)
        phase, state = tr.phase(t), tr.state(t)
        assert ((phase >= 0) & (phase < 4 * np.pi)).all()
        assert np.abs(state.body(tr.plan.radius) - tr.plan.body_curve(phase)).max() < 1e-12
        assert np.abs(np.linalg.norm(state.body(tr.plan.radius), axis=1) - tr.plan.radius).max() < 1e-12


def test_the_phase_colours_the_arcs_of_a_circle_plan():
    # Arc a (phi < 2 pi) runs from knot 2k to knot 2k + 1; knots are 0, the junctions, the duration.
    for timing in ballplate.TIMINGS["circles"]:
        tr = trajectory("circles", timing)
        knots = np.concatenate([[0.0], tr.junctions, [tr.duration]])
        t = np.linspace(0, tr.duration, 5001)
        on_arc_a = (np.searchsorted(knots, t, side="right") - 1) % 2 == 0
        on_arc_a[-1] = False  # the end closes the last arc b
        assert np.array_equal(tr.phase(t) < 2 * np.pi, on_arc_a), timing


def test_viviani_junctions_are_where_steps_meet():
    tr = trajectory("viviani", "smooth")
    assert len(tr.junctions) == EXAMPLE["n"] - 1
    # The body is back at the south pole, and the plane point has travelled k steps.
    state = tr.state(tr.junctions)
    assert np.abs(state.body(EXAMPLE["radius"]) - [0, 0, -EXAMPLE["radius"]]).max() < 1e-9
    sim = ballplate.simulate(tr.plan, samples_per_step=1024)
    nodes = np.column_stack([sim.u_a, sim.v_a])[1024::1024][:-1]
    assert np.abs(np.column_stack([state.u_a, state.v_a]) - nodes).max() < 1e-9


# -- continuity at the junctions ----------------------------------------------------------------


def curvature_jump(plan: ballplate.Plan) -> float:
    """1/r(a) + 1/r(b), (6): the signed curvature goes from +1/r(a) to -1/r(b) or back."""
    return sum(math.sqrt(1 - (x / plan.radius) ** 2) / x for x in (plan.a, plan.b))


def test_circles_cubic_passes_junctions_moving_with_an_acceleration_jump():
    tr = trajectory("circles", "cubic")
    c = tr.continuity()
    assert len(c.junctions) == 2 * EXAMPLE["n"] - 1 and c.order == 1
    assert c.relative[:2].max() < 1e-9 and c.relative[2] > 0.1
    assert c.speed.min() > 0.2 * peaks("circles", "cubic")[1]
    # The normal acceleration s'^2 kappa flips: the jump is s'^2 (1/r(a) + 1/r(b)).
    speed = np.linalg.norm(tr.evaluate(tr.junctions, 1), axis=1)
    assert np.allclose(c.jumps[:, 2], speed**2 * curvature_jump(tr.plan), rtol=1e-9)
    assert np.allclose(one_sided(tr, 2, 1e-7), c.jumps[:, 2], rtol=1e-5)
    assert one_sided(tr, 1, 1e-7).max() < 1e-5 * peaks("circles", "cubic")[1]


@pytest.mark.parametrize("timing", ["quintic", "rest"])
def test_circles_stopping_timings_have_continuous_acceleration_and_jerk(timing):
    tr = trajectory("circles", timing)
    c = tr.continuity()
    assert c.speed.max() < 1e-12 * peaks("circles", timing)[1]
    assert c.relative[:4].max() < 1e-9
    # The snap jumps: both laws are measured continuous through order 3 only.
    assert c.order == 3 and c.relative[4] > 0.01
    for k in (2, 3):
        assert one_sided(tr, k, 1e-7).max() < 1e-5 * peaks("circles", timing)[k]
    assert one_sided(tr, 4, 1e-7).min() > 1e-3 * peaks("circles", timing)[4]


def forward_progress(tr: ballplate.Trajectory, t: np.ndarray) -> np.ndarray:
    """The rate of the arc length s: the velocity along the forward tangent of the closed-form arc
    that the point lies on."""
    distance, tangent = nearest_arc(tr.evaluate(t, 0), plane_arcs(tr.plan))
    assert distance.max() < 1e-10
    return np.sum(tr.evaluate(t, 1) * tangent, axis=1)


def test_circles_rest_never_runs_backward_and_quintic_does():
    t = np.linspace(0, DURATION, 40001)
    rest, quintic = trajectory("circles", "rest"), trajectory("circles", "quintic")
    assert forward_progress(rest, t).min() > -1e-12
    assert forward_progress(quintic, t).min() < -1e-4
    # At every junction the quintic's velocity reverses (s' changes sign), the rest law's does not.
    for tr, sign in ((quintic, -1), (rest, 1)):
        eps = 1e-3
        before, after = tr.evaluate(tr.junctions - eps, 1), tr.evaluate(tr.junctions + eps, 1)
        assert (sign * np.sum(before * after, axis=1) > 0).all()


def test_circles_smooth_is_continuous_through_order_4():
    tr = trajectory("circles", "smooth")
    c = tr.continuity()
    assert c.order == 4 and c.relative.max() < 1e-9 and c.speed.max() == 0.0
    for k in range(1, 5):
        assert one_sided(tr, k, 1e-2).max() < 1e-12 * peaks("circles", "smooth")[k]


def test_viviani_smooth_is_continuous_through_order_4_everywhere_and_rests_at_both_ends():
    tr = trajectory("viviani", "smooth")
    c = tr.continuity()
    assert c.order == 4 and c.relative.max() < 1e-9
    assert c.speed.min() > 0.5 * peaks("viviani", "smooth")[1]  # steps meet in full motion
    # Everywhere: the largest change between neighbouring samples halves with the spacing, as for
    # a continuous derivative; a jump would not shrink.
    for k in range(5):
        coarse, fine = (np.diff(tr.evaluate(np.linspace(0, DURATION, m), k), axis=0) for m in (4001, 8001))
        ratio = np.linalg.norm(coarse, axis=1).max() / np.linalg.norm(fine, axis=1).max()
        assert 1.8 < ratio < 2.2, (k, ratio)
    ends = np.linalg.norm(tr.evaluate([0.0, DURATION], 1), axis=1)
    assert ends.max() == 0.0
    for k in range(1, 5):
        assert np.abs(tr.evaluate([0.0, DURATION], k)).max() < 1e-12 * peaks("viviani", "smooth")[k]


def test_viviani_polynomial_laws_are_smooth_at_the_junctions():
    for timing in ("cubic", "quintic"):
        assert trajectory("viviani", timing).continuity().order == 4


def test_the_duration_only_rescales_time():
    # The same law on a longer duration: positions at the same fraction agree, derivatives scale
    # as duration^-k.
    short, long = trajectory("circles", "quintic"), trajectory("circles", "quintic", 2 * DURATION)
    fraction = np.linspace(0, 1, 301)
    for k in range(5):
        a = short.evaluate(fraction * DURATION, k)
        b = long.evaluate(fraction * 2 * DURATION, k) * 2**k
        assert np.abs(a - b).max() < 1e-9 * max(1.0, np.abs(a).max()), k
    assert np.allclose(long.junctions, 2 * short.junctions, rtol=1e-14)


def test_rest_shares_the_duration_by_the_cube_root_of_arc_length():
    tr = trajectory("circles", "rest")
    spans = np.diff(np.concatenate([[0.0], tr.junctions, [tr.duration]]))
    lengths = np.tile([tr.plan.a, tr.plan.b], tr.plan.n)
    assert np.allclose(spans / np.cbrt(lengths), spans[0] / np.cbrt(lengths[0]), rtol=1e-12)


# -- sampling and export ------------------------------------------------------------------------


def test_sample_and_csv_are_the_trajectory_at_the_rate(tmp_path):
    tr = trajectory("circles", "quintic")
    path = tmp_path / "traj.csv"
    rows = tr.to_csv(path, 250)
    assert rows == 2001
    header = path.read_text().splitlines()[0]
    assert header.split(",") == list(CSV_COLUMNS)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (2001, len(CSV_COLUMNS))
    t = table[:, 0]
    assert np.allclose(np.diff(t), 1 / 250, rtol=0, atol=1e-12) and t[-1] == DURATION
    column = {name: table[:, i] for i, name in enumerate(CSV_COLUMNS)}
    for k, (u, v) in enumerate(
        [("u_a", "v_a"), ("du_a", "dv_a"), ("d2u_a", "d2v_a"), ("d3u_a", "d3v_a"), ("d4u_a", "d4v_a")]
    ):
        assert np.array_equal(np.column_stack([column[u], column[v]]), tr.evaluate(t, k))
    state = tr.state(t)
    assert np.array_equal(column["psi"], state.psi)
    assert np.abs(column["z_o"] - state.body(tr.plan.radius)[:, 2]).max() < 1e-15
    assert np.array_equal(column["phase"], tr.phase(t))


def test_sample_stops_at_the_last_tick_within_the_duration():
    tr = paper_plan("viviani").trajectory(0.3, "smooth")
    s = tr.sample(10)
    assert s.t.tolist() == [0.0, 0.1, 0.2, 0.3] and not np.isnan(s.derivatives).any()
    assert len(paper_plan("viviani").trajectory(0.35, "smooth").sample(10).t) == 4


def test_times_outside_the_duration_are_nan():
    tr = trajectory("viviani", "quintic")
    out = tr.evaluate([-0.1, 0.5, DURATION + 1e-9, np.nan], 2)
    assert np.isnan(out[[0, 2, 3]]).all() and np.isfinite(out[1]).all()
    assert np.isnan(tr.state([np.inf]).body(1.0)).all() and np.isnan(tr.phase([-1.0])).all()


def test_cli_writes_the_trajectory(tmp_path, capsys):
    out = tmp_path / "traj.csv"
    argv = ["trajectory", "--method", "circles", "--timing", "quintic", "--target", "0.2", "0.3",
            "--psi", "0.5235987755982988", "--n", "4", "--radius", "0.2", "--duration", "8",
            "--rate", "1000", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    assert "8001 rows" in capsys.readouterr().out
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 2:4], trajectory("circles", "quintic").evaluate(table[:, 0], 0))


# -- errors -------------------------------------------------------------------------------------


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf])
def test_invalid_durations_name_the_argument(duration):
    with pytest.raises(ValueError, match=r"^duration"):
        paper_plan("circles").trajectory(duration)


@pytest.mark.parametrize(("method", "timing"), [("circles", "septic"), ("viviani", "rest"), ("viviani", "Cubic")])
def test_invalid_timings_name_the_argument(method, timing):
    with pytest.raises(ValueError, match=r"^timing"):
        paper_plan(method).trajectory(DURATION, timing)


@pytest.mark.parametrize("rate", [0.0, -100.0, math.nan, math.inf])
def test_invalid_rates_name_the_argument(rate, tmp_path):
    tr = trajectory("viviani", "smooth")
    with pytest.raises(ValueError, match=r"^rate"):
        tr.sample(rate)
    with pytest.raises(ValueError, match=r"^rate"):
        tr.to_csv(tmp_path / "x.csv", rate)


@pytest.mark.parametrize("order", [-1, 5, 2.5])
def test_invalid_orders_name_the_argument(order):
    with pytest.raises(ValueError, match=r"^order"):
        trajectory("viviani", "smooth").evaluate([1.0], order)


@pytest.mark.parametrize(
    "extra",
    [
        ["--method", "viviani", "--timing", "rest", "--duration", "8", "--rate", "100"],
        ["--method", "circles", "--duration", "-8", "--rate", "100"],
        ["--method", "circles", "--duration", "8", "--rate", "0"],
    ],
)
def test_cli_errors_are_one_line_and_a_nonzero_exit(extra, tmp_path, capsys):
    assert main(["trajectory", *extra, "--out", str(tmp_path / "x.csv")]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ballplate: error: ")


def test_cli_rejects_an_unknown_timing_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["trajectory", "--timing", "septic", "--duration", "8", "--rate", "10", "--out", str(tmp_path / "x.csv")])
    assert exit_.value.code != 0 and capsys.readouterr().err.count("\n") == 1


def test_stops_are_the_junctions_where_a_law_rests():
    """A circle plan's "rest" law stops at every junction (s' = 0 there); the cubic spline passes
    them moving (24)-(25)."""
    plan = ballplate.plan(method="circles", **EXAMPLE)
    rest, cubic = plan.trajectory(8.0, "rest"), plan.trajectory(8.0, "cubic")
    assert np.array_equal(rest.continuity().stops, rest.junctions) and len(rest.junctions) == 2 * plan.n - 1
    assert len(cubic.continuity().stops) == 0
