"""ballplate.dask on a real two-process LocalCluster: maps and batches equal the in-process
results bit for bit, survive a killed worker, and write to zarr."""

import os
import subprocess
import sys
import time

import dask.array as da
import numpy as np
import pytest
import zarr
from distributed import Client

import ballplate
import ballplate.dask as bd
from ballplate.cli import main

RADIUS = 0.2


@pytest.fixture(scope="module")
def client():
    with bd.local_cluster(2) as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        yield client


def bits(x):
    """The array's bit patterns: equality of these is equality bit for bit, NaN included."""
    return np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)


def assert_same_map(got, expected):
    for name in ("a", "b", "h", "eta"):
        np.testing.assert_array_equal(bits(got[name]), bits(getattr(expected, name)), err_msg=name)


def random_rows(count, seed):
    """Targets within and beyond reach (some rows infeasible), angles, and n from 1 to 6.

    Angles stay within 1.2 rad: an infeasible near target with a large angle can take seconds
    (the search of issue 8), which would spend the budget on what these tests do not measure.
    """
    rng = np.random.default_rng(seed)
    targets = rng.uniform(-0.6, 0.6, size=(count, 2))
    return targets, rng.uniform(-1.2, 1.2, size=count), rng.integers(1, 7, size=count)


def planned_row_by_row(targets, psis, ns, method):
    """The in-process plans, row by row; NaN and n = -1 where the target is infeasible."""
    out = {name: np.full(len(psis), np.nan) for name in ("a", "b", "theta", "residual")}
    out["n"], out["ok"] = np.full(len(psis), -1, dtype=np.int64), np.zeros(len(psis), dtype=bool)
    for row in range(len(psis)):
        try:
            p = ballplate.plan(targets[row], psis[row], int(ns[row]), method=method, radius=RADIUS)
        except ballplate.InfeasibleTarget:
            continue
        out["ok"][row], out["n"][row] = True, p.n
        for name in ("a", "b", "theta", "residual"):
            out[name][row] = getattr(p, name)
    return out


def assert_same_batch(got, expected):
    for name in ("a", "b", "theta", "residual"):
        np.testing.assert_array_equal(bits(got[name]), bits(expected[name]), err_msg=name)
    np.testing.assert_array_equal(got["n"], expected["n"])
    np.testing.assert_array_equal(got["ok"], expected["ok"])


@pytest.mark.parametrize("method", ["viviani", "circles"])
def test_step_map_equals_in_process_bit_for_bit(client, method):
    # 250 is no multiple of the chunks: short last chunks on both axes, rectangular chunks.
    lazy = bd.step_map(method, RADIUS, 250, chunks=(64, 100))
    assert isinstance(lazy.h, da.Array) and lazy.h.chunks == ((64, 64, 64, 58), (100, 100, 50))
    got = lazy.compute()
    assert isinstance(got, ballplate.StepMap) and got.method == method and got.radius == RADIUS
    expected = ballplate.step_map(method, RADIUS, 250)
    assert_same_map(vars(got), expected)
    assert np.isfinite(expected.h).sum() > 1000
    if method == "viviani":  # cells outside the admissible region too
        assert np.isnan(expected.h).sum() > 1000


def test_step_map_options_reach_the_core(client):
    lazy = bd.step_map("viviani", RADIUS, 40, chunks=16, steps=256, extrapolate=False)
    expected = ballplate.step_map("viviani", RADIUS, 40, steps=256, extrapolate=False)
    assert_same_map(vars(lazy.compute()), expected)
    # ... and differ from the default resolution, so the options are not lost on the way.
    assert not np.array_equal(bits(expected.h), bits(ballplate.step_map("viviani", RADIUS, 40).h))


def test_4096_map_through_zarr_matches(client, tmp_path):
    path = bd.step_map("viviani", RADIUS, 4096, chunks=1024).to_zarr(tmp_path / "map.zarr")
    group = zarr.open_group(path, mode="r")
    assert dict(group.attrs) == {"method": "viviani", "radius": RADIUS}
    assert group["h"].shape == (4096, 4096) and group["h"].chunks == (1024, 1024)
    # The lattice of Fig. 9 in full: the cell centres of a / R in (1/2, 1) and b / R in (-1/4, 1/4).
    centres = (np.arange(4096) + 0.5) / 4096
    a, b = np.meshgrid((0.5 + 0.5 * centres) * RADIUS, (-0.25 + 0.5 * centres) * RADIUS, indexing="ij")
    for name, expected in (("a", a), ("b", b)):
        np.testing.assert_array_equal(bits(group[name][...]), bits(expected), err_msg=name)
    # The step at 65536 cells drawn across the map (all 16 chunks), from the in-process kernel, bit
    # for bit: the whole map in process would take as long again as the cluster's.
    i, j = np.random.default_rng(4096).integers(4096, size=(2, 65536))
    expected = ballplate.viviani_step(a[i, j], b[i, j], RADIUS)
    assert np.isnan(expected[0]).any() and np.isfinite(expected[0]).any()  # cells outside the region too
    assert len(set(zip(i // 1024, j // 1024, strict=True))) == 16
    for name, values in zip(("h", "eta"), expected, strict=True):
        np.testing.assert_array_equal(bits(group[name][...][i, j]), bits(values), err_msg=name)
    with pytest.raises(FileExistsError, match="path"):
        bd.step_map("circles", RADIUS, 8, chunks=4).to_zarr(path)


def test_plan_many_equals_plan_bit_for_bit(client):
    targets, psis, ns = random_rows(120, seed=1)
    expected = planned_row_by_row(targets, psis, ns, "viviani")
    assert 0 < expected["ok"].sum() < len(psis)  # feasible and infeasible rows
    batch = bd.plan_many(targets, psis, ns, method="viviani", radius=RADIUS, chunks=50)
    assert batch.a.chunks == ((50, 50, 20),)
    assert_same_batch(batch.compute(), expected)
    # dask input keeps its chunks of rows; one n for every row
    lazy = bd.plan_many(
        da.from_array(targets, chunks=(35, 2)), da.from_array(psis, chunks=35), 3, method="circles", radius=RADIUS
    )
    assert lazy.ok.chunks == ((35, 35, 35, 15),)
    got = lazy.compute()
    assert_same_batch(got, planned_row_by_row(targets, psis, np.full(len(psis), 3), "circles"))
    assert (got["residual"][got["ok"]] < 1e-8).all()


def test_plan_many_to_zarr(client, tmp_path):
    targets, psis, ns = random_rows(60, seed=2)
    path = bd.plan_many(targets, psis, ns, method="viviani", radius=RADIUS, chunks=16).to_zarr(tmp_path / "plans.zarr")
    group = zarr.open_group(path, mode="r")
    assert_same_batch(
        {name: group[name][...] for name in group.array_keys()}, planned_row_by_row(targets, psis, ns, "viviani")
    )


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: bd.step_map("viviani", RADIUS, 64, chunks=0), "chunks"),
        (lambda: bd.step_map("viviani", RADIUS, 64, chunks=(8, 8, 8)), "chunks"),
        (lambda: bd.step_map("ellipses", RADIUS, 64), "method"),
        (lambda: bd.step_map("viviani", -1.0, 64), "radius"),
        (lambda: bd.step_map("viviani", RADIUS, 64, steps=7), "steps"),
        (lambda: bd.plan_many(np.zeros((4, 3)), np.zeros(4), 2), "targets"),
        (lambda: bd.plan_many(np.zeros((4, 2)), np.zeros(5), 2), "psis"),
        (lambda: bd.plan_many(np.zeros((4, 2)), np.zeros(4), np.ones(3, dtype=int)), "n"),
        (lambda: bd.plan_many(np.zeros((4, 2)), np.zeros(4), 0), "n"),
        (lambda: bd.plan_many(np.zeros((4, 2)), np.zeros(4), 2, chunks=0), "chunks"),
        (lambda: bd.connect("somewhere").__enter__(), "scheduler"),
    ],
)
def test_bad_arguments_are_named(call, name):
    with pytest.raises((ValueError, TypeError), match=name):
        call()


def test_cli_map_to_zarr_on_a_running_cluster(client, tmp_path, capsys):
    out = tmp_path / "map.zarr"
    argv = ["map", "--method", "viviani", "--radius", "0.2", "--grid", "96", "--chunks", "32", "--out", str(out)]
    assert main([*argv, "--scheduler", client.scheduler.address]) == 0
    assert "9 chunks on 2 workers" in capsys.readouterr().out
    group = zarr.open_group(out, mode="r")
    assert_same_map({name: group[name][...] for name in ("a", "b", "h", "eta")}, ballplate.step_map("viviani", 0.2, 96))


@pytest.mark.parametrize(
    "args, text",
    [
        (["--out", "x.npz", "--scheduler", "local"], "--scheduler"),
        (["--out", "x.zarr", "--scheduler", "nowhere"], "scheduler"),
        (["--out", "x.zarr", "--chunks", "0"], "chunks"),
    ],
)
def test_cli_map_dask_errors_are_one_line(args, text, tmp_path, capsys):
    os.chdir(tmp_path)
    assert main(["map", "--grid", "8", *args]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err and "Traceback" not in err


def test_cli_map_on_a_local_cluster_shows_progress(tmp_path):
    out = tmp_path / "map.zarr"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "ballplate.cli",
            "map",
            "--method",
            "circles",
            "--grid",
            "64",
            "--chunks",
            "16",
            "--out",
            str(out),
            "--scheduler",
            "local",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    assert "16 chunks" in run.stdout and "100%" in run.stdout
    group = zarr.open_group(out, mode="r")
    np.testing.assert_array_equal(bits(group["eta"][...]), bits(ballplate.step_map("circles", 0.2, 64).eta))


def test_to_zarr_progress_without_a_cluster(tmp_path):
    """No distributed client: Dask's threads, and dask.diagnostics' progress bar."""
    out = tmp_path / "map.zarr"
    code = (
        f"import ballplate.dask as bd; bd.step_map('circles', 0.2, 16, chunks=8).to_zarr({str(out)!r}, progress=True)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "100% Completed" in run.stdout
    np.testing.assert_array_equal(
        bits(zarr.open_group(out, mode="r")["h"][...]), bits(ballplate.step_map("circles", 0.2, 16).h)
    )


def test_a_killed_worker_still_gives_the_complete_identical_result(client):
    """Last in the module: a worker dies (os._exit) holding finished chunks; the scheduler
    recomputes them on the survivor and on the nanny's new worker."""
    lazy = bd.step_map("viviani", RADIUS, 1536, chunks=384)
    futures = client.compute([lazy.h, lazy.eta])
    victim = sorted(client.scheduler_info()["workers"])[0]
    deadline = time.monotonic() + 120
    while not client.has_what().get(victim) and time.monotonic() < deadline:
        time.sleep(0.005)
    assert client.has_what().get(victim), "the victim never held a finished chunk"
    assert not all(f.done() for f in futures), "the map was finished before the kill"
    client.run(os._exit, 1, workers=[victim], on_error="ignore")  # its comm closes: nothing to return
    h, eta = client.gather(futures)
    assert victim not in client.scheduler_info()["workers"]  # it really died
    expected = ballplate.step_map("viviani", RADIUS, 1536)
    np.testing.assert_array_equal(bits(h), bits(expected.h))
    np.testing.assert_array_equal(bits(eta), bits(expected.eta))
