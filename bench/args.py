"""Command-line arguments of ``mpcgen bench`` (light: no solver imports), shared by
``python -m mpcgen.bench.run`` and the ``mpcgen bench`` subcommand."""
from __future__ import annotations

import argparse
from pathlib import Path

BENCH_DIR = Path(__file__).resolve().parent
HORIZONS = (5, 10, 16, 20, 30, 50)


def add_arguments(ap: argparse.ArgumentParser) -> argparse.ArgumentParser:
    ap.add_argument("--quick", action="store_true",
                    help="small problem sets and budgets (under 2 minutes once the problems are built)")
    ap.add_argument("--out", type=Path, default=BENCH_DIR,
                    help="output folder for results.json, README.md, time_vs_horizon.png (default: bench/)")
    ap.add_argument("--horizons", type=int, nargs="+", metavar="N",
                    help=f"horizons to run (default {' '.join(map(str, HORIZONS))})")
    ap.add_argument("--no-o3", action="store_true", help="skip the -O3 -march=native build of ours")
    ap.add_argument("--rerecord", action="store_true", help="record the trot problems again (MuJoCo if usable)")
    ap.add_argument("--recording", type=Path, help="a recording .npz (default bench/data/trot_mujoco.npz)")
    ap.add_argument("--hard-only", action="store_true",
                    help="run only the hard-problem section (issue #12) into an existing OUT/results.json")
    ap.add_argument("--render-only", action="store_true",
                    help="re-render README.md and the plot from an existing OUT/results.json")
    return ap
