"""Issue 10, findings 1 and 2 (the C half): the exact solver's step search indexed row -1
on huge but finite states (segfault at -O2), and "solved" came back outside the
constraints (mu = 1e-200, inputs of 1e12). Reproduced here before the fix:

- tests/c/test_exact.c (``test_huge``) calls the solver directly with g up to 1e50 (no
  range check in between), under gcc ASan + UBSan, double and float;
- the fuzz targets' replay builds (tests/fuzz/replay_main.c) run the committed seeds and
  the reproducers (tests/fuzz/repro/: the issue's cases through ``_solve`` and through the
  runtime) under gcc ASan + UBSan and at -O2 without sanitizers, every invariant checked
  in C (tests/fuzz/fuzz_common.c);
- the issue's cases through the Python binding of an -O2 library, in a subprocess (a
  segfault must not take pytest down), with the status and the rejected field asserted;
- a hard random set (large velocity errors, tilts to 0.8 rad, mu 0.01-0.3, f_max near the
  weight share, few contacts; N = 10) on the exact and the ADMM build: `solved` never
  comes with a row violated beyond the stated tolerance or a non-finite residual.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cbuild
from mpcgen.binding import Solver
from mpcgen.cases import parse_case, quat_from_rpy
from mpcgen.problem import SolverKind
from specs import std_spec

REPO = Path(__file__).resolve().parents[1]
FUZZ = REPO / "tests" / "fuzz"
SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g")
MIT_SAMPLE = REPO / "tests" / "data" / "mit_reference_sample.json"
EXACT_TOL_PRIMAL = 1e-9   # MPCG_EXACT_TOL_PRIMAL_DEFAULT (double)
EPS = np.finfo(float).eps
ADMM_EPS_ABS = ADMM_EPS_REL = 1e-4  # mpcg_admm_default_settings


@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_exact_solver_huge_inputs_under_sanitizers(use_float):
    """test_exact.c (with test_huge: g up to 1e50, ten warm solves each) under ASan + UBSan."""
    res = cbuild.run_c_program(
        [REPO / "tests" / "c" / "test_exact.c", cbuild.CSRC / "mpcg_exact.c", cbuild.CSRC / "mpcg_linalg.c"],
        name=f"test_exact_san_{'f' if use_float else 'd'}", defines={"MPCG_USE_FLOAT": None} if use_float else {},
        cflags=(*cbuild.STRICT_FLAGS[:-1], "-O1", *SANITIZE), timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "0 failures" in res.stdout and "runtime error" not in res.stderr


def test_fuzz_inputs_replay_under_sanitizers_and_o2():
    """Seeds and reproducers of all three targets: ASan + UBSan build and -O2 build."""
    res = subprocess.run(["make", "-s", "-C", str(FUZZ), "replay", f"PY={sys.executable}"],
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    for target in ("solve_exact", "solve_admm", "runtime"):
        n = len(list((FUZZ / "corpus" / target).iterdir())) + len(list((FUZZ / "repro" / target).iterdir()))
        assert res.stdout.count(f"replayed {n} inputs") >= 1, (target, res.stdout)
    assert res.stdout.count("replayed") == 6  # each target: sanitizer and -O2 build


def _mit_params(spec, index: int) -> np.ndarray:
    cases = [c for c in json.loads(MIT_SAMPLE.read_text())["cases"] if c["horizon"] == 10]
    return parse_case(cases[index]).params(spec)


_BINDING_SCRIPT = """
import json, sys
import numpy as np
from mpcgen.binding import Solver
from mpcgen.problem import ProblemSpec
spec = ProblemSpec(name="t10", horizon=10)
s = Solver(sys.argv[1], spec)
out = []
for p in np.load(sys.argv[2]):
    s.reset()
    for _ in range(10):
        r = s.solve(p, warm_start=False)
    out.append([r.status, r.bad_param, float(np.abs(r.u).max())])
print(json.dumps(out))
"""


def test_issue_cases_through_binding_at_o2(problem_builder, tmp_path):
    """The issue's inputs, ten solves each, through the -O2 library: no crash, invalid input
    naming the field, zero forces; and a good case still solves after them."""
    spec = std_spec(10)
    _, lib = problem_builder(spec)
    off = spec.layout.offsets()
    cases = []
    for index, name, k, value in ((0, "position", 2, 1.37e33), (0, "position", 0, -3.9266276924140956e34),
                                  (0, "position", 2, 1e50), (2, "mu", 0, 1e-200), (3, "velocity", 0, 1e12)):
        p = _mit_params(spec, index)
        p[off[name][0] + k] = value
        cases.append((p, off[name][0] + k))
    good = _mit_params(spec, 2)
    arr = np.array([c[0] for c in cases] + [good])
    np.save(tmp_path / "p.npy", arr)
    res = subprocess.run([sys.executable, "-c", _BINDING_SCRIPT, str(lib), str(tmp_path / "p.npy")],
                         capture_output=True, text=True, timeout=300, env={**os.environ})
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout)
    for (status, bad, umax), (_, where) in zip(out[:-1], cases):
        assert (status, bad, umax) == ("invalid_input", where, 0.0)
    assert out[-1][0] == "solved" and out[-1][2] > 1.0


# --------------------------------------------------------------------------
# hard random set
# --------------------------------------------------------------------------

def _hard_case(rng: np.random.Generator, spec) -> np.ndarray:
    n = spec.horizon
    roll, pitch = rng.uniform(-0.8, 0.8, 2)
    yaw = rng.uniform(-math.pi, math.pi)
    mass = rng.uniform(8, 14)
    contacts = (rng.random((n, 4)) < rng.uniform(0.15, 0.6)).astype(float)
    n_stance = max(1.0, contacts.sum(axis=1).mean())
    hips = np.array([[0.19, -0.11, -0.29], [0.19, 0.11, -0.29], [-0.19, -0.11, -0.29], [-0.19, 0.11, -0.29]])
    ref = np.zeros((n, 12))
    ref[:, 2] = yaw
    ref[:, 5] = 0.29
    ref[:, 9:11] = rng.normal(0, 1.0, 2)
    ref[:, 3:5] = np.outer(np.arange(1, n + 1) * spec.dt, ref[0, 9:11])
    values = {
        "position": np.array([0.0, 0.0, rng.uniform(0.15, 0.4)]), "velocity": rng.normal(0, 3.0, 3),
        "quaternion": quat_from_rpy(roll, pitch, yaw), "angular_velocity": rng.normal(0, 4.0, 3),
        "feet": hips + rng.normal(0, 0.05, (4, 3)), "reference": ref, "contacts": contacts,
        "mass": np.array([mass]), "inertia": np.diag(rng.uniform([0.05, 0.2, 0.2], [0.15, 0.45, 0.45])),
        "mu": np.array([rng.uniform(0.01, 0.3)]),
        "f_max": np.array([mass * 9.81 / n_stance * rng.uniform(0.8, 1.5)]),
        "weights": np.array([0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1]) * rng.uniform(0.3, 3.0, 12),
        "alpha": np.array([10 ** rng.uniform(-6, -4)]), "gravity": np.array([9.81]), "dt": np.array([spec.dt]),
    }
    return spec.layout.pack(values)


def max_violation(u: np.ndarray, p: np.ndarray, spec, solver: SolverKind) -> tuple[float, float]:
    """(worst row violation, the solver's stated tolerance) of forces u (N x 4 x 3), in the
    unit each solver states its tolerance in (see tests/fuzz/fuzz_common.c)."""
    vals = spec.layout.unpack(p)
    mu, fmax = float(vals["mu"][0]), float(vals["f_max"][0])
    stance = vals["contacts"].astype(bool)
    f = u[stance]
    assert np.all(u[~stance] == 0.0)
    fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
    bounds = [-fz, fz - fmax]
    if solver is SolverKind.EXACT:
        s = 1.0 / math.sqrt(1 + mu * mu)
        faces = [-(mu * fz + fx) * s, -(mu * fz - fx) * s, -(mu * fz + fy) * s, -(mu * fz - fy) * s]
        tol = 10 * EXACT_TOL_PRIMAL + 100 * EPS * max(1.0, fmax)
    else:
        rows = [fz + fx / mu, fz - fx / mu, fz + fy / mu, fz - fy / mu]
        faces = [-r for r in rows]
        az = max(np.abs(np.concatenate(rows + [fz])).max(initial=0.0), 0.0)
        tol = ADMM_EPS_ABS + ADMM_EPS_REL * az + 1e-12 * (1 + az)
    worst = max((float(np.max(v, initial=0.0)) for v in faces + bounds), default=0.0)
    return worst, tol


@pytest.mark.parametrize("solver", [SolverKind.EXACT, SolverKind.ADMM], ids=["exact", "admm"])
def test_hard_set_solved_means_feasible(problem_builder, solver):
    spec = std_spec(10, solver=solver)
    _, lib = problem_builder(spec)
    s = Solver(lib, spec)
    rng = np.random.default_rng(20261217)
    counts: dict[str, int] = {}
    for _ in range(1500):
        p = _hard_case(rng, spec)
        r = s.solve(p, warm_start=bool(rng.integers(2)), max_iter=int(rng.choice([0, 0, 0, 5, 30])))
        counts[r.status] = counts.get(r.status, 0) + 1
        assert np.all(np.isfinite(r.u))
        if r.status in ("invalid_input", "numerical_error"):
            assert np.all(r.u == 0.0)
        if r.status == "solved":
            assert math.isfinite(r.primal_residual)
            worst, tol = max_violation(r.u, p, spec, solver)
            assert worst <= tol, (worst, tol)
    assert counts.get("solved", 0) >= 600, counts  # the set is hard, not invalid


@pytest.mark.parametrize("solver", [SolverKind.EXACT, SolverKind.ADMM], ids=["exact", "admm"])
def test_budget_used_up_still_feasible(problem_builder, solver):
    """#12 item 5: with max_iter 1, 2, 3 on hard cases, max_iter answers satisfy every
    friction-pyramid and force-limit row to 1e-9 N (the last iterate projected foot by foot)."""
    spec = std_spec(10, solver=solver)
    _, lib = problem_builder(spec)
    s = Solver(lib, spec)
    rng = np.random.default_rng(5)
    seen = 0
    for _ in range(300):
        p = _hard_case(rng, spec)
        vals = spec.layout.unpack(p)
        mu, fmax = float(vals["mu"][0]), float(vals["f_max"][0])
        for budget in (1, 2, 3):
            r = s.solve(p, warm_start=False, max_iter=budget)
            if r.status != "max_iter":
                continue
            seen += 1
            f = r.u[vals["contacts"].astype(bool)]
            assert np.all(r.u[~vals["contacts"].astype(bool)] == 0.0)
            assert np.all(f[:, 2] >= -1e-9) and np.all(f[:, 2] <= fmax + 1e-9)
            assert np.all(np.abs(f[:, 0]) <= mu * f[:, 2] + 1e-9)
            assert np.all(np.abs(f[:, 1]) <= mu * f[:, 2] + 1e-9)
    assert seen >= 100  # budgets this small do run out on this set
