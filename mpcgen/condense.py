"""The condensed and sparse QPs of the convex MPC as CasADi Functions of the flat
runtime parameter vector (FORMULATION.md)."""
from __future__ import annotations

import dataclasses
import functools

import casadi as ca

from . import dynamics
from .problem import NX, NU_STEP, N_LEGS, ROWS_PER_FOOT, FeetMode, ProblemSpec

Sym = ca.SX


@dataclasses.dataclass(frozen=True)
class SymbolicParams:
    """The runtime parameters as symbols, split by name."""

    p: Sym  # (n_params,)
    parts: dict[str, Sym]

    @classmethod
    def of(cls, spec: ProblemSpec) -> "SymbolicParams":
        p = Sym.sym("p", spec.layout.size)
        parts: dict[str, Sym] = {}
        for name, (off, shape) in spec.layout.offsets().items():
            size = 1
            for d in shape:
                size *= d
            flat = p[off : off + size]
            if len(shape) == 2:  # row-major (rows, cols)
                parts[name] = ca.reshape(flat, shape[1], shape[0]).T
            else:
                parts[name] = flat
        return cls(p, parts)

    def feet(self, spec: ProblemSpec, step: int) -> Sym:
        """Foot vectors (4 x 3, world) used at horizon step ``step``."""
        off, _ = spec.layout.offsets()["feet"]
        if spec.feet is FeetMode.PER_STEP:
            off += step * N_LEGS * 3
        return ca.reshape(self.p[off : off + N_LEGS * 3], 3, N_LEGS).T


@dataclasses.dataclass(frozen=True)
class Model:
    """x0, the discrete dynamics per step and the cost data, as symbols."""

    x0: Sym  # (13,)
    a_d: Sym  # (13, 13)
    b_d: tuple[Sym, ...]  # N (per-step feet) or 1 entries of (13, 12)
    p1: tuple[Sym, ...]  # like b_d: dt B_c
    p2: tuple[Sym, ...]  # like b_d: dt^2 A_c B_c; A_d^k B_d = P1 + (k + c0) P2
    q_diag: Sym  # (13,) state weights, last 0
    x_ref: tuple[Sym, ...]  # N entries of (13,), steps 1..N

    def b_at(self, step: int) -> Sym:
        return self.b_d[step] if len(self.b_d) > 1 else self.b_d[0]


def build_model(spec: ProblemSpec, sp: SymbolicParams) -> Model:
    """State, discrete (A_d, B_d) and cost data from the parameters."""
    prm = sp.parts
    roll, pitch, yaw = dynamics.quat_to_rpy(prm["quaternion"])
    gravity = prm["gravity"][0]
    x0 = ca.vertcat(roll, pitch, yaw, prm["position"], prm["angular_velocity"], prm["velocity"], -gravity)
    mass, dt = prm["mass"][0], prm["dt"][0]
    a_c = dynamics.continuous_a(yaw)
    b_list, p1_list, p2_list = [], [], []
    for step in range(spec.n_feet_sets):
        b_c = dynamics.continuous_b(yaw, prm["inertia"], mass, sp.feet(spec, step))
        dynamics.check_power_factors(a_c, b_c)
        a_d, b_d = dynamics.discretize(a_c, b_c, dt, spec.discretization)
        p1, p2 = dynamics.power_factors(a_c, b_c, dt)
        b_list.append(b_d)
        p1_list.append(p1)
        p2_list.append(p2)
    q_diag = ca.vertcat(prm["weights"], 0)
    ref = prm["reference"]
    x_ref = tuple(ca.vertcat(ref[i, :].T, 0) for i in range(spec.horizon))
    return Model(
        x0=x0, a_d=a_d, b_d=tuple(b_list), p1=tuple(p1_list), p2=tuple(p2_list), q_diag=q_diag, x_ref=x_ref
    )


def friction_block(mu: Sym) -> Sym:
    """The 5 x 3 friction-pyramid rows of one foot (MIT order)."""
    k = 1 / mu
    return ca.vertcat(
        ca.horzcat(k, 0, 1),
        ca.horzcat(-k, 0, 1),
        ca.horzcat(0, k, 1),
        ca.horzcat(0, -k, 1),
        ca.horzcat(0, 0, 1),
    )


def friction_constraints(spec: ProblemSpec, sp: SymbolicParams) -> tuple[Sym, Sym, Sym]:
    """Constraint matrix (20 N x 12 N, block diagonal), lower and upper bounds."""
    prm = sp.parts
    block = friction_block(prm["mu"][0])
    n_feet = spec.horizon * N_LEGS
    a = ca.diagcat(*([block] * n_feet))
    lba = Sym.zeros(spec.nc, 1)
    uba_rows = []
    for i in range(spec.horizon):
        for leg in range(N_LEGS):
            c = prm["contacts"][i, leg]
            uba_rows += [ca.inf] * (ROWS_PER_FOOT - 1) + [c * prm["f_max"][0]]
    return a, lba, ca.vertcat(*uba_rows)


MODEL_OUTPUTS = ("x0", "A_d", "B_d", "P1", "P2", "q", "x_ref")


@functools.lru_cache(maxsize=64)
def model_function(spec: ProblemSpec, name: str = "model") -> ca.Function:
    """``model(p) -> (x0, A_d, B_d, P1, P2, q, x_ref)``, dense, column-major in C: the small
    SX core every QP is built from.

    B_d, P1, P2 are 13 x 12 (fixed feet) or 13 x 12 N (per-step feet, step-major
    columns), with A_d^k B_d = P1 + (k + c0) P2; q holds the 13 state weights (last 0);
    x_ref is 13 x N (column i = target of step i + 1).
    """
    sp = SymbolicParams.of(spec)
    model = build_model(spec, sp)
    outs = [model.x0, model.a_d, ca.horzcat(*model.b_d), ca.horzcat(*model.p1), ca.horzcat(*model.p2),
            model.q_diag, ca.horzcat(*model.x_ref)]
    return ca.Function(name, [sp.p], [ca.densify(o) for o in outs], ["p"], list(MODEL_OUTPUTS))


def a_d_nonzeros(spec: ProblemSpec) -> list[tuple[int, int]]:
    """Structurally non-zero (row, col) entries of A_d, column-major order."""
    sp = SymbolicParams.of(spec)
    a_d = build_model(spec, sp).a_d
    sparsity = a_d.sparsity()
    return list(zip(sparsity.row(), sparsity.get_col()))


def check_stagewise_structure(spec: ProblemSpec) -> None:
    """The stage-wise factorisation (csrc/mpcg_riccati.c) relies on A_d restricted to the
    12 physical states being exactly [I F; 0 I] with F 6 x 6 ([roll, pitch, yaw, p] driven
    by [w, v]). Raise ValueError if the model does not have that structure."""
    sp = SymbolicParams.of(spec)
    model = build_model(spec, sp)
    a_d = model.a_d
    nz = set(a_d_nonzeros(spec))
    for r in range(12):
        if (r, r) not in nz or not (a_d[r, r].is_constant() and float(a_d[r, r]) == 1.0):
            raise ValueError(f"stage-wise factorisation needs A_d[{r},{r}] = 1")
    for r, c in nz:
        if r == 12 and c != 12:  # the gravity state must stay constant
            raise ValueError(f"stage-wise factorisation needs a constant gravity state; A_d[12,{c}] is non-zero")
        if r < 12 and c < 12 and r != c and not (r < 6 <= c):
            raise ValueError(f"stage-wise factorisation needs A_d = [I F; 0 I]; A_d[{r},{c}] is non-zero")
    for b in model.b_d:
        if any(int(r) == 12 for r in b.sparsity().row()):
            raise ValueError("stage-wise factorisation needs B_d's gravity row to be zero")


def power_factor_rows(spec: ProblemSpec) -> tuple[list[int], list[int]]:
    """Structurally non-zero rows of P1 and of P2 (union over columns and steps)."""
    sp = SymbolicParams.of(spec)
    model = build_model(spec, sp)

    def rows(mats: tuple[Sym, ...]) -> list[int]:
        out: set[int] = set()
        for m in mats:
            out.update(m.sparsity().row())
        return sorted(out)

    return rows(model.p1), rows(model.p2)


def prediction_matrices(spec: ProblemSpec, a_d: ca.MX, b_d: list[ca.MX]) -> tuple[ca.MX, ca.MX]:
    """A_qp (13 N x 13) and B_qp (13 N x 12 N): X = A_qp x0 + B_qp U."""
    n = spec.horizon
    powers = [ca.MX.eye(NX)]
    for _ in range(n):
        powers.append(ca.mtimes(powers[-1], a_d))
    a_qp = ca.vertcat(*powers[1:])
    rows = []
    for i in range(n):
        row = []
        for j in range(n):
            b_j = b_d[j] if len(b_d) > 1 else b_d[0]
            row.append(ca.mtimes(powers[i - j], b_j) if i >= j else ca.MX(NX, NU_STEP))
        rows.append(ca.horzcat(*row))
    return a_qp, ca.vertcat(*rows)


@functools.lru_cache(maxsize=64)
def constraints_function(spec: ProblemSpec, name: str = "constraints") -> ca.Function:
    """``constraints(p) -> (A, lba, uba)``: the friction pyramid and contact bounds."""
    sym = SymbolicParams.of(spec)
    return ca.Function(name, [sym.p], list(friction_constraints(spec, sym)), ["p"], ["A", "lba", "uba"])


def _qp_inputs(spec: ProblemSpec, p: ca.MX, model_name: str = "model"):
    x0, a_d, b_all, _, _, q, x_ref = model_function(spec, model_name)(p)
    b_d = [b_all[:, k * NU_STEP : (k + 1) * NU_STEP] for k in range(spec.n_feet_sets)]
    alpha = p[spec.layout.offsets()["alpha"][0]]
    a, lba, uba = constraints_function(spec, model_name.replace("model", "constraints"))(p)
    return x0, a_d, b_d, q, x_ref, alpha, (a, lba, uba)


def condensed_qp_naive(spec: ProblemSpec) -> ca.Function:
    """The condensed QP with dense products exactly as FORMULATION.md writes them:
    H = 2 (B_qp' S B_qp + alpha I), g = 2 B_qp' S (A_qp x0 - X_ref). For checking only."""
    p = ca.MX.sym("p", spec.layout.size)
    x0, a_d, b_d, q, x_ref, alpha, cons = _qp_inputs(spec, p)
    a_qp, b_qp = prediction_matrices(spec, a_d, b_d)
    sb = ca.mtimes(ca.diag(ca.repmat(q, spec.horizon, 1)), b_qp)
    h = 2 * (ca.mtimes(b_qp.T, sb) + alpha * ca.MX.eye(spec.nu))
    g = 2 * ca.mtimes(sb.T, ca.mtimes(a_qp, x0) - ca.vec(x_ref))
    return ca.Function("qp_naive", [p], [ca.densify(h), g, *cons], ["p"], ["H", "g", "A", "lba", "uba"])


@functools.lru_cache(maxsize=64)
def condensed_qp(spec: ProblemSpec, name: str = "qp") -> ca.Function:
    """``qp(p) -> (H, g, A, lba, uba)``: min 1/2 U'HU + g'U s.t. lba <= A U <= uba.

    Equal to H = 2 (B_qp' S B_qp + alpha I), g = 2 B_qp' S (A_qp x0 - X_ref), but built
    from the stage structure by backward recursion (no dense B_qp product):
    M_{N-1} = Q, M_j = Q + A' M_{j+1} A; H_ij = 2 (A^{j-i} B_i)' M_j B_j for i <= j;
    lam_{N-1} = Q e_N, lam_i = Q e_{i+1} + A' lam_{i+1}, g_i = 2 B_i' lam_i with
    e_k = A^k x0 - x_ref_k.
    """
    n = spec.horizon
    p = ca.MX.sym("p", spec.layout.size)
    x0, a_d, b_d, q, x_ref, alpha, cons = _qp_inputs(spec, p, name.replace("qp", "model"))
    q_mat = ca.diag(q)

    def b(j: int) -> ca.MX:
        return b_d[j] if len(b_d) > 1 else b_d[0]

    m = [None] * n
    m[n - 1] = q_mat
    for j in range(n - 2, -1, -1):
        m[j] = q_mat + ca.mtimes([a_d.T, m[j + 1], a_d])
    mb = [ca.mtimes(m[j], b(j)) for j in range(n)]
    # G[d][i] = A^d B_i
    g_blk: dict[tuple[int, int], ca.MX] = {}
    for i in range(n):
        g_blk[(0, i)] = b(i)
        for d in range(1, n - i):
            if len(b_d) == 1 and i > 0:
                g_blk[(d, i)] = g_blk[(d, 0)]
            else:
                g_blk[(d, i)] = ca.mtimes(a_d, g_blk[(d - 1, i)])
    eye = ca.MX.eye(NU_STEP)
    rows = []
    blocks: dict[tuple[int, int], ca.MX] = {}
    for i in range(n):
        for j in range(i, n):
            blk = 2 * ca.mtimes(g_blk[(j - i, i)].T, mb[j])
            if i == j:
                blk = blk + 2 * alpha * eye
            blocks[(i, j)] = blk
    for i in range(n):
        rows.append(ca.horzcat(*[blocks[(i, j)] if j >= i else blocks[(j, i)].T for j in range(n)]))
    h = ca.vertcat(*rows)
    x_free = []
    xk = x0
    for k in range(n):
        xk = ca.mtimes(a_d, xk)
        x_free.append(xk - x_ref[:, k])
    lam = [None] * n
    lam[n - 1] = q * x_free[n - 1]
    for i in range(n - 2, -1, -1):
        lam[i] = q * x_free[i] + ca.mtimes(a_d.T, lam[i + 1])
    g = ca.vertcat(*[2 * ca.mtimes(b(i).T, lam[i]) for i in range(n)])
    return ca.Function(name, [p], [h, g, *cons], ["p"], ["H", "g", "A", "lba", "uba"])


@functools.lru_cache(maxsize=64)
def sparse_qp(spec: ProblemSpec, name: str = "sparse_qp") -> ca.Function:
    """``sparse_qp(p) -> (P, q, A, lba, uba)`` over w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N].

    Cost 1/2 w'Pw + q'w equal to the condensed cost up to a constant; the first 13 N rows
    of A are the dynamics x_{k+1} - A_d x_k - B_d u_k = 0 (x_0 moved to the bounds), the
    rest the friction rows of every u_k.
    """
    n = spec.horizon
    p = ca.MX.sym("p", spec.layout.size)
    x0, a_d, b_d, q, x_ref, alpha, (a_fric, lba_f, uba_f) = _qp_inputs(spec, p, name.replace("sparse_qp", "model"))
    p_blocks, q_blocks = [], []
    for k in range(n):
        p_blocks += [2 * alpha * ca.MX.eye(NU_STEP), 2 * ca.diag(q)]
        q_blocks += [ca.MX(NU_STEP, 1), -2 * q * x_ref[:, k]]
    eye = ca.MX.eye(NX)
    zero_x = ca.MX(NX, NX)
    zero_u = ca.MX(NX, NU_STEP)
    dyn_rows = []
    for k in range(n):
        row = []
        for j in range(n):  # block column j holds [u_j, x_{j+1}]
            b_k = b_d[k] if len(b_d) > 1 else b_d[0]
            u_blk = -b_k if j == k else zero_u
            if j == k:
                x_blk = eye
            elif j == k - 1:
                x_blk = -a_d
            else:
                x_blk = zero_x
            row += [u_blk, x_blk]
        dyn_rows.append(ca.horzcat(*row))
    a_dyn = ca.vertcat(*dyn_rows)
    b_dyn = ca.vertcat(ca.mtimes(a_d, x0), ca.MX(NX * (n - 1), 1))
    # friction rows act on the u blocks only
    sel_rows = []
    rows_per_step = N_LEGS * ROWS_PER_FOOT
    for k in range(n):
        row = []
        for j in range(n):
            blk = a_fric[k * rows_per_step : (k + 1) * rows_per_step, k * NU_STEP : (k + 1) * NU_STEP]
            row += [blk if j == k else ca.MX(rows_per_step, NU_STEP), ca.MX(rows_per_step, NX)]
        sel_rows.append(ca.horzcat(*row))
    a_u = ca.vertcat(*sel_rows)
    return ca.Function(
        name, [p],
        [ca.diagcat(*p_blocks), ca.vertcat(*q_blocks), ca.vertcat(a_dyn, a_u),
         ca.vertcat(b_dyn, lba_f), ca.vertcat(b_dyn, uba_f)],
        ["p"], ["P", "q", "A", "lba", "uba"],
    )


def sparse_u_indices(spec: ProblemSpec) -> list[int]:
    """Positions of U = [u_0 .. u_{N-1}] inside the sparse variable vector w."""
    out: list[int] = []
    for k in range(spec.horizon):
        base = k * (NU_STEP + NX)
        out += list(range(base, base + NU_STEP))
    return out
