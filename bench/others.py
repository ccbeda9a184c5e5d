"""General QP solvers on the same QPs as ours: qpOASES (CasADi plugin), OSQP 1.x, DAQP,
ProxQP (proxsuite) and HPIPM (CasADi plugin), each on the forms of :mod:`.qps` it takes.

Every solver reports its own internal time; which figure that is, is in
``Variant.time_kind`` (and the README). None of them includes building the QP.

- qpOASES: ``stats()["t_wall_solver"]`` of the CasADi conic (init, or hotstart on a
  repeated call). CasADi's plugin keeps one qpOASES SQProblem per Function object and
  hotstarts every call after the first from the previous active set (checked by
  :func:`qpoases_repeat_check`: the same QP again takes 0 iterations). Cold = a new
  Function per problem; warm = one Function through the sequence. Options: qpOASES's
  ``setToMPC`` preset, which MIT's controller uses.
- OSQP: ``info.run_time`` = setup (cold) or update (warm: new P, A values and vectors,
  which refactors the KKT matrix) + solve + polish. Every MPC problem has a new P, so
  a warm OSQP pays the refactorisation in ``update_time``. eps_abs = eps_rel = 1e-4,
  polishing on.
- DAQP: ``setup_time + solve_time`` of ``daqp.solve``: every MPC problem has a new H,
  so its factorisation (setup) is part of the work. Cold only (one-shot API).
- ProxQP (dense backend): ``setup_time + solve_time`` (init or update, then solve;
  ``compute_timings``). eps_abs = 1e-6, eps_rel = 0. Warm: update + warm start with
  the previous result.
- HPIPM: ``t_wall_solver`` of CasADi's hpipm conic on the sparse QP with its OCP
  structure given (N, nx = [0, 13 ...], nu, ng per stage; x_0 eliminated). Mode
  "speed", residual tolerances 1e-6. Cold only (an interior-point method).
"""
from __future__ import annotations

import contextlib
import dataclasses
import os
import time
from typing import Callable, Iterator, Sequence

import numpy as np
import scipy.sparse as sp

from .qps import QP

#: qpOASES Options::setToMPC(), as MIT's ConvexMPC sets it.
QPOASES_MPC = dict(enableRamping=False, enableFarBounds=True, enableFlippingBounds=False, enableRegularisation=True,
                   enableFullLITests=False, enableNZCTests=False, enableDriftCorrection=0,
                   enableCholeskyRefactorisation=0, enableEqualities=True, terminationTolerance=1e9 * 2.221e-16,
                   initialStatusBounds="inactive", numRegularisationSteps=1, numRefinementSteps=0)
OSQP_EPS = 1e-4
PROXQP_EPS = 1e-6
HPIPM_TOL = 1e-6
PIQP_EPS = 1e-11
BIG = 1e20


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence C-level prints (qpOASES banner, OSQP polishing notes) on fd 1."""
    try:
        fd = os.dup(1)
    except OSError:
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)
        os.close(devnull)


@dataclasses.dataclass
class Outcome:
    x: np.ndarray
    time_us: float
    iterations: int
    ok: bool


class Adapter:
    """One solver on one QP form. ``solve(qp, warm)`` solves, warm-starting from the
    previous call when ``warm`` and the solver can."""

    name = ""
    time_kind = ""
    can_warm = False

    def reset(self) -> None:
        pass

    def solve(self, qp: QP, warm: bool) -> Outcome:
        raise NotImplementedError


def _bounds(qp: QP) -> tuple[np.ndarray, np.ndarray]:
    return np.maximum(qp.lba, -BIG), np.minimum(qp.uba, BIG)


class QpoasesAdapter(Adapter):
    name = "qpoases"
    time_kind = "t_wall_solver (CasADi stats): qpOASES init or hotstart"
    can_warm = True

    def __init__(self) -> None:
        import casadi as ca

        self.ca = ca
        self._fn = None
        self._key = None

    def reset(self) -> None:
        self._fn = None

    def _make(self, qp: QP):
        ca = self.ca
        opts = {"printLevel": "none", "error_on_fail": False, "nWSR": 100000, **QPOASES_MPC}
        h, a = qp.h_dm, qp.a_dm
        with quiet_stdout():
            return ca.conic("qpoases", "qpoases", {"h": h.sparsity(), "a": a.sparsity()}, opts)

    def solve(self, qp: QP, warm: bool) -> Outcome:
        key = (qp.n, qp.m, qp.h.nnz, qp.a.nnz)
        if not warm or self._fn is None or key != self._key:
            self._fn, self._key = self._make(qp), key
        lo, up = _bounds(qp)
        with quiet_stdout():
            out = self._fn(h=qp.h_dm, g=qp.g, a=qp.a_dm, lba=lo, uba=up)
        st = self._fn.stats()
        return Outcome(np.array(out["x"]).ravel(), st["t_wall_solver"] * 1e6, int(st.get("iter_count", -1)),
                       bool(st.get("success", False)))


def qpoases_repeat_check(qp: QP) -> dict:
    """What CasADi's qpOASES plugin does on repeated calls of one Function: iterations
    and time of the first call and of the same QP again."""
    a = QpoasesAdapter()
    first = a.solve(qp, warm=True)
    again = a.solve(qp, warm=True)
    return {"first_iterations": first.iterations, "first_us": first.time_us, "repeat_iterations": again.iterations,
            "repeat_us": again.time_us, "hotstarts": again.iterations == 0}


class OsqpAdapter(Adapter):
    name = "osqp"
    time_kind = "info.run_time: setup (cold) or update incl. refactorisation (warm) + solve + polish"
    can_warm = True

    def __init__(self, eps: float = OSQP_EPS) -> None:
        import osqp

        self.osqp = osqp
        self.eps = eps
        self._prob = None
        self._key = None

    def reset(self) -> None:
        self._prob = None

    def solve(self, qp: QP, warm: bool) -> Outcome:
        p_up = qp.h_upper
        a = qp.a
        lo, up = _bounds(qp)
        key = (qp.n, qp.m, p_up.nnz, a.nnz, hash(p_up.indices.tobytes()), hash(a.indices.tobytes()))
        with quiet_stdout():
            if not warm or self._prob is None or key != self._key:
                self._prob = self.osqp.OSQP()
                self._prob.setup(P=p_up, q=qp.g, A=a, l=lo, u=up, eps_abs=self.eps, eps_rel=self.eps,
                                 polishing=True, verbose=False, warm_starting=True, max_iter=100000)
                self._key = key
            else:
                self._prob.update(q=qp.g, l=lo, u=up, Px=p_up.data, Ax=a.data)
            res = self._prob.solve(raise_error=False)
        info = res.info
        ok = str(info.status).startswith("solved")
        return Outcome(np.array(res.x), info.run_time * 1e6, int(info.iter), ok)


class DaqpAdapter(Adapter):
    name = "daqp"
    time_kind = "setup_time + solve_time (daqp.solve; the setup factorises the new H)"

    def __init__(self) -> None:
        import daqp

        self.daqp = daqp

    def solve(self, qp: QP, warm: bool) -> Outcome:
        lo, up = _bounds(qp)
        h, a = qp.h_dense, qp.a_dense
        sense = np.zeros(qp.m, dtype=np.intc)
        x, _, flag, info = self.daqp.solve(h, np.ascontiguousarray(qp.g), a, up, lo, sense)
        return Outcome(np.array(x), (info["setup_time"] + info["solve_time"]) * 1e6, int(info["iterations"]),
                       flag == 1)


class ProxqpAdapter(Adapter):
    name = "proxqp"
    time_kind = "setup_time + solve_time (proxsuite dense; init or update, then solve)"
    can_warm = True

    def __init__(self, eps: float = PROXQP_EPS) -> None:
        import proxsuite

        self.px = proxsuite.proxqp
        self.eps = eps
        self._qp = None
        self._key = None

    def reset(self) -> None:
        self._qp = None

    def solve(self, qp: QP, warm: bool) -> Outcome:
        px = self.px
        lo, up = _bounds(qp)
        h, c = qp.h_dense, qp.a_dense
        key = (qp.n, qp.m)
        if not warm or self._qp is None or key != self._key:
            q = px.dense.QP(qp.n, 0, qp.m)
            q.settings.eps_abs = self.eps
            q.settings.eps_rel = 0.0
            q.settings.verbose = False
            q.settings.compute_timings = True
            q.settings.initial_guess = px.InitialGuess.NO_INITIAL_GUESS
            q.init(h, qp.g, None, None, c, lo, up)
            self._qp, self._key = q, key
        else:
            q = self._qp
            q.settings.initial_guess = px.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            q.update(H=h, g=qp.g, C=c, l=lo, u=up)
        q.solve()
        info = q.results.info
        ok = info.status == px.QPSolverOutput.PROXQP_SOLVED
        return Outcome(np.array(q.results.x), info.setup_time + info.solve_time, int(info.iter), ok)


class HpipmAdapter(Adapter):
    name = "hpipm"
    time_kind = "t_wall_solver (CasADi stats) of the hpipm conic, OCP structure given"

    def __init__(self, tol: float = HPIPM_TOL) -> None:
        import casadi as ca

        self.ca = ca
        self.tol = tol
        self._fns: dict = {}

    def solve(self, qp: QP, warm: bool) -> Outcome:
        ca = self.ca
        if not qp.stage_nu:
            raise ValueError("HPIPM needs a sparse (stage-ordered) QP")
        n = len(qp.stage_nu)
        key = (qp.stage_nu, qp.stage_ng, qp.h.nnz, qp.a.nnz)
        h, a = qp.h_dm, qp.a_dm
        if key not in self._fns:
            opts = {"N": n, "nx": [0] + [13] * n, "nu": list(qp.stage_nu) + [0], "ng": list(qp.stage_ng) + [0],
                    "error_on_fail": False, "inf": 1e8,
                    "hpipm": {"mode": "speed", "iter_max": 100, "res_g_max": self.tol, "res_b_max": self.tol,
                              "res_d_max": self.tol, "res_m_max": self.tol}}
            with quiet_stdout():
                self._fns[key] = ca.conic("hpipm", "hpipm", {"h": h.sparsity(), "a": a.sparsity()}, opts)
        fn = self._fns[key]
        with quiet_stdout():
            out = fn(h=h, g=qp.g, a=a, lba=np.maximum(qp.lba, -1e8), uba=np.minimum(qp.uba, 1e8))
        st = fn.stats()
        return Outcome(np.array(out["x"]).ravel(), st["t_wall_solver"] * 1e6, int(st.get("iter_count", -1)),
                       st.get("return_status") == 0)


class PiqpAdapter(Adapter):
    """PIQP (an interior-point proximal method): the dense interface on the dense forms,
    the sparse one (multistage KKT solver) on the stage-ordered sparse forms, where the
    dynamics rows are its equalities."""

    name = "piqp"
    time_kind = "info.run_time (setup + solve; compute_timings)"

    def __init__(self, eps: float = PIQP_EPS) -> None:
        import piqp

        self.piqp = piqp
        self.eps = eps

    def solve(self, qp: QP, warm: bool) -> Outcome:
        piqp = self.piqp
        eq = (qp.lba == qp.uba) if qp.stage_nu else np.zeros(qp.m, dtype=bool)
        lo, up = qp.lba, qp.uba
        if qp.stage_nu:
            solver = piqp.SparseSolver()
            solver.settings.kkt_solver = piqp.KKTSolver.sparse_multistage
            a = qp.a.tocsr()
            args = dict(P=sp.csc_matrix(qp.h), c=qp.g, A=sp.csc_matrix(a[eq]), b=qp.lba[eq],
                        G=sp.csc_matrix(a[~eq]), h_l=lo[~eq], h_u=up[~eq])
        else:
            solver = piqp.DenseSolver()
            args = dict(P=qp.h_dense, c=qp.g, G=qp.a_dense, h_l=lo, h_u=up)
        st = solver.settings
        st.eps_abs, st.eps_rel, st.compute_timings, st.verbose, st.max_iter = self.eps, 0.0, True, False, 200
        solver.setup(**args)
        status = solver.solve()
        info = solver.result.info
        return Outcome(np.array(solver.result.x), info.run_time * 1e6, int(info.iter), status == piqp.PIQP_SOLVED)


#: Which forms each solver runs on (``sparse*`` only where the solver exploits it).
SOLVER_FORMS: dict[str, tuple[str, ...]] = {
    "qpoases": ("full", "reduced"),
    "osqp": ("full", "reduced", "sparse", "sparse_reduced"),
    "daqp": ("full", "reduced"),
    "proxqp": ("full", "reduced"),
    "hpipm": ("sparse", "sparse_reduced"),
    "piqp": ("reduced", "sparse_reduced"),
}
ADAPTERS: dict[str, Callable[[], Adapter]] = {
    "qpoases": QpoasesAdapter, "osqp": OsqpAdapter, "daqp": DaqpAdapter, "proxqp": ProxqpAdapter,
    "hpipm": HpipmAdapter, "piqp": PiqpAdapter,
}
#: The QP form each solver's variant is compared on.
COMPARE_FORM = {"full": "full", "reduced": "reduced", "sparse": "full", "sparse_reduced": "reduced"}


@dataclasses.dataclass
class VariantResult:
    solver: str
    form: str
    start: str  # "cold" or "warm"
    time_kind: str
    time_us: np.ndarray  # (k,) per problem: median over repeats (cold) or the one call (warm)
    iterations: np.ndarray  # (k,) int
    ok: np.ndarray  # (k,) bool
    u: np.ndarray  # (k, 12 N)
    n_planned: int
    wall_s: float

    @property
    def key(self) -> str:
        return f"{self.solver}/{self.form}/{self.start}"

    @property
    def n_done(self) -> int:
        return int(self.time_us.size)


def run_variant(solver: str, form: str, start: str, qps_of: Callable[[int], QP], n: int, *, repeats: int = 1,
                budget_s: float = 30.0, min_problems: int = 3) -> VariantResult:
    """``solver`` on problems 0..n-1 (their ``form`` QP from ``qps_of(i)``) in order;
    stops early (after at least ``min_problems``) when ``budget_s`` of wall time is spent,
    and takes one sample per problem once the budget is spent.
    Cold: ``repeats`` fresh solves per problem (median time). Warm: in order, each
    problem warm-started from the previous one; with ``repeats`` > 1 the previous
    problem is solved again (untimed) before each further timed repetition, as the C
    harness does for ours."""
    adapter = ADAPTERS[solver]()
    warm = start == "warm"
    if warm and not adapter.can_warm:
        raise ValueError(f"{solver} has no warm start here")
    times, iters, oks, us = [], [], [], []
    t0 = time.perf_counter()
    for i in range(n):
        qp = qps_of(i)
        if warm:
            out = adapter.solve(qp, warm=i > 0)
            samples = [out.time_us]
            for _ in range(max(1, repeats) - 1):
                if time.perf_counter() - t0 > budget_s:
                    break  # slow solver: one sample per problem
                if i > 0:
                    adapter.solve(qps_of(i - 1), warm=True)
                else:
                    adapter.reset()
                out = adapter.solve(qp, warm=i > 0)
                samples.append(out.time_us)
            t = float(np.median(samples))
        else:
            samples = []
            for r in range(max(1, repeats)):
                if r > 0 and time.perf_counter() - t0 > budget_s:
                    break  # slow solver: one sample per problem
                adapter.reset()
                out = adapter.solve(qp, warm=False)
                samples.append(out.time_us)
            t = float(np.median(samples))
        times.append(t)
        iters.append(out.iterations)
        oks.append(out.ok)
        us.append(qp.u_of(out.x))
        if i + 1 >= min_problems and time.perf_counter() - t0 > budget_s:
            break
    return VariantResult(solver=solver, form=form, start=start, time_kind=adapter.time_kind,
                         time_us=np.array(times), iterations=np.array(iters, dtype=int), ok=np.array(oks, dtype=bool),
                         u=np.array(us), n_planned=n, wall_s=time.perf_counter() - t0)


def variants(solvers: Sequence[str] = tuple(SOLVER_FORMS)) -> list[tuple[str, str, str]]:
    """(solver, form, start) of every variant the bench runs."""
    out = []
    for s in solvers:
        can_warm = ADAPTERS[s] in (QpoasesAdapter, OsqpAdapter, ProxqpAdapter)
        for f in SOLVER_FORMS[s]:
            out.append((s, f, "cold"))
            if can_warm:
                out.append((s, f, "warm"))
    return out


def reference_u(qp_reduced: QP) -> np.ndarray:
    """High-accuracy U: DAQP (an exact dual active-set method) on the reduced QP."""
    return qp_reduced.u_of(DaqpAdapter().solve(qp_reduced, warm=False).x)


def proxqp_tight_u(qp: QP) -> np.ndarray:
    """U from ProxQP at eps_abs 1e-12 (cross-check of the reference)."""
    return qp.u_of(ProxqpAdapter(eps=1e-12).solve(qp, warm=False).x)
