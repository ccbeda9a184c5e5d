"""`mpcgen solve` on case files: MIT's cases, random cases against a reference, bad input."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from mpcgen import cases, condense, reference

REPO = Path(__file__).resolve().parents[1]
MIT = Path(__file__).parent / "data" / "mit_reference_sample.json"


def run_solve(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mpcgen.cli", "solve", *args], cwd=REPO, capture_output=True,
                          text=True, timeout=900)


def test_solve_mit_file_as_it_is(tmp_path):
    out = tmp_path / "res.json"
    res = run_solve([str(MIT), "--out", str(out)])
    assert res.returncode == 0, res.stderr
    results = json.loads(out.read_text())
    data = json.loads(MIT.read_text())["cases"]
    assert len(results) == len(data)
    worst = 0.0
    for r, c in zip(results, data):
        assert r["status"] == "solved"
        assert r["solve_time_us"] > 0 and isinstance(r["iterations"], int)
        worst = max(worst, float(np.max(np.abs(np.array(r["U"]) - np.array(c["expected"]["U"])))))
        assert np.max(np.abs(np.array(r["forces"]) - np.array(c["expected"]["forces"]))) <= 1e-6
    assert worst <= 1e-6


def test_solve_random_file_agrees_with_reference(tmp_path):
    rng = np.random.default_rng(42)
    raw = []
    kinds = ("standing", "trotting", "bounding", "pronking", "galloping", "random", "flight")
    for i in range(300):
        n = (5, 10, 16)[i % 3]
        case = cases.random_case(rng, horizon=n, kind=kinds[i % len(kinds)], discretization=("zoh", "euler")[i % 2])
        d = cases.case_to_json(case)
        d["note"] = "unknown fields are ignored"
        raw.append(d)
    path = tmp_path / "cases.json"
    path.write_text(json.dumps({"cases": raw}))
    res = run_solve([str(path), "--out", str(tmp_path / "r.json")])
    assert res.returncode == 0, res.stderr
    results = json.loads((tmp_path / "r.json").read_text())
    worst = 0.0
    for d, r in zip(raw, results):
        case = cases.parse_case(d)
        spec = case.spec()
        h, g, a, lba, uba = (np.array(o.full()) for o in condense.condensed_qp(spec)(case.params(spec)))
        ref = reference.solve(h, g.ravel(), a, lba.ravel(), uba.ravel(), "daqp")
        u = np.array(r["U"]).reshape(-1)
        worst = max(worst, float(np.max(np.abs(u - ref.x)) / max(1.0, np.max(np.abs(ref.x)))))
    assert worst <= 1e-6, worst


def test_malformed_cases_are_reported_and_others_solved(tmp_path):
    good = json.loads(MIT.read_text())["cases"][0]
    bad_mu = dict(good, mu=-0.4)
    missing = {k: v for k, v in good.items() if k != "feet"}
    wrong_shape = dict(good, reference=good["reference"][:3])
    nan_state = dict(good, position=[0.0, "x", 0.3])
    not_object = [1, 2, 3]
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps([good, bad_mu, missing, wrong_shape, nan_state, not_object, good]))
    res = run_solve([str(path), "--out", str(tmp_path / "r.json")])
    assert res.returncode == 0, res.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert [x["status"] for x in r] == ["solved"] + ["invalid_input"] * 5 + ["solved"]
    assert "mu" in r[1]["error"] and "feet" in r[2]["error"] and "reference" in r[3]["error"]
    assert "position" in r[4]["error"]
    assert r[0]["U"] == r[6]["U"]


def test_file_that_is_not_json(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    res = run_solve([str(path)])
    assert res.returncode != 0
    assert "not JSON" in res.stderr and "Traceback" not in res.stderr
    res = run_solve([str(tmp_path / "missing.json")])
    assert res.returncode != 0 and "Traceback" not in res.stderr
