"""The QP of one MPC parameter vector in every form the bench's solvers take.

All forms come from the CasADi functions of ``mpcgen.condense`` (``condensed_qp`` and
``sparse_qp``, the functions a generated problem exports as ``<name>_qp`` and
``<name>_sparse_qp``), evaluated by CasADi, so every other solver sees identical data:

- ``full``: the condensed QP, 12 N forces, 20 N friction rows (swing feet bounded to 0).
- ``reduced``: MIT's reduced QP, the forces of stance feet only (rows 5 k .. 5 k + 4 of
  each stance foot k), :func:`mpcgen.reference.reduce_swing`.
- ``sparse``: states kept as variables, in HPIPM's stage order:
  w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N], rows [dyn_0, fric_0, dyn_1, fric_1, ...],
  dyn_k: A_d x_k + B_d u_k - x_{k+1} = 0 (A_d x_0 moved to the bounds of dyn_0).
  ``sparse_reduced`` drops the swing-foot forces and their rows from it.

Every form knows where U (12 N, leg-major) sits in its variables (``u_of``).
"""
from __future__ import annotations

import dataclasses
import functools

import casadi as ca
import numpy as np
import scipy.sparse as sp

from mpcgen import condense
from mpcgen.problem import NU_STEP, NX, N_LEGS, ROWS_PER_FOOT, ProblemSpec
from mpcgen.reference import reduce_swing

INF = 1e20  #: what stands for an infinite bound where a solver wants a finite number


@dataclasses.dataclass
class QP:
    """min 1/2 x'Hx + g'x  s.t.  lba <= A x <= uba (treat as immutable)."""

    h: sp.csc_matrix  # (n, n) symmetric, both triangles
    g: np.ndarray  # (n,)
    a: sp.csc_matrix  # (m, n)
    lba: np.ndarray  # (m,) -inf allowed
    uba: np.ndarray  # (m,) +inf allowed
    u_index: np.ndarray  # (n_u,) int: positions in x of the kept entries of U
    u_keep: np.ndarray  # (n_u,) int: which entries of U (0 .. 12 N - 1) those are
    n_total_u: int  # 12 N
    stage_nu: tuple[int, ...] = ()  # sparse forms: forces per stage
    stage_ng: tuple[int, ...] = ()  # sparse forms: friction rows per stage

    @property
    def n(self) -> int:
        return self.h.shape[0]

    @property
    def m(self) -> int:
        return self.a.shape[0]

    @functools.cached_property
    def h_dense(self) -> np.ndarray:
        return np.ascontiguousarray(self.h.toarray())

    @functools.cached_property
    def a_dense(self) -> np.ndarray:
        return np.ascontiguousarray(self.a.toarray())

    @functools.cached_property
    def h_dm(self) -> ca.DM:
        return _dm(self.h)

    @functools.cached_property
    def a_dm(self) -> ca.DM:
        return _dm(self.a)

    @functools.cached_property
    def h_upper(self) -> sp.csc_matrix:
        return sp.triu(self.h, format="csc")

    def u_of(self, x: np.ndarray) -> np.ndarray:
        """U (12 N) of a solution x of this form; removed swing forces are 0."""
        u = np.zeros(self.n_total_u)
        u[self.u_keep] = np.asarray(x).ravel()[self.u_index]
        return u


def _dm(m: sp.csc_matrix) -> ca.DM:
    """A CSC matrix as a CasADi DM with the same pattern (fast: no per-entry Python)."""
    m = sp.csc_matrix(m)
    pattern = ca.Sparsity(m.shape[0], m.shape[1], m.indptr.tolist(), m.indices.tolist())
    return ca.DM(pattern, m.data)


def dense_csc(m: np.ndarray) -> sp.csc_matrix:
    """A dense matrix as CSC with every entry stored (zeros too: a fixed pattern)."""
    rows, cols = m.shape
    return sp.csc_matrix((np.asarray(m, dtype=float).ravel(order="F"), np.tile(np.arange(rows), cols),
                          np.arange(0, rows * cols + 1, rows)), shape=m.shape)


@dataclasses.dataclass(frozen=True)
class _Pattern:
    """A CasADi sparsity as numpy index arrays (converted once)."""

    shape: tuple[int, int]
    row: np.ndarray
    colind: np.ndarray

    @classmethod
    def of(cls, s: ca.Sparsity) -> "_Pattern":
        return cls((s.size1(), s.size2()), np.array(s.row(), dtype=np.int32), np.array(s.colind(), dtype=np.int32))

    def matrix(self, nz: np.ndarray) -> sp.csc_matrix | np.ndarray:
        if self.shape[1] == 1:
            dense = np.zeros(self.shape[0])
            dense[self.row] = nz
            return dense
        return sp.csc_matrix((nz, self.row, self.colind), shape=self.shape)


class QPBuilder:
    """Evaluates the QP functions of one problem."""

    def __init__(self, spec: ProblemSpec) -> None:
        self.spec = spec
        self._fn = {"qp": condense.condensed_qp(spec), "sparse_qp": condense.sparse_qp(spec)}
        self._sp = {name: [_Pattern.of(fn.sparsity_out(i)) for i in range(fn.n_out())]
                    for name, fn in self._fn.items()}
        self._u_sparse = np.array(condense.sparse_u_indices(spec))
        self._perm = self._stage_order()
        self._contacts_off = spec.layout.offsets()["contacts"][0]
        self._a_map = None

    def _outputs(self, name: str, p: np.ndarray) -> list:
        return [pat.matrix(nz) for pat, nz in zip(self._sp[name], self._call(name, p))]

    def _call(self, name: str, p: np.ndarray) -> list[np.ndarray]:
        """The outputs' non-zeros, in the functions' output sparsity."""
        outs = self._fn[name].call([ca.DM(np.asarray(p, dtype=float))])
        res = []
        for pat, dm in zip(self._sp[name], outs):
            if pat.row.size == pat.shape[0] * pat.shape[1]:
                res.append(dm.full().ravel(order="F"))  # dense: column-major non-zeros
            else:
                res.append(np.array(dm.nonzeros()))
        return res

    def contacts(self, p: np.ndarray) -> np.ndarray:
        """The contact table (N, 4) of a parameter vector."""
        off = self._contacts_off
        return np.asarray(p)[off : off + N_LEGS * self.spec.horizon].reshape(self.spec.horizon, N_LEGS)

    def full(self, p: np.ndarray) -> QP:
        h, g, a, lba, uba = self._outputs("qp", p)
        nu = self.spec.nu
        idx = np.arange(nu)
        return QP(h=h, g=g, a=a, lba=lba, uba=uba, u_index=idx, u_keep=idx, n_total_u=nu)

    def reduced(self, p: np.ndarray, full: QP | None = None) -> QP:
        full = full or self.full(p)
        c = self.contacts(p).reshape(-1)
        h_r, g_r, keep = reduce_swing(full.h_dense, full.g, c)
        feet = [k for k in range(c.size) if c[k] > 0.5]
        rows = np.array([ROWS_PER_FOOT * k + r for k in feet for r in range(ROWS_PER_FOOT)], dtype=int)
        a_r = full.a[rows][:, keep] if rows.size else sp.csc_matrix((0, keep.size))
        return QP(h=dense_csc(h_r), g=g_r, a=sp.csc_matrix(a_r), lba=full.lba[rows], uba=full.uba[rows],
                  u_index=np.arange(keep.size), u_keep=keep, n_total_u=full.n_total_u)

    def _stage_order(self) -> np.ndarray:
        """Row permutation from mpcgen's sparse order (all dynamics, then all friction)
        to HPIPM's [dyn_0, fric_0, dyn_1, fric_1, ...]."""
        n = self.spec.horizon
        rows_f = N_LEGS * ROWS_PER_FOOT
        perm = []
        for k in range(n):
            perm += list(range(NX * k, NX * (k + 1)))
            perm += list(range(NX * n + rows_f * k, NX * n + rows_f * (k + 1)))
        return np.array(perm)

    def _stage_a(self, pat: "_Pattern", nz: np.ndarray, sign: np.ndarray) -> sp.csc_matrix:
        """sign * A with rows in stage order; the index map is computed once."""
        if self._a_map is None:
            coo = pat.matrix(np.arange(1.0, nz.size + 1.0)).tocoo()
            inv = np.empty_like(self._perm)
            inv[self._perm] = np.arange(self._perm.size)
            m = sp.csc_matrix((coo.data, (inv[coo.row], coo.col)), shape=pat.shape)
            m.sort_indices()
            src = m.data.astype(int) - 1
            self._a_map = (src, sign[coo.row[np.argsort(coo.data)]][src], m.indices.copy(), m.indptr.copy())
        src, sgn, indices, indptr = self._a_map
        return sp.csc_matrix((sgn * nz[src], indices, indptr), shape=pat.shape)

    def sparse(self, p: np.ndarray) -> QP:
        """The sparse QP in HPIPM's stage order."""
        n = self.spec.horizon
        pats = self._sp["sparse_qp"]
        outs = self._call("sparse_qp", p)
        pm, q = pats[0].matrix(outs[0]), pats[1].matrix(outs[1])
        lba, uba = pats[3].matrix(outs[3]), pats[4].matrix(outs[4])
        sign = np.ones(pats[2].shape[0])
        sign[: NX * n] = -1.0  # x_{k+1} - A x_k - B u_k = b  ->  A x_k + B u_k - x_{k+1} = -b
        a = self._stage_a(pats[2], outs[2], sign)
        lo, up = sign * lba, sign * uba
        lo[: NX * n], up[: NX * n] = np.minimum(lo, up)[: NX * n], np.maximum(lo, up)[: NX * n]
        lo, up = lo[self._perm], up[self._perm]
        return QP(h=sp.csc_matrix(pm), g=q, a=a, lba=lo, uba=up, u_index=self._u_sparse.copy(),
                  u_keep=np.arange(self.spec.nu), n_total_u=self.spec.nu,
                  stage_nu=(NU_STEP,) * n, stage_ng=(N_LEGS * ROWS_PER_FOOT,) * n)

    def sparse_reduced(self, p: np.ndarray, sparse: QP | None = None) -> QP:
        """The sparse QP without the swing-foot forces and their friction rows."""
        full = sparse or self.sparse(p)
        n = self.spec.horizon
        c = self.contacts(p)  # (N, 4)
        col_keep, row_keep, u_keep = [], [], []
        stage_nu, stage_ng = [], []
        rows_per_stage = NX + N_LEGS * ROWS_PER_FOOT
        for k in range(n):
            base = k * (NU_STEP + NX)
            stance = [leg for leg in range(N_LEGS) if c[k, leg] > 0.5]
            for leg in stance:
                col_keep += [base + 3 * leg + ax for ax in range(3)]
                u_keep += [NU_STEP * k + 3 * leg + ax for ax in range(3)]
            col_keep += list(range(base + NU_STEP, base + NU_STEP + NX))
            r0 = k * rows_per_stage
            row_keep += list(range(r0, r0 + NX))
            for leg in stance:
                row_keep += [r0 + NX + ROWS_PER_FOOT * leg + r for r in range(ROWS_PER_FOOT)]
            stage_nu.append(3 * len(stance))
            stage_ng.append(ROWS_PER_FOOT * len(stance))
        cols, rows = np.array(col_keep), np.array(row_keep)
        pos = -np.ones(full.n, dtype=int)
        pos[cols] = np.arange(cols.size)
        u_keep_a = np.array(u_keep, dtype=int)
        return QP(h=sp.csc_matrix(full.h[cols][:, cols]), g=full.g[cols], a=sp.csc_matrix(full.a[rows][:, cols]),
                  lba=full.lba[rows], uba=full.uba[rows], u_index=pos[self._u_sparse[u_keep_a]], u_keep=u_keep_a,
                  n_total_u=self.spec.nu, stage_nu=tuple(stage_nu), stage_ng=tuple(stage_ng))
