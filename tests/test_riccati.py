"""The stage-wise (Riccati) factorisation of the reduced Hessian against the dense one:
same H, same forces, any horizon (N = 50 included, where the dense path is O(N^3))."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mpcgen import build, cases, codegen
from mpcgen.binding import Solver
from mpcgen.problem import FeetMode, ProblemSpec
from specs import std_spec

KINDS = ("standing", "trotting", "bounding", "pronking", "galloping", "random", "flight")


def _update_lib(spec: ProblemSpec, root) -> Solver:
    """The MPC update alone (no CasADi full-QP file, whose compile takes minutes at N = 50)."""
    folder = codegen.generate(spec, root / spec.name)
    srcs = [s for s in build.problem_sources(folder) if not s.name.endswith("_qp_data.c")]
    lib = build.compile_shared(srcs, root / f"lib{spec.name}.so", include_dirs=[folder])
    return Solver(lib, spec)


@pytest.mark.parametrize("horizon,kw,n_cases,tol", [
    (5, {"discretization": "euler"}, 80, 1e-9),
    (10, {}, 150, 1e-9),
    (16, {"feet": "per_step"}, 80, 1e-9),
    (30, {}, 60, 1e-9),
    (50, {}, 40, 1e-8),
    (10, {"scalar": "float"}, 80, 2e-3),
])
def test_riccati_equals_dense(horizon, kw, n_cases, tol, tmp_path_factory):
    root = tmp_path_factory.mktemp("ric")
    # the GI path alone (no PDAS phase, which the dense build lacks): the same iterations;
    # tests/test_pdas.py compares the PDAS phase with it
    spec_r = std_spec(horizon, factorization="riccati", exact_pdas_at=0, **kw)
    spec_d = std_spec(horizon, factorization="dense", **kw)
    assert spec_r.factorization.value == "riccati" and spec_d.factorization.value == "dense"
    ric, dense = _update_lib(spec_r, root), _update_lib(spec_d, root)
    rng = np.random.default_rng(300 + horizon)
    worst_u = worst_h = 0.0
    iters = [0, 0]
    for i in range(n_cases):
        case = cases.random_case(rng, horizon=horizon, kind=KINDS[i % len(KINDS)],
                                 discretization=spec_r.discretization.value,
                                 per_step_feet=spec_r.feet is FeetMode.PER_STEP)
        p = case.params(spec_r)
        a, b = ric.solve(p, warm_start=False), dense.solve(p, warm_start=False)
        assert a.status == b.status == "solved"
        worst_u = max(worst_u, float(np.abs(a.u - b.u).max() / max(1.0, np.abs(b.u).max())))
        iters[0] += a.iterations
        iters[1] += b.iterations
        if i % 10 == 0:  # the H the stage-wise solver works with (H e_j products) vs the dense build
            _, feet_r, h_r, g_r = ric.build_qp(p)
            _, feet_d, h_d, g_d = dense.build_qp(p)
            assert np.array_equal(feet_r, feet_d)
            if h_d.size:
                worst_h = max(worst_h, float(np.abs(h_r - h_d).max() / np.abs(h_d).max()))
                assert np.abs(g_r - g_d).max() <= 1e-12 * max(1.0, np.abs(g_d).max())
    print(f"{spec_r.name}: {n_cases} cases, max rel U difference riccati vs dense {worst_u:.1e}, "
          f"H {worst_h:.1e}, iterations {iters[0]} vs {iters[1]}")
    assert worst_u <= tol
    assert worst_h <= (1e-5 if spec_r.scalar.value == "float" else 1e-13)
    assert iters[0] == iters[1]  # the same active-set path, only H^-1 computed differently


def test_overflow_is_invalid_input_on_both_paths(tmp_path_factory):
    """Finite parameters whose model data overflow (2 alpha = inf) are invalid input with
    zero forces on the stage-wise path, as they are on the dense one (non-finite H)."""
    root = tmp_path_factory.mktemp("ovf")
    spec = std_spec(10)
    ric = _update_lib(spec, root)
    dense = _update_lib(std_spec(10, factorization="dense"), root)
    case = cases.random_case(np.random.default_rng(5), horizon=10, kind="trotting")
    p = case.params(spec)
    off = spec.layout.offsets()["alpha"][0]
    p[off] = 1.5e308
    for s in (ric, dense):
        res = s.solve(p, warm_start=False)
        assert res.status == "invalid_input", s.spec.name
        assert np.all(res.u == 0.0)
    p[off] = 4e-5
    assert ric.solve(p).status == dense.solve(p).status == "solved"  # and both recover


def test_admm_is_always_dense(tmp_path):
    from mpcgen import cli

    assert std_spec(10, solver="admm").factorization.value == "dense"
    assert std_spec(10, solver="admm", factorization="riccati").factorization.value == "dense"
    assert dataclasses.replace(std_spec(10), solver="admm").factorization.value == "dense"
    with pytest.raises(SystemExit, match="exact solver"):
        cli.main(["generate", "--solver", "admm", "--factorization", "riccati", "--out", str(tmp_path / "x")])


def test_generated_riccati_problem_has_no_dense_hessian(tmp_path):
    """A stage-wise problem never forms H: no nv x nv array in its workspace, no Cholesky.
    (Without the PDAS phase, whose O(N) workspace tests/test_pdas.py sizes.)"""
    spec = std_spec(10, exact_pdas_at=0)
    folder = codegen.generate(spec, tmp_path / spec.name)
    header = (folder / f"{spec.name}.h").read_text()
    assert f"#define {spec.name.upper()}_EXACT_RICCATI 1" in header
    assert (folder / f"{spec.name}_riccati.c").exists()
    dense = codegen.generate(dataclasses.replace(spec, name="t10_dd", factorization="dense"), tmp_path / "t10_dd")
    assert not (dense / "t10_dd_riccati.c").exists()
    r, d = _update_lib(spec, tmp_path), _update_lib(dataclasses.replace(spec, name="t10_dd", factorization="dense"),
                                                      tmp_path)
    size = lambda s: int(getattr(s.lib, f"{s.spec.name}_workspace_size")())  # noqa: E731
    # the dense build holds H and its factor (2 nv_max^2 doubles) that the stage-wise one does not
    assert size(d) - size(r) >= 2 * 120 * 120 * 8 - 64 * 1024


def test_auto_factorization_by_horizon(tmp_path):
    """The default (auto) resolves by horizon when the spec is built: dense up to
    DENSE_MAX_HORIZON, stage-wise beyond; an explicit choice is kept at any horizon; the
    generated header and the CLI say which one was emitted."""
    from mpcgen import DENSE_MAX_HORIZON, Factorization, auto_factorization, cli

    short, long_ = DENSE_MAX_HORIZON, DENSE_MAX_HORIZON + 1
    assert auto_factorization(short) is Factorization.DENSE
    assert auto_factorization(long_) is Factorization.RICCATI
    for n, want in ((short, "dense"), (long_, "riccati")):
        for fact in (None, "auto", Factorization.AUTO):
            assert ProblemSpec(name="x", horizon=n, factorization=fact).factorization.value == want
        assert ProblemSpec(name="x", horizon=n, factorization="riccati").factorization is Factorization.RICCATI
        assert ProblemSpec(name="x", horizon=n, factorization="dense").factorization is Factorization.DENSE
    for n, has_riccati in ((short, False), (long_, True)):
        spec = ProblemSpec(name=f"auto_n{n}", horizon=n)
        folder = codegen.generate(spec, tmp_path / spec.name)
        header = (folder / f"{spec.name}.h").read_text()
        assert (f"#define {spec.name.upper()}_EXACT_RICCATI 1" in header) is has_riccati
        assert (folder / f"{spec.name}_riccati.c").exists() is has_riccati
    out = tmp_path / "cli"
    assert cli.main(["generate", "--horizon", str(short), "--out", str(out)]) == 0
    assert not (out / f"mini_cheetah_n{short}_riccati.c").exists()


@pytest.mark.parametrize("scalar,sanitize", [("double", False), ("float", False), ("double", True)],
                         ids=["double", "float", "double-asan-ubsan"])
def test_riccati_against_independent_dense_h(scalar, sanitize):
    """tests/c/test_riccati.c: multiply, factor and solve against a dense H built from the
    dynamics' unit responses, with the generated models' block-diagonal F and with a dense F
    (a path the generated models never take) and dense B, alpha down to MIT's 4e-5; once
    under ASan + UBSan."""
    import cbuild

    defines = {"MPCG_N": "4", "MPCG_N_FEET_SETS": "1", "MPCG_NX": "13", "MPCG_NU_STEP": "12"}
    if scalar == "float":
        defines["MPCG_USE_FLOAT"] = None
    san = ("-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g") if sanitize else ()
    cflags = (*cbuild.STRICT_FLAGS[:-1], *san) if sanitize else cbuild.STRICT_FLAGS
    res = cbuild.run_c_program([cbuild.REPO / "tests" / "c" / "test_riccati.c", cbuild.CSRC / "mpcg_riccati.c"],
                               name=f"test_riccati_{scalar}{'_san' if sanitize else ''}", defines=defines,
                               cflags=cflags, ldflags=(*san[1:2], "-lm"))
    print(res.stdout)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "runtime error" not in res.stderr
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("case") and " digest " not in ln]
    assert len(lines) == 40 and sum("dense F" in ln for ln in lines) == 20
    assert res.stdout.rstrip().endswith("ok (0 failed)")


def test_riccati_simd_dot_gives_the_plain_bits():
    """ric_dot12's two-lane SSE2 form (double builds on x86) and its plain C form
    (-DMPCG_NO_SIMD, and every other target) must round the same operations in the same
    order: the residuals of tests/c/test_riccati.c, printed exactly (%a), agree bit for bit."""
    import cbuild

    defines = {"MPCG_N": "4", "MPCG_N_FEET_SETS": "1", "MPCG_NX": "13", "MPCG_NU_STEP": "12"}
    digests = []
    for extra in ({}, {"MPCG_NO_SIMD": None}):
        res = cbuild.run_c_program([cbuild.REPO / "tests" / "c" / "test_riccati.c", cbuild.CSRC / "mpcg_riccati.c"],
                                   name=f"test_riccati_digest{'_plain' if extra else ''}", defines={**defines, **extra},
                                   cflags=cbuild.STRICT_FLAGS, ldflags=("-lm",))
        assert res.returncode == 0, res.stdout + res.stderr
        digests.append([ln for ln in res.stdout.splitlines() if " digest " in ln])
    assert len(digests[0]) == 40 and digests[0] == digests[1]
