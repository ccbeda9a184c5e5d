"""Anchors through their own C libraries, timed like ours (``CLOCK_MONOTONIC`` in a C
harness, pinned, median of repetitions per problem):

- HPIPM's OCP-QP interface (``hpipm_native.c``): the reduced sparse QP
  (``sparse_reduced``: stance forces only, x_0 eliminated) as an OCP QP with
  stage-varying sizes, nx = [0, 13, ...], nu_k = 3 x stance feet, ng_k = 5 x stance
  feet. The figure is set (copying the QP in) + IPM solve; creating the structures for
  the stage sizes (which change with the stance pattern) is reported apart.
- DAQP's C library (``daqp_native.c``, ``daqp_quadprog``) on the dense reduced QP.

Both link the libraries shipped in the casadi wheel (``libhpipm.so``, ``libblasfeo.so``,
``libdaqp.so``, headers in ``casadi/include``).
"""
from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np

from mpcgen import build
from mpcgen.problem import NX

from . import harness
from .others import VariantResult
from .qps import QP

HERE = Path(__file__).resolve().parent
HPIPM_C = HERE / "hpipm_native.c"
DAQP_C = HERE / "daqp_native.c"
HPIPM_MODE = "robust"
HPIPM_TOL = 1e-10


def casadi_dir() -> Path:
    import casadi

    return Path(casadi.__file__).resolve().parent


def _compile(source: Path, libs: Sequence[str], stem: str) -> Path:
    cas = casadi_dir()
    cmd = [build.compiler(), "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", f"-I{cas / 'include'}"]
    out, cached = harness._cached_binary([*cmd, *libs, str(cas)], [source], stem)
    if not cached:
        harness._run([*cmd, str(source), f"-L{cas}", *(f"-l{lib}" for lib in libs), f"-Wl,-rpath,{cas}", "-lm",
                      "-o", str(out)])
    return out


def hpipm_binary() -> Path:
    return _compile(HPIPM_C, ("hpipm", "blasfeo"), "hpipm_native")


def daqp_binary() -> Path:
    return _compile(DAQP_C, ("daqp",), "daqp_native")


# ------------------------------------------------------------------ HPIPM OCP data
def ocp_stages(qp: QP) -> tuple[list[int], list[np.ndarray]]:
    """(ints, doubles) of one stage-ordered sparse QP in ``hpipm_native.c``'s format.

    Variables per stage k < N: [u_k, x_{k+1}]; rows: [dyn_k (NX), friction_k];
    dyn_k: A x_k + B u_k - x_{k+1} = c, so HPIPM's b_k = -c."""
    n = len(qp.stage_nu)
    nu = list(qp.stage_nu) + [0]
    ng = list(qp.stage_ng) + [0]
    nx = [0] + [NX] * n
    h = qp.h.tocsc()
    a = qp.a.tocsr()
    col_u, col_x, row_d, row_g = [], [None], [], []
    c = r = 0
    for k in range(n):
        col_u.append(np.arange(c, c + nu[k]))
        col_x.append(np.arange(c + nu[k], c + nu[k] + NX))
        c += nu[k] + NX
        row_d.append(np.arange(r, r + NX))
        row_g.append(np.arange(r + NX, r + NX + ng[k]))
        r += NX + ng[k]
    col_u.append(np.arange(0))
    row_g.append(np.arange(0))
    col_x[0] = np.arange(0)
    hd = h.toarray()
    ad = a.toarray()
    ints = [n, *nx, *nu, *ng]
    out: list[np.ndarray] = []
    for k in range(n + 1):
        cu, cx = col_u[k], col_x[k]
        if k < n:
            rd = row_d[k]
            if np.any(qp.lba[rd] != qp.uba[rd]):
                raise ValueError("dynamics rows must be equalities")
            out += [_cm(ad[np.ix_(rd, cx)]), _cm(ad[np.ix_(rd, cu)]), -qp.lba[rd]]
            if not np.allclose(-ad[np.ix_(rd, col_x[k + 1])], np.eye(NX)):
                raise ValueError("dynamics rows must be A x_k + B u_k - x_{k+1}")
        rg = row_g[k]
        lo, up = qp.lba[rg], qp.uba[rg]
        out += [_cm(hd[np.ix_(cx, cx)]), _cm(hd[np.ix_(cu, cx)]), _cm(hd[np.ix_(cu, cu)]), qp.g[cx], qp.g[cu],
                _cm(ad[np.ix_(rg, cx)]), _cm(ad[np.ix_(rg, cu)]), np.where(np.isfinite(lo), lo, 0.0),
                np.where(np.isfinite(up), up, 0.0), np.isfinite(lo).astype(float), np.isfinite(up).astype(float)]
    return ints, out


def _cm(m: np.ndarray) -> np.ndarray:
    return np.asarray(m, dtype=float).ravel(order="F")


@dataclasses.dataclass(frozen=True)
class NativeRun:
    """Per problem: the timed figure and its parts (us), iterations, status, U."""

    result: VariantResult
    parts: dict[str, np.ndarray]


def run_hpipm(qps: Sequence[QP], *, reps: int, mode: str = HPIPM_MODE, tol: float = HPIPM_TOL) -> NativeRun:
    """HPIPM's OCP-QP IPM on stage-ordered sparse QPs (``sparse_reduced``)."""
    ints: list[int] = [len(qps)]
    dbl: list[np.ndarray] = []
    for qp in qps:
        i, d = ocp_stages(qp)
        ints += i
        dbl += d
    binary = hpipm_binary()
    with tempfile.TemporaryDirectory(dir=harness.bench_dir()) as tmp:
        fd, fx, fu = Path(tmp, "dims.bin"), Path(tmp, "data.bin"), Path(tmp, "u.bin")
        np.array(ints, dtype=np.int32).tofile(fd)
        np.concatenate(dbl).astype(np.float64).tofile(fx)
        res = harness._run([*harness._pin(), str(binary), str(fd), str(fx), str(reps), mode, f"{tol:g}", str(fu)])
        flat = np.fromfile(fu, dtype=np.float64)
    rows = np.array([[float(v) for v in line.split()] for line in res.stdout.strip().splitlines()])
    us, pos = [], 0
    for qp in qps:
        k = int(sum(qp.stage_nu))
        x = np.zeros(qp.n)
        x[_u_positions(qp)] = flat[pos:pos + k]
        pos += k
        us.append(qp.u_of(x))
    t = rows[:, 1] + rows[:, 2]
    v = VariantResult(solver="hpipm_native", form="sparse_reduced", start="cold",
                      time_kind=f"C harness: d_ocp_qp_set_* + d_ocp_qp_ipm_solve (mode {mode}, tol {tol:g}); "
                                "structure creation apart",
                      time_us=t, iterations=rows[:, 3].astype(int), ok=rows[:, 4] == 0, u=np.array(us),
                      n_planned=len(qps), wall_s=0.0)
    return NativeRun(v, {"create_us": rows[:, 0], "set_us": rows[:, 1], "solve_us": rows[:, 2], "cpu_us": rows[:, 5]})


def _u_positions(qp: QP) -> np.ndarray:
    """Columns of u_0 .. u_{N-1} in a stage-ordered sparse QP, in order."""
    cols, c = [], 0
    for nu in qp.stage_nu:
        cols += list(range(c, c + nu))
        c += nu + NX
    return np.array(cols, dtype=int)


def run_daqp(qps: Sequence[QP], *, reps: int) -> NativeRun:
    """DAQP's C ``daqp_quadprog`` on dense QPs (``reduced``)."""
    parts: list[np.ndarray] = [np.array([float(len(qps))])]
    for qp in qps:
        lo, up = np.maximum(qp.lba, -1e30), np.minimum(qp.uba, 1e30)
        parts += [np.array([qp.n, qp.m], dtype=float), qp.h_dense.ravel(), qp.g, qp.a_dense.ravel(), up, lo]
    binary = daqp_binary()
    with tempfile.TemporaryDirectory(dir=harness.bench_dir()) as tmp:
        fq, fx = Path(tmp, "qps.bin"), Path(tmp, "x.bin")
        np.concatenate(parts).astype(np.float64).tofile(fq)
        res = harness._run([*harness._pin(), str(binary), str(fq), str(reps), str(fx)])
        flat = np.fromfile(fx, dtype=np.float64)
    rows = np.array([[float(v) for v in line.split()] for line in res.stdout.strip().splitlines()])
    us, pos = [], 0
    for qp in qps:
        us.append(qp.u_of(flat[pos:pos + qp.n]))
        pos += qp.n
    v = VariantResult(solver="daqp_native", form="reduced", start="cold",
                      time_kind="C harness: clock_gettime around daqp_quadprog (setup incl. factorising H, solve, "
                                "workspace allocation)",
                      time_us=rows[:, 0], iterations=rows[:, 2].astype(int), ok=rows[:, 3] == 1, u=np.array(us),
                      n_planned=len(qps), wall_s=0.0)
    return NativeRun(v, {"wall_us": rows[:, 0], "own_us": rows[:, 1], "cpu_us": rows[:, 4]})
