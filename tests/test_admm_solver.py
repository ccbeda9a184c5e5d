"""Tests of the ADMM QP solver (mpcgen/csrc/mpcg_admm.c) through ctypes.

The C sources are compiled here into shared libraries (double and float builds, strict
warnings as errors, through mpcgen.build's cache); tests/c/test_admm.c runs in both. Problems are the reduced MIT Cheetah MPC QP,
built independently in numpy from docs FORMULATION.md (swing-foot variables
removed), and compared with daqp (exact dual active set; proxsuite at eps_abs = 1e-12 as a
cross-check).
"""
from __future__ import annotations

import ctypes
import pathlib
import re
import tempfile

import numpy as np
import pytest

import cbuild

CSRC = cbuild.CSRC
NV_MAX = 192            # workspace size of the test builds (MPCG_NV_MAX)
TOL_Z = 1e-3            # documented accuracy of the default settings (relative, inf-norm)

SOLVED, MAX_ITER, NUMERICAL_ERROR, INVALID_INPUT = 0, 1, 2, 3
POLISH_FAILED, POLISH_NOT_RUN, POLISH_SUCCESS = -1, 0, 1

# A shim exporting the workspace size, so Python can allocate it.
SHIM = """
#include <stddef.h>
#include "mpcg_admm.h"
size_t test_admm_work_size(void) { return sizeof(mpcg_admm_work); }
"""


# ----------------------------------------------------------------------------------
# Building and loading the C solver
# ----------------------------------------------------------------------------------
def compile_solver(out_dir: pathlib.Path, use_float: bool, nv_max: int = NV_MAX) -> pathlib.Path:
    shim = out_dir / "shim.c"
    shim.write_text(SHIM)
    defines: dict[str, str | None] = {"MPCG_NV_MAX": str(nv_max)}
    if use_float:
        defines["MPCG_USE_FLOAT"] = None
    return cbuild.build_shared([CSRC / "mpcg_admm.c", CSRC / "mpcg_linalg.c", shim], defines=defines,
                               name="libadmm_f" if use_float else "libadmm_d")


def _settings_type(real):
    class Settings(ctypes.Structure):
        _fields_ = [("rho", real), ("sigma", real), ("alpha", real), ("eps_abs", real),
                    ("eps_rel", real), ("max_iter", ctypes.c_int),
                    ("check_termination", ctypes.c_int), ("scaling", ctypes.c_int),
                    ("adaptive_rho", ctypes.c_int), ("adaptive_rho_interval", ctypes.c_int),
                    ("adaptive_rho_tolerance", real), ("warm_start", ctypes.c_int),
                    ("polish", ctypes.c_int), ("polish_early", ctypes.c_int),
                    ("polish_refine", ctypes.c_int), ("polish_retries", ctypes.c_int),
                    ("polish_tol", real)]
    return Settings


def _info_type(real):
    class Info(ctypes.Structure):
        _fields_ = [("status", ctypes.c_int), ("polish_status", ctypes.c_int),
                    ("iterations", ctypes.c_int), ("rho_updates", ctypes.c_int),
                    ("polish_attempts", ctypes.c_int), ("warm_started", ctypes.c_int),
                    ("rho", real), ("primal_residual", real), ("dual_residual", real),
                    ("eps_primal", real), ("eps_dual", real), ("objective", real)]
    return Info


class AdmmSolver:
    """One compiled build and one workspace."""

    def __init__(self, lib_path: pathlib.Path, use_float: bool):
        self.lib = ctypes.CDLL(str(lib_path))
        self.real = ctypes.c_float if use_float else ctypes.c_double
        self.dtype = np.float32 if use_float else np.float64
        self.Settings = _settings_type(self.real)
        self.Info = _info_type(self.real)
        self.lib.test_admm_work_size.restype = ctypes.c_size_t
        self.work = ctypes.create_string_buffer(self.lib.test_admm_work_size())
        preal = ctypes.POINTER(self.real)
        self.lib.mpcg_admm_solve.restype = ctypes.c_int
        self.lib.mpcg_admm_solve.argtypes = [ctypes.c_void_p, ctypes.c_int, preal, preal,
                                             self.real, preal, ctypes.c_void_p, preal,
                                             ctypes.c_void_p]
        self.lib.mpcg_admm_default_settings.argtypes = [ctypes.c_void_p]
        self.lib.mpcg_admm_init.argtypes = [ctypes.c_void_p]
        self.lib.mpcg_admm_get_dual.argtypes = [ctypes.c_void_p, ctypes.c_int, preal]
        self.lib.mpcg_admm_get_y.argtypes = [ctypes.c_void_p, ctypes.c_int, preal]
        self.lib.mpcg_admm_status_message.restype = ctypes.c_char_p
        self.lib.mpcg_admm_init(self.work)

    def default_settings(self, **overrides):
        s = self.Settings()
        self.lib.mpcg_admm_default_settings(ctypes.byref(s))
        for key, val in overrides.items():
            setattr(s, key, val)
        return s

    def _ptr(self, a):
        return a.ctypes.data_as(ctypes.POINTER(self.real))

    def solve(self, h, g, mu, fmax, settings=None, m=None):
        """Returns (z (nv,), info, y (5 m,), lam (6 m,)) as numpy arrays in the build's dtype."""
        h = np.ascontiguousarray(h, dtype=self.dtype)
        g = np.ascontiguousarray(g, dtype=self.dtype)
        fmax = np.ascontiguousarray(fmax, dtype=self.dtype)
        m = len(fmax) if m is None else m
        z = np.full(max(3 * m, 1), np.nan, dtype=self.dtype)
        info = self.Info()
        sp = ctypes.byref(settings) if settings is not None else None
        ret = self.lib.mpcg_admm_solve(self.work, m, self._ptr(h), self._ptr(g), mu,
                                       self._ptr(fmax), sp, self._ptr(z), ctypes.byref(info))
        assert ret == info.status
        y = np.zeros(max(5 * m, 1), dtype=self.dtype)
        lam = np.zeros(max(6 * m, 1), dtype=self.dtype)
        if m >= 1:
            self.lib.mpcg_admm_get_y(self.work, m, self._ptr(y))
            self.lib.mpcg_admm_get_dual(self.work, m, self._ptr(lam))
        return z, info, y, lam

    def reset(self):
        self.lib.mpcg_admm_init(self.work)


@pytest.fixture(scope="module")
def builds():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "d").mkdir()
        (tmp / "f").mkdir()
        yield {"double": AdmmSolver(compile_solver(tmp / "d", False), False),
               "float": AdmmSolver(compile_solver(tmp / "f", True), True)}


# ----------------------------------------------------------------------------------
# The MPC QP in numpy (independent of mpcgen), per FORMULATION.md
# ----------------------------------------------------------------------------------
MASS = 9.0
I_BODY = np.diag([0.07, 0.26, 0.242])
Q_W = np.array([0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1])
DT_MPC = 0.026
GAITS = {  # offsets, durations (legs FR, FL, HR, HL), 10 segments
    "trotting": ((0, 5, 5, 0), (5, 5, 5, 5)),
    "trot_running": ((0, 5, 5, 0), (4, 4, 4, 4)),
    "bounding": ((5, 5, 0, 0), (4, 4, 4, 4)),
    "pronking": ((0, 0, 0, 0), (4, 4, 4, 4)),
    "pacing": ((5, 0, 5, 0), (5, 5, 5, 5)),
    "galloping": ((0, 2, 7, 9), (4, 4, 4, 4)),
    "walking": ((0, 3, 5, 8), (5, 5, 5, 5)),
    "standing": ((0, 0, 0, 0), (10, 10, 10, 10)),
}
HIP_XY_B = np.array([[0.19, -0.11], [0.19, 0.11], [-0.19, -0.11], [-0.19, 0.11]])  # (4, 2)
HEIGHT = 0.29


def rot_z(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def gait_table(name, segment, n_steps):
    """(n_steps, 4) contact flags, leg b in stance at step i (MIT OffsetDurationGait)."""
    offsets, durations = GAITS[name]
    tab = np.zeros((n_steps, 4), dtype=int)
    for i in range(n_steps):
        for b in range(4):
            tab[i, b] = ((segment + i + 1) % 10 - offsets[b]) % 10 < durations[b]
    return tab


def build_qp(x0, x_ref, r_feet_w, gait, dt=DT_MPC, alpha=4e-5):
    """Reduced condensed QP. x0 (13,), x_ref (N, 12), r_feet_w (4, 3), gait (N, 4).

    Returns H (nv, nv), g (nv,), m; variables are the stance feet's forces, step-major
    then leg order, [fx, fy, fz] each.
    """
    n_steps = gait.shape[0]
    r_z = rot_z(x0[2])
    a_c = np.zeros((13, 13))
    a_c[0:3, 6:9] = r_z.T
    a_c[3:6, 9:12] = np.eye(3)
    a_c[11, 12] = 1.0
    i_w_inv = np.linalg.inv(r_z @ I_BODY @ r_z.T)
    b_c = np.zeros((13, 12))
    for b in range(4):
        b_c[6:9, 3 * b:3 * b + 3] = i_w_inv @ skew(r_feet_w[b])
        b_c[9:12, 3 * b:3 * b + 3] = np.eye(3) / MASS
    a_d = np.eye(13) + a_c * dt + a_c @ a_c * dt ** 2 / 2
    b_d = (np.eye(13) * dt + a_c * dt ** 2 / 2 + a_c @ a_c * dt ** 3 / 6) @ b_c
    powers = [np.eye(13)]
    for _ in range(n_steps):
        powers.append(a_d @ powers[-1])
    a_qp = np.vstack(powers[1:])                                   # (13 N, 13)
    b_qp = np.zeros((13 * n_steps, 12 * n_steps))                  # (13 N, 12 N)
    for i in range(n_steps):
        for j in range(i + 1):
            b_qp[13 * i:13 * i + 13, 12 * j:12 * j + 12] = powers[i - j] @ b_d
    s_diag = np.tile(np.append(Q_W, 0.0), n_steps)
    x_ref_full = np.hstack([x_ref, np.zeros((n_steps, 1))]).ravel()
    h_full = 2 * (b_qp.T @ (s_diag[:, None] * b_qp) + alpha * np.eye(12 * n_steps))
    g_full = 2 * b_qp.T @ (s_diag * (a_qp @ x0 - x_ref_full))
    keep = np.repeat(gait.ravel().astype(bool), 3)
    h = h_full[np.ix_(keep, keep)]
    return 0.5 * (h + h.T), g_full[keep], int(gait.sum())


def random_case(rng, gait_name=None, n_steps=10, stress=None):
    """A realistic reduced QP (or a stress variant). Returns H, g, mu, fmax (m,)."""
    if gait_name is None:
        gait_name = list(GAITS)[rng.integers(len(GAITS))]
    gait = gait_table(gait_name, int(rng.integers(10)), n_steps)
    if gait.sum() == 0:
        gait[0, 0] = 1
    yaw = rng.uniform(-np.pi, np.pi)
    v_cmd_b = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5)])
    yaw_rate = rng.uniform(-1, 1)
    x0 = np.zeros(13)
    x0[0:2] = rng.uniform(-0.05, 0.05, 2)
    x0[2] = yaw
    x0[3:5] = rng.uniform(-1, 1, 2)
    x0[5] = HEIGHT + rng.uniform(-0.015, 0.015)
    x0[6:8] = rng.uniform(-0.3, 0.3, 2)
    x0[8] = yaw_rate + rng.uniform(-0.2, 0.2)
    x0[9:11] = rot_z(yaw)[:2, :2] @ v_cmd_b + rng.uniform(-0.25, 0.25, 2)
    x0[11] = rng.uniform(-0.1, 0.1)
    x0[12] = -9.81
    h_ref = HEIGHT
    mu = 0.4
    if stress == "big_error":        # large tracking errors: friction and fmax active
        x0[9:12] = rng.uniform(-3, 3, 3)
        x0[6:9] = rng.uniform(-3, 3, 3)
        x0[0:2] = rng.uniform(-0.4, 0.4, 2)
        v_cmd_b = rng.uniform(-4, 4, 2)
        h_ref = HEIGHT + rng.uniform(-0.15, 0.15)
        mu = rng.uniform(0.2, 0.8)
    elif stress == "near_zero":      # body rising, reference low: many feet at f = 0
        x0[11] = rng.uniform(0.5, 2.0)
        h_ref = HEIGHT - rng.uniform(0.05, 0.2)
    v_w = rot_z(yaw)[:2, :2] @ v_cmd_b
    x_ref = np.zeros((n_steps, 12))
    x_start = x0[3:5]
    for i in range(n_steps):
        t = DT_MPC * (i + 1)
        x_ref[i] = [0, 0, yaw + yaw_rate * t, x_start[0] + v_w[0] * t,
                    x_start[1] + v_w[1] * t, h_ref, 0, 0, yaw_rate, v_w[0], v_w[1], 0]
    r_feet_w = np.zeros((4, 3))
    for b in range(4):
        r_feet_w[b, :2] = rot_z(yaw)[:2, :2] @ HIP_XY_B[b] + rng.uniform(-0.06, 0.06, 2)
        r_feet_w[b, 2] = -x0[5] + rng.uniform(-0.02, 0.02)
    h, g, m = build_qp(x0, x_ref, r_feet_w, gait)
    fmax = np.full(m, 120.0)
    if stress == "tight_fmax":
        fmax = rng.uniform(5, 40, m)
    return h, g, mu, fmax


def constraint_matrix(m, mu):
    """(5 m, 3 m) rows of mpcg_admm.h and bounds l, u (5 m,) given fmax later."""
    blk = np.array([[1 / mu, 0, 1], [-1 / mu, 0, 1], [0, 1 / mu, 1], [0, -1 / mu, 1],
                    [0, 0, 1.0]])
    return np.kron(np.eye(m), blk)


def reference_solve(h, g, mu, fmax):
    """Exact reference: daqp (dual active set), exit flag 1 = optimal."""
    import daqp
    m = len(fmax)
    a = constraint_matrix(m, mu)
    lo = np.zeros(5 * m)
    up = np.full(5 * m, 1e30)
    up[4::5] = fmax
    x, _, flag, _ = daqp.solve(h, g, a, up, lo, np.zeros(5 * m, dtype=ctypes.c_int))
    assert flag == 1
    return np.asarray(x, dtype=np.float64).copy()


def proxsuite_solve(h, g, mu, fmax):
    """Second reference: proxsuite at eps_abs = 1e-12."""
    import proxsuite
    m = len(fmax)
    a = constraint_matrix(m, mu)
    lo = np.zeros(5 * m)
    up = np.full(5 * m, 1e20)
    up[4::5] = fmax
    qp = proxsuite.proxqp.dense.QP(3 * m, 0, 5 * m)
    qp.settings.eps_abs = 1e-12
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = 100000
    qp.init(h, g, None, None, a, lo, up)
    qp.solve()
    assert qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
    return qp.results.x.copy()


def recompute_residuals(h, g, mu, fmax, z, y):
    """The residual definitions of mpcg_admm.h, in double, from z (nv,) and y (5 m,)."""
    m = len(fmax)
    z = z.astype(np.float64)
    y = y.astype(np.float64)
    a = constraint_matrix(m, mu)
    v = a @ z
    up = np.full(5 * m, np.inf)
    up[4::5] = fmax
    p = np.maximum(np.maximum(-v, v - up), 0.0)
    p = np.where(y < 0, np.abs(v), p)
    p = np.where(y > 0, np.abs(v - up), p)
    hz = h @ z
    aty = a.T @ y
    rp = p.max()
    rd = np.abs(hz + g + aty).max()
    return rp, rd, np.abs(v).max(), max(np.abs(hz).max(), np.abs(aty).max(), np.abs(g).max())


def rel_err(z, z_ref):
    return np.abs(z.astype(np.float64) - z_ref).max() / max(1.0, np.abs(z_ref).max())


# ----------------------------------------------------------------------------------
# Problem sets
# ----------------------------------------------------------------------------------
def problem_set(seed=0):
    """~300 cases: nv in {12, 60, 120, 192} and all gaits, plus stress cases."""
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(150):                       # realistic, N = 10, all gaits
        cases.append(("realistic",) + random_case(rng))
    for i in range(25):                        # trot N = 10: nv = 60
        cases.append(("trot60",) + random_case(rng, "trotting"))
    for i in range(25):                        # standing N = 10: nv = 120
        cases.append(("stand120",) + random_case(rng, "standing"))
    for i in range(15):                        # standing N = 16: nv = 192
        cases.append(("stand192",) + random_case(rng, "standing", n_steps=16))
    for i in range(15):                        # standing N = 1: nv = 12
        cases.append(("stand12",) + random_case(rng, "standing", n_steps=1))
    for stress in ("big_error", "near_zero", "tight_fmax"):
        for i in range(25):
            cases.append((stress,) + random_case(rng, stress=stress,
                                                  n_steps=int(rng.choice([1, 10, 16]))))
    return cases


@pytest.fixture(scope="module")
def cases_with_ref():
    out = []
    for name, h, g, mu, fmax in problem_set():
        if 3 * len(fmax) > NV_MAX:
            continue
        out.append((name, h, g, mu, fmax, reference_solve(h, g, mu, fmax)))
    return out


# ----------------------------------------------------------------------------------
# Tests
# ----------------------------------------------------------------------------------
def test_problem_set_covers_sizes_and_active_sets(cases_with_ref):
    sizes = {3 * len(c[4]) for c in cases_with_ref}
    assert {12, 60, 120, 192} <= sizes
    n_active = []
    for _, h, g, mu, fmax, z_ref in cases_with_ref:
        v = constraint_matrix(len(fmax), mu) @ z_ref
        up = np.full(len(v), np.inf)
        up[4::5] = fmax
        n_active.append(int(np.sum((v < 1e-7) | (v > up - 1e-7))))
    assert max(n_active) >= 30      # stress cases with many active rows exist
    assert np.median(n_active) <= 6
    # the two references agree (proxsuite's residual tolerance limits it to ~1e-8)
    for _, h, g, mu, fmax, z_ref in cases_with_ref[::7]:
        assert rel_err(proxsuite_solve(h, g, mu, fmax), z_ref) <= 1e-7


@pytest.mark.parametrize("build", ["double", "float"])
def test_accuracy_default_settings(builds, cases_with_ref, build):
    solver = builds[build]
    tol = TOL_Z
    n_polished = 0
    for name, h, g, mu, fmax, z_ref in cases_with_ref:
        solver.reset()
        z, info, y, lam = solver.solve(h, g, mu, fmax)
        assert np.all(np.isfinite(z))
        assert info.status == SOLVED, (name, info.status, info.iterations)
        err = rel_err(z, z_ref)
        assert err <= tol, (name, err, info.polish_status, info.iterations)
        n_polished += info.polish_status == POLISH_SUCCESS
        if info.polish_status == POLISH_SUCCESS:     # exact up to round-off
            assert err <= (1e-4 if build == "float" else 1e-10), (name, err)
    assert n_polished == len(cases_with_ref)


@pytest.mark.parametrize("build", ["double", "float"])
def test_solved_means_residuals_within_tolerance(builds, cases_with_ref, build):
    """Reported residuals = recomputed ones, and within tolerance whenever solved, for
    the default settings and for settings where the ADMM iterate itself is returned."""
    solver = builds[build]
    prec = 1e-5 if build == "float" else 1e-10
    variants = [dict(), dict(polish=0), dict(polish=0, eps_abs=1e-3, eps_rel=1e-3),
                dict(polish_early=0), dict(polish=0, max_iter=40)]
    for k, (name, h, g, mu, fmax, z_ref) in enumerate(cases_with_ref[::3]):
        for var in variants:
            solver.reset()
            s = solver.default_settings(warm_start=0, **var)
            z, info, y, lam = solver.solve(h, g, mu, fmax, s)
            assert info.status in (SOLVED, MAX_ITER)
            rp, rd, az_n, dscale = recompute_residuals(h, g, mu, fmax, z, y)
            # reported residuals agree with the recomputed ones
            assert abs(rp - info.primal_residual) <= prec * max(1.0, az_n), (name, var)
            assert abs(rd - info.dual_residual) <= prec * max(1.0, dscale), (name, var)
            eps_p = s.eps_abs + s.eps_rel * az_n
            eps_d = s.eps_abs + s.eps_rel * dscale
            assert info.eps_primal == pytest.approx(eps_p, rel=1e-5, abs=1e-12)
            assert info.eps_dual == pytest.approx(eps_d, rel=1e-5, abs=1e-12)
            if info.status == SOLVED:
                assert info.primal_residual <= info.eps_primal
                assert info.dual_residual <= info.eps_dual
                assert rp <= eps_p * (1 + 1e-4) + prec and rd <= eps_d * (1 + 1e-4) + prec
            else:
                assert not (info.primal_residual <= info.eps_primal
                            and info.dual_residual <= info.eps_dual)
            # duals: OSQP sign convention; get_dual is the exact solver's convention
            assert np.all(y[np.arange(len(y)) % 5 != 4] <= 0)
            assert np.all(lam >= 0)
            m = len(fmax)
            y_back = -lam.reshape(m, 6)[:, :5].copy()
            y_back[:, 4] = lam.reshape(m, 6)[:, 5] - lam.reshape(m, 6)[:, 4]
            np.testing.assert_array_equal(y_back.ravel(), y)
            if info.polish_status == POLISH_SUCCESS:
                assert info.primal_residual <= s.polish_tol * max(1.0, az_n) * 1.001
                assert info.dual_residual <= s.polish_tol * dscale * 1.001


def test_accuracy_osqp_like_polish_at_end(builds, cases_with_ref):
    """polish_early = 0, polish_refine = 0: OSQP's single polish after convergence."""
    solver = builds["double"]
    for name, h, g, mu, fmax, z_ref in cases_with_ref:
        solver.reset()
        s = solver.default_settings(warm_start=0, polish_early=0, polish_refine=0)
        z, info, y, lam = solver.solve(h, g, mu, fmax, s)
        assert info.status == SOLVED, name
        assert rel_err(z, z_ref) <= TOL_Z, (name, info.polish_status)


def test_long_horizon_nv600(tmp_path):
    """N = 50 standing (nv = 600, the largest size of the class), double build."""
    solver = AdmmSolver(compile_solver(tmp_path, False, nv_max=600), False)
    rng = np.random.default_rng(11)
    for _ in range(3):
        h, g, mu, fmax = random_case(rng, "standing", n_steps=50)
        assert 3 * len(fmax) == 600
        z, info, _, _ = solver.solve(h, g, mu, fmax)
        assert info.status == SOLVED and info.polish_status == POLISH_SUCCESS
        assert rel_err(z, reference_solve(h, g, mu, fmax)) <= 1e-9


def test_admm_without_polish_converges(builds, cases_with_ref):
    """Plain OSQP behaviour: tight tolerances alone reach the reference."""
    solver = builds["double"]
    for name, h, g, mu, fmax, z_ref in cases_with_ref[::10]:
        solver.reset()
        s = solver.default_settings(polish=0, eps_abs=1e-8, eps_rel=1e-8, max_iter=20000)
        z, info, y, lam = solver.solve(h, g, mu, fmax, s)
        assert info.status == SOLVED, name
        assert info.polish_status == POLISH_NOT_RUN
        assert rel_err(z, z_ref) <= 1e-3, name


def _perturbed_sequence(rng, n_ticks=12):
    """A standing MPC sequence: the state drifts a little from tick to tick."""
    gait = gait_table("standing", 0, 10)
    yaw = 0.3
    x0 = np.zeros(13)
    x0[2] = yaw
    x0[5] = HEIGHT - 0.01
    x0[9] = 0.3
    x0[12] = -9.81
    r_feet_w = np.zeros((4, 3))
    for b in range(4):
        r_feet_w[b, :2] = rot_z(yaw)[:2, :2] @ HIP_XY_B[b]
        r_feet_w[b, 2] = -HEIGHT
    seq = []
    for tick in range(n_ticks):
        x0 = x0.copy()
        x0[[0, 1, 5, 6, 7, 9, 10, 11]] += rng.normal(0, 0.003, 8)
        x_ref = np.zeros((10, 12))
        for i in range(10):
            x_ref[i] = [0, 0, yaw, x0[3] + 0.5 * DT_MPC * (i + 1), x0[4], HEIGHT + 0.04,
                        0, 0, 0, 0.5, 0, 0]
        h, g, m = build_qp(x0, x_ref, r_feet_w, gait)
        seq.append((h, g, 0.4, np.full(m, 40.0)))   # fmax 40 N: upper bounds active
    return seq


def test_warm_start_same_answer_fewer_iterations(builds):
    """A slowly drifting sequence: warm and cold give the same z; warm needs fewer
    ADMM iterations (polish at the end, OSQP-like) and fewer polish attempts (default
    early polish starts from the stored active set)."""
    solver = builds["double"]
    seq = _perturbed_sequence(np.random.default_rng(5))
    refs = [reference_solve(*case) for case in seq]
    for variant, counter in ((dict(polish_early=0), "iterations"), (dict(), "polish_attempts")):
        cold = warm = 0
        solver.reset()
        for i, ((h, g, mu, fmax), z_ref) in enumerate(zip(seq, refs)):
            zw, iw, _, _ = solver.solve(h, g, mu, fmax, solver.default_settings(warm_start=1, **variant))
            assert iw.status == SOLVED and rel_err(zw, z_ref) <= 1e-9
            assert iw.warm_started == (i > 0)
            if i > 0:
                warm += getattr(iw, counter)
        for i, ((h, g, mu, fmax), z_ref) in enumerate(zip(seq, refs)):
            solver.reset()
            zc, ic, _, _ = solver.solve(h, g, mu, fmax, solver.default_settings(warm_start=0, **variant))
            assert ic.status == SOLVED and rel_err(zc, z_ref) <= 1e-9
            if i > 0:
                cold += getattr(ic, counter)
        assert warm < cold, (variant, warm, cold)


def test_warm_start_with_other_m_is_cold(builds):
    solver = builds["double"]
    rng = np.random.default_rng(9)
    h1, g1, mu1, f1 = random_case(rng, "standing")
    h2, g2, mu2, f2 = random_case(rng, "trotting")
    solver.reset()
    solver.solve(h1, g1, mu1, f1)
    z, info, _, _ = solver.solve(h2, g2, mu2, f2)
    assert info.warm_started == 0 and info.status == SOLVED
    assert rel_err(z, reference_solve(h2, g2, mu2, f2)) <= 1e-7


def test_invalid_inputs(builds):
    solver = builds["double"]
    rng = np.random.default_rng(1)
    h, g, mu, fmax = random_case(rng, "trotting")
    m = len(fmax)

    def check(h_, g_, mu_, fmax_, settings=None, m_=None):
        z, info, _, _ = solver.solve(h_, g_, mu_, fmax_, settings, m=m_)
        assert info.status == INVALID_INPUT
        if (m_ if m_ is not None else m) >= 1:
            assert np.all(z[:3 * (m_ if m_ is not None else m)] == 0)

    bad = h.copy()
    bad[3, 5] = np.nan
    check(bad, g, mu, fmax)
    bad = h.copy()
    bad[0, 0] = np.inf
    check(bad, g, mu, fmax)
    bad = g.copy()
    bad[7] = np.nan
    check(h, bad, mu, fmax)
    check(h, g, 0.0, fmax)
    check(h, g, -0.4, fmax)
    check(h, g, float("nan"), fmax)
    bad = fmax.copy()
    bad[2] = 0.0
    check(h, g, mu, bad)
    bad[2] = -1.0
    check(h, g, mu, bad)
    bad[2] = np.inf
    check(h, g, mu, bad)
    check(h, g, mu, fmax, m_=0)
    big = NV_MAX // 3 + 1
    check(np.eye(3 * big), np.zeros(3 * big), mu, np.ones(big), m_=big)
    for key, val in [("rho", 0.0), ("sigma", -1.0), ("alpha", 2.0), ("eps_abs", -1.0),
                     ("max_iter", 0), ("check_termination", 0), ("polish_tol", 0.0),
                     ("adaptive_rho_tolerance", 0.5), ("scaling", -1)]:
        check(h, g, mu, fmax, solver.default_settings(**{key: val}))
    assert solver.lib.mpcg_admm_status_message(INVALID_INPUT) == b"invalid input"
    assert solver.lib.mpcg_admm_status_message(42) == b"unknown status"
    # a valid solve afterwards still works
    z, info, _, _ = solver.solve(h, g, mu, fmax)
    assert info.status == SOLVED


def test_not_positive_definite_is_numerical_error(builds):
    solver = builds["double"]
    rng = np.random.default_rng(2)
    h, g, mu, fmax = random_case(rng, "trotting")
    w, v = np.linalg.eigh(h)
    w[0] = -1.0
    h_bad = (v * w) @ v.T
    solver.reset()
    z, info, _, _ = solver.solve(h_bad, g, mu, fmax)
    assert info.status == NUMERICAL_ERROR
    assert np.all(z == 0)


def test_zero_gradient_and_degenerate_apex(builds):
    """g = 0 gives z = 0; a gradient pushing every foot down gives the apex f = 0,
    where five rows are active on three variables."""
    solver = builds["double"]
    rng = np.random.default_rng(3)
    h, g, mu, fmax = random_case(rng, "trotting")
    z, info, _, _ = solver.solve(h, np.zeros_like(g), mu, fmax)
    assert info.status == SOLVED and np.all(np.abs(z) <= 1e-12)
    g_up = np.tile([0.0, 0.0, 5.0], len(fmax))          # wants fz < 0 everywhere
    solver.reset()
    z, info, y, lam = solver.solve(h, g_up, mu, fmax)
    assert info.status == SOLVED and info.polish_status == POLISH_SUCCESS
    assert np.all(np.abs(z) <= 1e-12)
    z_ref = reference_solve(h, g_up, mu, fmax)
    assert rel_err(z, z_ref) <= 1e-8


@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_c_unit_test_program(use_float):
    """tests/c/test_admm.c (random problems against their own KKT conditions, warm start,
    invalid inputs) builds under the strict flags and passes every check."""
    defines: dict[str, str | None] = {"MPCG_NV_MAX": str(NV_MAX)}
    if use_float:
        defines["MPCG_USE_FLOAT"] = None
    res = cbuild.run_c_program([cbuild.REPO / "tests" / "c" / "test_admm.c", CSRC / "mpcg_admm.c",
                                CSRC / "mpcg_linalg.c"], name=f"test_admm_{'f' if use_float else 'd'}",
                               defines=defines)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-4000:]
    m = re.search(r"(\d+) checks, (\d+) failures \((\w+) build", res.stdout)
    assert m, out[-4000:]
    assert int(m.group(2)) == 0 and m.group(3) == ("float" if use_float else "double")
    assert int(m.group(1)) >= 1000, "test_admm.c ran far fewer checks than it holds"
