"""A tiny ``mpcgen bench`` run (seconds): the result file covers every solver variant
and horizon of the run, and its accuracy column is computed from the solutions."""
from __future__ import annotations

import copy
import dataclasses
import json

import numpy as np
import pytest

from mpcgen import condense, reference
from mpcgen.bench import others, record, run

TINY = dataclasses.replace(
    run.QUICK, name="test", horizons=(4, 5), n_trot={4: 4, 5: 4}, reps={4: 3, 5: 3}, random_per_kind=1,
    repeats_cold=1, budget_s={4: 0.05, 5: 0.05}, budget_random_s=0.02, callgrind_cases=2,
    callgrind_horizons=(5,), opts=("O2",), dense_exact=True,
)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    rec_path = record.default_path("mujoco")
    if not rec_path.exists():
        rec_path = None  # records (MuJoCo, or the SRB stand-in) into bench/data
    res = run.run(TINY, out, progress=run.Progress(enabled=False), recording=rec_path)
    return out, res


@pytest.fixture(scope="module")
def recording(results):
    """The recording the run used (recorded by it if there was none)."""
    return record.load_or_record(max(TINY.n_trot.values()), path=record.default_path("mujoco")
                                 if record.default_path("mujoco").exists() else None,
                                 progress=run.Progress(enabled=False))


def test_files_written(results):
    out, res = results
    assert (out / "README.md").read_text().startswith("# mpcgen bench results")
    assert (out / "time_vs_horizon.png").stat().st_size > 1000
    assert json.loads((out / "results.json").read_text())["meta"]["config"] == "test"


def test_every_solver_and_horizon(results):
    _, res = results
    expected_others = {f"{s}/{f}/{st}" for s, f, st in others.variants()}
    for n in TINY.horizons:
        hz = res["horizons"][str(n)]
        for kind in ("trot", "random"):
            r = hz[kind]
            assert r["n_problems"] > 0
            want = expected_others if kind == "trot" else {k for k in expected_others if k.endswith("/cold")}
            assert set(r["others"]) == want, (n, kind)
            ours = {"exact/cold/O2", "admm/cold/O2", "exact_dense/cold/O2"} \
                | ({"exact/warm/O2", "admm/warm/O2"} if kind == "trot" else set())
            assert set(r["ours"]) == ours
            for key, e in {**r["others"], **r["ours"]}.items():
                assert "error" not in e, (key, e.get("error"))
                assert np.isfinite(e["err_max_N"]), key
        sizes = hz["trot"]["sizes"]["exact/O2"]
        assert sizes["struct_bytes"]["workspace"] > 0
        assert sizes["code"]["update_linked"]["text"] > 0


def test_accuracy_is_computed_not_copied(results, recording):
    """Each variant's reported worst error equals the error of its stored worst solution
    against an independent reference: the full condensed QP (mpcgen.condense) rebuilt here
    from the same recorded problem and solved by ProxQP through mpcgen.reference."""
    _, res = results
    n = 5
    r = res["horizons"][str(n)]["trot"]
    pset = run.trot_set(recording, n, r["n_problems"])
    qp = condense.condensed_qp(pset.spec)
    refs: dict[int, np.ndarray] = {}
    for key, e in {**r["others"], **r["ours"]}.items():
        w = e["worst"]
        i = w["problem"]
        if i not in refs:
            h, g, a, lba, uba = (np.array(o.full()) for o in qp(pset.params[i]))
            sol = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "proxqp")
            assert sol.success, (key, i)
            refs[i] = np.asarray(sol.x)
        u = np.array(w["u"])
        independent = float(np.abs(u - refs[i]).max())
        assert independent == pytest.approx(e["err_max_N"], abs=1e-6 * max(1.0, np.abs(u).max())), key
    # the exact solvers agree with the reference; OSQP on the sparse QP (eps 1e-4) does not to 1e-9
    assert r["ours"]["exact/cold/O2"]["err_max_N"] < 1e-8
    assert r["others"]["daqp/full/cold"]["err_max_N"] < 1e-8
    # perturbing a solution changes the error by exactly the perturbation
    e = r["ours"]["exact/warm/O2"]
    u_ref = np.array(e["worst"]["u_ref"])
    u = u_ref.copy()
    u[7] += 0.25
    assert run.error_stats(u[None, :], u_ref[None, :])["err_max_N"] == pytest.approx(0.25)
    assert run.error_stats(u_ref[None, :], u_ref[None, :])["err_max_N"] == 0.0


def test_reference_cross_check(results):
    """The bench's reference (DAQP, reduced QP) agrees with ProxQP at eps_abs 1e-12 on the
    full QP on every checked problem, for every horizon and problem kind."""
    _, res = results
    for n in TINY.horizons:
        for kind in ("trot", "random"):
            ref = res["horizons"][str(n)][kind]["reference"]
            assert ref["checked_problems"] >= 1, (n, kind)
            assert 0.0 <= ref["max_abs_diff_N"] < 1e-6, (n, kind, ref)


def _best_reduced(others_entries: dict) -> float:
    return min(e["median_us"] for e in others_entries.values()
               if "error" not in e and e["compare_form"] == "reduced"
               and e.get("not_solved", 0) <= 0.5 * e.get("n_problems", 1))


def test_targets_listed(results):
    """The recorded targets are the evaluation of the run's own numbers: the tiny run has
    no N = 10, so it says so; its N = 5 numbers presented as N = 10 are judged (met when
    ours is fast enough, not met when ours is made 1000x slower)."""
    _, res = results
    assert res["targets"] == run.evaluate_targets(res)
    assert [t["met"] for t in res["targets"]] == [None]
    fake = {"horizons": {"10": copy.deepcopy(res["horizons"]["5"])}}
    ours = fake["horizons"]["10"]["trot"]["ours"][run.HEADLINE]
    # solve = update - build of medians can come out at or below 0 on a loaded machine
    # (the tiny run's few repetitions): the verdicts below need a positive one
    ours["solve"]["median_us"] = max(ours["solve"]["median_us"], 0.5 * ours["update"]["median_us"])
    targets = run.evaluate_targets(fake)
    for t in targets:
        assert set(t) == {"target", "met", "detail"}
    by_name = {t["target"]: t for t in targets}
    t2x = by_name[">= 2x faster than the fastest other solver on the reduced QP (N = 10, trot)"]
    solve = ours["solve"]["median_us"]
    assert t2x["met"] == (_best_reduced(fake["horizons"]["10"]["trot"]["others"]) / solve >= 2)
    assert f"{solve:.2f} us" in t2x["detail"]
    for factor, expected in ((1e3, False), (1e-3, True)):
        scaled = copy.deepcopy(fake)
        o = scaled["horizons"]["10"]["trot"]["ours"][run.HEADLINE]
        o["solve"]["median_us"] *= factor
        o["update"]["median_us"] *= factor
        speed = [t for t in run.evaluate_targets(scaled) if "faster" in t["target"] and "N = 10" in t["target"]]
        assert len(speed) >= 3
        assert all(t["met"] is expected for t in speed), (factor, speed)


def _anchor_entry(median: float, p99: float, ours_median: float, ours_p99: float) -> dict:
    return {"median_us": median, "p99_us": p99, "n_problems": 10, "not_solved": 0,
            "ratio_median": median / ours_median, "ratio_p99": p99 / ours_p99}


def test_hard_targets_use_the_bracketed_anchor_timing():
    """The speed verdict takes an anchor's bracketed ratio (timed between two of our passes)
    where it has one, and then the fastest anchor can change."""
    from mpcgen.bench import hard

    anchors = {"daqp/reduced/cold": _anchor_entry(40.0, 80.0, 10.0, 20.0),  # 4x / 4x at the 1st timing
               "piqp/reduced/cold": _anchor_entry(35.0, 100.0, 10.0, 20.0)}  # 3.5x / 5x
    assert hard._fastest(anchors, "ratio_median")[0] == "piqp/reduced/cold"
    # re-timed beside our 2nd and 3rd passes, daqp is the faster one: 2.5x
    anchors["daqp/reduced/cold"]["bracket"] = {"median_us": 30.0, "p99_us": 60.0, "ratio_median": 2.5,
                                               "ratio_p99": 2.5, "ours_median_us_same": 12.0,
                                               "ours_p99_us_same": 24.0}
    key, e = hard._fastest(anchors, "ratio_median")
    assert key == "daqp/reduced/cold" and hard._ratio(e, "ratio_median") == 2.5
    assert hard._fastest(anchors, "ratio_median", bracketed=False)[0] == "piqp/reduced/cold"
    ours = {"update": {"median_us": 10.0, "p99_us": 20.0, "max_us": 30.0}}
    r = {"headline": "exact/cold/hot", "recorded": False, "anchors": anchors,
         "ours": {"exact/cold/hot": ours}}
    out = hard.evaluate({"horizons": {"16": {"random_hard": r}}, "binding_share": 0.1})
    speed = [t for t in out if t["target"].startswith("hard: update >= 3x")]
    assert len(speed) == 1 and speed[0]["met"] is False  # 2.5x bracketed, though 3.5x and 4x at the 1st timing
    assert "against our 12.0 us (2.5x)" in speed[0]["detail"]
    # the other way round: a slower second timing (6x) does not lift the 1st timing's 3.5x ...
    anchors["piqp/reduced/cold"]["bracket"] = dict(anchors["daqp/reduced/cold"]["bracket"], ratio_median=6.0,
                                                   ratio_p99=6.0)
    anchors["daqp/reduced/cold"]["bracket"].update(ratio_median=6.0, ratio_p99=6.0)
    assert hard._ratio(anchors["piqp/reduced/cold"], "ratio_median") == 3.5
    out = hard.evaluate({"horizons": {"16": {"random_hard": r}}, "binding_share": 0.1})
    speed = [t for t in out if t["target"].startswith("hard: update >= 3x")]
    assert speed[0]["met"] is True  # ... and with 3.5x (piqp, median) and 4x (daqp, p99) at worst, the target holds
    anchors["piqp/reduced/cold"]["ratio_median"] = 2.9
    out = hard.evaluate({"horizons": {"16": {"random_hard": r}}, "binding_share": 0.1})
    assert [t for t in out if t["target"].startswith("hard: update >= 3x")][0]["met"] is False


def test_hard_sets_keep_their_order_through_results_json():
    """A fresh run and ``--render-only`` list the hard sets in one order, though results.json
    stores them sorted by name."""
    from mpcgen.bench import hard

    run_order = {name: i for i, name in enumerate(hard.SET_ORDER)}
    stored = json.loads(run.dumps(run_order))
    assert list(stored) != list(hard.SET_ORDER)  # sorted by name on disk
    assert [k for k, _ in hard.set_items(stored)] == list(hard.SET_ORDER)
    assert [k for k, _ in hard.set_items(run_order)] == list(hard.SET_ORDER)
    extra = hard.set_items({**stored, "zz_new": 0, "aa_new": 0})
    assert [k for k, _ in extra][-2:] == ["aa_new", "zz_new"]


def test_guess_quality_counts_rows_that_join_or_leave():
    """Rows at their bound are read from the forces (a foot at f = 0 has five, f_max one), and
    the warm start's guess is the previous answer's rows one step on."""
    from mpcgen.bench import hard, hard_sets

    spec = hard_sets.spec_for("mini_cheetah", 5)
    off = spec.layout.offsets()
    params = np.zeros((3, spec.layout.size))
    c0 = off["contacts"][0]
    params[:, c0:c0 + 20] = 1.0
    params[:, off["mu"][0]] = 0.5
    params[:, off["f_max"][0]] = 100.0
    u = np.zeros((3, 5, 4, 3))
    u[..., 2] = 50.0  # interior: 50 N up, no tangential force
    u[0, 1, 0] = 0.0  # step 1, leg 0 at the vertex
    u[1, 0, 0] = 0.0  # the same foot one step on: the guess is exact
    u[2, 2, 1, 2] = 100.0  # a new row (f_max); the old one left the horizon
    u[2, 3, 1, 0] = 25.0  # on the +x face: mu fz - fx = 0
    g = hard.guess_quality(spec, params, u.reshape(3, -1))
    assert g["rows"] == [5, 5, 2]
    assert g["per_problem"] == [0, 0, 2]
    assert g["binding_problems"] == 2 and g["exact_share"] == 0.5 and g["off_max"] == 2


def test_instructions_per_update_add_up_to_the_whole_run():
    """Per-call counts (collection inside the top-level solve only) sum to the whole run's
    inclusive count of the solve, and differ from problem to problem."""
    from mpcgen.bench import hard_sets, harness
    from mpcgen.bench.sets import problem_folder

    spec = hard_sets.spec_for("mini_cheetah", 5)
    binary = harness.compile_harness(spec, problem_folder(spec), "O2")
    params = hard_sets.random_hard_params(spec, 6)
    per = harness.callgrind_per_update(binary, params, spec)
    whole = harness.callgrind(binary, params, spec, ("solve",))["solve"]["instructions_total"]
    assert per.shape == (6,) and (per > 0).all() and len(set(per.tolist())) > 1
    assert abs(int(per.sum()) - whole) <= 1e-4 * whole, (per.sum(), whole)


def test_cold_instructions_per_update_do_not_depend_on_the_problem_before():
    """Mode "cold" solves each case from scratch: a problem costs the same (to 1e-4; 0.5 % for
    the pass's first call, which also resolves libm's symbols) whatever came before, while the warm pass
    starts it from its predecessor: two unrelated random hard cases, where the warm start
    costs more than cold (docs/FORMULATION.md, warm start)."""
    from mpcgen.bench import hard_sets, harness
    from mpcgen.bench.sets import problem_folder

    spec = hard_sets.spec_for("mini_cheetah", 5)
    binary = harness.compile_harness(spec, problem_folder(spec), "O2")
    p0, p1 = hard_sets.random_hard_params(spec, 2)
    params = np.stack([p1, p0, p0, p1, p0])
    cold = harness.callgrind_per_update(binary, params, spec, mode="cold")
    seq = harness.callgrind_per_update(binary, params, spec)
    assert cold.shape == (5,)
    for i, j, tol in ((1, 2, 1e-4), (1, 4, 1e-4), (0, 3, 5e-3)):
        assert abs(int(cold[i]) - int(cold[j])) <= tol * cold[i], (i, j, cold)
    assert abs(int(cold[1]) - int(cold[3])) > 1e-2 * cold[1]  # two different problems
    assert seq[4] > 1.05 * cold[4], (seq, cold)  # p0 warm-started from p1
    with pytest.raises(ValueError):
        harness.callgrind_per_update(binary, params, spec, mode="warm")


def test_warm_vs_cold_cell_gives_the_warm_pass_against_the_cold_one():
    from mpcgen.bench import hard

    ins = {"total": 90.0, "p99": 110.0, "max": 100, "cold": {"total": 100.0, "p99": 100.0, "max": 100}}
    assert hard.warm_vs_cold_cell(ins) == "-10.0 % / +10.0 % / +0.0 %"
    assert hard.warm_vs_cold_cell({"total": 1.0, "p99": 1.0, "max": 1}) == "-"


def test_closed_loop_rerun_reproduces_the_recording():
    """The bench's closed-loop check re-runs the trot in MuJoCo. The simulation is deterministic:
    two runs here give the same problems bit for bit. Against the stored recording it agrees to
    rounding: another MuJoCo release or CPU (libm picks FMA code paths by CPU) moves the last
    bits, 1.5e-13 on a fresh install with mujoco 4.2.0 against the recording's, never more than
    1e-9 in any parameter. Every solve has an in-loop C time."""
    from mpcgen.bench import hard_sets

    rec = hard_sets.run_closed_loop(hard_sets.CLOSED_LOOP, 10, n_problems=12)
    again = hard_sets.run_closed_loop(hard_sets.CLOSED_LOOP, 10, n_problems=12)
    stored = hard_sets.load_hard(hard_sets.CLOSED_LOOP, 10)
    assert stored is not None, "bench/data/hard_trot1_n10.npz is committed"
    assert rec["params"].shape == (12, stored[0].shape[1])
    assert np.array_equal(rec["params"], again["params"])
    np.testing.assert_allclose(rec["params"], stored[0][:12], rtol=0, atol=1e-9)
    assert rec["sim_solve_us"].shape == (12,) and (rec["sim_solve_us"] > 0).all()
    assert not rec["meta"]["fell"] and rec["meta"]["n_problems"] == 12


def test_closed_loop_text_fits_where_the_loop_median_lies():
    """The explanation depends on where the loop's median lies against the hot and the evicted
    harness figures: between them (partly cold caches), or above both (not only caches)."""
    from mpcgen.bench import hard

    def cl(loop: float, hot: float, ev: float) -> dict:
        stat = lambda v: {"median_us": v, "p99_us": 2 * v}  # noqa: E731
        return {"in_loop": stat(loop), "hot_warm": {**stat(hot), "iterations_max": 0}, "hot_cold": stat(hot),
                "evict_warm": stat(ev), "evict_cold": stat(ev), "n_problems": 5, "same_as_recording": True}

    between = hard.closed_loop_text(cl(40.0, 20.0, 60.0))
    assert "50 % of the way" in between and "partly cold caches" in between
    above = hard.closed_loop_text(cl(34.0, 25.0, 31.0))
    assert "above even the evicted figure" in above and "at most 6.0 of the 9.0 us" in above
    assert "partly cold" not in above and "are bit for bit" in above
    assert "as fast as the hot harness" in hard.closed_loop_text(cl(19.0, 20.0, 60.0))
    moved = hard.closed_loop_text({**cl(34.0, 25.0, 31.0), "same_as_recording": False,
                                   "max_diff_from_recording": 1.5e-13})
    assert "by at most 1.5e-13" in moved and "are bit for bit" not in moved
