"""The ``ballplate`` command line. Errors are one line on stderr and a non-zero exit."""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import secrets
import sys
from collections.abc import Callable
from typing import NoReturn

import numpy as np

from . import plot
from ._checks import METHODS
from .animate import animate
from .between import plan_between
from .comparison import compare
from .dynamics import Hemisphere, dynamic_error, roll_dynamics
from .execution import Disturbance, execute, monte_carlo
from .explore import serve
from .fastest import Limits
from .figures import write_paper_figures
from .paper import EXAMPLE, example_plans, table
from .planning import Plan, plan, plan_many
from .steps import step_map
from .trajectory import LAWS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


def _steps(text: str) -> int | str:
    """``--n``: an integer or "auto"."""
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer or 'auto', not {text!r}") from None


def _shared_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", choices=METHODS, default="viviani")
    parser.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")
    parser.add_argument(
        "--max-polar-angle",
        type=float,
        default=None,
        help="keep every body point within this angle of the south pole [rad]",
    )


def _body_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mass", type=float, default=1.0, help="the hemisphere's mass [kg]")
    p.add_argument("--load-mass", type=float, default=1.0, help="the load's mass [kg]")
    p.add_argument("--load-height", type=float, default=0.0, help="the load's height above the face [m]")
    p.add_argument("--face-radius", type=float, default=None, help="the face's usable radius (default: radius)")
    p.add_argument("--friction", type=float, default=None, help="the friction coefficient (default: no slip)")


def _plan_arguments(parser: argparse.ArgumentParser) -> None:
    _shared_arguments(parser)
    parser.add_argument("--target", nargs=2, type=float, metavar=("X", "Y"), default=EXAMPLE["target"])
    parser.add_argument("--psi", type=float, default=EXAMPLE["psi"], help="desired relative angle [rad]")
    parser.add_argument("--n", type=_steps, default=EXAMPLE["n"], help="number of movement steps, or auto")


def _plan_from(args: argparse.Namespace) -> Plan:
    return plan(
        args.target, args.psi, args.n, method=args.method, radius=args.radius, max_polar_angle=args.max_polar_angle
    )


def _cmd_plan(args: argparse.Namespace) -> None:
    p = _plan_from(args)
    if args.json:
        print(json.dumps(p.to_dict(), indent=2))
        return
    print(f"{p.method} plan, n = {p.n}, R = {p.radius:g}, target = {p.target}, psi = {p.psi:.6f}")
    for name in ("a", "b", "theta", "h_step", "eta_step", "residual"):
        print(f"  {name:<9}= {getattr(p, name):.12g}")


def _cmd_plan_between(args: argparse.Namespace) -> None:
    c = plan_between(args.start, args.goal, method=args.method, radius=args.radius, n=args.n,
                     max_polar_angle=args.max_polar_angle)  # fmt: skip
    if args.json:
        print(json.dumps(c.to_dict(), indent=2))
        return
    print(f"{c.method} plan between states, R = {c.radius:g}, {len(c.stages)} stages, residual {c.residual:.1e}")
    for stage, start in zip(c.stages, c.starts, strict=True):
        if isinstance(stage, Plan):
            print(f"  parking: n = {stage.n}, target = ({stage.target[0]:.9g}, {stage.target[1]:.9g}), "
                  f"psi = {stage.psi:.9g}, a = {stage.a:.9g}, b = {stage.b:.9g}, "
                  f"theta = {stage.theta:.9g}")  # fmt: skip
        else:
            way = "to the pole" if stage.toward_pole else "to the goal"
            print(f"  geodesic {way}: length {stage.length:.9g}, from (u_a, v_a, psi) = "
                  f"({start.u_a:.9g}, {start.v_a:.9g}, {start.psi:.9g})")  # fmt: skip


def _cmd_execute(args: argparse.Namespace) -> None:
    seed = secrets.randbits(64) if args.seed is None else args.seed  # one seed for both modes
    disturbance = Disturbance(speed_gain=args.gain, heading=args.heading, slip=args.slip, noise=args.noise,
                              measurement=args.measurement, seed=seed)  # fmt: skip
    shared = dict(
        method=args.method, radius=args.radius, rate=args.rate, tolerance=args.tolerance, max_steps=args.max_steps
    )
    modes = ("none", args.feedback)
    results = [monte_carlo(args.start, args.goal, disturbance, args.runs, feedback=f, **shared) for f in modes]
    one = execute(args.start, args.goal, disturbance=disturbance, feedback=args.feedback, **shared)
    os.makedirs(args.out, exist_ok=True)
    pyplot = plot._pyplot()
    figures = {name: os.path.join(args.out, f"{name}.png") for name in ("execution", "final_errors")}
    drawn = [pyplot.figure() for _ in figures]
    plot.execution(one, ax=drawn[0].add_subplot())
    plot.final_errors(results, ax=drawn[1].add_subplot())
    for figure, path in zip(drawn, figures.values(), strict=True):
        figure.savefig(path, dpi=120, bbox_inches="tight")
        pyplot.close(figure)
    summary = {
        "start": list(args.start), "goal": list(args.goal), "method": args.method, "radius": args.radius,
        "disturbance": dict(disturbance.__dict__), "rate": one.rate, "tolerance": args.tolerance,
        "open_loop": results[0].to_dict(), "closed_loop": results[1].to_dict(),
        "execution": {"feedback": one.feedback, "stop": one.stop, "steps": one.steps, "plans": len(one.plans),
                      "position_error": one.position_error, "planning_time": one.planning_time}, "figures": figures,
    }  # fmt: skip
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    medians = [r.to_dict()["median_position_error"] for r in results]
    print(f"{args.runs} runs each: median final position error / R open loop {medians[0]:.2e}, "
          f"feedback {args.feedback} {medians[1]:.2e}; wrote {args.out}")  # fmt: skip


def _body_from(args: argparse.Namespace) -> Hemisphere:
    return Hemisphere(args.radius, args.mass, args.load_mass, load_height=args.load_height,
                      face_radius=args.face_radius, friction=args.friction)  # fmt: skip


def _cmd_dynamics(args: argparse.Namespace) -> None:
    body = _body_from(args)
    limit = body.max_polar_angle if args.max_polar_angle is None else args.max_polar_angle
    planned = plan(args.target, args.psi, args.n, method=args.method, radius=args.radius, max_polar_angle=limit)
    result = dynamic_error(planned, body, args.durations)
    trajectory = planned.trajectory(args.duration)
    loads = {"quasi_static": trajectory.actuation(body), "feedforward": trajectory.actuation(body, dynamic=True)}
    goal = trajectory.state([args.duration])
    misses = {name: float(roll_dynamics(body, load).miss(goal, body.radius).max()) for name, load in loads.items()}
    os.makedirs(args.out, exist_ok=True)
    pyplot = plot._pyplot()
    figures = {name: os.path.join(args.out, f"{name}.png") for name in ("load_path", "dynamic_error")}
    paths = pyplot.figure(figsize=(11.0, 4.4), layout="constrained")
    for k, load in enumerate(loads.values()):
        plot.actuation(load, ax=paths.add_subplot(1, 2, k + 1))
    error = pyplot.figure()
    plot.dynamic_error(result, ax=error.add_subplot())
    for figure, path in zip((paths, error), figures.values(), strict=True):
        figure.savefig(path, dpi=120, bbox_inches="tight")
        pyplot.close(figure)

    def nan_to_none(values: np.ndarray) -> list[float | None]:  # JSON has no NaN
        return [None if math.isnan(v) else float(v) for v in values]

    summary = {
        "plan": planned.to_dict(), "body": {"radius": body.radius, "mass": body.mass, "load_mass": body.load_mass,
        "load_height": body.load_height, "face_radius": body.face_radius, "friction": body.friction,
        "max_polar_angle": body.max_polar_angle}, "durations": result.durations.tolist(),
        "largest_miss": nan_to_none(result.largest), "rocking": nan_to_none(result.rocking),
        "rim": nan_to_none(result.rim), "threshold": None if math.isnan(result.threshold) else result.threshold,
        "duration": args.duration, "final_miss": misses, "figures": figures,
    }  # fmt: skip
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(f"quasi-static threshold {result.threshold:g} s; at {args.duration:g} s the largest final miss is "
          f"{misses['quasi_static']:.2e} quasi-static, {misses['feedforward']:.2e} with the feedforward; "
          f"wrote {args.out}")  # fmt: skip


def _cmd_trajectory(args: argparse.Namespace) -> None:
    trajectory = _plan_from(args).trajectory(args.duration, args.timing)
    rows = trajectory.to_csv(args.out, args.rate)
    continuity = trajectory.continuity()
    print(
        f"{args.method} plan, {args.timing} timing over {trajectory.duration:g} s: "
        f"{rows} rows at {args.rate:g} Hz to {args.out}"
    )
    print(
        f"  continuous through order {continuity.order} at {len(trajectory.junctions)} junctions; "
        "largest relative jump by order:"
    )
    print("  " + "  ".join(f"{k}: {jump:.1e}" for k, jump in enumerate(continuity.relative)))


def _limit_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed", type=float, default=None, help="contact speed limit [m/s]")
    p.add_argument("--acceleration", type=float, default=None, help="contact acceleration limit [m/s^2]")
    p.add_argument("--jerk", type=float, default=None, help="contact jerk limit [m/s^3]")
    p.add_argument("--norm", choices=("euclidean", "box"), default="euclidean", help="how a plane vector is bounded")
    p.add_argument("--load-speed", type=float, default=None, help="the load's speed limit on the face [m/s]")
    p.add_argument("--load-acceleration", type=float, default=None, help="the load's acceleration limit [m/s^2]")


def _limits_from(args: argparse.Namespace) -> Limits:
    return Limits(contact_speed=args.speed, contact_acceleration=args.acceleration, contact_jerk=args.jerk,
                  load_speed=args.load_speed, load_acceleration=args.load_acceleration, norm=args.norm)  # fmt: skip


def _cmd_fastest(args: argparse.Namespace) -> None:
    limits = _limits_from(args)
    if args.load_out is not None and not args.body:
        raise ValueError("--load-out: the load path needs --body")
    body = _body_from(args) if args.body else None
    trajectory = _plan_from(args).fastest(limits, body=body, timing_grid=args.grid)
    profile = trajectory.profile
    assert profile is not None  # a fastest trajectory has its profile
    rows = trajectory.to_csv(args.out, args.rate)
    print(f"{args.method} plan, fastest under {args.norm} limits: {trajectory.duration:.6g} s")
    print(f"  active limit: {profile.binding} (largest use of each limit along the result: "
          + ", ".join(f"{name} {used:.6f}" for name, used in profile.utilization.items()) + ")")  # fmt: skip
    if args.jerk is not None:
        print(f"  without the jerk limit: {profile.unlimited_duration:.6g} s")
    if body is not None:
        print(f"  the body's limits slowed the kinematic optimum down {profile.slow_down:.6g} times")
    print(f"  {rows} rows at {args.rate:g} Hz to {args.out}")
    if body is not None and args.load_out is not None:
        loads = trajectory.actuation(body, dynamic=True).to_csv(args.load_out, args.rate)
        print(f"  the load path (dynamic feedforward): {loads} rows at {args.rate:g} Hz to {args.load_out}")
    if args.figure is not None:
        pyplot = plot._pyplot()
        figure, ax = pyplot.subplots(figsize=(8, 4))
        plot.speed_profile(trajectory, ax=ax)
        ax.set_title(f"{args.method} plan: fastest under {args.norm} limits, {trajectory.duration:.4g} s")
        figure.savefig(args.figure, dpi=120, bbox_inches="tight")
        pyplot.close(figure)
        print(f"  the speed profile to {args.figure}")


def _cmd_compare(args: argparse.Namespace) -> None:
    names = ("speed", "acceleration", "jerk", "load_speed", "load_acceleration")
    given = any(getattr(args, name) is not None for name in names)
    limits = _limits_from(args) if given else None
    comparison = compare(args.target, args.psi, radius=args.radius, methods=args.methods, n=args.n,
                         max_polar_angle=args.max_polar_angle, limits=limits,
                         body=_body_from(args) if args.body else None, repeats=args.repeats)  # fmt: skip
    print(json.dumps(comparison.to_dict(), indent=2) if args.json else comparison)
    if args.out is not None:
        os.makedirs(args.out, exist_ok=True)
        drawn = plot.compare(comparison)[0].get_figure(root=True)
        assert drawn is not None  # the axes of a new figure
        figure = os.path.join(args.out, "compare.png")
        drawn.savefig(figure, dpi=120, bbox_inches="tight")
        plot._pyplot().close(drawn)
        with open(os.path.join(args.out, "comparison.json"), "w") as f:
            json.dump(comparison.to_dict(), f, indent=2)
        if not args.json:
            print(f"wrote {figure} and {os.path.join(args.out, 'comparison.json')}")


def _cmd_paper(args: argparse.Namespace) -> None:
    plans = example_plans()
    print("The paper's example: R = 0.2 m, target (0.2, 0.3) m, psi_des = pi/6, n = 4")
    print(table(plans))
    if args.out is not None:
        write_paper_figures(args.out, plans)


def _cmd_animate(args: argparse.Namespace) -> None:
    p = _plan_from(args)
    print(f"wrote {animate(p, args.out, fps=args.fps, frames_per_step=args.frames_per_step)}")


#: The plan columns that ``plan-many`` adds to every input row.
PLAN_COLUMNS = (
    "a",
    "b",
    "theta",
    "n_steps",
    "h_step",
    "eta_step",
    "residual",
    "max_polar_angle_reached",
    "ok",
    "reason",
)


def _read_targets(path: str) -> tuple[list[dict[str, str]], list[str]]:
    """The rows of a CSV file with columns x, y, psi and optionally n, and its column names."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            columns = list(reader.fieldnames or [])
    except OSError as error:
        raise OSError(f"targets: cannot read {path!r}: {error.strerror or error}") from None
    missing = [c for c in ("x", "y", "psi") if c not in columns]
    if missing:
        raise ValueError(f"targets: {path} has no column {', '.join(missing)} (needs x, y, psi and optionally n)")
    return rows, columns


def _numbers(rows: list[dict[str, str]], column: str, kind: type[float] | type[int], path: str) -> np.ndarray:
    try:
        return np.array([kind(row[column]) for row in rows], dtype=kind)
    except (TypeError, ValueError):
        bad = next(i for i, row in enumerate(rows) if not _parses(kind, row[column]))
        raise ValueError(
            f"targets: {path} row {bad + 1}, column {column}: {rows[bad][column]!r} is not a number"
        ) from None


def _parses(kind: Callable[[str], object], text: str) -> bool:
    try:
        kind(text)
    except (TypeError, ValueError):
        return False
    return True


def _progress_bar(rows: int) -> tuple[Callable[[int, int], None] | None, Callable[[], object]]:
    """A tqdm bar on stderr when tqdm is installed, else None; returns (callback, close)."""
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=rows, unit="plan", file=sys.stderr)

    def update(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return update, bar.close


def _cmd_plan_many(args: argparse.Namespace) -> None:
    rows, columns = _read_targets(args.targets)
    targets = np.stack([_numbers(rows, "x", float, args.targets), _numbers(rows, "y", float, args.targets)], axis=1)
    psis = _numbers(rows, "psi", float, args.targets)
    if args.n is not None:
        n = args.n
    elif "n" in columns:
        n = _numbers(rows, "n", int, args.targets)
    else:
        raise ValueError(f"--n: needed, as {args.targets} has no column n")
    progress, close = _progress_bar(len(rows))
    try:
        batch = plan_many(
            targets.reshape(-1, 2),
            psis,
            n,
            method=args.method,
            radius=args.radius,
            max_polar_angle=args.max_polar_angle,
            progress=progress,
        )
    finally:
        close()
    values: dict[str, np.ndarray | tuple[str, ...]] = {
        "a": batch.a,
        "b": batch.b,
        "theta": batch.theta,
        "n_steps": batch.n,
        "h_step": batch.h_step,
        "eta_step": batch.eta_step,
        "residual": batch.residual,
        "max_polar_angle_reached": batch.max_polar_angle_reached,
        "ok": batch.ok,
        "reason": batch.reason,
    }
    out_columns = columns + [c for c in PLAN_COLUMNS if c not in columns]
    try:
        with open(args.out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=out_columns)
            writer.writeheader()
            for i, row in enumerate(rows):
                plan_row = {
                    c: (repr(float(v[i])) if isinstance(v, np.ndarray) and v.dtype.kind == "f" else v[i])
                    for c, v in values.items()
                }
                plan_row["ok"] = str(bool(batch.ok[i])).lower()
                writer.writerow({**row, **plan_row})
    except OSError as error:
        raise OSError(f"--out: cannot write {args.out!r}: {error.strerror or error}") from None
    print(f"{args.method} plans, R = {args.radius:g}: {int(batch.ok.sum())} of {len(batch)} rows planned -> {args.out}")


def _cmd_map(args: argparse.Namespace) -> None:
    if args.out.endswith(".zarr"):
        return _map_on_dask(args)
    if args.scheduler is not None:
        raise ValueError("--scheduler: runs a map on Dask, which writes a .zarr --out, not a .npz")
    m = step_map(args.method, args.radius, args.grid)
    try:
        with open(args.out, "wb") as f:
            np.savez(f, a=m.a, b=m.b, h=m.h, eta=m.eta)
    except OSError as error:
        raise OSError(f"--out: cannot write {args.out!r}: {error.strerror or error}") from None
    cells = int(np.isfinite(m.h).sum())
    print(
        f"{m.method} step map, R = {m.radius:g}, {args.grid} x {args.grid} grid, {cells} admissible cells -> {args.out}"
    )


def _map_on_dask(args: argparse.Namespace) -> None:
    from . import dask as bd  # needs the dask extra

    m = bd.step_map(args.method, args.radius, args.grid, args.chunks)
    with bd.connect(args.scheduler or "local") as client:
        print(
            f"{m.method} step map, R = {m.radius:g}, {args.grid} x {args.grid} grid in {m.h.npartitions} chunks "
            f"on {len(client.scheduler_info()['workers'])} workers ({args.scheduler or 'local'}) -> {args.out}"
        )
        try:
            m.to_zarr(args.out, overwrite=True, progress=True)
        except OSError as error:
            raise OSError(f"--out: cannot write {args.out!r}: {error.strerror or error}") from None


def _cmd_explore(args: argparse.Namespace) -> None:
    serve(args.port, open_browser=not args.no_browser)


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``ballplate`` command, one subcommand per task."""
    top = _Parser(prog="ballplate", description="Motion planning for a hemisphere rolling on a plane.")
    commands = top.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = commands.add_parser("plan", help="plan n movement steps to a target")
    _plan_arguments(p)
    p.add_argument("--json", action="store_true", help="print Plan.to_dict() as JSON")
    p.set_defaults(run=_cmd_plan)

    p = commands.add_parser("plan-many", help="plan every row of a CSV file (columns x, y, psi, optionally n)")
    p.add_argument("targets", help="CSV file with columns x, y, psi and optionally n")
    _shared_arguments(p)
    p.add_argument("--n", type=_steps, default=None, help="steps of every row, or auto (default: the n column)")
    p.add_argument("--out", required=True, help="CSV file to write: every input row with its plan")
    p.set_defaults(run=_cmd_plan_many)

    p = commands.add_parser("plan-between", help="plan from one contact state to another")
    state = ("U_O", "V_O", "U_A", "V_A", "PSI")
    p.add_argument("--start", nargs=5, type=float, metavar=state, required=True, help="start state")
    p.add_argument("--goal", nargs=5, type=float, metavar=state, required=True, help="goal state")
    _shared_arguments(p)
    p.add_argument("--n", type=_steps, default="auto", help="movement steps of the parking stage, or auto (default)")
    p.add_argument("--json", action="store_true", help="print CompositePlan.to_dict() as JSON")
    p.set_defaults(run=_cmd_plan_between)

    p = commands.add_parser("execute", help="execute plans under disturbances, open and closed loop (figures, JSON)")
    p.add_argument("--start", nargs=5, type=float, metavar=state, required=True, help="start state")
    p.add_argument("--goal", nargs=5, type=float, metavar=state, required=True, help="goal state")
    p.add_argument("--method", choices=METHODS, default="viviani")
    p.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")
    for flag, text in (("--gain", "speed gain"), ("--heading", "heading error [rad]"), ("--slip", "slip fraction"),
                       ("--noise", "random walk of the body velocity [R/s per tick]"),
                       ("--measurement", "measurement noise")):  # fmt: skip
        p.add_argument(flag, type=float, default=0.0, help=f"standard deviation of the {text}")
    p.add_argument("--seed", type=int, default=None, help="seed of the draws (default: a random one, in the JSON)")
    p.add_argument("--feedback", choices=("step", "rate", "none"), default="step", help="the closed loop to compare")
    p.add_argument("--rate", type=float, default=None, help="control ticks per second (default 100)")
    p.add_argument("--tolerance", type=float, default=1e-6, help="stop within this of the goal")
    p.add_argument("--max-steps", type=int, default=None, help="stop after this many movement steps")
    p.add_argument("--runs", type=int, default=100, help="Monte Carlo runs of each mode")
    p.add_argument("--out", required=True, help="directory for execution.png, final_errors.png, summary.json")
    p.set_defaults(run=_cmd_execute)

    p = commands.add_parser("dynamics", help="a plan executed by the hemisphere's dynamics (figures, JSON)")
    _plan_arguments(p)
    _body_arguments(p)
    durations = [16.0, 24.0, 32.0, 48.0, 64.0, 96.0, 128.0, 256.0, 512.0]
    p.add_argument("--durations", nargs="+", type=float, default=durations, help="durations to execute [s]")
    p.add_argument("--duration", type=float, default=32.0, help="the duration of the load paths drawn [s]")
    p.add_argument("--out", required=True, help="directory for load_path.png, dynamic_error.png, summary.json")
    p.set_defaults(run=_cmd_dynamics)

    p = commands.add_parser("map", help="h(a, b) and eta(a, b) of one step over a grid (Fig. 9), as .npz or .zarr")
    p.add_argument("--method", choices=METHODS, default="viviani")
    p.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")
    p.add_argument("--grid", type=int, default=256, help="cells along each axis")
    p.add_argument(
        "--out", required=True, help="output: numpy .npz, or a .zarr directory computed on Dask (a, b, h, eta)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        help="for .zarr: 'local' (default: a LocalCluster of this machine's cores) or tcp://HOST:8786",
    )
    p.add_argument(
        "--chunks", type=int, default=4096, help="for .zarr: cells per chunk along each axis (one task each)"
    )
    p.set_defaults(run=_cmd_map)

    p = commands.add_parser("trajectory", help="sample a plan's maneuver in time to CSV")
    _plan_arguments(p)
    p.add_argument(
        "--timing",
        choices=LAWS,
        default=None,
        help="time law (see ballplate.trajectory.TIMINGS per method; default: quintic, rest for a polygon)",
    )
    p.add_argument("--duration", type=float, required=True, help="duration of the maneuver [s]")
    p.add_argument("--rate", type=float, required=True, help="control rate [Hz]")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(run=_cmd_trajectory)

    p = commands.add_parser("fastest", help="the fastest trajectory of a plan under limits (TOPP-RA), to CSV")
    _plan_arguments(p)
    _limit_arguments(p)
    p.add_argument(
        "--grid", type=int, default=None, help="grid intervals along the path (default: 1000, and 250 a movement step)"
    )
    p.add_argument("--rate", type=float, required=True, help="control rate [Hz]")
    p.add_argument("--out", required=True, help="CSV file of the trajectory")
    p.add_argument("--body", action="store_true", help="keep the body's limits (face, lift-off, slip; needs --jerk)")
    _body_arguments(p)
    p.add_argument("--load-out", default=None, help="CSV file of the load path (the feedforward; needs --body)")
    p.add_argument("--figure", default=None, help="image file of the speed profile (needs the plot extra)")
    p.set_defaults(run=_cmd_fastest)

    p = commands.add_parser("compare", help="every method planned to one target, side by side (table, figure)")
    p.add_argument("--target", nargs=2, type=float, metavar=("X", "Y"), default=EXAMPLE["target"])
    p.add_argument("--psi", type=float, default=EXAMPLE["psi"], help="desired relative angle [rad]")
    p.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")
    p.add_argument("--methods", nargs="+", default=list(METHODS), help=f"methods to compare (default: {METHODS})")
    p.add_argument("--n", type=_steps, default="auto", help="movement steps of every plan, or auto (default)")
    p.add_argument(
        "--max-polar-angle",
        type=float,
        default=None,
        help="keep every body point within this angle of the south pole [rad]",
    )
    _limit_arguments(p)
    p.add_argument("--body", action="store_true", help="keep the body's limits (face, lift-off, slip; needs --jerk)")
    _body_arguments(p)
    p.add_argument("--repeats", type=int, default=5, help="plans per method for the median planning time")
    p.add_argument("--json", action="store_true", help="print Comparison.to_dict() as JSON instead of the table")
    p.add_argument("--out", default=None, help="directory for compare.png and comparison.json (needs the plot extra)")
    p.set_defaults(run=_cmd_compare)

    p = commands.add_parser("paper", help="reproduce the paper's example")
    p.add_argument("--out", default=None, help="directory for the figures")
    p.set_defaults(run=_cmd_paper)

    p = commands.add_parser("animate", help="animate the hemisphere rolling along a plan")
    _plan_arguments(p)
    p.add_argument("--out", required=True, help="the animation file, .gif or .mp4 (needs ffmpeg)")
    p.add_argument("--fps", type=int, default=30, help="frames per second")
    p.add_argument("--frames-per-step", type=int, default=40, help="frames per movement step")
    p.set_defaults(run=_cmd_animate)

    p = commands.add_parser("explore", help="the interactive explorer in the browser, on 127.0.0.1 (explore extra)")
    p.add_argument("--port", type=int, default=8765, help="TCP port on 127.0.0.1 (0: any free port)")
    p.add_argument("--no-browser", action="store_true", help="do not open the page in a browser")
    p.set_defaults(run=_cmd_explore)
    return top


def main(argv: list[str] | None = None) -> int:
    """Run the ``ballplate`` command on ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    args = parser().parse_args(argv)
    try:
        args.run(args)
    except (ValueError, TypeError, OSError, ImportError, MemoryError) as error:
        print(f"ballplate: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
