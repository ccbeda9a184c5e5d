"""Command line: ``mpcgen generate | solve | demo | sim | bench``."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from .problem import Discretization, FeetMode, ProblemSpec, Scalar, SolverKind

DEFAULT_ROBOT = "mini_cheetah"


def spec_for_robot(robot: str, *, horizon: int, dt: float, name: str | None = None,
                   urdf: str | None = None, srdf: str | None = None,
                   discretization: str = "zoh", feet: str = "fixed", scalar: str = "double",
                   solver: str = "exact", mass: float | None = None,
                   inertia: Sequence[float] | None = None) -> ProblemSpec:
    """The problem spec of a robot: MIT's numbers for the Mini Cheetah, Pinocchio's
    mass and inertia for every other robot (both overridable)."""
    from . import model

    if urdf:
        rm = model.load_urdf(urdf, srdf=srdf)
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
        solver=SolverKind(solver), mass=float(rm.mass), inertia=inertia_t,
        standing_height=float(rm.base_height),
    )


def _add_problem_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=DEFAULT_ROBOT, help="built-in robot (mini_cheetah, go1, a1, solo12)")
    p.add_argument("--urdf", help="any other quadruped URDF (with --srdf holding a 'standing' state)")
    p.add_argument("--srdf")
    p.add_argument("--horizon", type=int, default=10)
    p.add_argument("--dt", type=float, default=0.026)
    p.add_argument("--discretization", choices=[d.value for d in Discretization], default="zoh")
    p.add_argument("--feet", choices=[f.value for f in FeetMode], default="fixed")
    p.add_argument("--solver", choices=[s.value for s in SolverKind], default="exact")
    p.add_argument("--float", dest="scalar", action="store_const", const="float", default="double",
                   help="solver arithmetic in float")
    p.add_argument("--mass", type=float)
    p.add_argument("--inertia", type=float, nargs=3, metavar=("IXX", "IYY", "IZZ"))
    p.add_argument("--name", help="C prefix and folder name (default ROBOT_nN)")


def _spec_from_args(a: argparse.Namespace) -> ProblemSpec:
    return spec_for_robot(a.robot, horizon=a.horizon, dt=a.dt, name=a.name, urdf=a.urdf, srdf=a.srdf,
                          discretization=a.discretization, feet=a.feet, scalar=a.scalar, solver=a.solver,
                          mass=a.mass, inertia=a.inertia)


def cmd_generate(a: argparse.Namespace) -> int:
    from . import codegen

    t0 = time.perf_counter()
    spec = _spec_from_args(a)
    out = Path(a.out or f"generated/{spec.name}")
    codegen.generate(spec, out)
    print(f"generated {spec.name} (N={spec.horizon}, {spec.discretization.value}, {spec.feet.value} feet, "
          f"{spec.scalar.value}, {spec.solver.value}) in {out} [{time.perf_counter() - t0:.1f} s]")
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
    return 0 if res.status == "solved" and np.all(np.isfinite(res.u)) else 1


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate", help="emit a problem folder of C code")
    _add_problem_args(g)
    g.add_argument("--out", help="output folder (default generated/NAME)")
    g.set_defaults(func=cmd_generate)
    d = sub.add_parser("demo", help="generate, build and solve a standing case")
    d.add_argument("--robot", default=DEFAULT_ROBOT)
    d.add_argument("--horizon", type=int, default=10)
    d.add_argument("--dt", type=float, default=0.026)
    d.set_defaults(func=cmd_demo)
    a = parser.parse_args(argv)
    try:
        return int(a.func(a))
    except (ValueError, FileNotFoundError) as exc:
        print(f"mpcgen: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
