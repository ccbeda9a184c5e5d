"""The emitted QP data: C vs CasADi vs an independent numpy build; condensed vs sparse."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import npqp
from mpcgen import cases, condense, reference
from mpcgen.cfunc import CasadiFunctions
from specs import std_spec
from mpcgen.problem import Discretization, FeetMode, ProblemSpec


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    finite = np.isfinite(b)
    assert np.array_equal(np.isfinite(a), finite)
    return float(np.max(np.abs(a[finite] - b[finite])) / max(1e-300, np.max(np.abs(b[finite]))))


def with_qp_export(spec: ProblemSpec) -> ProblemSpec:
    """``spec`` with the full-QP export file (``*_qp_data.c``), under its own name."""
    return dataclasses.replace(spec, name=spec.name + "_qpx", export_full_qp=True)


SPECS = [with_qp_export(s) for s in (std_spec(10), std_spec(5, discretization="euler"), std_spec(16, feet="per_step"))]


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_c_equals_casadi_and_numpy(spec, problem_builder):
    _, lib = problem_builder(spec)
    cf = CasadiFunctions(lib, spec)
    qp = condense.condensed_qp(spec)
    naive = condense.condensed_qp_naive(spec)
    rng = np.random.default_rng(spec.horizon)
    n_cases = 200 if spec.horizon == 10 else 70
    worst = {"casadi": 0.0, "numpy": 0.0, "naive": 0.0}
    for _ in range(n_cases):
        case = cases.random_case(rng, horizon=spec.horizon, discretization=spec.discretization.value,
                                 per_step_feet=spec.feet is FeetMode.PER_STEP)
        p = case.params(spec)
        c_out = cf.dense("qp", p)
        ca_out = [np.array(o.full()).squeeze() for o in qp(p)]
        for c, r in zip(c_out, ca_out):
            worst["casadi"] = max(worst["casadi"], rel_err(c.reshape(r.shape), r))
        np_out = npqp.build_qp(case.values, spec.horizon, case.dt, spec.discretization.value)
        for c, r in zip(c_out, np_out):
            worst["numpy"] = max(worst["numpy"], rel_err(c.reshape(r.shape), r))
        nv_out = [np.array(o.full()).squeeze() for o in naive(p)]
        worst["naive"] = max(worst["naive"], rel_err(ca_out[0], nv_out[0]), rel_err(ca_out[1], nv_out[1]))
    assert worst["casadi"] <= 1e-12, worst
    assert worst["numpy"] <= 1e-10, worst
    assert worst["naive"] <= 1e-12, worst


@pytest.mark.parametrize("spec", SPECS[:2], ids=lambda s: s.name)
def test_model_function_c_equals_casadi(spec, problem_builder):
    _, lib = problem_builder(spec)
    cf = CasadiFunctions(lib, spec)
    f = condense.model_function(spec)
    rng = np.random.default_rng(3)
    for _ in range(50):
        p = cases.random_case(rng, horizon=spec.horizon).params(spec)
        for c, r in zip(cf.call("model", p), f(p)):
            assert rel_err(c, np.array(r.full()).ravel(order="F")) <= 1e-12


def test_full_qp_export_only_on_request(tmp_path):
    """The update never needs *_qp_data.c: it is emitted (and its functions declared) only
    when the spec asks; the default folder builds and solves without it."""
    from mpcgen import build, codegen
    from mpcgen.binding import Solver

    plain = std_spec(5)
    folder = codegen.generate(plain, tmp_path / "plain")
    assert not list(folder.glob("*_qp_data.c"))
    headers = "".join(h.read_text() for h in folder.glob("*.h"))
    assert f"{plain.name}_qp(" not in headers and f"{plain.name}_sparse_qp(" not in headers
    assert not (folder / f"{plain.name}_qp_data.h").exists()
    lib = build.compile_shared(build.problem_sources(folder), tmp_path / "libplain.so", include_dirs=[folder])
    p = cases.random_case(np.random.default_rng(1), horizon=5, kind="standing").params(plain)
    assert Solver(lib, plain).solve(p).status == "solved"
    full = with_qp_export(plain)
    folder = codegen.generate(full, tmp_path / "full")
    assert (folder / f"{full.name}_qp_data.c").exists()
    assert f"{full.name}_sparse_qp(" in (folder / f"{full.name}_qp_data.h").read_text()
    assert f"{full.name}_sparse_qp(" not in (folder / f"{full.name}.h").read_text()


def test_power_factors_reproduce_discrete_powers():
    """A_d^k B_d = P1 + (k + c0) P2, the identity the structured C condensing uses."""
    rng = np.random.default_rng(4)
    for disc in Discretization:
        spec = ProblemSpec(name="pf", horizon=8, discretization=disc)
        f = condense.model_function(spec)
        c0 = 0.5 if disc is Discretization.ZOH else 0.0
        for _ in range(10):
            out = dict(zip(condense.MODEL_OUTPUTS, (np.array(o.full()) for o in f(cases.random_case(rng, horizon=8).params(spec)))))
            for k in range(8):
                lhs = np.linalg.matrix_power(out["A_d"], k) @ out["B_d"]
                rhs = out["P1"] + (k + c0) * out["P2"]
                assert np.max(np.abs(lhs - rhs)) <= 1e-12 * np.max(np.abs(lhs))


def test_zoh_closed_form_matches_expm():
    rng = np.random.default_rng(5)
    spec = ProblemSpec(name="zx", horizon=3)
    f = condense.model_function(spec)
    for _ in range(20):
        case = cases.random_case(rng, horizon=3)
        out = dict(zip(condense.MODEL_OUTPUTS, (np.array(o.full()) for o in f(case.params(spec)))))
        _, _, yaw = npqp.rpy_from_quat(case.values["quaternion"])
        a_c, b_c = npqp.continuous(yaw, case.values["inertia"], case.values["mass"][0], case.values["feet"])
        a_d, b_d = npqp.discretize(a_c, b_c, case.dt, "zoh")
        assert np.max(np.abs(out["A_d"] - a_d)) <= 1e-13
        assert np.max(np.abs(out["B_d"] - b_d)) <= 1e-13 * np.max(np.abs(b_d))


def test_condensed_and_sparse_have_the_same_optimum():
    rng = np.random.default_rng(6)
    worst = 0.0
    for i in range(100):
        n = (5, 10)[i % 2]
        spec = ProblemSpec(name="cs", horizon=n)
        case = cases.random_case(rng, horizon=n)
        p = case.params(spec)
        h, g, a, lba, uba = (np.array(o.full()) for o in condense.condensed_qp(spec)(p))
        u_c = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "proxqp")
        ps, qs, as_, ls, us = condense.sparse_qp(spec)(p)
        w = reference.solve(np.array(ps.full()), np.array(qs.full()).ravel(), np.array(as_.full()),
                            np.array(ls.full()).ravel(), np.array(us.full()).ravel(), "proxqp")
        assert u_c.success and w.success
        u_s = w.x[condense.sparse_u_indices(spec)]
        worst = max(worst, np.max(np.abs(u_c.x - u_s)) / max(1.0, np.max(np.abs(u_c.x))))
    assert worst <= 1e-6, worst


def _standing_case(alpha: float, contacts: np.ndarray, horizon: int = 10) -> cases.Case:
    rng = np.random.default_rng(0)
    c = cases.random_case(rng, horizon=horizon, kind="standing", mit=True)
    v = dict(c.values)
    v["position"] = np.array([0.0, 0.0, 0.29])
    v["velocity"] = np.zeros(3)
    v["angular_velocity"] = np.zeros(3)
    v["quaternion"] = np.array([1.0, 0, 0, 0])
    v["feet"] = np.array([[0.19, -0.11, -0.29], [0.19, 0.11, -0.29], [-0.19, -0.11, -0.29], [-0.19, 0.11, -0.29]])
    ref = np.zeros((horizon, 12))
    ref[:, 5] = 0.29
    v["reference"] = ref
    v["contacts"] = contacts.astype(float)
    v["alpha"] = np.array([alpha])
    return cases.Case(horizon=horizon, dt=0.026, discretization=Discretization.ZOH, values=v)


def test_standing_forces_tend_to_weight():
    spec = ProblemSpec(name="st", horizon=10)
    mg = 9.0 * 9.81
    sums = []
    for alpha in (4e-5, 1e-7, 1e-10):
        case = _standing_case(alpha, np.ones((10, 4)))
        h, g, a, lba, uba = (np.array(o.full()) for o in condense.condensed_qp(spec)(case.params(spec)))
        sol = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "proxqp")
        sums.append(sol.x.reshape(10, 4, 3)[0, :, 2].sum())
    assert abs(sums[-1] - mg) <= 1e-3 * mg, sums
    assert abs(sums[0] - mg) > 1e-3 * mg  # alpha = 4e-5 is not small here (FORMULATION.md)


def test_trot_swing_feet_get_zero_force():
    from mpcgen.gait import GAITS
    spec = ProblemSpec(name="tr", horizon=10)
    table = GAITS["trotting"].table(10, 3)
    case = _standing_case(4e-5, table)
    h, g, a, lba, uba = (np.array(o.full()) for o in condense.condensed_qp(spec)(case.params(spec)))
    full = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "daqp")
    f_full = full.x.reshape(10, 4, 3)
    assert np.max(np.abs(f_full[table == 0])) <= 1e-9  # the bounds force swing feet to zero
    # MIT's reduction (swing variables removed) gives the same optimum with exact zeros.
    h_r, g_r, keep = reference.reduce_swing(h, g.ravel(), table)
    rows = [5 * (k // 3) + r for k in keep[::3] for r in range(5)]
    red = reference.solve(h_r, g_r, a[np.ix_(rows, keep)], lba.ravel()[rows], uba.ravel()[rows], "daqp")
    u = np.zeros(120)
    u[keep] = red.x
    f = u.reshape(10, 4, 3)
    assert np.all(f[table == 0] == 0.0)
    assert np.max(np.abs(f - f_full)) <= 1e-7
    assert np.all(f[table == 1][:, 2] > 1.0)
