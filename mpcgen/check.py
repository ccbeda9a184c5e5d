"""``mpcgen check``: the generated solver against a reference QP solver and against the
forces a case file expects (as MIT's sample carries them), with KKT residuals.

Every case is solved through the C runtime (as ``mpcgen solve`` does) and its full
condensed QP (CasADi, :func:`mpcgen.condense.condensed_qp`) by the reference at tight
tolerance; differences are relative to max(1 N, largest reference force)."""
from __future__ import annotations

import contextlib
import dataclasses
import enum
import math
import os
import sys
from typing import Any, Callable, Iterable, Iterator

import numpy as np
import scipy.optimize

from . import condense, reference
from .api import CaseSolver
from .cases import Case
from .problem import ProblemSpec, SolverKind

#: Default largest accepted relative difference (and KKT residual).
DEFAULT_TOL = 1e-6


class Reference(str, enum.Enum):
    """The reference QP solver."""

    DAQP = "daqp"  #: DAQP (exact dual active set) through CasADi's conic plugin
    CASADI = "casadi"  #: qpOASES through CasADi's conic plugin, tight tolerances


_PLUGIN = {Reference.DAQP: reference.RefSolver.DAQP, Reference.CASADI: reference.RefSolver.QPOASES}


@dataclasses.dataclass(frozen=True)
class CaseCheck:
    """One case's comparison (nan where a number does not apply)."""

    index: int
    status: str  #: the generated solver's status
    error: str  #: why the case was not solved ("" if it was)
    vs_reference: float  #: max |U - U_ref| / max(1, max |U_ref|)
    vs_expected: float  #: same against the case's 'expected' forces (and U), nan if none
    primal: float  #: largest constraint violation of U, relative as above
    kkt: float  #: stationarity residual of U (multipliers by NNLS on its active rows)

    def worst(self) -> float:
        vals = [v for v in (self.vs_reference, self.vs_expected, self.primal, self.kkt) if not math.isnan(v)]
        return max(vals) if vals else math.inf

    def passed(self, tol: float) -> bool:
        return self.status == "solved" and self.worst() <= tol


@dataclasses.dataclass(frozen=True)
class CheckReport:
    rows: list[CaseCheck]
    tol: float
    reference: Reference

    @property
    def passed(self) -> bool:
        return bool(self.rows) and all(r.passed(self.tol) for r in self.rows)

    def worst_first(self) -> list[CaseCheck]:
        return sorted(self.rows, key=lambda r: (r.passed(self.tol), -r.worst(), r.index))


def kkt_residuals(h: np.ndarray, g: np.ndarray, a: np.ndarray, lba: np.ndarray, uba: np.ndarray,
                  x: np.ndarray) -> tuple[float, float]:
    """(primal violation, stationarity residual) of ``x``, both relative to max(1, |x|).

    Stationarity: H x + g = A_l' lam_l - A_u' lam_u, lam >= 0 on the rows at their lower
    (upper) bound, by non-negative least squares; residual relative to max(1, |Hx|, |g|)."""
    scale = max(1.0, float(np.max(np.abs(x))))
    ax = a @ x
    viol = float(max(0.0, np.max(lba - ax), np.max(ax - uba))) / scale
    act = 1e-7 * scale
    low, up = np.where(ax - lba <= act)[0], np.where(uba - ax <= act)[0]
    grad = h @ x + g
    cols = np.hstack([a[low].T, -a[up].T])
    res = grad
    if cols.shape[1]:
        lam, _ = scipy.optimize.nnls(cols, grad, maxiter=50 * cols.shape[1])
        res = grad - cols @ lam
    return viol, float(np.max(np.abs(res))) / max(1.0, float(np.max(np.abs(h @ x))), float(np.max(np.abs(g))))


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Send what C libraries print to fd 1 (qpOASES' banner) to /dev/null meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _rel(u: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(u - ref))) / max(1.0, float(np.max(np.abs(ref))))


def _vs_expected(raw: Any, u: np.ndarray) -> float:
    exp = raw.get("expected") if isinstance(raw, dict) else None
    if not isinstance(exp, dict) or "forces" not in exp:
        return math.nan
    try:
        diffs = [_rel(u[0].reshape(4, 3), np.asarray(exp["forces"], dtype=float).reshape(4, 3))]
        if "U" in exp:
            diffs.append(_rel(u.reshape(-1), np.asarray(exp["U"], dtype=float).reshape(-1)))
    except (TypeError, ValueError):
        return math.inf  # expected forces that are not 4 x 3 numbers never match
    return max(diffs)


def _check_one(index: int, raw: Any, case: Case, result: dict, spec: ProblemSpec, ref: Reference) -> CaseCheck:
    if result["status"] == "invalid_input":
        return CaseCheck(index, "invalid_input", result["error"], math.nan, math.nan, math.nan, math.nan)
    u = np.asarray(result["U"], dtype=float).reshape(case.horizon, 4, 3)
    h, g, a, lba, uba = (np.array(o.full()) for o in condense.condensed_qp(spec)(case.params(spec)))
    g, lba, uba = g.ravel(), lba.ravel(), uba.ravel()
    with _quiet_stdout():
        sol = reference.solve(h, g, a, lba, uba, _PLUGIN[ref])
    vs_ref = _rel(u.reshape(-1), sol.x) if sol.success else math.inf
    primal, kkt = kkt_residuals(h, g, a, lba, uba, u.reshape(-1))
    error = "" if sol.success else f"reference {ref.value} failed ({sol.status})"
    return CaseCheck(index, result["status"], error, vs_ref, _vs_expected(raw, u), primal, kkt)


def check_cases(raw_cases: Iterable[Any], *, solver: SolverKind | str = SolverKind.EXACT,
                reference: Reference | str = Reference.DAQP, tol: float = DEFAULT_TOL,
                on_build: Callable[[ProblemSpec], None] | None = None) -> CheckReport:
    """Check every raw case (parsed JSON, as :func:`mpcgen.api.iter_cases_file` yields)."""
    ref = Reference(reference)
    cs = CaseSolver(solver=solver, on_build=on_build)
    rows = []
    for i, raw in enumerate(raw_cases):
        case = cs.parse(raw)
        if isinstance(case, dict):
            rows.append(CaseCheck(i, "invalid_input", case["error"], math.nan, math.nan, math.nan, math.nan))
            continue
        result = cs.solve_case(case)
        rows.append(_check_one(i, raw, case, result, cs.runtime(case)[1], ref))
    return CheckReport(rows=rows, tol=tol, reference=ref)


def _fmt(v: float) -> str:
    return "-" if math.isnan(v) else f"{v:.2e}"


def format_table(report: CheckReport, *, limit: int = 20) -> str:
    """The report as a text table, worst cases first, with a summary line."""
    rows = report.worst_first()
    lines = [f"{'case':>6}  {'status':<15} {'vs ' + report.reference.value:>10} {'vs expected':>11} "
             f"{'primal':>9} {'kkt':>9}  verdict"]
    for r in rows[:limit]:
        verdict = "ok" if r.passed(report.tol) else ("FAIL " + r.error if r.error else "FAIL")
        lines.append(f"{r.index:>6}  {r.status:<15} {_fmt(r.vs_reference):>10} {_fmt(r.vs_expected):>11} "
                     f"{_fmt(r.primal):>9} {_fmt(r.kkt):>9}  {verdict}")
    if len(rows) > limit:
        lines.append(f"  ... {len(rows) - limit} more (better) cases")
    n_fail = sum(not r.passed(report.tol) for r in rows)
    with_exp = [r.vs_expected for r in rows if not math.isnan(r.vs_expected)]
    exp_txt = (f"; expected forces of {len(with_exp)} case(s) reproduced to {max(with_exp):.1e}"
               if with_exp and all(v <= report.tol for v in with_exp) else
               f"; {sum(v > report.tol for v in with_exp)} case(s) differ from their expected forces"
               if with_exp else "")
    lines.append(f"{len(rows)} case(s), {len(rows) - n_fail} within tol {report.tol:g}, {n_fail} not"
                 f" (reference {report.reference.value}){exp_txt}: {'PASS' if report.passed else 'FAIL'}")
    return "\n".join(lines)
