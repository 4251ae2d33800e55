"""The command line: output, JSON, and one-line errors with a non-zero exit."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import ballplate


def run(*args):
    return subprocess.run([sys.executable, "-m", "ballplate.cli", *args], capture_output=True, text=True)


def test_paper_prints_both_plans_beside_the_paper():
    out = run("paper")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    circles = next(line for line in lines if line.startswith("circles")).split()
    viviani = next(line for line in lines if line.startswith("viviani")).split()
    assert [round(float(v), 4) for v in circles[1:7:2]] == [0.0846, 0.0751, -1.6410]
    assert [round(float(v), 4) for v in viviani[1:7:2]] == [0.1495, 0.0072, -0.1491]
    assert float(circles[-1]) < 1e-9 and float(viviani[-1]) < 1e-9


def test_plan_json_is_the_plan():
    out = run(
        "plan",
        "--method",
        "viviani",
        "--target",
        "0.2",
        "0.3",
        "--psi",
        str(math.pi / 6),
        "--n",
        "4",
        "--radius",
        "0.2",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    plan = json.loads(out.stdout)
    assert plan["method"] == "viviani" and plan["n"] == 4
    assert plan["a"] == pytest.approx(0.149498926496, abs=1e-8)
    assert plan["residual"] < 1e-9


@pytest.mark.parametrize(
    "args, text",
    [
        (["plan", "--radius", "-1"], "radius"),
        (["plan", "--n", "0"], "n"),
        (["plan", "--n", "1"], "smallest n"),
        (["plan", "--method", "squares"], "method"),
        (["plan", "--target", "1"], "target"),
        (["nonsense"], "invalid choice"),
        (["plan-between", "--start", "1.7", "0", "0", "0", "0", "--goal", "0", "0", "0", "0", "0"], "start:"),
        (["dynamics", "--mass", "-1", "--out", "unwritten"], "mass:"),
        (["dynamics", "--durations", "0", "--out", "unwritten"], "durations:"),
        (["dynamics", "--duration", "0.5", "--durations", "64", "--out", "unwritten"], "leave the face"),
        (["compare", "--methods", "viviani", "squares"], "methods:"),
        (["compare", "--radius", "nan"], "radius:"),
        (["compare", "--target", "1", "inf"], "target:"),
        (["compare", "--n", "0"], "n:"),
        (["compare", "--speed", "-1"], "contact_speed:"),
        (["compare", "--load-speed", "1"], "limits:"),
    ],
)
def test_errors_are_one_line_and_non_zero(args, text):
    out = run(*args)
    assert out.returncode != 0
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert text in out.stderr and "Traceback" not in out.stderr


def test_plan_between_json_reaches_the_goal():
    start, goal = ["0.5", "-0.3", "-0.1", "0.05", "0.4"], ["-0.4", "0.6", "0.3", "0.25", "-0.8"]
    out = run("plan-between", "--start", *start, "--goal", *goal, "--radius", "0.2", "--n", "4", "--json")
    assert out.returncode == 0, out.stderr
    plan = json.loads(out.stdout)
    assert [s["kind"] for s in plan["stages"]] == ["geodesic", "parking", "geodesic"]
    assert plan["goal"]["u_o"] == -0.4 and plan["residual"] < 1e-8
    text = run("plan-between", "--start", *start, "--goal", *goal, "--radius", "0.2")
    assert text.returncode == 0 and "parking: n = " in text.stdout, text.stderr  # n = "auto" by default


def test_dynamics_writes_the_load_paths_the_errors_and_the_threshold(tmp_path):
    out = run("dynamics", "--durations", "48", "64", "--duration", "48", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert all((tmp_path / f"{name}.png").stat().st_size > 10_000 for name in ("load_path", "dynamic_error"))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["durations"] == [48.0, 64.0]
    assert summary["body"]["max_polar_angle"] == pytest.approx(math.atan(8 / 3))  # tan P = m R / (3 M R / 8)
    # Past the threshold the quasi-static miss falls at least as 1 / T; the feedforward meets the plan.
    largest = summary["largest_miss"]
    assert summary["threshold"] == 48.0 and largest[1] * 64 <= largest[0] * 48
    assert summary["final_miss"]["quasi_static"] == largest[0] > 1e-2
    assert summary["final_miss"]["feedforward"] < 1e-6
    assert "quasi-static threshold 48 s" in out.stdout


def test_fastest_writes_the_trajectory_the_load_path_and_the_speed_profile(tmp_path):
    trajectory, load, figure = (tmp_path / name for name in ("fastest.csv", "load.csv", "speed_profile.png"))
    out = run("fastest", "--speed", "0.5", "--acceleration", "5", "--jerk", "20", "--rate", "100", "--grid", "400",
              "--out", str(trajectory), "--body", "--friction", "0.05", "--load-out", str(load),
              "--figure", str(figure))  # fmt: skip
    assert out.returncode == 0, out.stderr
    duration = float(out.stdout.split(": ")[1].split(" s")[0])
    rows = np.loadtxt(trajectory, delimiter=",", skiprows=1)
    assert len(rows) == math.floor(duration * 100 + 1e-9) + 1 and rows[-1, 0] <= duration < rows[-1, 0] + 0.01
    assert "active limit: body (slip)" in out.stdout and "slowed the kinematic optimum down" in out.stdout
    loads = np.loadtxt(load, delimiter=",", skiprows=1)
    # The feedforward starts before the trajectory and ends after it.
    assert loads[0, 0] < 0 < duration < loads[-1, 0]
    assert figure.stat().st_size > 10_000


def test_fastest_refuses_a_load_path_without_a_body(tmp_path):
    out = run("fastest", "--speed", "0.5", "--rate", "100", "--out", str(tmp_path / "t.csv"), "--load-out", "x.csv")
    assert out.returncode != 0 and out.stderr.count("\n") == 1
    assert out.stderr.startswith("ballplate: error: --load-out:")


def test_compare_prints_the_table_and_writes_the_figure(tmp_path):
    out = run("compare", "--target", "0.2", "0.3", "--psi", str(math.pi / 6), "--radius", "0.2",
              "--methods", "circles", "viviani", "--speed", "0.05", "--acceleration", "0.2", "--repeats", "1",
              "--out", str(tmp_path))  # fmt: skip
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    header = next(k for k, line in enumerate(lines) if line.startswith("method"))
    assert [line.split()[0] for line in lines[header + 1 : header + 3]] == ["circles", "viviani"]
    # n = "auto": the smallest n of each method, as plan gives it
    for line, method in zip(lines[header + 1 : header + 3], ("circles", "viviani"), strict=True):
        smallest = ballplate.plan((0.2, 0.3), math.pi / 6, "auto", method=method, radius=0.2).n
        assert line.split()[1] == str(smallest)
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    saved = json.loads((tmp_path / "comparison.json").read_text())
    assert [row["method"] for row in saved["rows"]] == ["circles", "viviani"]
    assert all(row["duration"] >= row["plane_length"] / 0.05 for row in saved["rows"])
