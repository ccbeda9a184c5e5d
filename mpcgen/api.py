"""The library's front door: a problem spec for a robot, the standing case, reading and
solving case files. Typed values in (enums; their string values are accepted too), plain
data out; nothing here parses arguments or prints (``mpcgen/cli.py`` does)."""
from __future__ import annotations

import contextlib
import dataclasses
import sys
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

from . import model
from .build import build_problem
from .cases import Case, CaseError, CaseFileError, CaseFormat, case_format, field_of_offset, iter_case_stream, \
    largest_field, parse_case
from .problem import (DEFAULT_ROBOT, Discretization, Factorization, FeetMode, ProblemSpec, Scalar, SolverKind,
                      check_horizon)
from .runtime import Runtime, RuntimeError_

__all__ = ["DEFAULT_ROBOT", "spec_for_robot", "standing_case", "iter_cases_file", "load_cases_file",
           "iter_solve_cases", "solve_cases", "build_problem", "CaseFileError", "CaseFormat"]


def _robot_model(robot: str, *, urdf: str | Path | None, srdf: str | Path | None,
                 q_standing: Sequence[float] | None) -> model.RobotModel:
    if urdf:
        return model.load_urdf(str(urdf), srdf=None if srdf is None else str(srdf),
                               q_standing=None if q_standing is None else np.asarray(q_standing, dtype=float))
    if robot == "mini_cheetah":
        return model.load_robot(robot, mass=model.MIT_MINI_CHEETAH_MASS, inertia=model.MIT_MINI_CHEETAH_INERTIA)
    return model.load_robot(robot)


def spec_for_robot(robot: str = DEFAULT_ROBOT, *, horizon: int, dt: float, name: str | None = None,
                   urdf: str | Path | None = None, srdf: str | Path | None = None,
                   discretization: Discretization | str = Discretization.ZOH,
                   feet: FeetMode | str = FeetMode.FIXED, scalar: Scalar | str = Scalar.DOUBLE,
                   solver: SolverKind | str = SolverKind.EXACT, factorization: Factorization | str | None = None,
                   mass: float | None = None, inertia: Sequence[float] | None = None,
                   q_standing: Sequence[float] | None = None, export_full_qp: bool = False,
                   exact_w_rows: int | None = None, exact_pdas_at: int | None = None,
                   exact_pdas_dense: int | None = None) -> ProblemSpec:
    """The problem spec of a robot: MIT's numbers for the Mini Cheetah, Pinocchio's
    mass and inertia for every other robot or URDF (both overridable)."""
    check_horizon(horizon)  # before the default name "<robot>_n<horizon>" is made of it
    rm = _robot_model(robot, urdf=urdf, srdf=srdf, q_standing=q_standing)
    if urdf:
        robot = rm.name
    if mass is not None or inertia is not None:
        rm = rm.with_overrides(mass=mass, inertia_body=inertia)
    inertia_t = tuple(tuple(float(v) for v in row) for row in rm.inertia_body)
    return ProblemSpec(
        name=name or f"{robot}_n{horizon}", horizon=horizon, dt=dt, robot=robot,
        discretization=Discretization(discretization), feet=FeetMode(feet), scalar=Scalar(scalar),
        solver=SolverKind(solver), factorization=None if factorization is None else Factorization(factorization),
        mass=float(rm.mass), inertia=inertia_t, standing_height=float(rm.base_height),
        export_full_qp=export_full_qp, exact_w_rows=exact_w_rows, exact_pdas_at=exact_pdas_at,
        exact_pdas_dense=exact_pdas_dense,
    )


def standing_case(spec: ProblemSpec) -> Case:
    """All feet under the hips, at the nominal height, zero error (the demo's case)."""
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


# --------------------------------------------------------------------------- case files
@contextlib.contextmanager
def _open_binary(path: str | Path) -> Iterator[Any]:
    if str(path) == "-":
        yield sys.stdin.buffer
    else:
        with open(path, "rb") as f:
            yield f


def iter_cases_file(path: str | Path, *, fmt: CaseFormat | str = CaseFormat.AUTO) -> Iterator[Any]:
    """The raw cases of a case file ('-' = stdin), streamed one at a time: one case, a
    JSON array of cases, an object whose 'cases' is such an array, or JSON Lines.
    Raises CaseFileError (a ValueError) for a file that is not JSON."""
    resolved = case_format(str(path), fmt)
    with _open_binary(path) as f:
        yield from iter_case_stream(f, fmt=resolved, name=str(path))


def load_cases_file(path: str | Path, *, fmt: CaseFormat | str = CaseFormat.AUTO) -> list:
    """:func:`iter_cases_file` as a list (the whole file in memory)."""
    return list(iter_cases_file(path, fmt=fmt))


# --------------------------------------------------------------------------- solving
_ZERO_FORCES = [[0.0, 0.0, 0.0] for _ in range(4)]


def invalid_result(error: str) -> dict:
    """The result of a case that was not solved because of its input (zero forces)."""
    return {"status": "invalid_input", "error": error, "forces": [list(f) for f in _ZERO_FORCES]}


def case_spec(case: Case, solver: SolverKind) -> ProblemSpec:
    """The generated problem that solves ``case`` with ``solver``."""
    spec = dataclasses.replace(case.spec(), solver=solver)
    return dataclasses.replace(spec, name=spec.name + ("_admm" if solver is SolverKind.ADMM else ""))


def _load_case(rt: Runtime, case: Case) -> None:
    """Hand the case's data to the runtime; RuntimeError_ names the rejected fields."""
    v = case.values
    steps: list[tuple[str, Callable[[], None]]] = [
        ("'mass', 'inertia', 'mu', 'f_max', 'weights', 'alpha', 'dt' or 'gravity'",
         lambda: rt.set_robot(mass=float(v["mass"][0]), inertia=v["inertia"], mu=float(v["mu"][0]),
                              f_max=float(v["f_max"][0]), weights=v["weights"], alpha=float(v["alpha"][0]),
                              dt=case.dt, gravity=float(v["gravity"][0]))),
        ("'position', 'velocity', 'quaternion' or 'angular_velocity'",
         lambda: rt.set_state(v["position"], v["velocity"], v["quaternion"], v["angular_velocity"])),
        ("'feet'", lambda: rt.set_feet(v["feet"])),
        ("'reference'", lambda: rt.set_reference(v["reference"])),
        ("'contacts'", lambda: rt.set_contacts(v["contacts"].astype(int))),
    ]
    for fields, step in steps:
        try:
            step()
        except (RuntimeError_, ValueError) as exc:
            raise RuntimeError_(f"{fields} rejected: {exc}") from None


def _solve_case(rt: Runtime, case: Case, spec: ProblemSpec) -> dict:
    try:
        _load_case(rt, case)
    except RuntimeError_ as exc:
        return invalid_result(str(exc))
    rt.set_solver(warm_start=False)
    status = rt.solve()
    info = rt.info()
    if status == "invalid_input":
        where = field_of_offset(spec, info.bad_param) if info.bad_param >= 0 else ""
        why = (f"{where} rejected by the solver (out of its accepted range)" if where else
               f"the data overflowed in the solver's QP build (largest entry {largest_field(case)})")
        return invalid_result(why)
    u = rt.solution()
    return {"status": status, "forces": u[0].tolist(), "U": u.reshape(case.horizon, 12).tolist(),
            "iterations": info.iterations, "solve_time_us": info.solve_time_us}


class CaseSolver:
    """Solves cases one by one through the C runtime, one built problem per (horizon,
    discretization, feet layout) it meets; ``on_build(spec)`` is called before each build."""

    def __init__(self, *, solver: SolverKind | str = SolverKind.EXACT,
                 on_build: Callable[[ProblemSpec], None] | None = None) -> None:
        self.solver = SolverKind(solver)
        self.on_build = on_build
        self._runtimes: dict[tuple, Runtime] = {}

    def runtime(self, case: Case) -> tuple[Runtime, ProblemSpec]:
        spec = case_spec(case, self.solver)
        key = (spec.horizon, spec.discretization, spec.feet, spec.solver)
        if key not in self._runtimes:
            if self.on_build is not None:
                self.on_build(spec)
            self._runtimes[key] = Runtime(spec)
        rt = self._runtimes[key]
        return rt, rt.spec

    def parse(self, raw: Any) -> Case | dict:
        """The validated case, or the invalid_input result of a raw case."""
        if isinstance(raw, CaseError):
            return invalid_result(str(raw))
        try:
            return parse_case(raw)
        except CaseError as exc:
            return invalid_result(str(exc))

    def solve_case(self, case: Case) -> dict:
        """The result dict of one validated case."""
        rt, spec = self.runtime(case)
        return _solve_case(rt, case, spec)

    def solve(self, raw: Any) -> dict:
        """The result dict of one raw case (invalid_input with the field for bad input)."""
        case = self.parse(raw)
        return case if isinstance(case, dict) else self.solve_case(case)


def iter_solve_cases(raw_cases: Iterable[Any], *, solver: SolverKind | str = SolverKind.EXACT,
                     on_build: Callable[[ProblemSpec], None] | None = None) -> Iterator[dict]:
    """Solve raw cases (parsed JSON) through the C runtime, yielding one result per case
    in order as it is solved; a case with bad input gets invalid_input naming the field."""
    cs = CaseSolver(solver=solver, on_build=on_build)
    for raw in raw_cases:
        yield cs.solve(raw)


def solve_cases(raw_cases: Iterable[Any], *, solver: SolverKind | str = SolverKind.EXACT,
                on_build: Callable[[ProblemSpec], None] | None = None) -> list[dict]:
    """:func:`iter_solve_cases` as a list."""
    return list(iter_solve_cases(raw_cases, solver=solver, on_build=on_build))
