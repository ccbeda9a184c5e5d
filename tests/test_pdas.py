"""The exact solver's primal-dual active-set (PDAS) phase (``ProblemSpec.exact_pdas_at``,
mpcg_exact.h): the same forces as the dual active-set loop alone (``exact_pdas_at = 0``) on
problems where it runs (random hard cases, cold, every one binding; recorded closed-loop
sets with large active sets, warm), in double and float, at N = 10 and 16 (where some
phases hit their iteration cap and hand their best active set to the dual loop), with the
restricted problems factored stage-wise, densely (``exact_pdas_dense``) or by size; fewer
iterations where the active set is large, also where a warm start's rounds grow it (the
go1 trot at 2.5 m/s); no workspace when it is off; and the PDAS-heavy sets under ASan +
UBSan with the -O2 build's bits, and under valgrind."""
from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from mpcgen import build, codegen, spec_for_robot
from mpcgen.binding import Solver
from mpcgen.bench import hard_sets
from mpcgen.problem import DEFAULT_PDAS_AT, DEFAULT_PDAS_DENSE
from specs import std_spec
import cbuild

#: (exact_pdas_at, exact_pdas_dense) by name: the dual loop alone; the defaults; the phase
#: whenever a row binds; the phase with every iteration on the Riccati factor; and with every
#: iteration on the dense one ("all": 12 N unknowns).
VARIANTS = {"dual": (0, None), "default": (None, None), "eager": (1, None), "riccati": (None, 0),
            "dense": (None, "all")}


def _lib(spec, root) -> Solver:
    folder = codegen.generate(spec, root / spec.name)
    srcs = [s for s in build.problem_sources(folder) if not s.name.endswith("_qp_data.c")]
    lib = build.compile_shared(srcs, root / f"lib{spec.name}.so", include_dirs=[folder])
    return Solver(lib, spec)


def _sequences(spec, n_random: int):
    """(warm, problems): a recorded binding set in closed-loop order, and random hard cases."""
    rec, _, _ = hard_sets.load_hard(hard_sets.ALL_RECORDED["slippery_push"], spec.horizon)
    return [(True, rec[:200]), (False, hard_sets.random_hard_params(spec, n_random, seed=91))]


@pytest.mark.parametrize("horizon,scalar,n_random", [(10, "double", 80), (16, "double", 60), (10, "float", 60)])
def test_pdas_same_forces_as_the_dual_loop(horizon, scalar, n_random, tmp_path_factory):
    """Every variant gives the dual loop's forces; the Riccati and the dense restricted
    factors (the default mixes them by size) both run and differ only in rounding."""
    root = tmp_path_factory.mktemp("pdas")
    libs = {v: _lib(std_spec(horizon, scalar=scalar, exact_pdas_at=at,
                             exact_pdas_dense=12 * horizon if dense == "all" else dense), root)
            for v, (at, dense) in VARIANTS.items()}
    tol = 1e-9 if scalar == "double" else 0.05  # N; relative to max(1, |u|) in double
    others = [v for v in VARIANTS if v != "dual"]
    worst = {v: 0.0 for v in others}
    iters = {(v, warm): 0 for v in VARIANTS for warm in (True, False)}
    differ = capped = 0
    bits = 0.0  # largest difference between the Riccati-only and the dense-only phase
    for warm, problems in _sequences(libs["dual"].spec, n_random):
        for lib in libs.values():
            lib.reset()
        for p in problems:
            ref = libs["dual"].solve(p, warm_start=warm)
            assert ref.status == "solved"
            iters["dual", warm] += ref.iterations
            res = {}
            for v in others:
                r = res[v] = libs[v].solve(p, warm_start=warm)
                assert r.status == "solved", (v, warm, r)
                iters[v, warm] += r.iterations
                scale = 1.0 if scalar == "float" else max(1.0, float(np.abs(ref.u).max()))
                worst[v] = max(worst[v], float(np.abs(r.u - ref.u).max()) / scale)
            differ += res["eager"].iterations != ref.iterations
            capped += res["eager"].iterations > 30  # a phase at its cap went on in the dual loop
            bits = max(bits, float(np.abs(res["riccati"].u - res["dense"].u).max()))
    print(f"N = {horizon} {scalar}: max |u - u_dual_loop| {worst}, iterations {iters}, "
          f"eager phase changed the path of {differ} problems, {capped} went past the cap; "
          f"Riccati-only vs dense-only phase: max |du| {bits:.1e}")
    for v in others:
        assert worst[v] <= tol, v
    assert differ > n_random // 2  # the phase did run, on most problems
    assert bits > 0.0  # the two factors did run (different rounding), and agree (above)
    # random hard cases from scratch: far fewer iterations than the dual loop
    assert iters["default", False] < 0.6 * iters["dual", False]
    if horizon == 16:
        assert capped > 0  # the hand-over to the dual loop was exercised


def test_pdas_threshold_default_and_workspace(tmp_path):
    """The header's defaults are DEFAULT_PDAS_AT and DEFAULT_PDAS_DENSE, each generated config
    states its own (the dense limit 0 where the phase is off), and the phase's workspace, and
    the dense factor's within it (D^2 + 18 D reals at least, mpcg_exact.h), exist only when on."""
    text = (cbuild.CSRC / "mpcg_exact.h").read_text()
    assert int(re.search(r"#define MPCG_EXACT_PDAS_AT (\d+)", text).group(1)) == DEFAULT_PDAS_AT
    assert int(re.search(r"#define MPCG_EXACT_PDAS_DENSE_NY (\d+)", text).group(1)) == DEFAULT_PDAS_DENSE
    sizes = {}
    for at, dense in ((0, None), (None, None), (5, None), (None, 0), (None, 24)):
        spec = std_spec(10, exact_pdas_at=at, exact_pdas_dense=dense)
        folder = codegen.generate(spec, tmp_path / spec.name)
        headers = "".join(h.read_text() for h in sorted(folder.glob("*.h")))
        want = DEFAULT_PDAS_AT if at is None else at
        want_dense = 0 if at == 0 else (DEFAULT_PDAS_DENSE if dense is None else dense)
        assert re.search(rf"#define {spec.name.upper()}_EXACT_PDAS_AT {want}\b", headers)
        assert re.search(rf"#define {spec.name.upper()}_EXACT_PDAS_DENSE_NY {want_dense}\b", headers)
        srcs = [s for s in build.problem_sources(folder) if not s.name.endswith("_qp_data.c")]
        sizes[at, dense] = Solver(build.compile_shared(srcs, tmp_path / f"lib{spec.name}.so",
                                                       include_dirs=[folder]), spec)._ws._length_
    print("workspace bytes by (threshold, dense limit):", sizes)
    assert sizes[None, None] == sizes[5, None] > sizes[0, None] + 30_000  # restricted Hessian, rows, P_t
    for d in (DEFAULT_PDAS_DENSE, 24):
        assert sizes[None, None if d == DEFAULT_PDAS_DENSE else d] >= sizes[None, 0] + 8 * (d * d + 18 * d)


def test_pdas_takes_large_warm_sets_from_the_rounds(tmp_path):
    """go1 trot at 2.5 m/s, warm, in closed-loop order: ticks whose set grows in the warm
    start's rounds to 32-50 rows. The rounds stop at the threshold and the phase takes the
    set (mpcg_exact.h), so on the ticks that end with >= 32 active rows the phase uses well
    under the dual loop's iterations (one per row), never more on any of them, with the
    same forces. Without the hand-over the rounds paid one solve per row up to the end (84 %
    of the dual loop's iterations on these ticks; 63 % with it)."""
    rec, _, _ = hard_sets.load_hard(hard_sets.ALL_RECORDED["go1_trot25"], 10)
    runs = {}
    for at in (0, None):
        spec = spec_for_robot("go1", horizon=10, dt=hard_sets.DT_MPC, exact_pdas_at=at,
                              name="g1_n10" + ("_p0" if at == 0 else ""))
        lib = _lib(spec, tmp_path)
        lib.reset()
        runs[at] = [lib.solve(p, warm_start=True) for p in rec]
    large = [i for i, r in enumerate(runs[0]) if r.n_active >= DEFAULT_PDAS_AT]
    it_dual = sum(runs[0][i].iterations for i in large)
    it_pdas = sum(runs[None][i].iterations for i in large)
    worst = max(float(np.abs(a.u - b.u).max()) / max(1.0, float(np.abs(a.u).max()))
                for a, b in zip(runs[0], runs[None]))
    print(f"{len(large)} ticks with >= {DEFAULT_PDAS_AT} rows: {it_dual} iterations (dual loop) vs "
          f"{it_pdas} (phase); max relative |du| {worst:.1e}")
    assert all(r.status == "solved" for rs in runs.values() for r in rs)
    assert len(large) >= 10
    assert worst <= 1e-9
    assert it_pdas <= 0.7 * it_dual
    assert all(runs[None][i].iterations <= runs[0][i].iterations for i in large)


@pytest.mark.parametrize("set_name,robot,horizon,count", [("random_hard", "mini_cheetah", 10, 60),
                                                          ("random_hard", "mini_cheetah", 16, 30),
                                                          ("go1_trot25", "go1", 10, None)])
def test_pdas_sets_under_sanitizers(set_name, robot, horizon, count, tmp_path):
    """The bench harness built with ASan + UBSan (the first finding is fatal) on the problems
    that live in the PDAS phase: random hard cases from scratch (both restricted factors; at
    N = 16 phases that reach their cap and hand over to the dual loop) and the go1 trot at
    2.5 m/s warm-started in sequence (warm rounds handing large sets over). Every update
    runs clean, with the iterations and the forces of the -O2 build bit for bit; the -O2 build
    is clean under valgrind memcheck too."""
    from mpcgen.bench import harness
    from mpcgen.bench.sets import problem_folder

    spec = hard_sets.spec_for(robot, horizon)
    if set_name == "random_hard":
        params, mode = hard_sets.random_hard_params(spec, count, seed=77), "cold"
    else:
        params, mode = hard_sets.load_hard(hard_sets.HARD_BY_NAME[set_name], horizon)[0], "seq"
    binaries = {opt: harness.compile_harness(spec, problem_folder(spec), opt) for opt in ("sanitize", "O2")}
    runs = {opt: harness.run_harness(b, params, reps=1, mode=mode, nu=12 * horizon) for opt, b in binaries.items()}
    san, o2 = runs["sanitize"], runs["O2"]
    assert (san.status == 0).all()
    assert (san.n_active >= DEFAULT_PDAS_AT).sum() >= 5  # the phase's sizes were reached
    np.testing.assert_array_equal(san.iterations, o2.iterations)
    np.testing.assert_array_equal(san.u, o2.u)
    # and the -O2 build under valgrind memcheck (reads of uninitialised memory, which ASan
    # does not see), on the first cases
    pfile = tmp_path / "params.bin"
    np.ascontiguousarray(params[:40], dtype=np.float64).tofile(pfile)
    res = subprocess.run(["valgrind", "-q", "--error-exitcode=9", str(binaries["O2"]), str(pfile), "1", mode],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
