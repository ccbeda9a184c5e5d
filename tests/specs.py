"""Canonical problem specs for the tests: one name per configuration, so every test
that needs the same configuration shares one build (objects are cached by content)."""
from __future__ import annotations

from mpcgen.problem import Discretization, Factorization, FeetMode, ProblemSpec, Scalar, SolverKind, auto_factorization


def std_spec(horizon: int = 10, *, discretization: Discretization | str = Discretization.ZOH,
             feet: FeetMode | str = FeetMode.FIXED, scalar: Scalar | str = Scalar.DOUBLE,
             solver: SolverKind | str = SolverKind.EXACT,
             factorization: Factorization | str | None = None,
             exact_pdas_at: int | None = None, exact_pdas_dense: int | None = None) -> ProblemSpec:
    """The default factorization (auto: by horizon) gets no suffix; an exact solver asked for
    the other one gets "_d" (dense) or "_r" (riccati); a PDAS threshold other than the
    default gets "_p<at>", a PDAS dense limit other than the default "_pd<limit>"."""
    d, f, s, k = Discretization(discretization), FeetMode(feet), Scalar(scalar), SolverKind(solver)
    fact = Factorization.AUTO if factorization is None else Factorization(factorization)
    other = k is SolverKind.EXACT and fact not in (Factorization.AUTO, auto_factorization(horizon))
    name = f"t{horizon}" + ("_e" if d is Discretization.EULER else "") + ("_ps" if f is FeetMode.PER_STEP else "") \
        + ("_f" if s is Scalar.FLOAT else "") + ("_a" if k is SolverKind.ADMM else "") \
        + (("_d" if fact is Factorization.DENSE else "_r") if other else "") \
        + ("" if exact_pdas_at is None else f"_p{exact_pdas_at}") \
        + ("" if exact_pdas_dense is None else f"_pd{exact_pdas_dense}")
    return ProblemSpec(name=name, horizon=horizon, discretization=d, feet=f, scalar=s, solver=k,
                       factorization=None if factorization is None else Factorization(factorization),
                       exact_pdas_at=exact_pdas_at, exact_pdas_dense=exact_pdas_dense)
