"""Canonical problem specs for the tests: one name per configuration, so every test
that needs the same configuration shares one build (objects are cached by content)."""
from __future__ import annotations

from mpcgen.problem import Discretization, Factorization, FeetMode, ProblemSpec, Scalar, SolverKind


def std_spec(horizon: int = 10, *, discretization: Discretization | str = Discretization.ZOH,
             feet: FeetMode | str = FeetMode.FIXED, scalar: Scalar | str = Scalar.DOUBLE,
             solver: SolverKind | str = SolverKind.EXACT,
             factorization: Factorization | str | None = None) -> ProblemSpec:
    """The default factorization (riccati for exact) gets no suffix; dense exact gets "_d"."""
    d, f, s, k = Discretization(discretization), FeetMode(feet), Scalar(scalar), SolverKind(solver)
    dense_exact = k is SolverKind.EXACT and factorization is not None \
        and Factorization(factorization) is Factorization.DENSE
    name = f"t{horizon}" + ("_e" if d is Discretization.EULER else "") + ("_ps" if f is FeetMode.PER_STEP else "") \
        + ("_f" if s is Scalar.FLOAT else "") + ("_a" if k is SolverKind.ADMM else "") + ("_d" if dense_exact else "")
    return ProblemSpec(name=name, horizon=horizon, discretization=d, feet=f, scalar=s, solver=k,
                       factorization=None if factorization is None else Factorization(factorization))
