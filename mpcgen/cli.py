"""Command line: ``mpcgen generate | solve | demo | sim | bench``."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from .problem import Discretization, Factorization, FeetMode, ProblemSpec, Scalar, SolverKind

DEFAULT_ROBOT = "mini_cheetah"


def spec_for_robot(robot: str, *, horizon: int, dt: float, name: str | None = None,
                   urdf: str | None = None, srdf: str | None = None,
                   discretization: str = "zoh", feet: str = "fixed", scalar: str = "double",
                   solver: str = "exact", factorization: str | None = None, mass: float | None = None,
                   inertia: Sequence[float] | None = None,
                   q_standing: Sequence[float] | None = None) -> ProblemSpec:
    """The problem spec of a robot: MIT's numbers for the Mini Cheetah, Pinocchio's
    mass and inertia for every other robot (both overridable)."""
    from . import model

    if urdf:
        import numpy as np

        rm = model.load_urdf(urdf, srdf=srdf, q_standing=None if q_standing is None else np.asarray(q_standing))
        robot = rm.name
    elif robot == "mini_cheetah":
        rm = model.load_robot(robot, mass=model.MIT_MINI_CHEETAH_MASS,
                              inertia=model.MIT_MINI_CHEETAH_INERTIA)
    else:
        rm = model.load_robot(robot)
    if mass is not None or inertia is not None:
        rm = rm.with_overrides(mass=mass, inertia_body=inertia)
    inertia_t = tuple(tuple(float(v) for v in row) for row in rm.inertia_body)
    return ProblemSpec(
        name=name or f"{robot}_n{horizon}", horizon=horizon, dt=dt, robot=robot,
        discretization=Discretization(discretization), feet=FeetMode(feet), scalar=Scalar(scalar),
        solver=SolverKind(solver), factorization=None if factorization is None else Factorization(factorization),
        mass=float(rm.mass), inertia=inertia_t,
        standing_height=float(rm.base_height),
    )


def _add_problem_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=DEFAULT_ROBOT, help="built-in robot (mini_cheetah, go1, a1, solo12)")
    p.add_argument("--urdf", help="any other quadruped URDF (with --srdf holding a 'standing' state)")
    p.add_argument("--srdf", help="SRDF with a 'standing' group_state")
    p.add_argument("--q-standing", type=float, nargs="+", metavar="Q",
                   help="explicit standing configuration (Pinocchio order, free-flyer first)")
    p.add_argument("--horizon", type=int, default=10)
    p.add_argument("--dt", type=float, default=0.026)
    p.add_argument("--discretization", choices=[d.value for d in Discretization], default="zoh")
    p.add_argument("--feet", choices=[f.value for f in FeetMode], default="fixed")
    p.add_argument("--solver", choices=[s.value for s in SolverKind], default="exact")
    p.add_argument("--factorization", choices=[f.value for f in Factorization], default=None,
                   help="exact solver: how H is factorised (default riccati: stage-wise, O(N); "
                        "dense: Cholesky of the condensed H, O(N^3)); ADMM is always dense")
    p.add_argument("--float", dest="scalar", action="store_const", const="float", default="double",
                   help="solver arithmetic in float")
    p.add_argument("--mass", type=float)
    p.add_argument("--inertia", type=float, nargs=3, metavar=("IXX", "IYY", "IZZ"))
    p.add_argument("--name", help="C prefix and folder name (default ROBOT_nN)")


def _spec_from_args(a: argparse.Namespace) -> ProblemSpec:
    if a.solver == "admm" and a.factorization == "riccati":
        raise SystemExit("mpcgen: --factorization riccati is for the exact solver (ADMM factorises H densely)")
    return spec_for_robot(a.robot, horizon=a.horizon, dt=a.dt, name=a.name, urdf=a.urdf, srdf=a.srdf,
                          discretization=a.discretization, feet=a.feet, scalar=a.scalar, solver=a.solver,
                          factorization=a.factorization, mass=a.mass, inertia=a.inertia, q_standing=a.q_standing)


def cmd_generate(a: argparse.Namespace) -> int:
    from . import codegen

    t0 = time.perf_counter()
    spec = _spec_from_args(a)
    out = Path(a.out or f"generated/{spec.name}")
    codegen.generate(spec, out)
    print(f"generated {spec.name} (N={spec.horizon}, {spec.discretization.value}, {spec.feet.value} feet, "
          f"{spec.scalar.value}, {spec.solver.value}, {spec.factorization.value}) in {out} [{time.perf_counter() - t0:.1f} s]")
    return 0


def standing_case(spec: ProblemSpec):
    """All feet under the hips, at the nominal height, zero error (the demo's case)."""
    import numpy as np

    from .cases import Case

    n = spec.horizon
    ref = np.zeros((n, 12))
    ref[:, 5] = spec.standing_height
    values = {
        "position": np.array([0.0, 0.0, spec.standing_height]), "velocity": np.zeros(3),
        "quaternion": np.array([1.0, 0.0, 0.0, 0.0]), "angular_velocity": np.zeros(3),
        "feet": np.array([[0.19, -0.11, -1.0], [0.19, 0.11, -1.0], [-0.19, -0.11, -1.0], [-0.19, 0.11, -1.0]])
        * np.array([1.0, 1.0, spec.standing_height]),
        "reference": ref, "contacts": np.ones((n, 4)),
    }
    values.update({k: np.asarray(v, dtype=float).reshape(np.shape(v)) for k, v in spec.default_values().items()
                   if k != "dt"})
    return Case(horizon=n, dt=spec.dt, discretization=spec.discretization, values=values)


def build_problem(spec: ProblemSpec, folder: Path | None = None) -> tuple[Path, Path]:
    """Generate (unless ``folder`` already holds this exact problem) and compile a problem
    into the cache; returns (folder, shared library)."""
    import json

    from . import build, codegen

    key = codegen.problem_hash(spec)
    if folder is not None and (folder / "manifest.json").exists():
        if json.loads((folder / "manifest.json").read_text()).get("problem_hash") != key:
            folder = None
    if folder is None:
        folder = build.cache_dir() / f"{spec.name}-{key}"
        if not (folder / "manifest.json").exists():
            codegen.generate(spec, folder)
    lib = build.compile_shared(build.problem_sources(folder), build.cache_dir() / f"lib{spec.name}-{key}.so",
                               include_dirs=[folder])
    return folder, lib


def cmd_demo(a: argparse.Namespace) -> int:
    import numpy as np

    from .binding import Solver

    t0 = time.perf_counter()
    spec = spec_for_robot(a.robot, horizon=a.horizon, dt=a.dt)
    folder, lib = build_problem(spec, Path("generated") / spec.name)
    print(f"[1/3] problem {spec.name}: {folder} ({time.perf_counter() - t0:.1f} s)")
    solver = Solver(lib, spec)
    case = standing_case(spec)
    p = case.params(spec)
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


def load_cases_file(path: str) -> list:
    """The case list of a cases file: one case, an array, or an object with 'cases'."""
    import json

    text = sys.stdin.read() if path == "-" else Path(path).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path} is not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    if isinstance(data, dict) and "cases" in data:
        data = data["cases"]
    elif isinstance(data, dict):
        data = [data]
    if not isinstance(data, list):
        raise ValueError(f"{path}: expected a case, an array of cases or an object with 'cases'")
    return data


def solve_cases(raw_cases: list, *, solver: str = "exact", progress: bool = False) -> list[dict]:
    """Solve every case through the C runtime; one result dict per case, in order."""
    import dataclasses

    from . import cases as cases_mod
    from .runtime import Runtime, RuntimeError_

    runtimes: dict[tuple, Runtime] = {}
    results: list[dict] = []
    t0 = time.perf_counter()
    for idx, raw in enumerate(raw_cases):
        try:
            case = cases_mod.parse_case(raw)
        except cases_mod.CaseError as exc:
            results.append({"status": "invalid_input", "error": str(exc)})
            continue
        spec = dataclasses.replace(case.spec(), solver=SolverKind(solver))
        spec = dataclasses.replace(spec, name=spec.name + ("_admm" if solver == "admm" else ""))
        key = (spec.horizon, spec.discretization, spec.feet, spec.solver)
        if key not in runtimes:
            if progress:
                print(f"  building {spec.name} (N={spec.horizon}, {spec.discretization.value}, "
                      f"{spec.feet.value} feet, {solver})", file=sys.stderr)
            runtimes[key] = Runtime(spec)
        rt = runtimes[key]
        v = case.values
        try:
            rt.set_robot(mass=float(v["mass"][0]), inertia=v["inertia"], mu=float(v["mu"][0]),
                         f_max=float(v["f_max"][0]), weights=v["weights"], alpha=float(v["alpha"][0]),
                         dt=case.dt, gravity=float(v["gravity"][0]))
            rt.set_state(v["position"], v["velocity"], v["quaternion"], v["angular_velocity"])
            rt.set_feet(v["feet"])
            rt.set_reference(v["reference"])
            rt.set_contacts(v["contacts"].astype(int))
        except (RuntimeError_, ValueError) as exc:
            results.append({"status": "invalid_input", "error": str(exc)})
            continue
        rt.set_solver(warm_start=False)
        status = rt.solve()
        info = rt.info()
        u = rt.solution()
        res = {"status": status, "forces": u[0].tolist(), "U": u.reshape(case.horizon, 12).tolist(),
               "iterations": info.iterations, "solve_time_us": info.solve_time_us}
        if status == "invalid_input":
            res = {"status": status, "error": f"parameter at offset {info.bad_param} rejected by the solver"}
        results.append(res)
        if progress and (idx + 1) % 100 == 0:
            print(f"  {idx + 1}/{len(raw_cases)} cases [{time.perf_counter() - t0:.1f} s]", file=sys.stderr)
    return results


def cmd_solve(a: argparse.Namespace) -> int:
    import json

    import numpy as np

    raw = load_cases_file(a.cases)
    print(f"mpcgen solve: {len(raw)} case(s) from {a.cases}, {a.solver} solver", file=sys.stderr)
    results = solve_cases(raw, solver=a.solver, progress=True)
    text = json.dumps(results, indent=1)
    if a.out:
        Path(a.out).write_text(text + "\n")
    else:
        print(text)
    solved = [r for r in results if r["status"] == "solved"]
    times = [r["solve_time_us"] for r in solved]
    summary = {s: sum(r["status"] == s for r in results) for s in sorted({r["status"] for r in results})}
    med = f", update median {np.median(times):.1f} us, max {max(times):.1f} us" if times else ""
    print(f"mpcgen solve: {summary}{med}" + (f"; results in {a.out}" if a.out else ""), file=sys.stderr)
    return 0


def cmd_bench(a: argparse.Namespace) -> int:
    from .bench.run import main_from_args

    return int(main_from_args(a))


def _run_sim(a: argparse.Namespace) -> int:
    from .sim.cli import run_from_args

    return int(run_from_args(a))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate", help="emit a problem folder of C code")
    _add_problem_args(g)
    g.add_argument("--out", help="output folder (default generated/NAME)")
    g.set_defaults(func=cmd_generate)
    sv = sub.add_parser("solve", help="solve MPC cases from a JSON file through the C runtime")
    sv.add_argument("cases", help="JSON file: a case, an array of cases, or {'cases': [...]} ('-' = stdin)")
    sv.add_argument("--solver", choices=[k.value for k in SolverKind], default="exact")
    sv.add_argument("--out", help="write results here (default: stdout)")
    sv.set_defaults(func=cmd_solve)
    sm = sub.add_parser("sim", help="closed-loop MuJoCo simulation on the generated solver")
    from .sim.cli import add_sim_arguments  # imports nothing heavy (MUJOCO_GL stays settable)

    add_sim_arguments(sm)
    sm.set_defaults(func=_run_sim)
    from .bench.args import add_arguments as add_bench_arguments  # light: no solver imports

    bn = sub.add_parser("bench", help="benchmark the generated solvers against qpOASES, OSQP, DAQP, ProxQP, HPIPM")
    add_bench_arguments(bn)
    bn.set_defaults(func=cmd_bench)
    d = sub.add_parser("demo", help="generate, build and solve a standing case")
    d.add_argument("--robot", default=DEFAULT_ROBOT)
    d.add_argument("--horizon", type=int, default=10)
    d.add_argument("--dt", type=float, default=0.026)
    d.add_argument("--duration", type=float, default=4.0, help="seconds of trot in the demo simulation")
    d.add_argument("--no-sim", action="store_true", help="skip the simulation")
    d.set_defaults(func=cmd_demo)
    a = parser.parse_args(argv)
    try:
        return int(a.func(a))
    except (ValueError, FileNotFoundError, OSError) as exc:
        print(f"mpcgen: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
