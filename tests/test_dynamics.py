"""The hemisphere's dynamics (issue 20), against independent truths: closed forms of the statics,
the rocking frequency, energy and work, the kinematics (3)-(5) in their angle form, and an
independent Newton-Euler integration in maximal coordinates (tests/independent.py)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import ballplate
import independent
from ballplate.dynamics import ACTUATION_COLUMNS
from ballplate.paper import EXAMPLE

BODY = ballplate.Hemisphere(0.2, 1.0, 1.0)


@functools.cache
def paper_plan() -> ballplate.Plan:
    return ballplate.plan(method="viviani", **EXAMPLE)


def still(position, duration: float, rate: float = 1000.0):
    """A load held at ``position`` as arrays."""
    t = np.linspace(0.0, duration, int(duration * rate) + 1)
    p = np.tile(np.asarray(position, dtype=float), (len(t), 1))
    return t, p, np.zeros_like(p), np.zeros_like(p)


# -- statics ---------------------------------------------------------------------------------


@pytest.mark.parametrize(("m", "h", "rho"), [(1.0, 0.0, None), (0.4, 0.05, 0.15), (2.0, 0.02, 0.1)])
def test_max_polar_angle_is_its_closed_form(m, h, rho):
    body = ballplate.Hemisphere(0.2, 1.0, m, load_height=h, face_radius=rho)
    face = 0.2 if rho is None else rho
    assert body.max_polar_angle == pytest.approx(math.atan(m * face / (3 * 0.2 / 8 - m * h)), abs=1e-15)
    # At that polar angle the equilibrium load is on the rim, in every direction.
    p = body.max_polar_angle
    for beta in np.linspace(0, 2 * np.pi, 7):
        c = np.array([np.sin(p) * np.cos(beta), np.sin(p) * np.sin(beta), -np.cos(p)])
        u, v = math.atan2(-c[0], -c[2]), math.asin(c[1])
        assert np.hypot(*ballplate.equilibrium_load(body, u, v)) == pytest.approx(face, rel=1e-12)


def test_the_equilibrium_load_puts_the_total_centre_of_mass_on_the_contact_normal():
    rng = np.random.default_rng(7)
    bodies = [BODY, ballplate.Hemisphere(0.3, 2.0, 0.7, load_height=0.04, center_of_mass=(0.01, -0.02, -0.1))]
    for body in bodies:
        u, v = rng.uniform(-1.2, 1.2, 200), rng.uniform(-1.2, 1.2, 200)
        load = ballplate.equilibrium_load(body, u, v)
        c = ballplate.ContactState(u, v, 0 * u, 0 * u, 0 * u).body(body.radius)
        points = np.column_stack([load, np.full(len(u), body.load_height)])
        total = (body.mass * np.array(body.center_of_mass) + body.load_mass * points) / body.total_mass
        distance = np.linalg.norm(np.cross(total, c), axis=1) / body.radius
        assert distance.max() < 1e-12 * body.radius and (np.einsum("ij,ij->i", total, c) > 0).all()


def test_bad_bodies_name_their_argument():
    for kwargs, name in [
        ({"radius": 0.0}, "radius"),
        ({"mass": float("nan")}, "mass"),
        ({"load_mass": -1.0}, "load_mass"),
        ({"friction": 0.0}, "friction"),
        ({"friction": float("inf")}, "friction"),
        ({"gravity": -9.81}, "gravity"),
        ({"face_radius": -0.1}, "face_radius"),
        ({"load_height": 0.08}, "load_height"),  # m h > 3 M R / 8: unstable
        ({"inertia": np.diag([1.0, -1.0, 1.0])}, "inertia"),
    ]:
        args = {"radius": 0.2, "mass": 1.0, "load_mass": 1.0} | kwargs
        with pytest.raises(ValueError, match=rf"^{name}:"):
            ballplate.Hemisphere(**args)


# -- frames and the quasi-static actuation -----------------------------------------------------


def test_at_the_pole_with_psi_zero_the_body_axes_are_the_planes():
    # A load moved along the body's +x (then +y) rolls the body along the plane's +x (+y), the
    # contact point staying under the total centre of mass: the body's x and y are the plane's; z
    # is up, since the body with its centre of mass below its centre is the stable one.
    for axis in (0, 1):
        position = np.zeros(2)
        position[axis] = 0.02
        sim = ballplate.roll_dynamics(BODY, still(position, 0.3))
        moved = np.array([sim.final.u_a, sim.final.v_a])
        assert moved[axis] > 1e-4 and abs(moved[1 - axis]) < 1e-12
    # The quasi-static load leads the motion in the body frame as on the plane.
    trajectory = paper_plan().trajectory(20.0)
    act = trajectory.actuation(BODY)
    t = np.array([0.05])
    velocity, load = trajectory.evaluate(t, 1)[0], act.evaluate(t)[0]
    assert np.dot(velocity, load) / (np.linalg.norm(velocity) * np.linalg.norm(load)) > 0.999


def test_the_actuation_derivatives_are_the_positions():
    act = paper_plan().trajectory(20.0).actuation(BODY)
    assert (act.start, act.end, act.dynamic) == (0.0, 20.0, False)
    t = np.linspace(0.5, 19.5, 13)
    delta = 1e-4
    for k in (1, 2):
        difference = (act.evaluate(t + delta, k - 1) - act.evaluate(t - delta, k - 1)) / (2 * delta)
        scale = np.abs(act.evaluate(t, k)).max()
        assert np.abs(difference - act.evaluate(t, k)).max() < 1e-6 * scale
    # The load is the equilibrium load of the trajectory's contact point.
    s = act.trajectory.state(t)
    # (to rounding: the jets take the body point from the state, equilibrium_load from (u_o, v_o))
    direct = ballplate.equilibrium_load(BODY, s.u_o, s.v_o)
    assert np.abs(act.evaluate(t) - direct).max() <= 4 * np.finfo(float).eps * BODY.radius
    assert np.isnan(act.evaluate([-1.0, 21.0])).all()


def test_sample_and_csv(tmp_path):
    act = paper_plan().trajectory(10.0).actuation(BODY)
    samples = act.sample(50.0)
    assert len(samples.t) == 501 and samples.derivatives.shape == (501, 3, 2)
    path = tmp_path / "load.csv"
    assert act.to_csv(path, 50.0) == 501
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert path.read_text().splitlines()[0] == ",".join(ACTUATION_COLUMNS)
    assert np.allclose(table[:, 1:3], act.evaluate(table[:, 0]), rtol=0, atol=1e-15)


def test_a_contact_beyond_what_the_load_holds_is_refused_with_its_time():
    small = ballplate.Hemisphere(0.2, 1.0, 1.0, face_radius=0.1)  # max_polar_angle = atan(4 / 3)
    with pytest.raises(ballplate.ActuationLimit, match="at t = ") as info:
        paper_plan().trajectory(10.0).actuation(small)
    assert info.value.reason == "face" and 0 < info.value.time < 10.0
    # A plan made with the body's polar limit is one the load holds.
    plan = ballplate.plan(method="viviani", **(EXAMPLE | {"n": "auto"}), max_polar_angle=small.max_polar_angle)
    assert plan.n > EXAMPLE["n"]
    plan.trajectory(10.0).actuation(small)


def test_a_composite_trajectory_is_actuated_from_its_start():
    start = ballplate.ContactState(0.2, -0.1, 0.1, 0.05, 0.3)
    goal = ballplate.ContactState(0.0, 0.0, 0.3, 0.2, 0.5)
    composite = ballplate.plan_between(start, goal, method="viviani", radius=0.2, max_polar_angle=BODY.max_polar_angle)
    act = composite.trajectory(30.0).actuation(BODY)
    first = act.evaluate([0.0])[0]
    assert np.allclose(first, ballplate.equilibrium_load(BODY, start.u_o, start.v_o), atol=1e-15)


# -- dynamics against independent truths -------------------------------------------------------


def test_energy_is_conserved_with_the_load_fixed():
    load = (0.03, -0.02)
    start = ballplate.ContactState(-0.2, -0.3, 0.0, 0.0, 0.1)
    sim = ballplate.roll_dynamics(BODY, still(load, 20.0, 100.0), start, rate=2000.0)
    every = slice(None, None, 400)
    positions = np.tile(load, (len(sim.t[every]), 1))
    state = ballplate.ContactState(*(np.asarray(x)[every] for x in sim.state))
    energy = independent.mechanical_energy(BODY, state, sim.angular_velocity[every], positions, 0 * positions)
    lowest = energy.min() - 0.1  # a scale: the energy above the lowest state is a fraction of a joule
    assert np.ptp(energy) / (energy[0] - lowest) < 1e-9


def test_the_drive_does_the_work_of_the_energy_change():
    t = np.linspace(0.0, 6.0, 6001)
    p = np.column_stack([0.01 * np.sin(1.3 * t), 0.006 * (1 - np.cos(0.7 * t))])
    v = np.column_stack([0.013 * np.cos(1.3 * t), 0.0042 * np.sin(0.7 * t)])
    a = np.column_stack([-0.0169 * np.sin(1.3 * t), 0.00294 * np.cos(0.7 * t)])
    sim = ballplate.roll_dynamics(BODY, (t, p, v, a), rate=1000.0)
    energy = independent.mechanical_energy(BODY, sim.state, sim.angular_velocity, p, v)
    # The drive's power: the body's force on the load, m (a_L - g), times the load's velocity
    # relative to the body, Q p'; a_L from the simulated motion (alpha by differences).
    alpha = np.gradient(sim.angular_velocity, sim.t, axis=0)
    drive = []
    for i in range(len(t)):
        Q = independent.contact_orientation(sim.state.u_o[i], sim.state.v_o[i], sim.state.psi[i], BODY.radius)
        w = sim.angular_velocity[i]
        q_l = Q @ np.array([p[i, 0], p[i, 1], BODY.load_height])
        arm = np.array([0.0, 0.0, BODY.radius]) + q_l
        rel_v, rel_a = Q @ np.append(v[i], 0.0), Q @ np.append(a[i], 0.0)
        a_l = np.cross(alpha[i], arm) + np.cross(w, np.cross(w, q_l)) + 2 * np.cross(w, rel_v) + rel_a
        drive.append(BODY.load_mass * (a_l + np.array([0.0, 0.0, BODY.gravity])) @ rel_v)
    work = np.trapezoid(drive, sim.t)
    assert abs(work) > 1e-4 and abs(energy[-1] - energy[0] - work) < 1e-5 * abs(work)


def test_the_contact_state_obeys_the_kinematics_without_spin():
    trajectory = paper_plan().trajectory(40.0)
    sim = ballplate.roll_dynamics(BODY, trajectory.actuation(BODY))
    s, dt = sim.state, sim.t[1] - sim.t[0]
    d = {name: np.gradient(np.asarray(getattr(s, name)), dt) for name in ("u_o", "v_o", "u_a", "v_a", "psi")}
    # (3)-(5) in the angle form of the chart: the plane velocity of the body's rolling, psi' from
    # the body curve's geodesic turn.
    R, u, v, psi = BODY.radius, np.asarray(s.u_o), np.asarray(s.v_o), np.asarray(s.psi)
    du = -R * np.cos(v) * d["u_o"] * np.cos(psi) + R * d["v_o"] * np.sin(psi)
    dv = R * np.cos(v) * d["u_o"] * np.sin(psi) + R * d["v_o"] * np.cos(psi)
    inner = slice(2, -2)
    speed = np.hypot(d["u_a"], d["v_a"]).max()
    assert np.abs(du - d["u_a"])[inner].max() < 1e-4 * speed
    assert np.abs(dv - d["v_a"])[inner].max() < 1e-4 * speed
    assert np.abs(np.sin(v) * d["u_o"] - d["psi"])[inner].max() < 1e-4 * np.abs(d["u_o"]).max()
    assert not np.any(sim.angular_velocity[:, 2])
    del u


def test_the_core_agrees_with_newton_euler_in_maximal_coordinates():
    duration = 40.0
    act = paper_plan().trajectory(duration).actuation(BODY)
    nodes = np.linspace(0.0, duration, 8001)
    jets = act._defined(nodes)
    from scipy.interpolate import BPoly

    curves = [BPoly.from_derivatives(nodes, jets[:, [c, c + 2, c + 4]]) for c in (0, 1)]
    derivatives = [[curve.derivative(k) if k else curve for k in range(3)] for curve in curves]

    def load(t):
        return tuple(np.array([derivatives[0][k](t), derivatives[1][k](t)]) for k in range(3))

    check = np.linspace(0.0, duration, 41)
    reference = independent.newton_euler(BODY, load, ballplate.ContactState(0.0, 0.0, 0.0, 0.0, 0.0), check)
    sim = ballplate.roll_dynamics(BODY, act, rate=4000.0)
    rows = np.round(check * 4000).astype(int)
    s = sim.state
    for j, i in enumerate(rows):
        Q = independent.contact_orientation(s.u_o[i], s.v_o[i], s.psi[i], BODY.radius)
        assert np.abs(Q - reference["orientation"][j]).max() < 1e-8
        centre = np.array([s.u_a[i], s.v_a[i], BODY.radius])
        assert np.linalg.norm(centre - reference["center"][j]) < 1e-8 * BODY.radius
    assert np.abs(sim.normal_force[rows] - reference["force"][:, 2]).max() < 1e-6


def test_small_rocking_has_the_closed_form_frequency():
    load = np.array([0.05, 0.0])
    M, m, R, g = BODY.mass, BODY.load_mass, BODY.radius, BODY.gravity
    com, p = np.array(BODY.center_of_mass), np.array([0.05, 0.0, 0.0])
    centre = (M * com + m * p) / (M + m)
    d = np.linalg.norm(centre)
    arm = lambda x: (x - centre)[0] ** 2 + (x - centre)[2] ** 2  # noqa: E731
    inertia = np.array(BODY.inertia)[1, 1] + M * arm(com) + m * arm(p) + (M + m) * (R - d) ** 2
    expected = math.sqrt((M + m) * g * d / inertia)
    u_eq = math.atan2(-centre[0], -centre[2])
    start = ballplate.ContactState(u_eq + 1e-4, 0.0, 0.0, 0.0, 0.0)
    sim = ballplate.roll_dynamics(BODY, still(load, 20.0, 100.0), start, rate=1000.0)
    x = np.asarray(sim.state.u_o) - u_eq
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = sim.t[up] + (sim.t[1] - sim.t[0]) * x[up] / (x[up] - x[up + 1])
    measured = 2 * math.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    assert measured == pytest.approx(expected, rel=1e-6)


# -- what the dynamics do to a plan; the feedforward -------------------------------------------

DURATIONS = np.array([16.0, 32.0, 64.0, 128.0, 256.0])


@functools.cache
def paper_dynamic_error() -> ballplate.DynamicError:
    return ballplate.dynamic_error(paper_plan(), BODY, DURATIONS)


def test_the_dynamic_error_falls_at_least_as_fast_as_one_over_the_duration():
    result = paper_dynamic_error()
    largest = result.largest
    # The quasi-static threshold, measured: past it every doubling at least halves the miss.
    past = DURATIONS >= 64.0
    ratios = largest[past][1:] / largest[past][:-1]
    assert (ratios <= 0.5).all(), (largest, ratios)
    assert result.threshold <= 64.0
    assert (result.rocking[past] < 0.1).all() and np.isnan(result.rim[past]).all()


def test_the_threshold_is_where_the_miss_starts_falling_as_one_over_the_duration():
    def threshold(durations, largest):
        miss = np.column_stack([largest, np.zeros((len(largest), 4))])
        nothing = np.full(len(largest), np.nan)
        return ballplate.DynamicError(np.array(durations), miss, nothing, nothing).threshold

    # miss * T: nan, 4, 2, 2, 1 (1 / T or faster from 2 s); the order of the durations does not matter.
    assert threshold([1.0, 2.0, 4.0, 8.0, 16.0], [np.nan, 2.0, 0.5, 0.25, 1 / 16]) == 2.0
    assert threshold([16.0, 4.0, 1.0, 8.0, 2.0], [1 / 16, 0.5, np.nan, 0.25, 2.0]) == 2.0
    assert threshold([1.0, 2.0, 4.0], [1.0, 0.6, 0.2]) == 2.0  # 1, 1.2, 0.8: slower than 1 / T at first
    assert math.isnan(threshold([1.0, 2.0], [1.0, 0.6]))  # the longest two: slower than 1 / T
    assert math.isnan(threshold([1.0, 2.0], [1.0, np.nan]))  # the longest reached the rim
    assert math.isnan(threshold([1.0], [1.0]))


def test_the_feedforward_meets_the_plan_where_quasi_statics_miss():
    duration = 32.0
    result = paper_dynamic_error()
    assert result.largest[list(DURATIONS).index(duration)] > 1e-2
    trajectory = paper_plan().trajectory(duration)
    act = trajectory.actuation(BODY, dynamic=True)
    assert act.dynamic and act.start < 0 and act.end > duration
    # Its tails: within 1e-9 R of the rest equilibria (the pole's: the face's centre).
    ends = act.evaluate([act.start, act.end])
    assert np.abs(ends).max() < 1e-9 * BODY.radius
    sim = ballplate.roll_dynamics(BODY, act)
    goal = trajectory.state([duration])
    miss = sim.miss(goal, BODY.radius)
    assert miss.max() < 1e-6, miss
    # Before t = 0 the contact point stays put (measured: 4e-12 R) while the load moves ahead of
    # the body (to 1e-4 R): the stable inversion's pre-actuation.
    before = np.flatnonzero(sim.t < 0.0)
    assert np.abs(np.column_stack([sim.state.u_a, sim.state.v_a])[before]).max() < 1e-9 * BODY.radius
    assert np.abs(sim.load[before]).max() > 1e-5 * BODY.radius


def test_a_feedforward_the_body_cannot_make_is_refused_with_its_time_and_reason():
    with pytest.raises(ballplate.ActuationLimit) as info:
        paper_plan().trajectory(2.0).actuation(BODY, dynamic=True)
    assert info.value.reason in ("face", "lift-off", "slip") and -5 < info.value.time < 7
    slippery = ballplate.Hemisphere(0.2, 1.0, 1.0, friction=1e-4)
    with pytest.raises(ballplate.ActuationLimit, match="slip") as info:
        paper_plan().trajectory(32.0).actuation(slippery, dynamic=True)
    assert info.value.reason == "slip"


def test_bad_dynamics_arguments_name_the_argument():
    act = paper_plan().trajectory(10.0).actuation(BODY)
    for kwargs, name in [({"rate": 0.0}, "rate"), ({"duration": -1.0}, "duration"), ({"rate": float("nan")}, "rate")]:
        with pytest.raises(ValueError, match=rf"^{name}:"):
            ballplate.roll_dynamics(BODY, act, **kwargs)
    with pytest.raises(ValueError, match=r"^durations:"):
        ballplate.dynamic_error(paper_plan(), BODY, [10.0, 0.0])
    with pytest.raises(ValueError, match=r"^k:"):
        act.evaluate([1.0], 3)
    with pytest.raises(TypeError, match=r"^body:"):
        ballplate.roll_dynamics("body", act)
    with pytest.raises(ValueError, match=r"^load:"):
        ballplate.roll_dynamics(BODY, ([0.0, 1.0, 3.0], np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2))))


def test_plots(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from ballplate import plot

    act = paper_plan().trajectory(20.0).actuation(BODY)
    ax = plot.actuation(act, BODY)
    assert ax.get_aspect() == 1.0
    result = ballplate.DynamicError(DURATIONS[:2], np.full((2, 5), 1e-2), np.array([0.1, 0.05]), np.full(2, np.nan))
    ax = plot.dynamic_error(result)
    assert ax.get_xscale() == "log"
