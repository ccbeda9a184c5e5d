"""Calling the CasADi-generated C functions of a built problem through ctypes."""
from __future__ import annotations

import ctypes
from pathlib import Path

import casadi as ca
import numpy as np

from . import condense
from .problem import ProblemSpec

_DP = ctypes.POINTER(ctypes.c_double)


class CasadiFunctions:
    """The model, qp and sparse_qp functions of one compiled problem library."""

    def __init__(self, lib_path: str | Path, spec: ProblemSpec) -> None:
        self.lib = ctypes.CDLL(str(lib_path))
        self.spec = spec
        self._ref = {
            "model": condense.model_function(spec),
            "qp": condense.condensed_qp(spec),
            "sparse_qp": condense.sparse_qp(spec),
        }

    def call(self, name: str, p: np.ndarray) -> list[np.ndarray]:
        """Run ``<prefix>_<name>(p)``; outputs as the non-zeros CasADi stores, in order."""
        ref = self._ref[name]
        fn = getattr(self.lib, f"{self.spec.name}_{name}")
        fn.restype = ctypes.c_int
        p = np.ascontiguousarray(p, dtype=float)
        outs = [np.zeros(ref.sparsity_out(i).nnz()) for i in range(ref.n_out())]
        arg = (_DP * max(1, int(ref.sz_arg())))(p.ctypes.data_as(_DP))
        res = (_DP * max(len(outs), int(ref.sz_res())))(*[o.ctypes.data_as(_DP) for o in outs])
        iw = (ctypes.c_int * max(1, int(ref.sz_iw())))()
        w = (ctypes.c_double * max(1, int(ref.sz_w())))()
        if fn(arg, res, iw, w, 0) != 0:
            raise RuntimeError(f"{name} returned an error")
        return outs

    def dense(self, name: str, p: np.ndarray) -> list[np.ndarray]:
        """Like :meth:`call` but each output as a dense numpy array (matrix shapes)."""
        ref = self._ref[name]
        out = []
        for i, nz in enumerate(self.call(name, p)):
            sp = ref.sparsity_out(i)
            m = ca.DM(sp, nz)
            a = np.array(ca.densify(m))
            out.append(a.ravel() if sp.size2() == 1 else a)
        return out
