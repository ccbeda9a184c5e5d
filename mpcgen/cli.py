"""Command line: ``mpcgen generate | solve | check | demo | sim | sweep | bench``.

Only argument parsing, calls into the library (:mod:`mpcgen.api`) and printing."""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path
from typing import IO, Iterator, Sequence

import numpy as np

from . import api, codegen
from .api import DEFAULT_ROBOT, CaseFormat
from .build import build_problem
from .problem import (DEFAULT_PDAS_AT, DEFAULT_PDAS_DENSE, DENSE_MAX_HORIZON, Discretization, Factorization, FeetMode,
                      ProblemSpec, SolverKind)


def _add_problem_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=DEFAULT_ROBOT, help="built-in robot (mini_cheetah, go1, a1, solo12)")
    p.add_argument("--urdf", help="any other quadruped URDF (with --srdf holding a 'standing' state)")
    p.add_argument("--srdf", help="SRDF with a 'standing' group_state")
    p.add_argument("--q-standing", type=float, nargs="+", metavar="Q",
                   help="explicit standing configuration (Pinocchio order, free-flyer first)")
    p.add_argument("--horizon", type=int, default=ProblemSpec.horizon)
    p.add_argument("--dt", type=float, default=ProblemSpec.dt)
    p.add_argument("--discretization", choices=[d.value for d in Discretization],
                   default=ProblemSpec.discretization.value)
    p.add_argument("--feet", choices=[f.value for f in FeetMode], default=ProblemSpec.feet.value)
    p.add_argument("--solver", choices=[s.value for s in SolverKind], default=ProblemSpec.solver.value)
    p.add_argument("--factorization", choices=[f.value for f in Factorization], default=None,
                   help="exact solver: how H is factorised (riccati: stage-wise, O(N); dense: Cholesky "
                        "of the condensed H, O(N^3); default auto: dense up to N = "
                        f"{DENSE_MAX_HORIZON}, where it is faster, riccati beyond); ADMM is always dense")
    p.add_argument("--float", dest="scalar", action="store_const", const="float",
                   default=ProblemSpec.scalar.value,
                   help="solver arithmetic in float")
    p.add_argument("--mass", type=float)
    p.add_argument("--inertia", type=float, nargs=3, metavar=("IXX", "IYY", "IZZ"))
    p.add_argument("--name", help="C prefix and folder name (default ROBOT_nN; not mpc*, mpcg*, casadi*)")
    p.add_argument("--export-full-qp", action="store_true",
                   help="also emit *_qp_data.c: the full condensed and sparse QP as C functions "
                        "(for your own QP solver; the MPC update never calls it)")
    p.add_argument("--exact-w-rows", type=int, default=None, metavar="ROWS",
                   help="exact solver: rows of W = H^-1 N_A the workspace keeps (default: all, the "
                        "fastest; 0: none, the least RAM, for microcontrollers: each product with the "
                        "rows not kept costs one more stage-wise solve)")
    p.add_argument("--exact-pdas-at", type=int, default=None, metavar="ROWS",
                   help="exact solver, stage-wise: active-set size from which a solve switches to "
                        f"its primal-dual active-set phase (default {DEFAULT_PDAS_AT}; 0: never, and "
                        "its workspace is left out)")
    p.add_argument("--exact-pdas-dense", type=int, default=None, metavar="UNKNOWNS",
                   help="exact solver, PDAS phase: iterations whose restricted problem has at most this "
                        f"many unknowns factor it densely (default {DEFAULT_PDAS_DENSE}; 0: never)")


def _spec_from_args(a: argparse.Namespace) -> ProblemSpec:
    if a.solver == "admm" and a.factorization == "riccati":
        raise SystemExit("mpcgen: --factorization riccati is for the exact solver (ADMM factorises H densely)")
    if a.solver == "admm" and a.exact_w_rows is not None:
        raise SystemExit("mpcgen: --exact-w-rows is for the exact solver")
    if a.solver == "admm" and a.exact_pdas_at is not None:
        raise SystemExit("mpcgen: --exact-pdas-at is for the exact solver")
    if a.solver == "admm" and a.exact_pdas_dense is not None:
        raise SystemExit("mpcgen: --exact-pdas-dense is for the exact solver")
    return api.spec_for_robot(a.robot, horizon=a.horizon, dt=a.dt, name=a.name, urdf=a.urdf, srdf=a.srdf,
                              discretization=Discretization(a.discretization), feet=FeetMode(a.feet),
                              scalar=a.scalar, solver=SolverKind(a.solver),
                              factorization=None if a.factorization is None else Factorization(a.factorization),
                              mass=a.mass, inertia=a.inertia, q_standing=a.q_standing,
                              export_full_qp=a.export_full_qp, exact_w_rows=a.exact_w_rows,
                              exact_pdas_at=a.exact_pdas_at, exact_pdas_dense=a.exact_pdas_dense)


def cmd_generate(a: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    spec = _spec_from_args(a)
    out = Path(a.out or f"generated/{spec.name}")
    codegen.generate(spec, out, force=a.force)
    print(f"generated {spec.name} (N={spec.horizon}, {spec.discretization.value}, {spec.feet.value} feet, "
          f"{spec.scalar.value}, {spec.solver.value}, {spec.factorization.value}"
          f"{', full-QP export' if spec.export_full_qp else ''}) in {out} [{time.perf_counter() - t0:.1f} s]")
    return 0


def cmd_demo(a: argparse.Namespace) -> int:
    from .binding import Solver

    t0 = time.perf_counter()
    spec = api.spec_for_robot(a.robot, horizon=a.horizon, dt=a.dt)
    folder, lib = build_problem(spec)
    print(f"[1/3] problem {spec.name}: {folder} ({time.perf_counter() - t0:.1f} s)")
    solver = Solver(lib, spec)
    p = api.standing_case(spec).params(spec)
    reps = 2000
    t1 = time.perf_counter()
    for _ in range(reps):
        res = solver.solve(p, warm_start=False)
    per = (time.perf_counter() - t1) / reps * 1e6
    print(f"[2/3] built {lib.name}; one MPC update (QP build + solve, via Python) {per:.1f} us")
    mg = spec.mass * spec.gravity
    print(f"[3/3] standing {spec.robot}: status {res.status}, {res.iterations} iterations")
    for leg, f in zip(("FR", "FL", "HR", "HL"), res.forces):
        print(f"      {leg}: fx {f[0]:+8.3f}  fy {f[1]:+8.3f}  fz {f[2]:8.3f} N")
    print(f"      sum fz {res.forces[:, 2].sum():.3f} N (m g = {mg:.3f} N; alpha = {spec.alpha:g} keeps it above)")
    if res.status != "solved" or not np.all(np.isfinite(res.u)):
        return 1
    if a.no_sim:
        return 0
    print("[sim] Mini Cheetah trot at 1 m/s in MuJoCo, MPC through the C runtime (log, plot in out/):")
    Path("out").mkdir(exist_ok=True)
    sim_args = ["sim", "--robot", a.robot, "--scenario", "trot", "--vx", "1.0", "--duration", str(a.duration),
                "--log", "out/demo.npz", "--plot", "out/demo.png"]
    return main(sim_args)


@contextlib.contextmanager
def _output(path: str | None) -> Iterator[IO[str]]:
    """The results file, opened (so checked writable) before anything is solved."""
    if path is None:
        yield sys.stdout
        return
    if Path(path).is_dir():
        raise OSError(f"--out {path} is a folder")
    with open(path, "w") as f:
        yield f


def _write_results(results: Iterator[dict], out: IO[str], fmt: CaseFormat) -> Iterator[dict]:
    """Write each result as it comes (a JSON array, or JSON Lines) and pass it on."""
    first = True
    if fmt is not CaseFormat.JSONL:
        out.write("[")
    for r in results:
        text = json.dumps(r)
        if fmt is CaseFormat.JSONL:
            out.write(text + "\n")
        else:
            out.write(("\n" if first else ",\n") + text)
        first = False
        yield r
    if fmt is not CaseFormat.JSONL:
        out.write("\n]\n")


def _progress(results: Iterator[dict], t0: float, every: int = 1000) -> Iterator[dict]:
    for i, r in enumerate(results, 1):
        if i % every == 0:
            print(f"  {i} cases [{time.perf_counter() - t0:.1f} s]", file=sys.stderr)
        yield r


def _on_build(spec: ProblemSpec) -> None:
    print(f"  building {spec.name} (N={spec.horizon}, {spec.discretization.value}, {spec.feet.value} feet, "
          f"{spec.solver.value})", file=sys.stderr)


def cmd_solve(a: argparse.Namespace) -> int:
    in_fmt = api.case_format(a.cases, a.input_format)
    out_fmt = CaseFormat(a.format) if a.format != "auto" else api.case_format(a.out or "", CaseFormat.AUTO)
    print(f"mpcgen solve: cases from {a.cases} ({in_fmt.value}), {a.solver} solver", file=sys.stderr)
    counts: dict[str, int] = {}
    times: list[float] = []
    t0 = time.perf_counter()
    with _output(a.out) as out:
        raw = api.iter_cases_file(a.cases, fmt=in_fmt)
        results = api.iter_solve_cases(raw, solver=SolverKind(a.solver), on_build=_on_build)
        for r in _progress(_write_results(results, out, out_fmt), t0):
            counts[r["status"]] = counts.get(r["status"], 0) + 1
            if r["status"] == "solved":
                times.append(r["solve_time_us"])
    med = f", update median {np.median(times):.1f} us, max {max(times):.1f} us" if times else ""
    print(f"mpcgen solve: {dict(sorted(counts.items()))}{med}" + (f"; results in {a.out}" if a.out else ""),
          file=sys.stderr)
    return 0


def cmd_check(a: argparse.Namespace) -> int:
    from . import check

    report = check.check_cases(api.iter_cases_file(a.cases, fmt=a.input_format), solver=SolverKind(a.solver),
                               reference=check.Reference(a.reference), tol=a.tol, on_build=_on_build)
    print(check.format_table(report, limit=a.show))
    return 0 if report.passed else 1


def cmd_bench(a: argparse.Namespace) -> int:
    from .bench.run import main_from_args

    return int(main_from_args(a))


def _run_sim(a: argparse.Namespace) -> int:
    from .sim.cli import run_from_args

    return int(run_from_args(a))


def _run_sweep(a: argparse.Namespace) -> int:
    from .sim.sweep_cli import run_from_args

    return int(run_from_args(a))


def _add_solve_parser(sub: argparse._SubParsersAction) -> None:
    sv = sub.add_parser("solve", help="solve MPC cases from a JSON file through the C runtime")
    sv.add_argument("cases", help="JSON file: a case, an array of cases, or {'cases': [...]}; or JSON Lines "
                                  "(.jsonl); '-' = stdin. Read and solved one case at a time")
    sv.add_argument("--solver", choices=[k.value for k in SolverKind], default=ProblemSpec.solver.value)
    sv.add_argument("--out", help="write results here (default: stdout); checked writable before solving")
    sv.add_argument("--input-format", choices=[f.value for f in CaseFormat], default="auto",
                    help="case file layout (auto: JSON Lines for .jsonl / .ndjson names)")
    sv.add_argument("--format", choices=[f.value for f in CaseFormat], default="auto",
                    help="results layout: a JSON array, or JSON Lines (auto: from the --out name)")
    sv.set_defaults(func=cmd_solve)


def _add_check_parser(sub: argparse._SubParsersAction) -> None:
    from .check import DEFAULT_TOL, Reference

    ck = sub.add_parser("check", help="compare the generated solver with a reference solver and expected forces")
    ck.add_argument("cases", help="case file as for 'solve' (cases may carry 'expected': {'forces', 'U'})")
    ck.add_argument("--reference", choices=[r.value for r in Reference], default=Reference.DAQP.value,
                    help="reference QP solver (default daqp; casadi: qpOASES through CasADi)")
    ck.add_argument("--solver", choices=[k.value for k in SolverKind], default=ProblemSpec.solver.value)
    ck.add_argument("--tol", type=float, default=DEFAULT_TOL,
                    help=f"largest accepted difference, relative to max(1 N, |reference|) (default {DEFAULT_TOL:g})")
    ck.add_argument("--input-format", choices=[f.value for f in CaseFormat], default="auto")
    ck.add_argument("--show", type=int, default=20, help="rows of the table (worst first; default 20)")
    ck.set_defaults(func=cmd_check)


def _add_entry_points(sub: argparse._SubParsersAction) -> None:
    sm = sub.add_parser("sim", help="closed-loop MuJoCo simulation on the generated solver")
    from .sim.cli import add_sim_arguments  # imports nothing heavy (MUJOCO_GL stays settable)

    add_sim_arguments(sm)
    sm.set_defaults(func=_run_sim)
    from .sim.sweep_cli import add_sweep_arguments  # light, as sim.cli

    sw = sub.add_parser("sweep", help="parameter sweeps of simulations on Dask, results as Parquet")
    add_sweep_arguments(sw)
    sw.set_defaults(func=_run_sweep)
    from .bench.args import add_arguments as add_bench_arguments  # light: no solver imports

    bn = sub.add_parser("bench", help="benchmark the generated solvers against qpOASES, OSQP, DAQP, ProxQP, HPIPM")
    add_bench_arguments(bn)
    bn.set_defaults(func=cmd_bench)


def build_parser() -> argparse.ArgumentParser:
    """The ``mpcgen`` argument parser."""
    parser = argparse.ArgumentParser(prog="mpcgen", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate", help="emit a problem folder of C code")
    _add_problem_args(g)
    g.add_argument("--out", help="output folder (default generated/NAME)")
    g.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that is not a generated problem (its files are kept)")
    g.set_defaults(func=cmd_generate)
    _add_solve_parser(sub)
    _add_check_parser(sub)
    _add_entry_points(sub)
    d = sub.add_parser("demo", help="generate, build and solve a standing case")
    d.add_argument("--robot", default=DEFAULT_ROBOT)
    d.add_argument("--horizon", type=int, default=ProblemSpec.horizon)
    d.add_argument("--dt", type=float, default=ProblemSpec.dt)
    d.add_argument("--duration", type=float, default=4.0, help="seconds of trot in the demo simulation")
    d.add_argument("--no-sim", action="store_true", help="skip the simulation")
    d.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    try:
        return int(a.func(a))
    except BrokenPipeError:  # `mpcgen solve ... | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ValueError, OSError) as exc:  # CaseFileError, CaseError, OutputFolderError, bad options
        print(f"mpcgen: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
