"""The exact solver with fewer stored rows of W = H^-1 N_A (``ProblemSpec.exact_w_rows``,
``mpcgen generate --exact-w-rows``; 0 is the least-RAM layout the Cortex-M builds use): the
same active-set path and the same forces as the default layout (every row stored), on a
recorded binding set and random hard cases, stage-wise (generated problems, double and
float) and dense (the C unit tests); and the workspace shrinks by what the header says."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mpcgen import build, codegen
from mpcgen.binding import Solver
from mpcgen.bench import hard_sets
from specs import std_spec
import cbuild

#: 0 stores no row (embedded builds); 7 stores some, so rows move between wa and solves.
W_ROWS = (0, 7)


def _spec(base, w_rows: int | None):
    if w_rows is None:
        return base
    return dataclasses.replace(base, name=f"{base.name}_w{w_rows}", exact_w_rows=w_rows)


def _lib(base, root, w_rows: int | None) -> Solver:
    spec = _spec(base, w_rows)
    folder = codegen.generate(spec, root / spec.name)
    srcs = [s for s in build.problem_sources(folder) if not s.name.endswith("_qp_data.c")]
    lib = build.compile_shared(srcs, root / f"lib{spec.name}.so", include_dirs=[folder])
    return Solver(lib, spec)


def _problems(spec) -> np.ndarray:
    """Mini Cheetah binding problems: 260 of the recorded slippery-push set (in order, so
    warm starts follow the closed loop) and 60 random hard cases (every one binds)."""
    params, _, _ = hard_sets.load_hard(hard_sets.ALL_RECORDED["slippery_push"], spec.horizon)
    return np.concatenate([params[:260], hard_sets.random_hard_params(spec, 60, seed=77)])


@pytest.mark.parametrize("scalar", ["double", "float"])
def test_w_rows_same_path_and_forces(scalar, tmp_path_factory):
    root = tmp_path_factory.mktemp("wrows")
    spec = std_spec(10, scalar=scalar)
    libs = {w: _lib(spec, root, w) for w in (None, *W_ROWS)}
    tol = 1e-9 if scalar == "double" else 0.05
    worst = {w: 0.0 for w in W_ROWS}
    iters = {w: 0 for w in (None, *W_ROWS)}
    active_max = 0
    for warm in (False, True):
        for p in _problems(spec):
            ref = libs[None].solve(p, warm_start=warm)
            iters[None] += ref.iterations
            active_max = max(active_max, ref.n_active)
            for w in W_ROWS:
                r = libs[w].solve(p, warm_start=warm)
                assert r.status == ref.status == "solved"
                iters[w] += r.iterations
                worst[w] = max(worst[w], float(np.abs(r.u - ref.u).max()))
    print(f"{spec.name}: iterations {iters}, max |u - u_default| {worst}, largest active set {active_max}")
    assert active_max > max(W_ROWS)  # rows beyond the stored ones were exercised
    for w in W_ROWS:
        assert worst[w] <= tol
        if scalar == "double":
            assert iters[w] == iters[None]  # the same active-set path


def test_w_rows_workspace_size(tmp_path):
    """sizeof(exact_work) drops by exactly W_ROWS x NV_MAX reals, as the header's formula says."""
    sizes = {}
    for w in (None, 0, 7):  # (without the PDAS phase's workspace: tests/test_pdas.py sizes it)
        spec = _spec(std_spec(10, exact_pdas_at=0), w)
        folder = codegen.generate(spec, tmp_path / spec.name)
        up = spec.name.upper()
        prog = tmp_path / f"size_{spec.name}.c"
        prog.write_text(f'#include "{spec.name}_internal.h"\n#include <stdio.h>\n'
                        f"int main(void) {{ printf(\"%lu %d %d %d %lu\\n\", "
                        f"(unsigned long)sizeof({spec.name}_exact_work), {up}_NV_MAX, {up}_EXACT_NACT_MAX, "
                        f"{up}_EXACT_W_ROWS, (unsigned long)sizeof(int *)); return 0; }}\n")
        res = cbuild.run_c_program([prog], name=f"wsize_{spec.name}", include_dirs=(folder,))
        assert res.returncode == 0, res.stderr
        size, nv, nact, w_rows, ptr = map(int, res.stdout.split())
        assert w_rows == (nact if w is None else w)
        sizes[w] = size
    real = 8
    # every row kept: W's rows and the warm start's `grows` flag (one int, padded or not)
    assert sizes[None] - sizes[0] - nact * nv * real in (0, ptr)
    assert sizes[7] - sizes[0] == 7 * nv * real
    # the formula in the header (stage-wise build): reals, ints, then the feet pointer
    unpadded = (nv * (nv + 1) // 2 + 9 * nv + 1) * real + (3 * nv + nv // 3 + 3) * 4
    assert sizes[0] == -(-unpadded // ptr) * ptr + ptr


@pytest.mark.parametrize("w_rows", W_ROWS)
@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_c_unit_test_program_w_rows(w_rows, use_float):
    """tests/c/test_exact.c (the dense build, warm starts, huge inputs) with fewer stored rows."""
    defines = {"MPCG_EXACT_W_ROWS": str(w_rows)}
    if use_float:
        defines["MPCG_USE_FLOAT"] = None
    res = cbuild.run_c_program([cbuild.REPO / "tests" / "c" / "test_exact.c", cbuild.CSRC / "mpcg_exact.c",
                                cbuild.CSRC / "mpcg_linalg.c"],
                               name=f"test_exact_w{w_rows}_{'f' if use_float else 'd'}", defines=defines,
                               timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "0 failures" in res.stdout


@pytest.mark.parametrize("bad", [-1, 121, True, 2.0])
def test_w_rows_out_of_range_is_refused(bad):
    with pytest.raises(ValueError, match="exact_w_rows"):
        dataclasses.replace(std_spec(10), exact_w_rows=bad)
