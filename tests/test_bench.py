"""A tiny ``mpcgen bench`` run (seconds): the result file covers every solver variant
and horizon of the run, and its accuracy column is computed from the solutions."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("osqp")
pytest.importorskip("daqp")
pytest.importorskip("proxsuite")

from mpcgen.bench import others, record, run  # noqa: E402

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


def test_accuracy_is_computed_not_copied(results):
    _, res = results
    r = res["horizons"]["5"]["trot"]
    for key, e in {**r["others"], **r["ours"]}.items():
        w = e["worst"]
        u, u_ref = np.array(w["u"]), np.array(w["u_ref"])
        # the reported error is recomputed from the stored solution and reference
        assert np.abs(u - u_ref).max() == pytest.approx(e["err_max_N"], rel=1e-12, abs=1e-15), key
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


def test_targets_listed(results):
    _, res = results
    assert res["targets"], "no targets evaluated"
    for t in res["targets"]:
        assert set(t) == {"target", "met", "detail"}
