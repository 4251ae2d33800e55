"""The plots, the paper's figures and the animation draw the library's own data."""

import json
import math
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

import ballplate
from ballplate import cli, figures, plot
from ballplate.animate import orientation
from ballplate.paper import example_plans

R = 0.2
RED, BLUE = matplotlib.colors.to_rgba("red"), matplotlib.colors.to_rgba("blue")


@pytest.fixture(scope="module")
def plans():
    return example_plans()


@pytest.fixture(autouse=True)
def no_show(monkeypatch):
    def show(*args, **kwargs):
        raise AssertionError("plt.show() called")

    monkeypatch.setattr(plt, "show", show)
    yield
    plt.close("all")


def joined(lines, coordinates):
    """The data of consecutive lines without the sample each repeats from the one before."""
    parts = [np.column_stack([getattr(line, f"get_{c}data")() for c in coordinates]) for line in lines]
    return np.vstack([parts[0]] + [part[1:] for part in parts[1:]])


def half_step_lines(ax):
    return [line for line in ax.get_lines() if matplotlib.colors.to_rgba(line.get_color()) in (RED, BLUE)]


def non_blank(path):
    pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
    return pixels.std() > 10.0


class StandInTrajectory:
    """What ``Plan.trajectory`` (issue 3) returns: here a contact point on a unit circle, one
    movement step (``phi`` over 4 pi) per second."""

    def __init__(self, duration, timing):
        self.duration, self.timing = float(duration), timing
        self.junctions = np.arange(0.0, self.duration + 0.25, 0.5)

    def evaluate(self, t, order):
        assert order == 1
        t = np.asarray(t)
        return np.column_stack([np.cos(t), -np.sin(t)])

    def phase(self, t):
        return (4 * math.pi * np.asarray(t)) % (4 * math.pi)


class StandInPlan:
    def __init__(self):
        self.timings = []

    def trajectory(self, duration, timing="cubic"):
        self.timings.append(timing)
        return StandInTrajectory(duration, timing)


# --- plane and body paths (Figs. 5 and 10) ---------------------------------------------------


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_plane_path_draws_the_simulated_contact_point(plans, method):
    plan = plans[method]
    _, given = plt.subplots()
    ax = plot.plane_path(plan, ax=given)
    assert ax is given
    sim = ballplate.simulate(plan, 512)
    lines = half_step_lines(ax)
    assert len(lines) == 2 * plan.n
    np.testing.assert_allclose(joined(lines, "xy"), np.column_stack([sim.u_a, sim.v_a]), atol=0)
    colours = [matplotlib.colors.to_rgba(line.get_color()) for line in lines]
    assert colours == [RED, BLUE] * plan.n
    # The red lines are the first half-steps: phi mod 4 pi below 2 pi.
    start = 0
    for line, colour in zip(lines, colours, strict=True):
        phase = (sim.phi[start : start + len(line.get_xdata())] % (4 * math.pi))[1:-2]  # off the joins
        assert ((phase < 2 * math.pi) == (colour == RED)).all()
        start += len(line.get_xdata()) - 1
    assert ax.get_xlabel() == "$u_a$ [m]" and ax.get_ylabel() == "$v_a$ [m]"
    assert ax.get_aspect() == 1.0


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_body_path_draws_the_simulated_body_curve_on_3d_axes(plans, method):
    plan = plans[method]
    ax = plot.body_path(plan)
    assert ax.name == "3d"
    sim = ballplate.simulate(plan, 512)
    lines = half_step_lines(ax)
    points = joined(lines, ["x", "y"])
    z = np.concatenate([lines[0].get_data_3d()[2]] + [line.get_data_3d()[2][1:] for line in lines[1:]])
    np.testing.assert_allclose(np.column_stack([points, z]), sim.body, atol=0)
    assert ax.collections, "the hemisphere is drawn"


def test_3d_plots_refuse_2d_axes(plans):
    _, flat = plt.subplots()
    with pytest.raises(TypeError, match="ax"):
        plot.body_path(plans["viviani"], ax=flat)
    with pytest.raises(TypeError, match="plan"):
        plot.plane_path("viviani")


# --- Fig. 3 ---------------------------------------------------------------------------------


def test_circle_plane_is_the_arc_of_6_to_8():
    a = 0.0846
    ax = plot.circle_plane(a, R)
    (arc,) = half_step_lines(ax)
    u, v = arc.get_xdata(), arc.get_ydata()
    k = math.sqrt(1 - (a / R) ** 2)
    r, zeta = a / k, 2 * math.pi * k  # (6), (7)
    np.testing.assert_allclose(np.hypot(u, v - r), r, rtol=1e-9)
    assert math.hypot(u[-1], v[-1]) == pytest.approx(2 * r * math.sin(zeta / 2), rel=1e-9)  # (8)
    body = plot.circle_body(a, R)
    (circle,) = half_step_lines(body)
    assert np.allclose(np.linalg.norm(np.column_stack(circle.get_data_3d()), axis=1), R)
    with pytest.raises(ValueError, match="a: must be < R / sqrt"):
        plot.circle_plane(0.15, R)


# --- Fig. 6 ---------------------------------------------------------------------------------


def test_velocity_draws_the_trajectory_rates_coloured_by_phase():
    trajectory = StandInTrajectory(2.0, "cubic")
    _, given = plt.subplots()
    ax = plot.velocity(trajectory, ax=given)
    assert ax is given
    lines = half_step_lines(ax)
    solid = [line for line in lines if line.get_linestyle() == "-"]
    dotted = [line for line in lines if line.get_linestyle() == ":"]
    assert len(solid) == len(dotted) == 4  # two steps of two half-steps
    t = joined(solid, "x")[:, 0]
    assert set(trajectory.junctions) <= set(t)
    np.testing.assert_allclose(joined(solid, "xy")[:, 1], np.cos(t))
    np.testing.assert_allclose(joined(dotted, "xy")[:, 1], -np.sin(t))
    for line in solid:
        inner = line.get_xdata()[1:-1]
        first = trajectory.phase(inner) < 2 * math.pi
        assert first.all() if matplotlib.colors.to_rgba(line.get_color()) == RED else not first.any()
    with pytest.raises(TypeError, match="trajectory"):
        plot.velocity(object())


def test_velocity_figure_uses_cubic_and_quintic_trajectories():
    stand_in = StandInPlan()
    fig = figures.velocity_figure(stand_in, duration=2.0)
    assert stand_in.timings == ["cubic", "quintic"]
    assert [ax.get_title() for ax in fig.axes] == ["cubic timing", "quintic timing"]


# --- Figs. 7, 8, 9 ----------------------------------------------------------------------------


def test_viviani_curves_are_the_plans_body_curve_and_its_projections(plans):
    plan = plans["viviani"]
    ax = plot.viviani_curves(R, (plan.a, plan.b))
    lines = ax.get_lines()
    curve = np.column_stack(lines[0].get_data_3d())
    phi = np.linspace(0.0, 4 * math.pi, len(curve))
    c, s = math.cos(plan.theta), math.sin(plan.theta)
    expected = plan.body_curve(phi) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])  # undo the heading
    np.testing.assert_allclose(curve, expected, atol=1e-12)
    for axis, wall, line in zip(range(3), (-R, R, 0.0), lines[1:], strict=True):
        projection = np.column_stack(line.get_data_3d())
        assert (projection[:, axis] == wall).all()
        others = [i for i in range(3) if i != axis]
        np.testing.assert_allclose(projection[:, others], curve[:, others])
    with pytest.raises(ValueError, match=r"shapes: .*admissible"):
        plot.viviani_curves(R, (0.15, 0.06))
    with pytest.raises(ValueError, match="shapes"):
        plot.viviani_curves(R)


def test_admissible_fill_is_viviani_admissible():
    ax = plot.admissible_region(R, grid=200)
    (mesh,) = [c for c in ax.collections if isinstance(c, matplotlib.collections.QuadMesh)]
    filled = ~np.ma.getmaskarray(mesh.get_array()).reshape(200, 200)
    a, b = np.meshgrid(np.linspace(0.45, 1.05, 200), np.linspace(-0.3, 0.3, 200), indexing="ij")
    np.testing.assert_array_equal(filled, ballplate.viviani_admissible(a * R, b * R, R))
    assert 0.1 < filled.mean() < 0.5
    assert ax.get_xlabel() == "$a/R$" and ax.get_ylabel() == "$b/R$"


def test_step_map_contours_are_level_lines_of_the_viviani_step():
    ax = plot.step_maps(R, grid=64, levels=5)
    h_lines, eta_lines = [c for c in ax.collections if isinstance(c, matplotlib.contour.ContourSet)]
    for contours, column, colour in ((h_lines, 0, "blue"), (eta_lines, 1, "red")):
        assert matplotlib.colors.to_rgba(contours.get_edgecolor()[0]) == matplotlib.colors.to_rgba(colour)
        checked = 0
        for level, path in zip(contours.levels, contours.get_paths(), strict=True):
            if len(path.vertices) == 0:
                continue
            a, b = path.vertices[:: max(1, len(path.vertices) // 5)].T
            value = np.array(ballplate.viviani_step(a * R, b * R, R))[column]
            value = value / R if column == 0 else value
            finite = np.isfinite(value)
            np.testing.assert_allclose(value[finite], level, atol=0.02)
            checked += finite.sum()
        assert checked > 10


def test_step_surface_checks_quantity():
    assert plot.step_surface(R, "eta", grid=16).name == "3d"
    with pytest.raises(ValueError, match="quantity"):
        plot.step_surface(R, "zeta")


def test_missing_matplotlib_names_the_extra(plans, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match=r'pip install "ballplate\[plot\]"'):
        plot.plane_path(plans["viviani"])


# --- the paper command ------------------------------------------------------------------------

FIGURES = [
    "fig3_circle.png",
    "fig5_circles_plan.png",
    "fig6_velocity.png",
    "fig7_viviani_curves.png",
    "fig8_admissible.png",
    "fig9_step_maps.png",
    "fig10_viviani_plan.png",
    "reachable_sets.png",
]


def test_paper_command_writes_the_figures_and_summary(tmp_path, capsys, plans):
    assert cli.main(["paper", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for name in FIGURES:
        assert (tmp_path / name).is_file() and non_blank(tmp_path / name), name
        assert f"wrote {tmp_path / name}" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    for method, plan in plans.items():
        assert summary["plans"][method] == plan.to_dict()
        assert summary["plans"][method]["residual"] < 1e-8


def test_paper_command_without_out_prints_only_the_table(capsys):
    assert cli.main(["paper"]) == 0
    out = capsys.readouterr().out
    assert "viviani" in out and "wrote" not in out


# --- the rolling hemisphere ----------------------------------------------------------------


@pytest.mark.parametrize("method", ["circles", "viviani"])
def test_orientation_rolls_without_slipping_or_spinning(plans, method):
    plan = plans[method]
    sim = ballplate.simulate(plan, 4096)
    q = orientation(sim.u_o, sim.v_o, sim.psi)
    np.testing.assert_allclose(q @ np.swapaxes(q, -1, -2), np.broadcast_to(np.eye(3), q.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(q), 1.0, atol=1e-12)
    centre = np.column_stack([sim.u_a, sim.v_a, np.full_like(sim.u_a, plan.radius)])
    contact = np.einsum("nij,nj->ni", q, sim.body) + centre
    np.testing.assert_allclose(contact, np.column_stack([sim.u_a, sim.v_a, 0 * sim.u_a]), atol=1e-14)
    # The body point at the contact does not move (no slip), and the body does not turn about the
    # plane's normal (no spin, (5)); central differences over phi.
    dphi = (sim.phi[2:] - sim.phi[:-2])[:, None]
    slip = (np.einsum("nij,nj->ni", q[2:] - q[:-2], sim.body[1:-1]) + centre[2:] - centre[:-2]) / dphi
    spin = np.einsum("nij,nkj->nik", q[2:] - q[:-2], q[1:-1])[:, 1, 0] / dphi[:, 0]
    speed = np.hypot(np.diff(sim.u_a), np.diff(sim.v_a)).max() / np.diff(sim.phi).max()
    assert np.abs(slip).max() < 1e-4 * speed
    assert np.abs(spin).max() < 1e-4


def test_orientation_is_the_identity_at_the_start():
    np.testing.assert_allclose(orientation(0.0, 0.0, 0.0), np.eye(3), atol=1e-15)


def test_animation_of_the_paper_viviani_plan(plans, tmp_path):
    path = ballplate.animate(plans["viviani"], tmp_path / "roll.gif", fps=30)
    gif = Image.open(path)
    assert gif.n_frames == 4 * 40 + 1
    gif.seek(gif.n_frames // 2)
    frame = np.asarray(gif.convert("RGB"), dtype=int)
    r, g, b = frame[..., 0], frame[..., 1], frame[..., 2]
    assert frame.std() > 10.0
    assert ((r > 180) & (g < 80) & (b < 80)).sum() > 50, "red trace"
    assert ((b > 180) & (r < 80) & (g < 80)).sum() > 20, "blue trace"
    assert ((r - b > 40) & (g - b > 15) & (r < 240)).sum() > 500, "the tan hemisphere"
    assert ((abs(r - g) < 6) & (abs(g - b) < 6) & (r > 200) & (r < 235)).sum() > 2000, "the grey plane"


def test_animate_checks_its_arguments(plans, tmp_path):
    with pytest.raises(ValueError, match=r"path: must end in .gif or .mp4"):
        ballplate.animate(plans["viviani"], tmp_path / "roll.avi")
    with pytest.raises(TypeError, match="plan"):
        ballplate.animate("viviani", tmp_path / "roll.gif")
    with pytest.raises(ValueError, match="fps"):
        ballplate.animate(plans["viviani"], tmp_path / "roll.gif", fps=0)


def test_animate_command(tmp_path, capsys):
    out = tmp_path / "roll.gif"
    argv = [
        "animate",
        "--method",
        "circles",
        "--n",
        "4",
        "--radius",
        "0.2",
        "--frames-per-step",
        "4",
        "--out",
        str(out),
    ]
    assert cli.main(argv) == 0
    assert Image.open(out).n_frames == 17 and f"wrote {out}" in capsys.readouterr().out
