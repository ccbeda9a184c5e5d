"""The generated solver end to end (parameters -> C update -> forces) against references."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kkt
from mpcgen import cases, condense, reference
from mpcgen.binding import Solver
from mpcgen.build import STRICT_CFLAGS
from specs import std_spec
from mpcgen.problem import SolverKind

DATA = Path(__file__).parent / "data" / "mit_reference_sample.json"
KINDS = ("standing", "trotting", "bounding", "pronking", "galloping", "random", "flight")


def _rel(u: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(u - ref)) / max(1.0, np.max(np.abs(ref))))


@pytest.mark.parametrize("horizon,n_cases", [(5, 300), (10, 400), (16, 200), (30, 100)])
def test_exact_matches_reference_and_kkt(horizon, n_cases, problem_builder):
    spec = std_spec(horizon)
    _, lib = problem_builder(spec)
    solver = Solver(lib, spec)
    qp = condense.condensed_qp(spec)
    rng = np.random.default_rng(100 + horizon)
    worst_u = worst_kkt = worst_viol = 0.0
    for i in range(n_cases):
        case = cases.random_case(rng, horizon=horizon, kind=KINDS[i % len(KINDS)])
        p = case.params(spec)
        res = solver.solve(p, warm_start=False)
        assert res.status == "solved"
        h, g, a, lba, uba = (np.array(o.full()) for o in qp(p))
        g, lba, uba = g.ravel(), lba.ravel(), uba.ravel()
        ref = reference.solve(h, g, a, lba, uba, "proxqp")
        assert ref.success
        u = res.u.reshape(-1)
        worst_u = max(worst_u, _rel(u, ref.x))
        viol, stat = kkt.kkt_residuals(h, g, a, lba, uba, u)
        worst_viol, worst_kkt = max(worst_viol, viol), max(worst_kkt, stat)
        contacts = case.values["contacts"]
        assert np.all(res.u[contacts == 0] == 0.0)
    print(f"N={horizon}: {n_cases} cases, max rel U error {worst_u:.2e}, KKT {worst_kkt:.2e}, viol {worst_viol:.2e}")
    assert worst_u <= 1e-6
    assert worst_kkt <= 1e-8 and worst_viol <= 1e-8


def test_mit_reference_cases(problem_builder):
    data = json.loads(DATA.read_text())
    worst = 0.0
    for c in data["cases"]:
        case = cases.parse_case(c)
        spec = case.spec()
        _, lib = problem_builder(spec)
        res = Solver(lib, spec).solve(case.params(spec), warm_start=False)
        assert res.status == "solved"
        expected = np.asarray(c["expected"]["U"]).reshape(case.horizon, 4, 3)
        worst = max(worst, float(np.max(np.abs(res.u - expected))))
        assert np.max(np.abs(res.forces - np.asarray(c["expected"]["forces"]))) <= 1e-6
    print(f"MIT cases: max |U - expected| = {worst:.2e} N")
    assert worst <= 1e-6


def test_float_build_close_to_double(problem_builder):
    spec_d = std_spec(10)
    spec_f = std_spec(10, scalar="float")
    sd = Solver(problem_builder(spec_d)[1], spec_d)
    sf = Solver(problem_builder(spec_f)[1], spec_f)
    rng = np.random.default_rng(7)
    worst = 0.0
    for i in range(200):
        case = cases.random_case(rng, horizon=10, kind=KINDS[i % len(KINDS)])
        rd = sd.solve(case.params(spec_d), warm_start=False)
        rf = sf.solve(case.params(spec_f), warm_start=False)
        assert rd.status == "solved" and rf.status == "solved"
        worst = max(worst, _rel(rf.u, rd.u))
    print(f"float vs double: max rel {worst:.2e}")
    assert worst <= 1e-3


@pytest.mark.parametrize("solver_kind", [SolverKind.EXACT, SolverKind.ADMM])
def test_invalid_inputs_give_invalid_input_and_zero_forces(solver_kind, problem_builder):
    spec = std_spec(10, solver=solver_kind)
    solver = Solver(problem_builder(spec)[1], spec)
    rng = np.random.default_rng(8)
    good = cases.random_case(rng, horizon=10, kind="trotting").params(spec)
    assert solver.solve(good).status == "solved"
    off = {k: v[0] for k, v in spec.layout.offsets().items()}
    bad_values = [("position", np.nan), ("velocity", np.inf), ("feet", -np.inf), ("reference", np.nan),
                  ("mu", 0.0), ("mu", -0.4), ("f_max", 0.0), ("f_max", -1.0), ("mass", 0.0), ("mass", -9.0),
                  ("alpha", 0.0), ("dt", 0.0), ("inertia", -1.0), ("quaternion", 2.0), ("contacts", 0.5),
                  ("weights", -1.0), ("gravity", np.nan)]
    for name, value in bad_values:
        p = good.copy()
        p[off[name]] = value
        res = solver.solve(p)
        assert res.status == "invalid_input", (name, value)
        assert np.all(res.u == 0.0)
        assert res.bad_param >= off[name] or name == "inertia"
    assert solver.solve(good).status == "solved"  # recovers after bad input


def test_out_of_range_reference_names_its_first_entry(problem_builder):
    """The reference's range check (one pass over the horizon, then the first bad entry in the
    documented order: every step's angles, then positions, angular velocities, velocities)
    names the same entry as an entry-by-entry scan would."""
    spec = std_spec(10)
    solver = Solver(problem_builder(spec)[1], spec)
    good = cases.random_case(np.random.default_rng(3), horizon=10, kind="trotting").params(spec)
    ref = spec.layout.offsets()["reference"][0]
    # (step, entry, value): 0-2 angles (<= 1e3 rad), 3-5 position (<= 1e4 m), 6-8 angular velocity
    # (<= 1e3 rad/s), 9-11 velocity (<= 1e2 m/s)
    for bad, first in ((((7, 10, 1e3), (5, 1, -2e3)), (5, 1)), (((2, 9, 5e2), (8, 4, 2e4)), (8, 4)),
                       (((9, 11, -1e3),), (9, 11)), (((4, 7, 1e4), (6, 7, 1e4)), (4, 7))):
        p = good.copy()
        for t, c, v in bad:
            p[ref + 12 * t + c] = v
        res = solver.solve(p)
        assert res.status == "invalid_input" and res.bad_param == ref + 12 * first[0] + first[1], (bad, res.bad_param)
    assert solver.solve(good).status == "solved"


def test_generated_objects_need_no_allocator(problem_builder, tmp_path):
    """Strict flags incl. -Wconversion (the builder uses them) and no malloc/printf in nm:
    both solvers, the dense exact build and the float stage-wise build (whose CasADi
    full-QP file is the same as the first one's, so it is compiled once)."""
    variants = [(std_spec(10, solver=kind), True) for kind in SolverKind] + [
        (std_spec(10, factorization="dense"), False), (std_spec(10, scalar="float"), False)]
    for spec, with_qp_data in variants:
        folder, lib = problem_builder(spec)
        for src in sorted(folder.glob("*.c")):
            if src.name.endswith("_qp_data.c") and not with_qp_data:
                continue
            obj = tmp_path / (src.stem + ".o")
            subprocess.run(["cc", *STRICT_CFLAGS, "-O2", "-c", str(src), "-I", str(folder), "-o", str(obj)],
                           check=True)
            undefined = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout
            names = {line.split()[-1] for line in undefined.splitlines() if line.strip()}
            assert not names & {"malloc", "calloc", "realloc", "free", "printf", "fprintf", "puts", "exit",
                                "abort"}, (src.name, names)


def _warm_vs_cold(spec, params, problem_builder) -> tuple[int, int, float]:
    """Solve consecutive problems warm (shifted active set) and cold: (iterations warm,
    iterations cold, max relative difference of U)."""
    warm = Solver(problem_builder(spec)[1], spec)
    cold = Solver(problem_builder(spec)[1], spec)
    it_warm = it_cold = 0
    worst = 0.0
    for p in params:
        rw = warm.solve(p, warm_start=True, warm_shift=1)
        rc = cold.solve(p, warm_start=False)
        assert rw.status == rc.status == "solved"
        worst = max(worst, _rel(rw.u, rc.u))
        it_warm += rw.iterations
        it_cold += rc.iterations
    return it_warm, it_cold, worst


def test_warm_start_along_a_closed_loop_trot(problem_builder):
    """Warm-started consecutive solves give the cold answers with fewer iterations."""
    from mpcgen.runtime import Runtime

    import srb_loop

    spec = std_spec(10)
    rt = Runtime(spec)
    params = srb_loop.run_trot(rt, steps=150, vx=1.5, yaw_rate=0.5, kick=0.1)
    it_warm, it_cold, worst = _warm_vs_cold(spec, params, problem_builder)
    print(f"closed-loop trot, {len(params)} updates: iterations warm {it_warm} vs cold {it_cold}, "
          f"max rel difference {worst:.1e}")
    assert worst <= 1e-9
    assert it_warm < it_cold


@pytest.mark.parametrize("horizon,n_cases", [(5, 100), (10, 150), (16, 80), (30, 40)])
def test_admm_within_documented_tolerance(horizon, n_cases, problem_builder):
    """Every case has a solution (the exact reference solves each one); ADMM solves at
    least 95 % of them, to the documented 1e-3, and says which ones it did not."""
    spec = std_spec(horizon, solver="admm")
    solver = Solver(problem_builder(spec)[1], spec)
    qp = condense.condensed_qp(spec)
    rng = np.random.default_rng(200 + horizon)
    worst = 0.0
    n_solved = 0
    not_solved: dict[str, int] = {}
    for i in range(n_cases):
        case = cases.random_case(rng, horizon=horizon, kind=KINDS[i % len(KINDS)])
        p = case.params(spec)
        res = solver.solve(p, warm_start=False)
        h, g, a, lba, uba = (np.array(o.full()) for o in qp(p))
        ref = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "daqp")
        assert ref.success, (i, KINDS[i % len(KINDS)])
        if res.status != "solved":
            not_solved[res.status] = not_solved.get(res.status, 0) + 1
            continue
        n_solved += 1
        worst = max(worst, _rel(res.u.reshape(-1), ref.x))
    print(f"ADMM N={horizon}: {n_solved}/{n_cases} solved, max rel U error {worst:.2e}, not solved {not_solved}")
    assert n_solved >= 0.95 * n_cases
    assert set(not_solved) <= {"max_iter"}, not_solved  # an unsolved case runs out of iterations, nothing else
    assert worst <= 1e-3


def test_warm_start_along_the_recorded_mujoco_trot(problem_builder):
    """251 consecutive MPC problems recorded from the closed-loop MuJoCo trot at 1 m/s on a
    mu = 0.3 floor with five alternating 30 N lateral pushes (tests/data/trot_mujoco_binding.npz,
    its `note` holds the command that re-records it): friction rows bind on 156 ticks and
    persist across the shift, so the warm start (previous active set, shifted one step)
    gives the cold answers with fewer iterations."""
    data = np.load(Path(__file__).parent / "data" / "trot_mujoco_binding.npz")
    spec = std_spec(10)
    it_warm, it_cold, worst = _warm_vs_cold(spec, data["params"], problem_builder)
    print(f"MuJoCo pushed trot, {len(data['params'])} updates: iterations warm {it_warm} vs cold {it_cold}, "
          f"max rel difference {worst:.1e}")
    assert it_cold > 500  # the recording exercises the active set
    assert worst <= 1e-9
    assert it_warm < it_cold


def test_warm_start_along_the_smooth_mujoco_trot(problem_builder):
    """The default 1 m/s MuJoCo trot (tests/data/trot_mujoco_sim.npz): no constraint binds,
    so warm and cold agree and neither iterates more than the other."""
    data = np.load(Path(__file__).parent / "data" / "trot_mujoco_sim.npz")
    it_warm, it_cold, worst = _warm_vs_cold(std_spec(10), data["params"], problem_builder)
    print(f"MuJoCo trot, {len(data['params'])} updates: iterations warm {it_warm} vs cold {it_cold}")
    assert worst <= 1e-9
    assert it_warm <= it_cold
