"""The step map over whole arrays, its CLI, and the planner's accuracy after the speed work."""

import math
import subprocess
import sys

import numpy as np
import pytest

import ballplate
from ballplate.cli import main


def test_viviani_step_matches_reference_steps(reference):
    for s in reference["viviani_steps"]:
        h, eta = ballplate.viviani_step(s["a"], s["b"], s["radius"])
        assert abs(h / s["radius"] - s["h_over_R"]) < 1e-10
        assert abs(eta - s["eta"]) < 1e-10


def test_extrapolated_and_plain_rk4_agree_and_validate():
    a, b = np.array([0.15, 0.13]), np.array([0.01, 0.005])
    h_x, eta_x = ballplate.viviani_step(a, b, 0.2, steps=128, extrapolate=True)
    h_p, eta_p = ballplate.viviani_step(a, b, 0.2, steps=2048, extrapolate=False)
    assert np.max(np.abs(h_x - h_p)) / 0.2 < 1e-9
    assert np.max(np.abs(eta_x - eta_p)) < 1e-12
    ballplate.viviani_step(a, b, 0.2, steps=7, extrapolate=False)  # odd is fine for plain RK4
    with pytest.raises(ValueError, match="steps"):
        ballplate.viviani_step(a, b, 0.2, steps=7, extrapolate=True)


def test_step_map_is_nan_exactly_outside_the_region():
    m = ballplate.step_map("viviani", 0.2, grid=32, steps=64)
    mask = ballplate.viviani_admissible(m.a, m.b, 0.2)
    assert m.h.shape == m.eta.shape == (32, 32)
    assert np.isnan(m.h[~mask]).all() and np.isnan(m.eta[~mask]).all()
    assert np.isfinite(m.h[mask]).all() and np.isfinite(m.eta[mask]).all()
    # h(a, -b) = h(a, b), eta(a, -b) = -eta(a, b) (to the discretization error at 64 steps):
    # the grid is symmetric in b.
    assert np.allclose(m.h, m.h[:, ::-1], rtol=0, atol=1e-7, equal_nan=True)
    assert np.allclose(m.eta, -m.eta[:, ::-1], rtol=0, atol=1e-7, equal_nan=True)


def test_paper_plans_after_speedup(reference):
    ex = reference["example"]
    for method in ("viviani", "circles"):
        p = ballplate.plan(ex["target"], ex["psi_des"], ex["n"], method=method, radius=ex["radius"])
        r = reference[method]
        assert abs(p.a - r["a"]) < 1e-8 and abs(p.b - r["b"]) < 1e-8 and abs(p.theta - r["theta"]) < 1e-8
        assert p.residual <= 1e-10


def test_cli_map_writes_npz(tmp_path):
    out = tmp_path / "map.npz"
    assert main(["map", "--method", "viviani", "--radius", "0.2", "--grid", "16", "--out", str(out)]) == 0
    with np.load(out) as d:
        assert sorted(d.files) == ["a", "b", "eta", "h"]
        assert d["h"].shape == (16, 16)
        expected = ballplate.step_map("viviani", 0.2, grid=16)
        np.testing.assert_array_equal(d["h"], expected.h)
        np.testing.assert_array_equal(d["eta"], expected.eta)
    assert main(["map", "--method", "circles", "--grid", "8", "--out", str(tmp_path / "c.npz")]) == 0


@pytest.mark.parametrize(
    "args",
    [
        ["map", "--radius", "-1", "--out", "x.npz"],
        ["map", "--grid", "1", "--out", "x.npz"],
        ["map", "--out", "/nonexistent-dir/x.npz"],
        ["map", "--method", "ellipses", "--out", "x.npz"],
        ["map"],
    ],
)
def test_cli_map_errors_are_one_line(args, tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "ballplate.cli", *args], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert run.returncode != 0
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "error" in run.stderr
    assert not (tmp_path / "x.npz").exists()


def test_map_accuracy_at_interior_cells():
    """The benchmark's accuracy check at a reduced grid: 128 steps extrapolated, within 1e-9."""
    m = ballplate.step_map("viviani", 0.2, grid=48, steps=128)
    ref = ballplate.step_map("viviani", 0.2, grid=48, steps=2048, extrapolate=False)
    inner = (m.a - np.abs(m.b) >= 0.55 * 0.2) & (m.a + np.abs(m.b) <= 0.95 * 0.2) & np.isfinite(m.h)
    assert inner.sum() > 100
    assert np.max(np.abs(m.h - ref.h)[inner]) / 0.2 <= 1e-9
    assert np.max(np.abs(m.eta - ref.eta)[inner]) <= 1e-9
    assert math.isfinite(float(np.nanmax(m.h)))
