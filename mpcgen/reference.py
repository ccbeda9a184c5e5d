"""Reference solutions of a QP ``min 1/2 x'Hx + g'x s.t. lba <= A x <= uba`` from
well-kept general solvers through ``casadi.conic``, at tight tolerances: what the tests
and benchmarks compare the generated solvers against."""
from __future__ import annotations

import dataclasses
import enum

import casadi as ca
import numpy as np


class RefSolver(str, enum.Enum):
    QPOASES = "qpoases"
    OSQP = "osqp"
    PROXQP = "proxqp"
    DAQP = "daqp"


_OPTIONS: dict[RefSolver, dict] = {
    RefSolver.QPOASES: {"printLevel": "none", "terminationTolerance": 1e-13, "boundTolerance": 1e-14,
                        "enableRegularisation": True, "nWSR": 100000},
    RefSolver.OSQP: {"osqp": {"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9, "max_iter": 200000,
                              "polishing": True}, "warm_start_primal": False},
    RefSolver.PROXQP: {"proxqp": {"eps_abs": 1e-12, "eps_rel": 0.0, "max_iter": 100000, "verbose": False}},
    RefSolver.DAQP: {},
}


@dataclasses.dataclass(frozen=True)
class RefResult:
    x: np.ndarray  # (n,)
    lam_a: np.ndarray  # (m,) constraint multipliers (CasADi sign convention)
    objective: float
    success: bool
    status: str


def _bounded(v: np.ndarray) -> np.ndarray:
    return np.where(np.isinf(v), np.sign(v) * 1e20, v)


def solve(h: np.ndarray, g: np.ndarray, a: np.ndarray, lba: np.ndarray, uba: np.ndarray,
          solver: RefSolver | str = RefSolver.QPOASES) -> RefResult:
    """Solve the QP with a CasADi conic plugin; dense or sparse numpy/CasADi inputs."""
    solver = RefSolver(solver)
    h_dm, a_dm = ca.sparsify(ca.DM(h)), ca.sparsify(ca.DM(a))
    opts = dict(_OPTIONS[solver])
    opts["error_on_fail"] = False
    qp = ca.conic("ref", solver.value, {"h": h_dm.sparsity(), "a": a_dm.sparsity()}, opts)
    sol = qp(h=h_dm, g=ca.DM(g), a=a_dm, lba=ca.DM(_bounded(np.asarray(lba, float))),
             uba=ca.DM(_bounded(np.asarray(uba, float))))
    stats = qp.stats()
    return RefResult(
        x=np.array(sol["x"]).ravel(),
        lam_a=np.array(sol["lam_a"]).ravel(),
        objective=float(sol["cost"]),
        success=bool(stats.get("success", False)),
        status=str(stats.get("return_status", "")),
    )


def reduce_swing(h: np.ndarray, g: np.ndarray, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MIT's reduction: drop the variables of swing feet. Returns (H_r, g_r, kept indices)."""
    c = np.asarray(contacts).reshape(-1)
    keep = np.array([3 * k + a for k in range(c.size) if c[k] > 0.5 for a in range(3)], dtype=int)
    return h[np.ix_(keep, keep)], g[keep], keep
