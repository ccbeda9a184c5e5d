"""Compile mpcgen's C sources into shared libraries and programs for the tests.

Used by tests/test_exact_solver.py, tests/test_admm_solver.py (not a pytest plugin).
The flags and the cache are mpcgen.build's (one compile module for the package, the
tests, the Makefiles and the bench).
"""
from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np

from mpcgen import build

REPO = Path(__file__).resolve().parents[1]
CSRC = REPO / "mpcgen" / "csrc"

# Strict flags every solver source must build under (see STYLE.md), at -O2.
STRICT_FLAGS = (*build.STRICT_CFLAGS, "-O2")


def compiler() -> str:
    """The C compiler (mpcgen.build's choice: $CC, else cc)."""
    return build.compiler()


def _defines(defines: dict[str, str | None] | None) -> list[str]:
    return [k if v is None else f"{k}={v}" for k, v in sorted((defines or {}).items())]


def build_shared(sources: list[Path], *, defines: dict[str, str | None] | None = None,
                 extra_flags: tuple[str, ...] = (), name: str = "lib") -> Path:
    """Compiles `sources` (with -I mpcgen/csrc) into one shared library and returns its path.

    `defines` maps macro names to values (None for a bare -DNAME). Cached by content in
    mpcgen.build's cache.
    """
    return build.compile_shared(sources, include_dirs=[CSRC], cflags=(*STRICT_FLAGS, *extra_flags),
                                defines=_defines(defines), name=name)


def run_c_program(sources: list[Path], *, name: str, defines: dict[str, str | None] | None = None,
                  include_dirs: tuple[Path, ...] = (CSRC,), cflags: tuple[str, ...] = STRICT_FLAGS,
                  ldflags: tuple[str, ...] = (), env: dict[str, str] | None = None,
                  timeout: float = 300) -> subprocess.CompletedProcess:
    """Builds a C test program with the strict flags (cached) and runs it."""
    exe = build.compile_executable(sources, name=name, include_dirs=include_dirs, cflags=cflags,
                                   defines=_defines(defines), ldflags=ldflags)
    return subprocess.run([str(exe)], capture_output=True, text=True, timeout=timeout, env=env)


# --------------------------------------------------------------------------
# ctypes binding of mpcg_exact (mpcgen/csrc/mpcg_exact.h)
# --------------------------------------------------------------------------

# A 3-line helper so the test never has to mirror the workspace layout.
_SIZEOF_SHIM = """#include "mpcg_exact.h"
#include <stddef.h>
size_t shim_sizeof_work(void) { return sizeof(mpcg_exact_work); }
size_t shim_sizeof_settings(void) { return sizeof(mpcg_exact_settings); }
size_t shim_sizeof_info(void) { return sizeof(mpcg_exact_info); }
"""

STATUS_SOLVED, STATUS_MAX_ITER, STATUS_NUMERICAL_ERROR, STATUS_INVALID_INPUT = 0, 1, 2, 3


def _structs(real):
    class Settings(ctypes.Structure):
        _fields_ = [("max_iter", ctypes.c_int), ("warm_start", ctypes.c_int),
                    ("reuse_factor", ctypes.c_int), ("compute_residuals", ctypes.c_int),
                    ("tol_primal", real)]

    class Info(ctypes.Structure):
        _fields_ = [("status", ctypes.c_int), ("iterations", ctypes.c_int),
                    ("n_active", ctypes.c_int), ("primal_residual", real),
                    ("dual_residual", real), ("objective", real)]

    return Settings, Info


class ExactLib:
    """The exact solver compiled with a given scalar type and MPCG_NV_MAX."""

    def __init__(self, *, nv_max: int = 360, use_float: bool = False,
                 extra_flags: tuple[str, ...] = ()):
        defines: dict[str, str | None] = {"MPCG_NV_MAX": str(nv_max)}
        if use_float:
            defines["MPCG_USE_FLOAT"] = None
        shim = build.cache_dir() / "exact_sizeof_shim.c"
        if not shim.exists() or shim.read_text() != _SIZEOF_SHIM:
            build.atomic_write_text(shim, _SIZEOF_SHIM)
        path = build_shared([CSRC / "mpcg_exact.c", CSRC / "mpcg_linalg.c", shim],
                            defines=defines, extra_flags=extra_flags,
                            name="exact_f" if use_float else "exact_d")
        self.lib = ctypes.CDLL(str(path))
        self.nv_max = nv_max
        self.m_max = nv_max // 3
        self.real = ctypes.c_float if use_float else ctypes.c_double
        self.dtype = np.float32 if use_float else np.float64
        self.Settings, self.Info = _structs(self.real)
        lib = self.lib
        for fn in ("shim_sizeof_work", "shim_sizeof_settings", "shim_sizeof_info"):
            getattr(lib, fn).restype = ctypes.c_size_t
        assert lib.shim_sizeof_settings() == ctypes.sizeof(self.Settings)
        assert lib.shim_sizeof_info() == ctypes.sizeof(self.Info)
        self.sizeof_work = int(lib.shim_sizeof_work())
        preal = ctypes.POINTER(self.real)
        pint = ctypes.POINTER(ctypes.c_int)
        lib.mpcg_exact_solve.restype = ctypes.c_int
        lib.mpcg_exact_solve.argtypes = [ctypes.c_void_p, ctypes.c_int, preal, preal, self.real,
                                         preal, ctypes.c_void_p, preal, ctypes.c_void_p]
        lib.mpcg_exact_default_settings.argtypes = [ctypes.c_void_p]
        lib.mpcg_exact_init.argtypes = [ctypes.c_void_p]
        lib.mpcg_exact_set_active.restype = ctypes.c_int
        lib.mpcg_exact_set_active.argtypes = [ctypes.c_void_p, pint, ctypes.c_int]
        lib.mpcg_exact_get_active.restype = ctypes.c_int
        lib.mpcg_exact_get_active.argtypes = [ctypes.c_void_p, pint]
        lib.mpcg_exact_get_dual.argtypes = [ctypes.c_void_p, ctypes.c_int, preal]
        lib.mpcg_exact_status_message.restype = ctypes.c_char_p
        lib.mpcg_exact_status_message.argtypes = [ctypes.c_int]

    def new_solver(self) -> "ExactSolver":
        return ExactSolver(self)


class ExactSolver:
    """One workspace plus convenience wrappers returning numpy arrays."""

    def __init__(self, lib: ExactLib):
        self.L = lib
        self.work = ctypes.create_string_buffer(lib.sizeof_work)
        lib.lib.mpcg_exact_init(self.work)

    def _arr(self, a, n):
        a = np.ascontiguousarray(np.asarray(a, dtype=self.L.dtype).reshape(-1))
        assert a.size == n
        return a

    def _ptr(self, a):
        return a.ctypes.data_as(ctypes.POINTER(self.L.real))

    def solve(self, H, g, mu, fmax, *, warm_start=True, max_iter=None, reuse_factor=False,
              compute_residuals=True, tol_primal=None, m=None, use_null_settings=False):
        """Returns (status, z [nv], info dict)."""
        L = self.L
        g = np.asarray(g)
        if m is None:
            m = g.size // 3
        nv = 3 * max(m, 0)
        Hc = self._arr(H, nv ** 2)
        gc = self._arr(g, nv)
        fc = self._arr(np.broadcast_to(np.asarray(fmax, dtype=float), (nv // 3,)), nv // 3)
        z = np.full(max(nv, 1), np.nan, dtype=L.dtype)
        st = L.Settings()
        L.lib.mpcg_exact_default_settings(ctypes.byref(st))
        st.warm_start = int(warm_start)
        st.reuse_factor = int(reuse_factor)
        st.compute_residuals = int(compute_residuals)
        if max_iter is not None:
            st.max_iter = int(max_iter)
        if tol_primal is not None:
            st.tol_primal = tol_primal
        info = L.Info()
        status = L.lib.mpcg_exact_solve(self.work, int(m), self._ptr(Hc), self._ptr(gc),
                                        L.real(mu), self._ptr(fc),
                                        None if use_null_settings else ctypes.byref(st),
                                        self._ptr(z), ctypes.byref(info))
        d = {k: getattr(info, k) for k, _ in L.Info._fields_}
        return status, z[:nv].astype(np.float64), d

    def set_active(self, ids) -> int:
        ids = np.ascontiguousarray(np.asarray(ids, dtype=np.intc).reshape(-1))
        return self.L.lib.mpcg_exact_set_active(
            self.work, ids.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), int(ids.size))

    def get_active(self) -> np.ndarray:
        buf = np.zeros(2 * self.L.nv_max, dtype=np.intc)
        n = self.L.lib.mpcg_exact_get_active(self.work,
                                             buf.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return buf[:n].copy()

    def get_dual(self, m) -> np.ndarray:
        lam = np.zeros(6 * m, dtype=self.L.dtype)
        self.L.lib.mpcg_exact_get_dual(self.work, int(m), self._ptr(lam))
        return lam.astype(np.float64)
