"""plan_many: row by row the plans of plan, marked rows, progress, and the plan-many command."""

import csv
import math

import numpy as np
import pytest

import ballplate
from ballplate import cli
from ballplate._checks import METHODS


def _plan_row(target, psi, n, **kwargs):
    try:
        return ballplate.plan(target, psi, n, **kwargs)
    except ballplate.InfeasibleTarget:
        return None


def _compare(batch, targets, psis, ns, **kwargs):
    for i in range(len(targets)):
        n = ns if isinstance(ns, str) else int(np.broadcast_to(ns, len(targets))[i])
        p = _plan_row(tuple(targets[i]), float(psis[i]), n, **kwargs)
        assert batch.ok[i] == (p is not None), i
        if p is None:
            assert batch.reason[i] and math.isnan(batch.a[i]) and batch.n[i] == -1
            with pytest.raises(ballplate.InfeasibleTarget):
                batch[i]
            continue
        assert batch.reason[i] == "" and batch.n[i] == p.n
        if p.n == 0:  # the empty plan: no step, NaN shape (which compares unequal)
            assert math.isnan(batch.a[i]) and batch.residual[i] == 0.0
            continue
        assert abs(batch.a[i] - p.a) <= 1e-12 and abs(batch.b[i] - p.b) <= 1e-12, i
        assert abs(batch.theta[i] - p.theta) <= 1e-12, i
        assert batch[i] == p


def test_ten_thousand_rows_are_the_plans_of_plan():
    rng = np.random.default_rng(8)
    rows = 10_000
    # A mix: near targets (mostly feasible with n = 4), far ones (infeasible), turns on the spot.
    distance = np.where(rng.random(rows) < 0.7, rng.uniform(0.0, 1.2, rows), rng.uniform(1.2, 12.0, rows))
    direction = rng.uniform(-math.pi, math.pi, rows)
    targets = 0.2 * distance[:, None] * np.stack([np.cos(direction), np.sin(direction)], axis=1)
    targets[:5] = 0.0
    psis = rng.uniform(-math.pi, math.pi, rows)
    batch = ballplate.plan_many(targets, psis, 4, method="viviani", radius=0.2)
    assert len(batch) == rows and 0.2 < batch.ok.mean() < 0.9
    assert set(batch.reason[:5]) == {"turn on the spot"}
    _compare(batch, targets, psis, 4, method="viviani", radius=0.2)


@pytest.mark.parametrize("method", METHODS)
def test_auto_and_per_row_n_and_a_limit(method):
    rng = np.random.default_rng(2)
    targets = rng.uniform(-0.6, 0.6, (60, 2))
    targets[0] = 0.0
    psis = rng.uniform(-math.pi, math.pi, 60)
    psis[0] = 0.0  # no motion: the empty plan
    ns = rng.integers(1, 9, 60)
    for n in ("auto", ns):
        batch = ballplate.plan_many(targets, psis, n, method=method, radius=0.2, max_polar_angle=1.2)
        _compare(batch, targets, psis, n, method=method, radius=0.2, max_polar_angle=1.2)
        assert batch.ok[0] and batch.n[0] == 0 and batch.residual[0] == 0.0
        assert (batch.max_polar_angle_reached[batch.ok] <= 1.2).all()


def test_progress_is_reported_chunk_by_chunk(monkeypatch):
    monkeypatch.setattr(ballplate.planning, "CHUNK_ROWS", 16)
    calls = []
    targets = np.tile([0.1, 0.05], (40, 1))
    batch = ballplate.plan_many(
        targets, np.full(40, 0.2), 2, radius=0.2, progress=lambda done, total: calls.append((done, total))
    )
    assert calls == [(16, 40), (32, 40), (40, 40)] and batch.ok.all()
    empty = ballplate.plan_many(np.zeros((0, 2)), np.zeros(0), "auto")
    assert len(empty) == 0 and empty.a.shape == (0,)


def test_invalid_rows_are_marked_and_bad_arrays_raise():
    batch = ballplate.plan_many([[np.nan, 0.0], [0.1, 0.0]], [0.0, 0.1], 2, radius=0.2)
    assert list(batch.ok) == [False, True] and batch.reason[0] == "invalid target"
    for kwargs, error, name in [
        (dict(targets=np.zeros((3, 3))), ValueError, "targets"),
        (dict(psis=np.zeros(2)), ValueError, "psis"),
        (dict(n=np.ones(2, dtype=int)), ValueError, "n"),
        (dict(n=0), ValueError, "n"),
        (dict(n=2.5), TypeError, "n"),
        (dict(n="most"), ValueError, "n"),
        (dict(radius=-1.0), ValueError, "radius"),
        (dict(max_polar_angle=3.0), ValueError, "max_polar_angle"),
    ]:
        args = {**dict(targets=np.zeros((3, 2)), psis=np.zeros(3), n=2), **kwargs}
        with pytest.raises(error, match=f"^{name}:"):
            ballplate.plan_many(args.pop("targets"), args.pop("psis"), args.pop("n"), **args)


def test_plan_many_command_keeps_every_row(tmp_path, capsys):
    source = tmp_path / "targets.csv"
    rows = [
        dict(id="a", x="0.2", y="0.3", psi=str(math.pi / 6)),
        dict(id="b", x="20", y="0", psi="0.3"),
        dict(id="c", x="0.05", y="0.0", psi="0.1"),
    ]
    with open(source, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["id", "x", "y", "psi"])
        writer.writeheader()
        writer.writerows(rows)
    out = tmp_path / "plans.csv"
    assert cli.main(["plan-many", str(source), "--radius", "0.2", "--n", "4", "--out", str(out)]) == 0
    assert "2 of 3 rows planned" in capsys.readouterr().out
    with open(out, newline="") as f:
        written = list(csv.DictReader(f))
    assert [r["id"] for r in written] == ["a", "b", "c"]
    assert [r["ok"] for r in written] == ["true", "false", "true"]
    assert written[1]["reason"].startswith("needs n = ")
    paper = ballplate.plan((0.2, 0.3), math.pi / 6, 4, radius=0.2)
    assert float(written[0]["a"]) == paper.a and float(written[0]["theta"]) == paper.theta
    assert cli.main(["plan-many", str(source), "--radius", "0.2", "--n", "auto", "--out", str(out)]) == 0
    with open(out, newline="") as f:
        assert all(r["ok"] == "true" for r in csv.DictReader(f))


def test_plan_many_command_errors_are_one_line(tmp_path, capsys):
    source = tmp_path / "targets.csv"
    source.write_text("x,y\n0.1,0.2\n")
    assert cli.main(["plan-many", str(source), "--n", "2", "--out", str(tmp_path / "o.csv")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no column psi" in err
    source.write_text("x,y,psi\n0.1,0.2,0.3\n")
    assert cli.main(["plan-many", str(source), "--out", str(tmp_path / "o.csv")]) == 1
    assert "--n: needed" in capsys.readouterr().err
    source.write_text("x,y,psi\n0.1,zero,0.3\n")
    assert cli.main(["plan-many", str(source), "--n", "2", "--out", str(tmp_path / "o.csv")]) == 1
    assert "row 1, column y" in capsys.readouterr().err
