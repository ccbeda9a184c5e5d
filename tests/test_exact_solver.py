"""The exact C QP solver (mpcgen/csrc/mpcg_exact.c) against reference solvers.

Problems are the reduced MIT condensed QP (swing-foot variables removed), built
here with numpy straight from docs/FORMULATION.md, plus stress variants with many
active rows (tight fmax, large errors, forces pushed to the f = 0 vertex). Each
solution is checked two ways: against DAQP at tight tolerance (proxsuite on a
subset) and by the KKT conditions with the solver's own multipliers.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import cbuild

NV_MAX = 360

# ---------------------------------------------------------------------------
# Problem generation (numpy, independent of the package code)
# ---------------------------------------------------------------------------

MASS = 9.0
I_BODY = np.diag([0.07, 0.26, 0.242])       # 3 x 3, body frame
Q_MIT = np.array([0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1])
ALPHA = 4e-5
DT = 0.026
HIPS = np.array([[0.19, -0.11], [0.19, 0.11], [-0.19, -0.11], [-0.19, 0.11]])  # FR FL HR HL
GAITS = {  # offsets, durations (10 segments)
    "trot": ((0, 5, 5, 0), (5, 5, 5, 5)),
    "trot_run": ((0, 5, 5, 0), (4, 4, 4, 4)),
    "bound": ((5, 5, 0, 0), (4, 4, 4, 4)),
    "pace": ((5, 0, 5, 0), (5, 5, 5, 5)),
    "gallop": ((0, 2, 7, 9), (4, 4, 4, 4)),
    "walk": ((0, 3, 5, 8), (5, 5, 5, 5)),
    "stand": ((0, 0, 0, 0), (10, 10, 10, 10)),
}


def rot_z(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def gait_table(name, horizon, segment):
    """gait[i, b] in {0, 1} for MPC step i and leg b (MIT OffsetDurationGait)."""
    off, dur = GAITS[name]
    tab = np.zeros((horizon, 4), dtype=int)
    for i in range(horizon):
        for b in range(4):
            tab[i, b] = ((segment + i + 1) % 10 - off[b]) % 10 < dur[b]
    return tab


def mpc_qp(rng, horizon=10, gait="trot", dev=1.0):
    """Reduced condensed QP: H [nv x nv], g [nv] over the stance-foot forces.

    dev scales the random state / reference error (large dev -> large forces).
    Returns None when the gait leaves no foot in stance over the horizon.
    """
    yaw = rng.uniform(-math.pi, math.pi)
    R_z = rot_z(yaw)
    r_w = np.array([R_z @ np.array([hx + rng.normal(0, 0.03), hy + rng.normal(0, 0.03),
                                    -0.29 + rng.normal(0, 0.02)]) for hx, hy in HIPS])
    I_w = R_z @ I_BODY @ R_z.T
    I_w_inv = np.linalg.inv(I_w)
    A_c = np.zeros((13, 13))
    A_c[0:3, 6:9] = R_z.T
    A_c[3:6, 9:12] = np.eye(3)
    A_c[11, 12] = 1.0
    B_c = np.zeros((13, 12))
    for b in range(4):
        B_c[6:9, 3 * b:3 * b + 3] = I_w_inv @ skew(r_w[b])
        B_c[9:12, 3 * b:3 * b + 3] = np.eye(3) / MASS
    A_d = np.eye(13) + A_c * DT + A_c @ A_c * DT ** 2 / 2
    B_d = (np.eye(13) * DT + A_c * DT ** 2 / 2 + A_c @ A_c * DT ** 3 / 6) @ B_c
    powers = [np.eye(13)]
    for _ in range(horizon):
        powers.append(A_d @ powers[-1])
    A_qp = np.vstack([powers[i + 1] for i in range(horizon)])            # 13N x 13
    B_qp = np.zeros((13 * horizon, 12 * horizon))                       # 13N x 12N
    for i in range(horizon):
        for j in range(i + 1):
            B_qp[13 * i:13 * i + 13, 12 * j:12 * j + 12] = powers[i - j] @ B_d
    S = np.diag(np.tile(np.append(Q_MIT, 0.0), horizon))
    x0 = np.zeros(13)
    x0[0:3] = [rng.normal(0, 0.05 * dev), rng.normal(0, 0.05 * dev), yaw]
    x0[3:6] = [rng.normal(0, 0.02), rng.normal(0, 0.02), 0.29 + rng.normal(0, 0.02 * dev)]
    x0[6:9] = rng.normal(0, 0.3 * dev, 3)
    x0[9:12] = rng.normal(0, 0.3 * dev, 3)
    x0[12] = -9.81
    v_cmd = rng.normal(0, 0.8 * dev, 2)
    yaw_rate = rng.normal(0, 0.5 * dev)
    x_ref = np.zeros((horizon, 13))
    for i in range(horizon):
        x_ref[i, 2] = yaw + DT * (i + 1) * yaw_rate
        x_ref[i, 3:5] = x0[3:5] + DT * (i + 1) * v_cmd
        x_ref[i, 5] = 0.29
        x_ref[i, 8] = yaw_rate
        x_ref[i, 9:11] = v_cmd
    H = 2 * (B_qp.T @ S @ B_qp + ALPHA * np.eye(12 * horizon))
    g = 2 * B_qp.T @ S @ (A_qp @ x0 - x_ref.reshape(-1))
    tab = gait_table(gait, horizon, int(rng.integers(0, 10)))
    keep = np.array([12 * i + 3 * b + a for i in range(horizon) for b in range(4)
                     for a in range(3) if tab[i, b]], dtype=int)
    if keep.size == 0:
        return None
    Hr = H[np.ix_(keep, keep)]
    return 0.5 * (Hr + Hr.T), g[keep]


def constraint_matrix(m, mu, fmax):
    """A [6m x 3m], b [6m]: rows A z >= b in the solver's id order (6 k + row)."""
    c = 1.0 / mu
    blk = np.array([[c, 0, 1], [-c, 0, 1], [0, c, 1], [0, -c, 1], [0, 0, 1], [0, 0, -1.0]])
    A = np.zeros((6 * m, 3 * m))
    b = np.zeros(6 * m)
    fmax = np.broadcast_to(np.asarray(fmax, float), (m,))
    for k in range(m):
        A[6 * k:6 * k + 6, 3 * k:3 * k + 3] = blk
        b[6 * k + 5] = -fmax[k]
    return A, b


def random_case(rng, nv, kind):
    """(H, g, mu, fmax) of size nv in one of several regimes."""
    m = nv // 3
    mu = 0.4
    fmax = np.full(m, 120.0)
    while True:
        if nv == 120 or nv == 192 or nv == 360 or nv == 12:
            gait = "stand"
            horizon = nv // 12
        else:
            gait = "trot"
            horizon = nv // 6
        if kind == "mpc":
            out = mpc_qp(rng, horizon=horizon, gait=gait, dev=1.0)
        elif kind in ("mpc_hard", "mpc_tight"):
            out = mpc_qp(rng, horizon=horizon, gait=gait, dev=float(rng.uniform(2.0, 6.0)))
        elif kind == "mpc_pull":   # gravity-like gradient flipped: forces want to pull
            out = mpc_qp(rng, horizon=horizon, gait=gait, dev=1.0)
            if out is not None:
                out = (out[0], -out[1] * float(rng.uniform(0.3, 2.0)))
        elif kind == "target":     # H from the MPC, g making a random target optimal
            out = mpc_qp(rng, horizon=horizon, gait=gait, dev=1.0)
            if out is not None:
                zt = np.empty(nv)
                zt[0::3] = rng.normal(0, 40, m)
                zt[1::3] = rng.normal(0, 40, m)
                zt[2::3] = rng.uniform(-60, 200, m)
                out = (out[0], -out[0] @ zt)
        else:
            raise ValueError(kind)
        if out is not None and out[1].size == nv:
            break
    H, g = out
    if kind == "mpc_tight":
        fmax = rng.uniform(5.0, 40.0, m)
        mu = float(rng.uniform(0.15, 1.0))
    elif kind == "target":
        fmax = rng.uniform(20.0, 150.0, m)
        mu = float(rng.uniform(0.2, 1.2))
    return H, g, mu, fmax


# ---------------------------------------------------------------------------
# References and checks
# ---------------------------------------------------------------------------

def daqp_solve(H, g, mu, fmax):
    import daqp
    m = g.size // 3
    A, b = constraint_matrix(m, mu, fmax)
    x, _, flag, _ = daqp.solve(H, g, A, np.full(6 * m, 1e30), b, np.zeros(6 * m, dtype=np.intc),
                               primal_tol=1e-11, dual_tol=1e-13)
    assert flag == 1, f"daqp exitflag {flag}"
    return np.asarray(x)


def proxsuite_solve(H, g, mu, fmax):
    import proxsuite
    m = g.size // 3
    A, b = constraint_matrix(m, mu, fmax)
    qp = proxsuite.proxqp.dense.QP(3 * m, 0, 6 * m)
    qp.settings.eps_abs = 1e-12
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = 100000
    qp.init(H, g, None, None, A, b, np.full(6 * m, 1e20))
    qp.solve()
    return np.asarray(qp.results.x)


def rel_err(z, z_ref):
    return float(np.max(np.abs(z - z_ref)) / max(1.0, float(np.max(np.abs(z_ref)))))


def kkt_errors(H, g, mu, fmax, z, lam):
    """(stationarity, min multiplier, complementarity, feasibility) errors."""
    m = g.size // 3
    A, b = constraint_matrix(m, mu, fmax)
    slack = A @ z - b
    stat = float(np.max(np.abs(H @ z + g - A.T @ lam)))
    return stat, float(min(0.0, lam.min())), float(np.max(np.abs(lam * slack))), \
        float(max(0.0, -slack.min()))


@pytest.fixture(scope="module")
def lib_d():
    return cbuild.ExactLib(nv_max=NV_MAX)


@pytest.fixture(scope="module")
def lib_f():
    return cbuild.ExactLib(nv_max=NV_MAX, use_float=True)


# ---------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------

SIZES = {12: 40, 60: 40, 120: 20, 192: 6, 360: 2}   # nv -> cases per kind
KINDS = ("mpc", "mpc_hard", "mpc_tight", "mpc_pull", "target")

STATS: dict[str, float] = {}


def _note(key, val):
    STATS[key] = max(STATS.get(key, 0.0), val)


@pytest.mark.parametrize("nv", sorted(SIZES))
@pytest.mark.parametrize("kind", KINDS)
def test_random_against_reference(lib_d, nv, kind):
    rng = np.random.default_rng(1000 * nv + KINDS.index(kind))
    solver = lib_d.new_solver()
    n_active_seen = 0
    for case in range(SIZES[nv]):
        H, g, mu, fmax = random_case(rng, nv, kind)
        z_ref = daqp_solve(H, g, mu, fmax)
        # Cold.
        st, z, info = solver.solve(H, g, mu, fmax, warm_start=False)
        assert st == cbuild.STATUS_SOLVED, (case, info)
        err = rel_err(z, z_ref)
        _note(f"cold rel err nv={nv}", err)
        assert err < 1e-6, (case, err, info)
        lam = solver.get_dual(nv // 3)
        stat, lneg, comp, feas = kkt_errors(H, g, mu, fmax, z, lam)
        _note("kkt stationarity", stat)
        _note("kkt complementarity", comp)
        _note("kkt feasibility", feas)
        assert stat < 1e-8 and lneg == 0.0 and comp < 1e-8 and feas < 1e-8, \
            (case, stat, lneg, comp, feas)
        assert info["dual_residual"] < 1e-8
        assert abs(info["primal_residual"] - feas) < 1e-12
        obj = 0.5 * z @ H @ z + g @ z
        assert abs(info["objective"] - obj) < 1e-9 * max(1.0, abs(obj))
        assert info["n_active"] >= np.count_nonzero(lam > 0)
        n_active_seen = max(n_active_seen, info["n_active"])
        # Warm from its own active set: same answer in one iteration.
        it_cold = info["iterations"]
        st2, z2, info2 = solver.solve(H, g, mu, fmax, warm_start=True)
        assert st2 == cbuild.STATUS_SOLVED
        assert rel_err(z2, z) < 1e-9
        assert info2["iterations"] <= max(1, it_cold)
        if info["n_active"] > 0:
            assert info2["iterations"] == 1
        # Warm on a perturbed problem (next MPC tick): same answer as cold.
        Hp = H * (1 + 0.02 * rng.standard_normal())
        gp = g + 0.05 * np.abs(g).max() * rng.standard_normal(nv)
        z_ref_p = daqp_solve(Hp, gp, mu, fmax)
        st3, z3, info3 = solver.solve(Hp, gp, mu, fmax, warm_start=True)
        assert st3 == cbuild.STATUS_SOLVED, info3
        err = rel_err(z3, z_ref_p)
        _note(f"warm rel err nv={nv}", err)
        assert err < 1e-6, (case, err)
        lam3 = solver.get_dual(nv // 3)
        stat, lneg, comp, feas = kkt_errors(Hp, gp, mu, fmax, z3, lam3)
        assert stat < 1e-8 and lneg == 0.0 and comp < 1e-8 and feas < 1e-8
    if kind in ("target", "mpc_pull", "mpc_tight"):
        assert n_active_seen > 0


def test_proxsuite_agrees(lib_d):
    rng = np.random.default_rng(7)
    solver = lib_d.new_solver()
    for case in range(20):
        nv = (12, 60, 120)[case % 3]
        H, g, mu, fmax = random_case(rng, nv, KINDS[case % len(KINDS)])
        z_ref = proxsuite_solve(H, g, mu, fmax)
        st, z, _ = solver.solve(H, g, mu, fmax, warm_start=False)
        assert st == cbuild.STATUS_SOLVED
        # proxsuite's eps_abs 1e-12 is on residuals; ~1e-9 N in z here.
        assert rel_err(z, z_ref) < 1e-6


def test_all_feet_at_vertex(lib_d):
    """Gradient pushes every force to pull: z = 0, 3 independent rows per foot."""
    rng = np.random.default_rng(3)
    solver = lib_d.new_solver()
    for nv in (12, 60, 120, 360):
        H, g, mu, fmax = random_case(rng, nv, "mpc")
        m = nv // 3
        zt = np.tile([0.0, 0.0, -50.0], m) + rng.normal(0, 2.0, nv)
        g = -H @ zt
        st, z, info = solver.solve(H, g, mu, fmax, warm_start=False)
        assert st == cbuild.STATUS_SOLVED, info
        z_ref = daqp_solve(H, g, mu, fmax)
        assert rel_err(z, z_ref) < 1e-6
        assert np.max(np.abs(z)) < 1e-9
        assert info["n_active"] == nv
        lam = solver.get_dual(m)
        stat, lneg, comp, feas = kkt_errors(H, g, mu, fmax, z, lam)
        assert stat < 1e-8 and lneg == 0.0 and comp < 1e-8 and feas < 1e-8
        # Warm start with every row of every foot (dependent rows): same answer.
        solver.set_active(np.arange(6 * m))
        st, z2, info2 = solver.solve(H, g, mu, fmax, warm_start=True)
        assert st == cbuild.STATUS_SOLVED
        assert np.max(np.abs(z2)) < 1e-9


def test_warm_start_saves_iterations_along_trajectory(lib_d):
    """Consecutive, slightly different problems: warm uses fewer iterations."""
    rng = np.random.default_rng(11)
    solver_w = lib_d.new_solver()
    solver_c = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 60, "mpc_tight")
    it_w = it_c = 0
    for tick in range(40):
        Ht = H * (1 + 0.01 * math.sin(0.3 * tick))
        gt = g * (1 + 0.05 * math.sin(0.2 * tick)) + 0.02 * np.abs(g).max() * math.cos(tick)
        st_w, z_w, info_w = solver_w.solve(Ht, gt, mu, fmax, warm_start=True)
        st_c, z_c, info_c = solver_c.solve(Ht, gt, mu, fmax, warm_start=False)
        assert st_w == st_c == cbuild.STATUS_SOLVED
        assert rel_err(z_w, z_c) < 1e-9
        it_w += info_w["iterations"]
        it_c += info_c["iterations"]
    assert it_c > 0
    assert it_w < it_c


def test_set_get_active_roundtrip(lib_d):
    solver = lib_d.new_solver()
    assert solver.set_active([5, 5, -1, 3, 6 * (NV_MAX // 3), 0]) == 3
    assert list(solver.get_active()) == [5, 3, 0]
    # A bad guess (rows that are not active) still gives the right answer.
    rng = np.random.default_rng(5)
    H, g, mu, fmax = random_case(rng, 60, "target")
    z_ref = daqp_solve(H, g, mu, fmax)
    for guess in (np.arange(0, 120, 7), np.arange(120), rng.permutation(120)[:40]):
        solver.set_active(guess)
        st, z, _ = solver.solve(H, g, mu, fmax, warm_start=True)
        assert st == cbuild.STATUS_SOLVED
        assert rel_err(z, z_ref) < 1e-6


def test_reuse_factor(lib_d):
    rng = np.random.default_rng(8)
    solver = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 60, "mpc_tight")
    solver.solve(H, g, mu, fmax)
    g2 = g * 1.1
    st, z, _ = solver.solve(H, g2, mu, fmax, reuse_factor=True)
    assert st == cbuild.STATUS_SOLVED
    assert rel_err(z, daqp_solve(H, g2, mu, fmax)) < 1e-6
    # Not reused when m changed: a fresh factor is made.
    H3, g3, mu3, fmax3 = random_case(rng, 12, "mpc")
    st, z, _ = solver.solve(H3, g3, mu3, fmax3, reuse_factor=True)
    assert st == cbuild.STATUS_SOLVED
    assert rel_err(z, daqp_solve(H3, g3, mu3, fmax3)) < 1e-6


def test_compute_residuals_off(lib_d):
    rng = np.random.default_rng(9)
    solver = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 60, "target")
    st, z, info = solver.solve(H, g, mu, fmax, compute_residuals=False, warm_start=False)
    assert st == cbuild.STATUS_SOLVED
    assert info["dual_residual"] == -1.0
    obj = 0.5 * z @ H @ z + g @ z
    assert abs(info["objective"] - obj) < 1e-9 * max(1.0, abs(obj))
    st, _, _ = solver.solve(H, g, mu, fmax, use_null_settings=True)
    assert st == cbuild.STATUS_SOLVED


def test_max_iter(lib_d):
    rng = np.random.default_rng(4)
    solver = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 60, "target")
    st, z, info = solver.solve(H, g, mu, fmax, warm_start=False)
    assert info["iterations"] > 2
    for budget in (0, 1, 2):
        st, z, info = solver.solve(H, g, mu, fmax, max_iter=budget, warm_start=False)
        assert st == cbuild.STATUS_MAX_ITER
        assert info["iterations"] == budget
        assert np.all(np.isfinite(z))
    # The budget-limited active set is a valid warm start.
    st, z, info = solver.solve(H, g, mu, fmax, warm_start=True)
    assert st == cbuild.STATUS_SOLVED
    assert rel_err(z, daqp_solve(H, g, mu, fmax)) < 1e-6


def test_invalid_input(lib_d):
    rng = np.random.default_rng(2)
    solver = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 12, "mpc")
    bad_H = H.copy()
    bad_H[0, 3] = np.nan
    inf_H = H.copy()
    inf_H[2, 2] = np.inf
    bad_g = g.copy()
    bad_g[4] = np.inf
    cases = [
        dict(H=bad_H), dict(H=inf_H), dict(g=bad_g), dict(mu=0.0), dict(mu=-1.0),
        dict(mu=np.nan), dict(mu=np.inf), dict(fmax=np.r_[fmax[:-1], 0.0]),
        dict(fmax=np.r_[fmax[:-1], np.nan]), dict(fmax=np.r_[np.inf, fmax[1:]]),
    ]
    for c in cases:
        args = dict(H=H, g=g, mu=mu, fmax=fmax)
        args.update(c)
        st, z, info = solver.solve(args["H"], args["g"], args["mu"], args["fmax"])
        assert st == cbuild.STATUS_INVALID_INPUT, c
        assert info["status"] == st
        assert np.all(z == 0.0)
    # m out of range: rejected, z not written (its length is unknown).
    for m in (0, -1, NV_MAX // 3 + 1):
        nv = 3 * max(m, 0)
        st, z, info = solver.solve(np.eye(nv), np.zeros(nv), 0.4, np.ones(max(m, 0)), m=m)
        assert st == cbuild.STATUS_INVALID_INPUT
        assert info["status"] == st
    # Not positive definite: numerical error, z = 0.
    st, z, info = solver.solve(-H, g, mu, fmax)
    assert st == cbuild.STATUS_NUMERICAL_ERROR
    assert np.all(z == 0.0)
    # And the solver still works afterwards.
    st, z, info = solver.solve(H, g, mu, fmax)
    assert st == cbuild.STATUS_SOLVED
    msg = lib_d.lib.mpcg_exact_status_message(st)
    assert msg == b"solved"
    assert lib_d.lib.mpcg_exact_status_message(99) == b"unknown status"


def test_float_build_matches_double(lib_d, lib_f):
    rng = np.random.default_rng(12)
    sd = lib_d.new_solver()
    sf = lib_f.new_solver()
    worst = 0.0
    for case in range(60):
        nv = (12, 60, 120)[case % 3]
        H, g, mu, fmax = random_case(rng, nv, KINDS[case % len(KINDS)])
        st_d, z_d, _ = sd.solve(H, g, mu, fmax, warm_start=False)
        st_f, z_f, info_f = sf.solve(H, g, mu, fmax, warm_start=False)
        assert st_d == cbuild.STATUS_SOLVED
        assert st_f == cbuild.STATUS_SOLVED, info_f
        worst = max(worst, rel_err(z_f, z_d))
        # Warm start in float too.
        st_f2, z_f2, _ = sf.solve(H, g, mu, fmax, warm_start=True)
        assert st_f2 == cbuild.STATUS_SOLVED
        worst = max(worst, rel_err(z_f2, z_d))
    _note("float vs double rel err", worst)
    assert worst < 1e-3


def test_lower_triangle_ignored(lib_d):
    rng = np.random.default_rng(13)
    solver = lib_d.new_solver()
    H, g, mu, fmax = random_case(rng, 60, "mpc_tight")
    st, z, _ = solver.solve(H, g, mu, fmax, warm_start=False)
    Hg = H.copy()
    Hg[np.tril_indices(60, -1)] = rng.normal(0, 1e3, 60 * 59 // 2)
    st2, z2, info2 = solver.solve(Hg, g, mu, fmax, warm_start=False, compute_residuals=False)
    assert st == st2 == cbuild.STATUS_SOLVED
    assert np.array_equal(z, z2)


@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_c_unit_test_program(use_float):
    """tests/c/test_exact.c builds under the strict flags and passes."""
    res = cbuild.run_c_program([cbuild.REPO / "tests" / "c" / "test_exact.c", cbuild.CSRC / "mpcg_exact.c",
                                cbuild.CSRC / "mpcg_linalg.c"], name=f"test_exact_{'f' if use_float else 'd'}",
                               defines={"MPCG_USE_FLOAT": None} if use_float else {}, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "0 failures" in res.stdout


#: Bound of each statistic noted by the tests above (key prefix -> worst allowed).
STAT_BOUNDS = {"cold rel err": 1e-6, "warm rel err": 1e-6, "kkt stationarity": 1e-8,
               "kkt complementarity": 1e-8, "kkt feasibility": 1e-8, "float vs double rel err": 1e-3}


def test_report_stats(lib_d):
    """The worst errors the tests above saw are finite and within their bounds (printed with
    -s); run alone, it first solves the nv = 60 MPC cases itself."""
    if not any(k.startswith("cold rel err") for k in STATS):
        test_random_against_reference(lib_d, 60, "mpc")
    assert any(k.startswith("kkt stationarity") for k in STATS), STATS
    for k in sorted(STATS):
        print(f"{k}: {STATS[k]:.3e}")
        bound = next(b for prefix, b in STAT_BOUNDS.items() if k.startswith(prefix))
        assert math.isfinite(STATS[k]) and 0.0 <= STATS[k] <= bound, (k, STATS[k], bound)
