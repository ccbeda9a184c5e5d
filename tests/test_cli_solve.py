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


def _mit_cases() -> list[dict]:
    return json.loads(MIT.read_text())["cases"]


def test_every_bad_field_is_that_cases_invalid_input(tmp_path):
    """#10 item 4: each per-case problem becomes that case's invalid_input naming the
    field, with zero forces; the good cases around them are still solved."""
    good = _mit_cases()[0]
    q_off = [v * 1.009 for v in good["quaternion"]]
    bad = {
        "feet": dict(good, feet="abc"),
        "ragged feet": dict(good, feet=[[0.1, 0.1, -0.3]] * 3 + [[0.1, 0.1]]),
        "feet {}": dict(good, feet={}),
        "huge position": dict(good, position=[1e308, 0.0, 0.29]),
        "string mass": dict(good, mass="9.0"),
        "bool contacts": dict(good, contacts=[[True] * 4] * good["horizon"]),
        "string horizon": dict(good, horizon="10"),
        "bool mu": dict(good, mu=True),
        "null weight": dict(good, weights=[None] * 12),
        "quaternion norm 1.5": dict(good, quaternion=[1.5, 0, 0, 0]),
    }
    fields = {"feet": "feet", "ragged feet": "feet", "feet {}": "feet", "huge position": "position",
              "string mass": "mass", "bool contacts": "contacts", "string horizon": "horizon", "bool mu": "mu",
              "null weight": "weights", "quaternion norm 1.5": "quaternion"}
    raw = [good] + [x for b in bad.values() for x in (b, good)] + [dict(good, quaternion=q_off)]
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(raw))
    res = run_solve([str(path), "--out", str(tmp_path / "r.json")])
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert len(r) == len(raw)
    for i, name in enumerate(bad):
        got = r[1 + 2 * i]
        assert got["status"] == "invalid_input", (name, got)
        assert f"'{fields[name]}'" in got["error"] and "offset" not in got["error"], (name, got["error"])
        assert got["forces"] == [[0.0, 0.0, 0.0]] * 4
        assert r[2 + 2 * i]["status"] == "solved" and r[2 + 2 * i]["U"] == r[0]["U"], name
    # a quaternion of norm 1.009 is normalised: same answer as the unit one
    assert r[-1]["status"] == "solved"
    assert np.max(np.abs(np.array(r[-1]["U"]) - np.array(r[0]["U"]))) <= 1e-9


def test_deep_nesting_and_broken_files_fail_clearly(tmp_path):
    good = _mit_cases()[0]
    deep = "[" * 100_000 + "]" * 100_000
    path = tmp_path / "deep.json"  # a case nested 100k deep, between two good ones
    path.write_text("[" + json.dumps(good) + ", " + deep + ", " + json.dumps(dict(good, extra=0)) + "]")
    res = run_solve([str(path), "--out", str(tmp_path / "r.json")])
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert [x["status"] for x in r] == ["solved", "invalid_input", "solved"]
    path.write_text(deep)  # the whole file one deep array: one invalid case, no RecursionError
    res = run_solve([str(path)])
    assert res.returncode == 0 and "Traceback" not in res.stderr and "RecursionError" not in res.stderr
    assert json.loads(res.stdout)[0]["status"] == "invalid_input"
    path.write_text('{"cases": [' + json.dumps(good) + ", {")  # truncated: an error, exit 2
    res = run_solve([str(path)])
    assert res.returncode == 2 and "not JSON" in res.stderr and "Traceback" not in res.stderr


def test_unwritable_out_fails_before_solving(tmp_path):
    path = tmp_path / "c.json"
    path.write_text(json.dumps(_mit_cases()[:2]))
    for out in (tmp_path / "no" / "such" / "dir" / "r.json", tmp_path):
        res = run_solve([str(path), "--out", str(out)])
        assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
        assert "building" not in res.stderr  # nothing was built or solved first


def test_streamed_json_and_json_lines_give_the_same_results(tmp_path):
    """#10 item 6: the streamed reader (array, {'cases': ...}, JSON Lines in and out)
    gives what the whole-file solve of the same cases gives."""
    from mpcgen import api

    raw = _mit_cases()[:12]
    (tmp_path / "a.json").write_text(json.dumps({"note": "x", "cases": raw, "after": [1, 2]}))
    (tmp_path / "a.jsonl").write_text("".join(json.dumps(c) + "\n" for c in raw) + "\n")
    whole = api.solve_cases(raw)
    assert api.load_cases_file(tmp_path / "a.json") == raw
    assert api.load_cases_file(tmp_path / "a.jsonl") == raw
    assert run_solve([str(tmp_path / "a.json"), "--out", str(tmp_path / "r.json")]).returncode == 0
    assert run_solve([str(tmp_path / "a.jsonl"), "--out", str(tmp_path / "r.jsonl")]).returncode == 0
    streamed = json.loads((tmp_path / "r.json").read_text())
    lines = [json.loads(x) for x in (tmp_path / "r.jsonl").read_text().splitlines()]
    strip = [{k: v for k, v in r.items() if k != "solve_time_us"} for r in whole]
    for got in (streamed, lines):
        assert [{k: v for k, v in r.items() if k != "solve_time_us"} for r in got] == strip
