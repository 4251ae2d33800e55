"""Fuzzed entry points: every public function and CLI command, called with arbitrary values, either
returns a valid result or raises ValueError/TypeError/MemoryError naming an argument (or
InfeasibleTarget); never OverflowError, RuntimeError, SystemError, a warning or a crash.

The budget is fixed (``EXAMPLES``, per entry point) and the examples derandomized, so CI runs the
same calls every time; ``BALLPLATE_FUZZ_SCALE`` multiplies the budget for a longer search by hand.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import pkgutil
import sys
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import ballplate
from ballplate import cli, plot
from ballplate._checks import CORNERED, METHODS
from ballplate.fastest import fastest_plan
from ballplate.paper import EXAMPLE

# Any warning is an error, but Hypothesis's own about the size of its strategies' repr (which it
# builds for a note when a draw is rejected, as a float16 draw past 65504 is).
pytestmark = pytest.mark.filterwarnings("error", "ignore::hypothesis.errors.HypothesisWarning")

SCALE = float(os.environ.get("BALLPLATE_FUZZ_SCALE", "1"))

#: Examples per entry point, fixed so that the whole file runs in CI in about 3 minutes on 2
#: cores: the issue's 2,000 per entry point takes far longer (plans that search for the smallest n,
#: figures, animations); raise BALLPLATE_FUZZ_SCALE for a longer search by hand.
EXAMPLES = {"cheap": 1000, "threads": 150, "plan": 300, "trajectory": 300, "plot": 10, "cli": 300, "animate": 6,
            "execute": 100, "fastest": 60, "compare": 25}  # fmt: skip


def budget(kind: str):
    return settings(
        max_examples=max(1, int(EXAMPLES[kind] * SCALE)),
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )


# -- arbitrary values --------------------------------------------------------------------------

DTYPES = [np.bool_, np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint64, np.float16, np.float32,
          np.float64, np.longdouble, np.complex64, np.complex128, ">f8", "<f4", ">i4"]  # fmt: skip

special_floats = st.sampled_from([0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e300, 1.7976931348623157e308,
                                  math.inf, -math.inf, math.nan, 0.2, -0.2, 1.0, 4.0])  # fmt: skip
floats = st.floats(allow_nan=True, allow_infinity=True) | special_floats
huge_ints = st.sampled_from(
    [2**31, 2**53 + 1, 2**63 - 1, 2**63, 2**64, 10**30, -(2**63), -(10**30), 10**400, -(10**400)]
)
huge_ints |= st.integers(min_value=2**1024)  # beyond float64
# Arbitrary integers, but not the sizes that fit in memory and take gigabytes of it (a simulation of
# 10**7 samples a step is a valid request; the suite runs beside others on a 24 GB machine).
ints = st.integers(-5, 70) | huge_ints | st.integers().filter(lambda k: not 10**4 < k < 10**11)


def _layout(array: np.ndarray, how: str) -> np.ndarray:
    """The same values as a strided, unaligned, byte-swapped or read-only array."""
    if how == "strided":
        return np.repeat(array, 2, axis=0)[::2] if array.ndim else array
    if how == "unaligned" and array.dtype == np.float64:
        raw = np.zeros(array.size * 8 + 1, dtype=np.uint8)
        out = np.frombuffer(raw.data, dtype=np.float64, count=array.size, offset=1).reshape(array.shape)
        np.copyto(out, array)
        return out
    if how == "swapped":
        return array.astype(array.dtype.newbyteorder())
    if how == "readonly":
        array = array.copy()
        array.flags.writeable = False
    return array


@st.composite
def arrays(draw, elements=None):
    dtype = draw(st.sampled_from(DTYPES if elements is None else [np.float64, ">f8", np.longdouble]))
    shape = draw(hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=4))
    array = draw(hnp.arrays(dtype, shape, elements=elements))
    return _layout(array, draw(st.sampled_from(["plain", "strided", "unaligned", "swapped", "readonly"])))


def _scalar(dtype, x):
    with np.errstate(all="ignore"):
        return np.array(x).astype(dtype)[()]


numpy_scalars = st.builds(_scalar, st.sampled_from(DTYPES), floats)
nested = st.recursive(floats | ints, lambda inner: st.lists(inner, max_size=3), max_leaves=6)
anything = st.one_of(
    floats, ints, huge_ints, special_floats, st.booleans(), st.none(), st.text(max_size=4), numpy_scalars, nested,
    arrays(),
    st.just(np.array(0.3)), st.complex_numbers(), st.just(object()),
)  # fmt: skip


def maybe(valid, weight: int = 3):
    """Mostly a plausible value, sometimes anything."""
    return st.one_of(*([valid] * weight), anything)


# -- the contract --------------------------------------------------------------------------------


REFUSED = object()

#: No call takes more than this [s] beyond what its output needs (``needs`` of :func:`outcome`):
#: the smaller of its wall time, which other work on a shared machine stretches, and the process's
#: CPU time (every thread of the core's), which other threads of the process add to (a rayon pool
#: let go, a server's threads). A call that is slow is slow by both.
CALL_BOUND = 1.0


def outcome(call, *names: str, needs: float = 0.0):
    """Run ``call``: its result, or ``REFUSED`` if it raised an allowed error naming one of ``names``;
    it fails if the call took more than ``CALL_BOUND`` plus the ``needs`` of its output [s]."""
    clock, wall = time.process_time(), time.perf_counter()
    result = REFUSED
    try:
        result = call()
    except ballplate.InfeasibleTarget as error:
        assert str(error).startswith(("no admissible movement step", "a turn on the spot")), error
    except (ValueError, TypeError, MemoryError) as error:
        message = str(error)
        assert "\n" not in message, message
        assert any(message.startswith(f"{name}:") for name in names), f"{type(error).__name__}: {message}"
    spent = min(time.process_time() - clock, time.perf_counter() - wall)
    assert spent <= CALL_BOUND + needs, f"the call took {spent:.2f} s"
    return result


def test_every_module_of_the_package_is_loaded_before_the_first_draw():
    """Hypothesis draws constants from the source of the modules loaded when it draws: with every
    module of the package loaded (by conftest), which tests ran before one does not change its
    examples. A module that is not loaded is one whose extra is missing."""
    names = [m.name for m in pkgutil.walk_packages(ballplate.__path__, "ballplate.")]
    assert "ballplate.fastest" in names
    for name in (n for n in names if n not in sys.modules):
        with pytest.raises(ImportError):
            importlib.import_module(name)


def test_every_array_numpy_converts_is_accepted():
    """The same values as unaligned, byte-swapped, strided, read-only, float32, 0-d or list give
    the same results as a plain float64 array."""
    a = np.array([0.15, 0.13, 0.17, 0.16])
    b = np.array([0.01, 0.005, -0.008, 0.0])
    expected = ballplate.viviani_step(a, b, 0.2)
    for how in ("strided", "unaligned", "swapped", "readonly"):
        got = ballplate.viviani_step(_layout(a, how), _layout(b, how), 0.2)
        assert all(np.array_equal(x, y) for x, y in zip(got, expected, strict=True)), how
    assert np.array_equal(ballplate.viviani_step(a.tolist(), b.tolist(), 0.2)[0], expected[0])
    assert (
        ballplate.viviani_step(np.array(0.15), np.float32(0.01), 0.2)[0]
        == ballplate.viviani_step(0.15, float(np.float32(0.01)), 0.2)[0]
    )
    p = ballplate.plan(np.array([0.2, 0.3], dtype=">f8"), np.float32(0.5), np.int64(4), radius=np.array(0.2))
    assert p.residual <= 1e-8 and p.target == (0.2, 0.3)


# -- plans, simulations, steps -----------------------------------------------------------------

methods = st.sampled_from(METHODS)
targets = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))


@budget("plan")
@example((0.2, 0.3), math.pi / 6, 10**30, "circles", 0.2)  # the defects, found again
@example((0.2, 0.3), 0.5, 4, "viviani", 1e-320)
@example((0.2, 0.3), 0.5, 2**63, "viviani", 0.2)
@example((0.2, 0.3), 10**400, 4, "viviani", 0.2)
@example((1e308, 1e308), 0.5, 4, "viviani", 0.2)
@example((0.89, 0.17), -0.0, "auto", "circles", 1.7976931348623157e308)  # once 67 s (with a limit of 0.71)
@given(maybe(targets), maybe(st.floats(-7, 7)), maybe(st.integers(1, 8)), maybe(methods, 8), maybe(st.floats(0.2, 2)))
def test_plan(target, psi, n, method, radius):
    p = outcome(
        lambda: ballplate.plan(target, psi, n, method=method, radius=radius), "target", "psi", "n", "method", "radius"
    )
    if p is not REFUSED:
        assert p.residual <= 1e-8
        # The empty plan (target at the origin, psi = 0 mod 2 pi) has no step: NaN shape.
        assert p.n == 0 or all(math.isfinite(x) for x in (p.a, p.b, p.theta, p.h_step, p.eta_step))


#: A plan of every method: the paper's example, or (for a polygon, which n equal steps cannot take
#: that far) its target brought to (0.04, 0.06).
PLANS = {m: ballplate.plan(method=m, **{**EXAMPLE, "target": (0.04, 0.06) if m in CORNERED else EXAMPLE["target"]})
         for m in METHODS}  # fmt: skip
plans = st.sampled_from(list(PLANS.values()))


# -- executions under disturbances ------------------------------------------------------------

states = st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3),
                   st.floats(-4, 4))  # fmt: skip
deviations = st.floats(0, 0.05)


@budget("cheap")
@given(maybe(deviations), maybe(deviations), maybe(deviations), maybe(deviations), maybe(deviations),
       maybe(st.integers(0, 2**64 - 1) | st.none()))  # fmt: skip
def test_disturbance(speed_gain, heading, slip, noise, measurement, seed):
    names = ("speed_gain", "heading", "slip", "noise", "measurement", "seed")
    d = outcome(lambda: ballplate.Disturbance(speed_gain, heading, slip, noise, measurement, seed), *names)
    if d is not REFUSED:
        assert all(isinstance(getattr(d, name), float) and getattr(d, name) >= 0 for name in names[:5])


def _at_most(limit: float):
    """Arbitrary values, but none that reads as a number above ``limit``: a valid but costly
    request (a rate of 10**4 Hz, 70 runs, no step limit) is slow, not wrong, and a fixed budget of
    examples leaves it out."""

    def cheap(value) -> bool:
        if value is None:
            return False
        try:
            with warnings.catch_warnings():  # float() of a complex NumPy scalar warns
                warnings.simplefilter("ignore")
                return not float(value) > limit
        except (TypeError, ValueError, OverflowError):
            return True

    return anything.filter(cheap)


@budget("execute")
@given(maybe(states), maybe(states), maybe(st.sampled_from(["none", "step", "rate"]), 5),
       st.floats(20, 60) | _at_most(60), maybe(st.floats(1e-8, 1e-2)), st.integers(1, 3) | _at_most(3),
       maybe(methods, 8), maybe(deviations), st.integers(1, 3) | _at_most(3))  # fmt: skip
def test_execute_and_monte_carlo(start, goal, feedback, rate, tolerance, max_steps, method, gain, runs):
    names = ("start", "goal", "feedback", "rate", "tolerance", "max_steps", "method", "speed_gain", "runs", "radius")
    d = outcome(lambda: ballplate.Disturbance(speed_gain=gain, slip=0.01, seed=1), *names)
    if d is REFUSED:
        return
    shared = dict(feedback=feedback, rate=rate, tolerance=tolerance, max_steps=max_steps, method=method, radius=0.2)
    run = outcome(lambda: ballplate.execute(start, goal, disturbance=d, **shared), *names)
    if run is not REFUSED:
        assert run.stop in ("tolerance", "max_steps", "settled", "plan_done", "replan_failed")
        assert np.all(np.isfinite(run.final_error)) and run.steps <= max_steps
    many = outcome(lambda: ballplate.monte_carlo(start, goal, d, runs, **shared), *names)
    if many is not REFUSED:
        assert many.final_errors.shape == (runs, 5)


@budget("cheap")
@given(maybe(plans, 5), maybe(st.integers(2, 64)))
def test_simulate(plan, samples):
    sim = outcome(lambda: ballplate.simulate(plan, samples), "plan", "samples_per_step")
    if sim is not REFUSED:
        # int: samples may be a NumPy integer as small as int8, in which n * samples + 1 wraps.
        assert sim.phi.shape == (plan.n * int(samples) + 1,) and np.isfinite(sim.u_a).all()


shapes = arrays(elements=st.floats(-0.3, 0.3)) | st.floats(-0.3, 0.3)


@budget("cheap")
@given(maybe(shapes), maybe(shapes), maybe(st.floats(0.05, 1)), maybe(st.integers(2, 64).map(lambda k: 2 * k)),
       st.booleans() | anything)  # fmt: skip
def test_viviani_step(a, b, radius, steps, extrapolate):
    out = outcome(lambda: ballplate.viviani_step(a, b, radius, steps=steps, extrapolate=extrapolate),
                  "a", "b", "radius", "steps", "extrapolate")  # fmt: skip
    if out is not REFUSED:
        h, eta = out
        assert np.shape(h) == np.broadcast_shapes(np.shape(a), np.shape(b)) == np.shape(eta)
        assert not (np.asarray(h) < 0).any()


@budget("cheap")
@given(maybe(shapes), maybe(shapes), maybe(st.floats(0.05, 1)))
def test_circle_step_and_admissible(a, b, radius):
    for function in (ballplate.circle_step, ballplate.viviani_admissible):
        out = outcome(lambda: function(a, b, radius), "a", "b", "radius")
        if out is not REFUSED:
            first = out[0] if function is ballplate.circle_step else out
            assert np.shape(first) == np.broadcast_shapes(np.shape(a), np.shape(b))


@budget("cheap")
@given(maybe(methods), maybe(st.floats(0.05, 1)), maybe(st.integers(2, 8)) | huge_ints,
       maybe(st.integers(4, 32).map(lambda k: 2 * k)))  # fmt: skip
def test_step_map(method, radius, grid, steps):
    m = outcome(lambda: ballplate.step_map(method, radius, grid, steps=steps), "method", "radius", "grid", "steps")
    if m is not REFUSED:
        assert m.h.shape == m.eta.shape == (grid, grid)


@budget("threads")
@given(maybe(st.integers(1, 4)))
def test_set_num_threads(threads):
    before = ballplate.get_num_threads()
    try:
        if outcome(lambda: ballplate.set_num_threads(threads), "threads") is not REFUSED:
            assert ballplate.get_num_threads() == threads
    finally:
        ballplate.set_num_threads(before)


plan_fields = st.fixed_dictionaries({
    "method": maybe(methods, 8), "radius": maybe(st.floats(0.05, 1)), "n": maybe(st.integers(1, 6)),
    "target": maybe(targets), "psi": maybe(st.floats(-4, 4)), "a": maybe(st.floats(-0.3, 0.3)),
    "b": maybe(st.floats(-0.3, 0.3)), "theta": maybe(st.floats(-4, 4)), "h_step": maybe(st.floats(0, 1)),
    "eta_step": maybe(st.floats(-1, 1)), "residual": maybe(st.floats(0, 1e-8)),
})  # fmt: skip
FIELDS = ("method", "radius", "n", "target", "psi", "a", "b", "theta", "h_step", "eta_step", "residual")


@budget("trajectory")
@given(plan_fields, maybe(arrays(elements=st.floats(0, 13))))
def test_plans_built_by_hand(fields, phi):
    """A Plan made by hand, with any fields, then simulated and drawn on the body."""
    p = outcome(lambda: ballplate.Plan(**fields), *FIELDS)
    if p is not REFUSED:
        sim = outcome(lambda: ballplate.simulate(p, 16), "samples_per_step")
        assert sim is REFUSED or sim.phi.shape == (16 * p.n + 1,)
        points = outcome(lambda: p.body_curve(phi), "phi")
        assert points is REFUSED or points.shape == (np.size(phi), 3)


timings = st.sampled_from(["quintic", "cubic", "rest", "smooth"])
times = arrays(elements=st.floats(-1, 9)) | st.floats(-1, 9)


@budget("trajectory")
@given(maybe(plans, 5), maybe(st.floats(0.5, 20)), maybe(timings, 5), maybe(times), maybe(st.integers(0, 4)),
       maybe(st.floats(1, 200)))  # fmt: skip
def test_trajectory(plan, duration, timing, t, order, rate):
    trajectory = outcome(lambda: ballplate.Trajectory(plan, duration, timing), "plan", "duration", "timing")
    if trajectory is REFUSED:
        return
    for call, names in [
        (lambda: trajectory.evaluate(t, order), ("t", "order")),
        (lambda: trajectory.phase(t), ("t",)),
        (lambda: trajectory.state(t).u_a, ("t",)),
        (lambda: trajectory.sample(rate).t, ("rate",)),
    ]:
        out = outcome(call, *names)
        assert out is REFUSED or out.shape[0] == (np.size(t) if "t" in names else out.shape[0])


limit_values = st.none() | st.floats(1e-3, 10) | floats
LIMIT_NAMES = ("contact_speed", "contact_acceleration", "contact_jerk", "load_speed", "load_acceleration", "limits",
               "norm")  # fmt: skip


@budget("cheap")
@given(maybe(limit_values, 5), maybe(limit_values, 5), maybe(limit_values, 5), maybe(limit_values, 5),
       maybe(limit_values, 5), maybe(st.sampled_from(["euclidean", "box"]), 5))  # fmt: skip
def test_limits(speed, acceleration, jerk, load_speed, load_acceleration, norm):
    outcome(lambda: ballplate.Limits(contact_speed=speed, contact_acceleration=acceleration, contact_jerk=jerk,
                                     load_speed=load_speed, load_acceleration=load_acceleration, norm=norm),
            *LIMIT_NAMES)  # fmt: skip


@budget("fastest")
@given(maybe(plans, 8), maybe(st.floats(0.01, 1)), maybe(st.floats(0.05, 5)),
       maybe(st.none() | st.floats(0.5, 50), 5), maybe(st.none() | st.floats(0.01, 1), 5),
       maybe(st.sampled_from(["euclidean", "box"]), 5), maybe(st.integers(8, 200) | st.integers(-3, 20), 5),
       maybe(st.none() | st.just(ballplate.Hemisphere(0.2, 1.0, 1.0, friction=0.5)), 5))  # fmt: skip
def test_fastest(plan, speed, acceleration, jerk, load_speed, norm, grid, body):
    limits = outcome(lambda: ballplate.Limits(contact_speed=speed, contact_acceleration=acceleration,
                                              contact_jerk=jerk, load_speed=load_speed, norm=norm),
                     *LIMIT_NAMES)  # fmt: skip
    if limits is REFUSED:
        return
    if isinstance(body, ballplate.Hemisphere) and limits.contact_jerk is not None:
        return  # valid, and seconds a call (a feedforward a step of the slow-down's bisection)
    trajectory = outcome(lambda: fastest_plan(plan, limits, grid, body=body), "plan", "limits", "timing_grid",
                         "body", "load_speed")  # fmt: skip
    assert trajectory is REFUSED or trajectory.duration > 0


COMPARE_ARGUMENTS = ("target", "psi_des", "radius", "methods", "n", "max_polar_angle", "limits", "body", "repeats")


@budget("compare")
@given(maybe(targets, 5), maybe(st.floats(-7, 7), 5), maybe(st.floats(0.2, 2), 5),
       maybe(st.lists(methods, min_size=1, max_size=2, unique=True).map(tuple), 5),
       maybe(st.just("auto") | st.integers(1, 6), 5), maybe(st.none() | st.floats(0.5, 1.5), 5),
       maybe(st.none() | st.builds(ballplate.Limits, contact_speed=st.floats(0.01, 1),
                                   contact_acceleration=st.floats(0.05, 5)), 5),
       maybe(st.just(1), 8))  # fmt: skip
def test_compare(target, psi, radius, methods, n, max_polar_angle, limits, repeats):
    def call():
        try:
            return ballplate.compare(target, psi, radius=radius, methods=methods, n=n,
                                     max_polar_angle=max_polar_angle, limits=limits, repeats=repeats)  # fmt: skip
        except ballplate.InfeasibleTarget as error:  # a method that does not reach the target is a row
            raise AssertionError(f"compare raised {error}") from None

    comparison = outcome(call, *COMPARE_ARGUMENTS, needs=5.0)
    if comparison is REFUSED:
        return
    for row in comparison.rows:
        assert (row.ok and row.residual <= 1e-8 and not row.reason) or (not row.ok and row.reason)
    json.dumps(comparison.to_dict())
    assert str(comparison)


@budget("plot")
@given(maybe(plans, 5), maybe(st.floats(0.05, 1)), maybe(st.floats(0.01, 0.14)), maybe(st.integers(2, 6)),
       maybe(st.sampled_from(["h", "eta"])),
       maybe(st.tuples(st.floats(0.1, 0.19), st.floats(-0.04, 0.04))))  # fmt: skip
def test_plots(plan, radius, a, grid, quantity, shape):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        for call, names in [
            (lambda: plot.plane_path(plan), ("plan",)),
            (lambda: plot.body_path(plan), ("plan",)),
            (lambda: plot.viviani_curves(radius, shape), ("radius", "shapes")),
            (lambda: plot.admissible_region(radius, grid=grid), ("radius", "grid")),
            (lambda: plot.step_surface(radius, quantity, grid=grid), ("radius", "quantity", "grid")),
            (lambda: plot.step_maps(radius, grid=grid, levels=grid), ("radius", "grid", "levels")),
            (lambda: plot.circle_body(a, radius), ("a", "radius")),
            (lambda: plot.circle_plane(a, radius), ("a", "radius")),
        ]:
            ax = outcome(call, *names)
            assert ax is REFUSED or hasattr(ax, "figure")
    finally:
        plt.close("all")


@budget("animate")
@given(maybe(plans, 5), maybe(st.sampled_from(["a.gif", "a.txt", "a.mp4"])), maybe(st.integers(1, 30)),
       maybe(st.integers(1, 2)), maybe(st.integers(8, 12)))  # fmt: skip
def test_animate(tmp_path_factory, plan, name, fps, frames_per_step, dpi):
    path = tmp_path_factory.mktemp("anim") / name if isinstance(name, str) else name
    # Its output is frames: a second each at most (a few 3-D frames of at most 12 dpi take less).
    frames = plan.n * frames_per_step if isinstance(plan, ballplate.Plan) and type(frames_per_step) is int else 0
    out = outcome(lambda: ballplate.animate(plan, path, fps, frames_per_step=frames_per_step, dpi=dpi),
                  "plan", "path", "fps", "frames_per_step", "dpi", needs=frames)  # fmt: skip
    assert out is REFUSED or out.exists()


# -- the command line --------------------------------------------------------------------------

VALUES = ["0.2", "0.3", "-0", "4", "1", "0", "-3", "nan", "inf", "-inf", "1e-320", "1e400", "2.5", "x", "",
          "99999999999999999999", "1e300", "100000000", "viviani", "circles", "cubic", "rest", "--json"]  # fmt: skip
FLAGS = ["--method", "--target", "--psi", "--n", "--radius", "--grid", "--timing", "--duration", "--rate", "--fps",
         "--frames-per-step", "--json", "--out", "--help-me"]  # fmt: skip
COMMANDS = ["plan", "map", "trajectory", "paper", "animate", "nonsense"]


@st.composite
def command_lines(draw, directory):
    command = draw(st.sampled_from(COMMANDS))
    argv = [command]
    for _ in range(draw(st.integers(0, 6))):
        flag = draw(st.sampled_from(FLAGS))
        if flag == "--out":
            # Paper figures and animations take seconds to write: only quickly failing paths for
            # animate, none for paper (it would write figures into the working directory).
            if command == "paper":
                continue
            names = ["out.npz", "out.csv", "missing/x.csv"] if command in ("map", "trajectory") else ["x.txt"]
            argv += [flag, draw(st.sampled_from([str(directory), *(str(directory / n) for n in names)]))]
        else:
            argv += [flag, *draw(st.lists(st.sampled_from(VALUES), max_size=2))]
    return argv


@budget("cli")
@given(st.data())
def test_cli(tmp_path_factory, capsys, data):
    directory = tmp_path_factory.mktemp("cli")
    argv = data.draw(command_lines(directory))
    if argv[0] == "map" and "--grid" not in argv:
        argv += ["--grid", "4"]  # the default 256 x 256 map takes a second
    clock = time.process_time()
    try:
        code = cli.main(argv)
    except SystemExit as exit_:  # argparse: usage errors and --help
        code = exit_.code
    spent = time.process_time() - clock
    written = sum(path.stat().st_size for path in directory.rglob("*") if path.is_file())
    assert spent <= CALL_BOUND + 1e-6 * written, (argv, spent, written)  # a microsecond a byte written
    err = capsys.readouterr().err
    if code:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("ballplate"), (argv, err)
        assert "Traceback" not in err


# -- the explorer ------------------------------------------------------------------------------

SETTING_VALUES = {
    "method": maybe(methods, 8),
    "radius": maybe(st.floats(0.1, 1)),
    "n": maybe(st.one_of(st.just("auto"), st.integers(1, 6))),
    "max_polar_angle": maybe(st.one_of(st.none(), st.floats(0.3, 1.5))),
    "timing": maybe(st.sampled_from(["cubic", "quintic", "rest", "smooth"])),
    "duration": maybe(st.floats(0.1, 5)),
    "goal": maybe(st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3)),
    "goal_body": maybe(st.lists(st.floats(-0.3, 0.3), min_size=2, max_size=2)),
    "start": maybe(st.lists(st.floats(-0.3, 0.3), min_size=5, max_size=5)),
    "unknown": anything,
}
explorer_settings = st.one_of(
    st.fixed_dictionaries({}, optional=SETTING_VALUES),
    anything,
    st.dictionaries(st.text(max_size=4), anything, max_size=2),
)


def _one_line_naming(message: str) -> None:
    assert "\n" not in message, message
    names = (*SETTING_VALUES, "settings", "x", "y", "psi", "u_o", "v_o", "u_a", "v_a", "target")
    infeasible = ("no admissible movement step", "a turn on the spot")
    assert message.startswith(infeasible) or any(message.startswith(f"{name}:") for name in names), message


@budget("plan")
@given(explorer_settings)
def test_explore_scene_and_frames(value):
    """The explorer's settings come from a browser: any value gets a scene or a one-line message
    naming the setting, never an exception."""
    from ballplate import explore

    scene = explore.scene(value)
    if scene["ok"]:
        assert scene["plan"]["residual"] <= 1e-8
        json.dumps(scene, allow_nan=False)
    else:
        _one_line_naming(scene["error"])
    frames = explore.frames(value)
    if not frames["ok"]:
        _one_line_naming(frames["error"])


@budget("plot")
@given(st.fixed_dictionaries({}, optional=SETTING_VALUES))
def test_explorer_widget(value):
    pytest.importorskip("anywidget")
    from ballplate.widgets import Explorer

    widget = outcome(lambda: Explorer(**value), *SETTING_VALUES, "settings", "goal")
    if widget is not REFUSED:
        assert widget.plan is None or widget.plan.residual <= 1e-8


@budget("cheap")
@given(anything, anything)
def test_explore_serve_arguments(port, open_browser):
    """The explorer's serve refuses a bad port or flag before it listens (a valid pair would serve: not drawn)."""
    from ballplate import _checks, explore

    # Valid as the package's own argument checks take them (NumPy integers and bools, 0-d arrays):
    # a narrower notion here let a valid pair through, and the test served on it until killed.
    try:
        _checks.count(port, "port", minimum=0, maximum=65535)
        _checks.flag(open_browser, "open_browser")
    except (TypeError, ValueError):
        pass
    else:
        return
    assert outcome(lambda: explore.serve(port, open_browser=open_browser), "port", "open_browser") is REFUSED


# -- the hemisphere's dynamics (issue 20) ------------------------------------------------------

EXAMPLES["dynamics"] = 60
body_numbers = st.floats(0.05, 2.0)


@budget("cheap")
@given(maybe(body_numbers), maybe(body_numbers), maybe(body_numbers), maybe(st.floats(0, 0.05)),
       maybe(st.none() | body_numbers), maybe(st.none() | body_numbers), maybe(st.floats(1, 20)),
       maybe(arrays(elements=st.floats(-1.5, 1.5))), maybe(arrays(elements=st.floats(-1.5, 1.5))))  # fmt: skip
def test_hemisphere_and_equilibrium_load(radius, mass, load_mass, height, face, friction, gravity, u, v):
    names = ("radius", "mass", "load_mass", "load_height", "face_radius", "friction", "gravity")
    body = outcome(lambda: ballplate.Hemisphere(radius, mass, load_mass, load_height=height, face_radius=face,
                                                friction=friction, gravity=gravity), *names)  # fmt: skip
    if body is REFUSED:
        return
    assert 0 < body.max_polar_angle <= math.pi / 2  # pi / 2 where the centre of mass is just below the centre
    out = outcome(lambda: ballplate.equilibrium_load(body, u, v), "u_o", "v_o")
    assert out is REFUSED or out.shape[-1] == 2


#: What one sample of an actuation needs at most [s] (measured: 4 to 10 microseconds).
SAMPLE_SECONDS = 2e-5


def sample_count(rate, seconds: float) -> float:
    """The samples ``rate`` asks for over ``seconds``: 0 where it is not a positive real number."""
    if np.ndim(rate) != 0 or np.iscomplexobj(rate):
        return 0.0
    try:
        value = float(np.asarray(rate, dtype=float).item())
    except (TypeError, ValueError, OverflowError):
        return 0.0
    return value * seconds if math.isfinite(value) and value > 0 else 0.0


@budget("dynamics")
@given(maybe(st.floats(0.1, 1.5)), maybe(st.floats(1, 300)), maybe(times), maybe(st.integers(0, 2)),
       maybe(st.floats(-0.05, 0.05)), maybe(states))  # fmt: skip
def test_roll_dynamics_and_actuation(duration, rate, t, k, offset, start):
    body = ballplate.Hemisphere(0.2, 1.0, 1.0)
    samples = np.linspace(0.0, 1.0, 11)
    position = np.column_stack([np.full(11, offset if isinstance(offset, float) else 0.0), np.zeros(11)])
    load = (samples, position, np.zeros((11, 2)), np.zeros((11, 2)))
    sim = outcome(lambda: ballplate.roll_dynamics(body, load, ballplate.ContactState(*start) if isinstance(start, tuple)
                                                  else start, duration=duration, rate=rate),
                  "load", "start", "duration", "rate")  # fmt: skip
    assert sim is REFUSED or len(sim.t) == len(sim.normal_force)
    if sim is not REFUSED:
        goal = ballplate.ContactState(*start) if isinstance(start, tuple) else start
        miss = outcome(lambda: sim.miss(goal, duration), "goal", "radius")  # any values as the radius
        assert miss is REFUSED or miss.shape == (5,)
    trajectory = ballplate.plan(method="viviani", **EXAMPLE).trajectory(40.0)
    act = trajectory.actuation(body)
    out = outcome(lambda: act.evaluate(t, k), "t", "k")
    assert out is REFUSED or out.shape == (np.size(t), 2)
    # Its output is samples, each a few microseconds (the trajectory's state and jets at its time):
    # a request of millions is valid and needs its seconds, so the suite leaves those out.
    requested = sample_count(rate, act.end - act.start)
    if requested < 2e5 or requested > 1e10:  # 1e10 samples fit in no memory: refused at once
        out = outcome(lambda: act.sample(rate).t, "rate", needs=SAMPLE_SECONDS * requested)
        assert out is REFUSED or len(out) == math.floor(requested * (1 + 1e-12)) + 1


@budget("plot")
@given(maybe(st.floats(8, 40)), maybe(timings, 5), maybe(st.floats(100, 2000)))
def test_dynamic_error(duration, timing, rate):
    body = ballplate.Hemisphere(0.2, 1.0, 1.0)
    plan = ballplate.plan(method="viviani", **EXAMPLE)
    out = outcome(lambda: ballplate.dynamic_error(plan, body, [duration], timing, rate=rate),
                  "durations", "timing", "rate")  # fmt: skip
    assert out is REFUSED or out.miss.shape == (1, 5)
    assert out is REFUSED or math.isnan(out.threshold)  # one duration: no threshold
