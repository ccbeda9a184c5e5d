"""``mpcgen sweep``: validation sweeps on Dask, and their robustness maps.

Hook into an argparse CLI with::

    p = subparsers.add_parser("sweep", help="...")
    from mpcgen.sim.sweep_cli import add_sweep_arguments, run_from_args
    add_sweep_arguments(p)
    p.set_defaults(func=run_from_args)    # returns the exit code

This module imports nothing heavy at load time. Examples::

    mpcgen sweep examples/sweeps/trot_push.toml --out results/trot_push --x vx --y push_force
    mpcgen sweep examples/sweeps/trot_push.toml --out results/trot_push --resume
    mpcgen sweep examples/sweeps/trot_push.toml --scheduler tcp://HOST:8786
    mpcgen sweep --plot results/trot_push --x vx --y push_force
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

__all__ = ["add_sweep_arguments", "main", "run_from_args"]


def add_sweep_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the sweep options to ``parser`` (a sub-command parser)."""
    parser.add_argument("spec", nargs="?", metavar="SWEEP.toml", help="sweep spec (TOML or JSON); see docs/sweep.md")
    parser.add_argument("--out", metavar="RESULTS", help="results folder (default: results/<spec name>)")
    parser.add_argument("--resume", action="store_true", help="run only the points missing from --out")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786",
                        help="an existing Dask scheduler (default: a LocalCluster on this machine)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="LocalCluster worker processes (default: one per core)")
    parser.add_argument("--timeout", type=float, metavar="S", help="per-run timeout (default: the spec's, or 600 s)")
    parser.add_argument("--max-runs", type=int, metavar="N", help="stop after N new runs (--resume continues)")
    parser.add_argument("--flush-seconds", type=float, default=10.0, metavar="S",
                        help="write finished rows at least this often (default 10 s)")
    parser.add_argument("--dry-run", action="store_true", help="print the points and their commands, run nothing")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    parser.add_argument("--plot", metavar="RESULTS", help="draw the maps and the summary of a results folder")
    parser.add_argument("--x", help="axis along x of the maps (with --y: also after a sweep)")
    parser.add_argument("--y", help="axis along y of the maps")
    parser.add_argument("--metric", default="velocity_error_abs_mean", help="tracking metric of the second map")
    parser.add_argument("--figure", metavar="PNG", help="where the maps go (default RESULTS/sweep_X_Y.png)")
    parser.add_argument("--summary", metavar="MD", help="where the summary goes (default RESULTS/summary.md)")
    return parser


def _report(folder: Path, args: argparse.Namespace) -> int:
    from .sweep import SpecError, plot_maps, write_summary

    try:
        if args.x and args.y:
            print(f"maps: {plot_maps(folder, x=args.x, y=args.y, metric=args.metric, path=args.figure)}")
        print(f"summary: {write_summary(folder, metric=args.metric, path=args.summary)}")
    except SpecError as exc:
        print(f"mpcgen sweep: {exc}", file=sys.stderr)
        return 2
    return 0


def run_from_args(args: argparse.Namespace) -> int:
    """Run the sweep (or draw the maps) the options describe. Exit code 0 when the
    sweep finished (failed runs are rows of the table), 2 on a bad spec or option."""
    if args.plot:
        return _report(Path(args.plot), args)
    if not args.spec:
        print("mpcgen sweep: a SWEEP.toml (or --plot RESULTS) is needed", file=sys.stderr)
        return 2
    from .sweep import SpecError, load_spec, run_sweep, sim_command

    try:
        spec = load_spec(args.spec)
    except (SpecError, OSError) as exc:
        print(f"mpcgen sweep: {exc}", file=sys.stderr)
        return 2
    points = spec.points()
    if args.dry_run:
        for p in points:
            print(sim_command(p))
        return 0
    out = Path(args.out or Path("results") / Path(args.spec).stem)
    where = args.scheduler or f"a LocalCluster ({args.workers or 'one worker per core'})"
    print(f"mpcgen sweep: {len(points)} points ({' x '.join(f'{k} {len(v)}' for k, v in spec.axes.items())}) "
          f"on {where} -> {out}", file=sys.stderr)
    try:
        res = run_sweep(spec, out, scheduler=args.scheduler, workers=args.workers, resume=args.resume,
                        timeout=args.timeout, max_runs=args.max_runs, flush_seconds=args.flush_seconds,
                        progress=not args.quiet)
    except SpecError as exc:
        print(f"mpcgen sweep: {exc}", file=sys.stderr)
        return 2
    rate = 60 * res.ran / res.wall_s if res.wall_s > 0 else float("nan")
    print(f"{res.ran} runs ({res.failed} failed or timed out), {res.skipped} already done, of {res.total}; "
          f"{res.wall_s:.0f} s, {rate:.1f} runs/min; results: {res.folder}")
    return _report(out, args)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen-sweep", description=__doc__.split("\n\n")[0])
    add_sweep_arguments(parser)
    return run_from_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
