"""The ``ballplate`` command line. Errors are one line on stderr and a non-zero exit."""

from __future__ import annotations

import argparse
import json
import sys

from .paper import EXAMPLE, example_plans, table
from .planning import plan
from .steps import step_map
from .trajectory import TIMINGS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


def _plan_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", choices=("viviani", "circles"), default="viviani")
    parser.add_argument("--target", nargs=2, type=float, metavar=("X", "Y"), default=EXAMPLE["target"])
    parser.add_argument("--psi", type=float, default=EXAMPLE["psi"], help="desired relative angle [rad]")
    parser.add_argument("--n", type=int, default=EXAMPLE["n"], help="number of movement steps")
    parser.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")


def _plan_from(args: argparse.Namespace):
    return plan(args.target, args.psi, args.n, method=args.method, radius=args.radius)


def _cmd_plan(args: argparse.Namespace) -> None:
    p = _plan_from(args)
    if args.json:
        print(json.dumps(p.to_dict(), indent=2))
        return
    print(f"{p.method} plan, n = {p.n}, R = {p.radius:g}, target = {p.target}, psi = {p.psi:.6f}")
    for name in ("a", "b", "theta", "h_step", "eta_step", "residual"):
        print(f"  {name:<9}= {getattr(p, name):.12g}")


def _cmd_trajectory(args: argparse.Namespace) -> None:
    trajectory = _plan_from(args).trajectory(args.duration, args.timing)
    rows = trajectory.to_csv(args.out, args.rate)
    continuity = trajectory.continuity()
    print(f"{args.method} plan, {args.timing} timing over {trajectory.duration:g} s: {rows} rows at {args.rate:g} Hz to {args.out}")
    print(f"  continuous through order {continuity.order} at {len(trajectory.junctions)} junctions; largest relative jump by order:")
    print("  " + "  ".join(f"{k}: {jump:.1e}" for k, jump in enumerate(continuity.relative)))


def _cmd_paper(args: argparse.Namespace) -> None:
    plans = example_plans()
    print("The paper's example: R = 0.2 m, target (0.2, 0.3) m, psi_des = pi/6, n = 4")
    print(table(plans))
    if args.out is not None:
        from .figures import write_paper_figures  # needs matplotlib, the plot extra

        write_paper_figures(args.out, plans)


def _cmd_animate(args: argparse.Namespace) -> None:
    from .animate import animate  # needs matplotlib, the plot extra

    p = _plan_from(args)
    print(f"wrote {animate(p, args.out, fps=args.fps, frames_per_step=args.frames_per_step)}")


def _cmd_map(args: argparse.Namespace) -> None:
    if args.out.endswith(".zarr"):
        return _map_on_dask(args)
    if args.scheduler is not None:
        raise ValueError("--scheduler: runs a map on Dask, which writes a .zarr --out, not a .npz")
    import numpy as np

    m = step_map(args.method, args.radius, args.grid)
    try:
        with open(args.out, "wb") as f:
            np.savez(f, a=m.a, b=m.b, h=m.h, eta=m.eta)
    except OSError as error:
        raise OSError(f"--out: cannot write {args.out!r}: {error.strerror or error}") from None
    cells = int(np.isfinite(m.h).sum())
    print(f"{m.method} step map, R = {m.radius:g}, {args.grid} x {args.grid} grid, {cells} admissible cells -> {args.out}")


def _map_on_dask(args: argparse.Namespace) -> None:
    from . import dask as bd  # needs the dask extra

    m = bd.step_map(args.method, args.radius, args.grid, args.chunks)
    with bd.connect(args.scheduler or "local") as client:
        print(f"{m.method} step map, R = {m.radius:g}, {args.grid} x {args.grid} grid in {m.h.npartitions} chunks "
              f"on {len(client.scheduler_info()['workers'])} workers ({args.scheduler or 'local'}) -> {args.out}")
        try:
            m.to_zarr(args.out, overwrite=True, progress=True)
        except OSError as error:
            raise OSError(f"--out: cannot write {args.out!r}: {error.strerror or error}") from None


def parser() -> argparse.ArgumentParser:
    top = _Parser(prog="ballplate", description="Motion planning for a hemisphere rolling on a plane.")
    commands = top.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = commands.add_parser("plan", help="plan n movement steps to a target")
    _plan_arguments(p)
    p.add_argument("--json", action="store_true", help="print Plan.to_dict() as JSON")
    p.set_defaults(run=_cmd_plan)

    p = commands.add_parser("map", help="h(a, b) and eta(a, b) of one step over a grid (Fig. 9), as .npz or .zarr")
    p.add_argument("--method", choices=("viviani", "circles"), default="viviani")
    p.add_argument("--radius", type=float, default=EXAMPLE["radius"], help="hemisphere radius")
    p.add_argument("--grid", type=int, default=256, help="cells along each axis")
    p.add_argument("--out", required=True, help="output: numpy .npz, or a .zarr directory computed on Dask (a, b, h, eta)")
    p.add_argument("--scheduler", default=None, help="for .zarr: 'local' (default: a LocalCluster of this machine's cores) or tcp://HOST:8786")
    p.add_argument("--chunks", type=int, default=4096, help="for .zarr: cells per chunk along each axis (one task each)")
    p.set_defaults(run=_cmd_map)

    p = commands.add_parser("trajectory", help="sample a plan's maneuver in time to CSV")
    _plan_arguments(p)
    p.add_argument("--timing", choices=TIMINGS["circles"], default="quintic", help="time law (rest: circles only)")
    p.add_argument("--duration", type=float, required=True, help="duration of the maneuver [s]")
    p.add_argument("--rate", type=float, required=True, help="control rate [Hz]")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(run=_cmd_trajectory)

    p = commands.add_parser("paper", help="reproduce the paper's example")
    p.add_argument("--out", default=None, help="directory for the figures")
    p.set_defaults(run=_cmd_paper)

    p = commands.add_parser("animate", help="animate the hemisphere rolling along a plan")
    _plan_arguments(p)
    p.add_argument("--out", required=True, help="the animation file, .gif or .mp4 (needs ffmpeg)")
    p.add_argument("--fps", type=int, default=30, help="frames per second")
    p.add_argument("--frames-per-step", type=int, default=40, help="frames per movement step")
    p.set_defaults(run=_cmd_animate)
    return top


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        args.run(args)
    except (ValueError, TypeError, OSError, ImportError) as error:
        print(f"ballplate: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
