"""mpcgen: embedded C solvers for the MIT Cheetah convex MPC, generated from a robot model.

The public API (imported on first use, so ``import mpcgen.problem`` stays light):

    spec = mpcgen.spec_for_robot("go1", horizon=16, dt=0.02)    # a ProblemSpec
    mpcgen.generate(spec, "out/go1_n16")                         # the C folder
    folder, lib = mpcgen.build_problem(spec)                     # compiled, cached
    solver = mpcgen.Solver(lib, spec); rt = mpcgen.Runtime(spec) # ctypes bindings
    results = mpcgen.solve_cases(mpcgen.load_cases_file("cases.json"))
    report = mpcgen.check_cases(mpcgen.load_cases_file("cases.json"))
"""
from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__

#: public name -> module that defines it
_EXPORTS = {
    "ProblemSpec": "problem", "Discretization": "problem", "FeetMode": "problem", "Scalar": "problem",
    "SolverKind": "problem", "Factorization": "problem", "auto_factorization": "problem",
    "DENSE_MAX_HORIZON": "problem",
    "STATUS_NAMES": "status", "STATUS_CODES": "status",
    "Case": "cases", "CaseError": "cases", "parse_case": "cases",
    "generate": "codegen",
    "build_problem": "build",
    "Solver": "binding", "SolveResult": "binding",
    "Runtime": "runtime",
    "DEFAULT_ROBOT": "api", "spec_for_robot": "api", "standing_case": "api", "load_cases_file": "api",
    "iter_cases_file": "api", "iter_solve_cases": "api", "solve_cases": "api", "CaseSolver": "api",
    "check_cases": "check", "Reference": "check",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mpcgen' has no attribute '{name}'")
    return getattr(importlib.import_module(f".{module}", __name__), name)
