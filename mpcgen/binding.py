"""ctypes binding of a built problem's one-call MPC update (``<prefix>_solve``)."""
from __future__ import annotations

import ctypes
import dataclasses
from pathlib import Path

import numpy as np

from .problem import ProblemSpec
from .status import STATUS_NAMES, check_struct_sizes, status_name

_DP = ctypes.POINTER(ctypes.c_double)
__all__ = ["Solver", "SolveResult", "STATUS_NAMES"]


class _Settings(ctypes.Structure):
    _fields_ = [("max_iter", ctypes.c_int), ("warm_start", ctypes.c_int), ("warm_shift", ctypes.c_int)]


class _Info(ctypes.Structure):
    _fields_ = [("status", ctypes.c_int), ("iterations", ctypes.c_int), ("n_stance", ctypes.c_int),
                ("n_active", ctypes.c_int), ("bad_param", ctypes.c_int), ("primal_residual", ctypes.c_double),
                ("dual_residual", ctypes.c_double), ("objective", ctypes.c_double)]


@dataclasses.dataclass(frozen=True)
class SolveResult:
    status: str
    u: np.ndarray  # (N, 4, 3) forces, world frame
    iterations: int
    n_active: int
    bad_param: int
    primal_residual: float
    dual_residual: float
    objective: float

    @property
    def forces(self) -> np.ndarray:
        """First-step forces (4 x 3)."""
        return self.u[0]


class Solver:
    """One workspace of a compiled problem; ``solve(p)`` runs one MPC update in C."""

    def __init__(self, lib_path: str | Path, spec: ProblemSpec) -> None:
        self.spec = spec
        self.lib = ctypes.CDLL(str(lib_path))
        pre = spec.name
        self._solve = getattr(self.lib, f"{pre}_solve")
        self._solve.restype = ctypes.c_int
        self._solve.argtypes = [ctypes.c_void_p, _DP, ctypes.POINTER(_Settings), _DP, ctypes.POINTER(_Info)]
        size = getattr(self.lib, f"{pre}_workspace_size")
        size.restype = ctypes.c_ulong
        self._ws = (ctypes.c_char * int(size()))()
        check_struct_sizes(self.lib, {f"{pre}_info_size": _Info, f"{pre}_settings_size": _Settings})
        init = getattr(self.lib, f"{pre}_init")
        init(self._ws)
        self._u = np.zeros(spec.nu)
        self.settings = _Settings(0, 1, 1)

    def build_qp(self, p: np.ndarray) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
        """Build (not solve) the reduced QP in C: (status, stance feet 4 i + leg, H, g)."""
        p = np.ascontiguousarray(p, dtype=float)
        pre = self.spec.name
        st = getattr(self.lib, f"{pre}_build_qp")(self._ws, p.ctypes.data_as(_DP))
        nv_max = self.spec.nu
        feet = np.zeros(nv_max // 3, dtype=np.int32)
        h = np.zeros(nv_max * nv_max)
        g = np.zeros(nv_max)
        get = getattr(self.lib, f"{pre}_get_reduced_qp")
        m = get(self._ws, feet.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), h.ctypes.data_as(_DP),
                g.ctypes.data_as(_DP))
        nv = 3 * m
        return status_name(st), feet[:m].copy(), h[: nv * nv].reshape(nv, nv), g[:nv].copy()

    def reset(self) -> None:
        """Forget the warm start."""
        getattr(self.lib, f"{self.spec.name}_init")(self._ws)

    def solve(self, p: np.ndarray, *, warm_start: bool = True, warm_shift: int = 1, max_iter: int = 0) -> SolveResult:
        p = np.ascontiguousarray(p, dtype=float)
        if p.shape != (self.spec.layout.size,):
            raise ValueError(f"parameter vector has shape {p.shape}, expected ({self.spec.layout.size},)")
        self.settings.warm_start = int(warm_start)
        self.settings.warm_shift = int(warm_shift)
        self.settings.max_iter = int(max_iter)
        info = _Info()
        self._solve(self._ws, p.ctypes.data_as(_DP), ctypes.byref(self.settings),
                    self._u.ctypes.data_as(_DP), ctypes.byref(info))
        return SolveResult(
            status=status_name(info.status),
            u=self._u.reshape(self.spec.horizon, 4, 3).copy(),
            iterations=info.iterations, n_active=info.n_active, bad_param=info.bad_param,
            primal_residual=info.primal_residual, dual_residual=info.dual_residual, objective=info.objective,
        )
