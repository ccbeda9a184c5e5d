"""The libFuzzer targets (tests/fuzz/): each built with clang -fsanitize=fuzzer,address,
undefined and run for about a minute from the committed seed corpus with a fixed seed
(``-seed=1 -max_total_time=60``). A sanitizer report or a violated invariant (forces not
finite, `solved` outside the stated tolerance, an error status with non-zero forces;
checked in tests/fuzz/fuzz_common.c) makes libFuzzer exit non-zero and fails the test,
with the crashing input left in build/fuzz/artifacts/. Longer runs: ``make fuzz``.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FUZZ = REPO / "tests" / "fuzz"
BUILD = REPO / "build" / "fuzz"
TARGETS = ("solve_exact", "solve_admm", "runtime")
SECONDS = 60


@pytest.fixture(scope="module")
def fuzzers() -> Path:
    if shutil.which("clang") is None:
        pytest.fail("clang not found: run `bash scripts/install-system-deps.sh` (clang, libfuzzer-14-dev, "
                    "libclang-rt-14-dev)", pytrace=False)
    res = subprocess.run(["make", "-s", "-C", str(FUZZ), "fuzzers", f"PY={sys.executable}"],
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return BUILD / "bin"


@pytest.mark.parametrize("target", TARGETS)
def test_fuzz_target_one_minute(fuzzers, target, tmp_path):
    work = tmp_path / "corpus"
    work.mkdir()
    artifacts = BUILD / "artifacts"
    artifacts.mkdir(parents=True, exist_ok=True)
    cmd = [str(fuzzers / f"fuzz_{target}"), "-seed=1", f"-max_total_time={SECONDS}", "-print_final_stats=1",
           f"-artifact_prefix={artifacts}/{target}-", str(work), str(FUZZ / "corpus" / target)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=SECONDS + 600)
    log = res.stdout + res.stderr
    assert res.returncode == 0, log[-6000:]
    assert "fuzz invariant violated" not in log and "runtime error" not in log and "ERROR:" not in log
    runs = re.search(r"stat::number_of_executed_units:\s*(\d+)", log)
    assert runs is not None, log[-2000:]
    print(f"fuzz_{target}: {runs.group(1)} executions in {SECONDS} s")
    assert int(runs.group(1)) > len(list((FUZZ / "corpus" / target).iterdir()))  # it fuzzed, not only replayed


def test_committed_inputs_are_what_make_inputs_writes(problem_builder):
    """corpus/ and repro/ hold make_inputs.py's output byte for byte, and its random hard
    seeds do what they are there for: on the committed problem each binds more rows than
    the exact solver's PDAS threshold, so replay and fuzzing start inside that phase."""
    import importlib.util

    import numpy as np

    from mpcgen.api import spec_for_robot
    from mpcgen.binding import Solver
    from mpcgen.problem import DEFAULT_PDAS_AT

    loader = importlib.util.spec_from_file_location("make_inputs", FUZZ / "make_inputs.py")
    mod = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(mod)
    expected = {("corpus", "solve_exact"): mod.solve_inputs(), ("corpus", "solve_admm"): mod.solve_inputs(),
                ("corpus", "runtime"): mod.runtime_inputs(),
                **{("repro", target): files for target, files in mod.repro_inputs().items()}}
    for (kind, target), files in expected.items():
        committed = {p.name: p.read_bytes() for p in sorted((FUZZ / kind / target).iterdir())}
        assert committed == files, (kind, target, sorted(set(committed) ^ set(files)))
    spec = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    _, lib = problem_builder(spec)
    solver = Solver(lib, spec)
    for p in mod.random_hard(3):
        solver.reset()
        res = solver.solve(np.asarray(p), warm_start=False)
        assert res.status == "solved" and res.n_active >= DEFAULT_PDAS_AT, res
