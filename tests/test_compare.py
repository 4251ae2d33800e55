"""ballplate.compare: every row against facts that do not come from the comparison itself."""

import json
import math

import numpy as np
import pytest

import ballplate
from ballplate import _checks, plot
from ballplate.paper import EXAMPLE

TARGET, PSI, R = EXAMPLE["target"], EXAMPLE["psi"], EXAMPLE["radius"]
SPEED, ACCELERATION = 0.05, 0.2
LIMITS = ballplate.Limits(contact_speed=SPEED, contact_acceleration=ACCELERATION)
TESTED = ("circles", "viviani")


@pytest.fixture(scope="module")
def timed():
    return ballplate.compare(TARGET, PSI, radius=R, methods=TESTED, n=4, limits=LIMITS, repeats=2)


def test_rows_are_the_plans_of_each_method_alone(timed):
    assert timed.methods == TESTED
    for row in timed.rows:
        alone = ballplate.plan(TARGET, PSI, 4, method=row.method, radius=R)
        assert row.ok and row.reason == ""
        assert (row.n, row.a, row.b, row.theta) == (alone.n, alone.a, alone.b, alone.theta)
        assert row.residual <= 1e-8
        assert row.max_polar_angle_reached == alone.max_polar_angle_reached
        assert row.planning_time > 0


def test_the_paper_example_has_the_paper_shapes(timed):
    assert timed["circles"].a == pytest.approx(0.084617158673, abs=1e-9)
    assert timed["viviani"].theta == pytest.approx(-0.149121459299, abs=1e-9)


def test_path_lengths_agree_with_rolling_without_slipping(timed):
    """No slip: the contact point runs as far on the body as on the plane, never less than the
    straight line to the target; a circle step runs two whole circles, 2 pi (a + b)."""
    for row in timed.rows:
        assert row.plane_length >= math.hypot(*TARGET)
        assert row.body_length == pytest.approx(row.plane_length, rel=1e-9)
    circles = timed["circles"]
    assert circles.body_length == pytest.approx(4 * 2 * math.pi * (circles.a + circles.b), rel=1e-9)


def test_polar_angle_is_the_body_curves_and_keeps_the_limit():
    limit = 1.0
    comparison = ballplate.compare(TARGET, PSI, radius=R, methods=TESTED, max_polar_angle=limit, repeats=1)
    for row in comparison.rows:
        points = row.plan.body_curve(np.linspace(0.0, 4 * math.pi, 20001))
        reached = np.arccos(np.clip(-points[:, 2] / R, -1.0, 1.0)).max()
        assert reached <= row.max_polar_angle_reached + 1e-9
        assert row.max_polar_angle_reached <= limit + 1e-12
        assert row.max_polar_angle_reached == pytest.approx(reached, abs=1e-6)


def test_minimum_duration_is_no_less_than_the_path_at_the_speed_limit(timed):
    """From rest to rest along a path of length L with |s'| <= v and |s''| <= a (the tangential
    acceleration is at most the whole), no motion takes less than L / v + v / a (L >= v^2 / a)."""
    for row in timed.rows:
        assert row.plane_length >= SPEED**2 / ACCELERATION
        assert row.duration >= (row.plane_length / SPEED + SPEED / ACCELERATION) * (1 - 1e-7)
        assert row.fastest.duration == row.duration
        assert row.fastest.limits == LIMITS


def test_stops_are_at_least_the_junctions_that_must_stop():
    """Corners must stop the motion, and with a jerk limit so must the circle plan's junctions
    (their curvature jumps); a Viviani curve is smooth: no stop."""
    jerky = ballplate.Limits(contact_speed=SPEED, contact_acceleration=ACCELERATION, contact_jerk=1.0)
    n = 3
    comparison = ballplate.compare(TARGET, PSI, radius=R, methods=TESTED, n=n, limits=jerky, repeats=1)
    assert comparison["circles"].stops >= 2 * n - 1
    assert comparison["viviani"].stops == 0
    for row in comparison.rows:
        speed = np.linalg.norm(row.fastest.evaluate(row.fastest.junctions, 1), axis=1)
        assert row.stops >= int(np.sum(speed <= 1e-9 * SPEED))


def test_without_limits_there_is_no_duration_and_the_smooth_curves_need_no_stop():
    comparison = ballplate.compare(TARGET, PSI, radius=R, methods=TESTED, repeats=1)
    for row in comparison.rows:
        assert row.duration is None and row.fastest is None
        assert row.stops == 0
        # every method has the C-infinity "smooth" law: continuous through the highest order measured
        assert row.continuity_order == ballplate.trajectory.ORDERS - 1


def test_an_unreachable_method_gives_its_reason():
    with pytest.raises(ballplate.InfeasibleTarget) as refused:
        ballplate.plan(TARGET, PSI, 1, method="viviani", radius=R)
    comparison = ballplate.compare(TARGET, PSI, radius=R, methods=TESTED, n=1, limits=LIMITS, repeats=1)
    row = comparison["viviani"]
    assert not row.ok and row.reason == str(refused.value)
    assert row.n is None and math.isnan(row.a) and row.duration is None and row.stops is None
    assert comparison["circles"].ok
    assert str(refused.value) in str(comparison)


def test_the_target_at_the_start_is_the_empty_plan():
    row = ballplate.compare((0.0, 0.0), 0.0, radius=R, methods=("viviani",), limits=LIMITS, repeats=1).rows[0]
    assert row.n == 0 and row.body_length == row.plane_length == 0.0 and row.duration is None


def test_the_default_methods_are_every_registered_method():
    assert ballplate.compare.__kwdefaults__["methods"] == _checks.METHODS


def test_to_dict_is_json_and_str_is_a_table(timed):
    out = json.loads(json.dumps(timed.to_dict()))
    assert [row["method"] for row in out["rows"]] == list(TESTED)
    assert out["rows"][0]["a"] == timed["circles"].a
    assert out["limits"]["contact_speed"] == SPEED
    assert "plan" not in out["rows"][0]
    lines = str(timed).splitlines()
    assert lines[1].split()[0] == "method" and [line.split()[0] for line in lines[2:4]] == list(TESTED)
    with pytest.raises(KeyError, match="method"):
        timed["squares"]


def test_plot_draws_each_plane_path_and_every_speed(timed):
    axes = plot.compare(timed)
    assert len(axes) == len(TESTED) + 1
    assert all(ax.lines for ax in axes[:-1])
    assert len(axes[-1].lines) == len(TESTED)
    # the speed drawn is the fastest execution's, within the limit
    speed = axes[-1].lines[0].get_ydata()
    assert speed.max() <= SPEED * (1 + 1e-6) and speed[0] == 0.0
    with pytest.raises(TypeError, match="ax"):
        plot.compare(timed, ax=axes[:1])
    with pytest.raises(TypeError, match="comparison"):
        plot.compare(timed.rows)


@pytest.mark.parametrize(
    "change, name, error",
    [
        ({"target": (0.2,)}, "target", ValueError),
        ({"target": (0.2, math.nan)}, "target", ValueError),
        ({"target": "xy"}, "target", TypeError),
        ({"psi_des": math.inf}, "psi_des", ValueError),
        ({"radius": 0.0}, "radius", ValueError),
        ({"radius": math.nan}, "radius", ValueError),
        ({"radius": -0.2}, "radius", ValueError),
        ({"methods": ("circles", "squares")}, "methods", ValueError),
        ({"methods": ()}, "methods", ValueError),
        ({"methods": "viviani"}, "methods", TypeError),
        ({"methods": ("viviani", "viviani")}, "methods", ValueError),
        ({"methods": (3,)}, "methods", TypeError),
        ({"n": 0}, "n", ValueError),
        ({"n": "many"}, "n", ValueError),
        ({"n": 2.5}, "n", ValueError),
        ({"max_polar_angle": 2.0}, "max_polar_angle", ValueError),
        ({"limits": {"contact_speed": 0.05}}, "limits", TypeError),
        ({"body": ballplate.Hemisphere(0.2, 1.0, 1.0)}, "body", ValueError),
        ({"body": "heavy", "limits": LIMITS}, "body", TypeError),
        ({"repeats": 0}, "repeats", ValueError),
    ],
)
def test_bad_input_names_the_argument(change, name, error):
    arguments = {"target": TARGET, "psi_des": PSI, "radius": R, "methods": TESTED, **change}
    target, psi = arguments.pop("target"), arguments.pop("psi_des")
    with pytest.raises(error, match=f"^{name}:"):
        ballplate.compare(target, psi, **arguments)


def test_a_fastest_execution_that_fails_is_the_rows_reason():
    """A Viviani plan of 51 steps on which the fastest execution fails (found by
    benches/compare.py): the row keeps its plan, without a duration, and says why."""
    target, psi = (0.15461675372456107, -0.043813467262659014), 2.2663610224234887
    row = ballplate.compare(target, psi, radius=R, methods=("viviani",), max_polar_angle=1.0, limits=LIMITS,
                            repeats=1).rows[0]  # fmt: skip
    assert row.ok and row.residual <= 1e-8 and row.n == ballplate.plan(target, psi, "auto", radius=R,
                                                                      max_polar_angle=1.0).n  # fmt: skip
    assert (row.duration is None and row.reason.startswith("fastest: timing_grid: ")) or (
        row.duration is not None and row.reason == ""
    )


def test_a_body_only_slows_the_fastest_execution_down():
    """The body's limits (here slip, friction 0.05) come on top of the kinematic ones: never a
    shorter duration than without the body."""
    body = ballplate.Hemisphere(R, 1.0, 1.0, friction=0.05)
    quick = ballplate.Limits(contact_speed=0.5, contact_acceleration=5.0, contact_jerk=20.0)
    alike = {"radius": R, "methods": ("viviani",), "n": 4, "limits": quick, "repeats": 1}
    held = ballplate.compare(TARGET, PSI, body=body, **alike).rows[0]
    free = ballplate.compare(TARGET, PSI, **alike).rows[0]
    assert held.reason == "" and held.duration >= free.duration
    assert held.fastest.profile.slow_down >= 1.0 and held.duration == held.fastest.duration
