"""A fuzzer of the case-file reader and the per-case parser (Hypothesis strategies over
the schema): whatever a case holds, no exception escapes, every case gets a result, and
an invalid case gets invalid_input with an error and zero forces."""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mpcgen import api
from mpcgen.cases import CaseFileError, CaseFormat, iter_case_stream
from mpcgen.status import STATUS_NAMES

MIT = Path(__file__).parent / "data" / "mit_reference_sample.json"
GOOD = json.loads(MIT.read_text())["cases"][0]
REQUIRED = ["horizon", "dt", "mass", "inertia", "mu", "f_max", "gravity", "weights", "alpha", "position",
            "velocity", "quaternion", "angular_velocity", "feet", "reference", "contacts"]  # README schema
FIELDS = [*REQUIRED, "discretization"]  # "zoh" when absent
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

numbers = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-10**30, 10**30),
                    st.sampled_from([0, 1, -1, 1e308, -1e308, 5e-324, 0.5, 1.009]))
scalars = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=5), st.sampled_from(["9.0", "abc", ""]))
json_values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=5),
                                                             st.dictionaries(st.text(max_size=3), inner, max_size=3)),
                           max_leaves=30)


def _like(value):
    """Values shaped like ``value`` with entries replaced (wrong types, huge numbers, ragged)."""
    if isinstance(value, list):
        return st.one_of(st.lists(st.deferred(lambda: _like(value[0])), min_size=len(value), max_size=len(value)),
                         st.lists(st.deferred(lambda: _like(value[0])), max_size=len(value) + 1))
    return st.one_of(scalars, st.just(value))


@st.composite
def mutated_case(draw):
    """The MIT case with a few fields replaced, removed, or set to arbitrary JSON."""
    case = dict(GOOD)
    for name in draw(st.lists(st.sampled_from(FIELDS), min_size=1, max_size=3, unique=True)):
        how = draw(st.sampled_from(["like", "any", "drop"]))
        if how == "drop":
            case.pop(name)
        elif name in ("horizon", "discretization"):  # no valid value that would build a new problem
            case[name] = draw(st.one_of(scalars, json_values).filter(lambda v: v != GOOD[name]))
        else:
            case[name] = draw(_like(GOOD[name]) if how == "like" else json_values)
    return case


CASE_SOLVER = api.CaseSolver()


def _assert_result(r: dict) -> None:
    assert r["status"] in STATUS_NAMES.values(), r
    forces = np.asarray(r["forces"], dtype=float)
    assert forces.shape == (4, 3) and np.all(np.isfinite(forces))
    if r["status"] == "invalid_input":
        assert isinstance(r["error"], str) and r["error"]
        assert np.all(forces == 0.0)


@SETTINGS
@given(st.lists(st.one_of(mutated_case(), json_values), min_size=1, max_size=4))
def test_mutated_cases_each_get_a_result(raw):
    results = [CASE_SOLVER.solve(c) for c in raw]
    assert len(results) == len(raw)
    for c, r in zip(raw, results):
        _assert_result(r)
        if not isinstance(c, dict) or any(k not in c for k in REQUIRED):
            assert r["status"] == "invalid_input", (type(c), c if not isinstance(c, dict) else [k for k in REQUIRED if k not in c])


@SETTINGS
@given(st.one_of(st.lists(json_values, max_size=5), st.dictionaries(st.sampled_from(["cases", "x"]), json_values),
                 json_values))
def test_reader_streams_any_json_like_json_loads(value):
    """The streamed reader yields the same cases as reading the whole text."""
    text = json.dumps(value).encode()
    expected = value["cases"] if isinstance(value, dict) and "cases" in value else (
        value if isinstance(value, list) else [value])
    try:
        got = list(iter_case_stream(io.BytesIO(text)))
    except CaseFileError:
        assert isinstance(value, dict) and not isinstance(value.get("cases"), list)
        return
    assert got == expected
    lines = b"".join(json.dumps(v).encode() + b"\n" for v in expected)
    assert list(iter_case_stream(io.BytesIO(lines), fmt=CaseFormat.JSONL)) == expected


@SETTINGS
@given(st.binary(max_size=200))
def test_reader_on_arbitrary_bytes_raises_only_case_file_errors(data):
    try:
        for _ in iter_case_stream(io.BytesIO(data)):
            pass
    except CaseFileError:
        pass
    results = [CASE_SOLVER.solve(c) for c in iter_case_stream(io.BytesIO(data), fmt=CaseFormat.JSONL)]
    for r in results:
        _assert_result(r)


def test_reader_holds_one_case_at_a_time(tmp_path):
    """Streaming: reading a file of 2000 cases (about 5 MB) never holds more than a small
    part of it in Python memory (the whole-file json.load holds ~10x the file)."""
    import tracemalloc

    path = tmp_path / "many.json"
    with path.open("w") as f:
        f.write('{"cases": [' + ",\n".join(json.dumps(GOOD) for _ in range(2000)) + "]}")
    size = path.stat().st_size
    tracemalloc.start()
    n = 0
    with path.open("rb") as f:
        for case in iter_case_stream(f):
            n += case["horizon"] == GOOD["horizon"]
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert n == 2000
    assert peak < size / 10, (peak, size)
