"""The C runtime (runtime/) tested as C: cmocka unit tests (plain and under ASan + UBSan),
a 1000-update soak under ASan + UBSan and under valgrind memcheck (tests/c/), on the committed problem and on a
per-step-feet and an ADMM problem; plus the Python binding's gait table against
mpcgen.gait.

Needs a C compiler, make, valgrind and cmocka (scripts/install-system-deps.sh). A
missing tool fails the tests with that message: nothing is skipped. Builds go to
build/tests-c/ at the repository root (make rebuilds only what changed); the builds and
runs of all problems go in parallel.
"""
from __future__ import annotations

import concurrent.futures
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from mpcgen import build, codegen
from mpcgen.gait import GAITS, Gait
from mpcgen.problem import FeetMode, ProblemSpec, SolverKind
from mpcgen.runtime import RUNTIME_SOURCES, Runtime, runtime_dir

REPO = Path(__file__).resolve().parents[1]
TESTS_C = REPO / "tests" / "c"
BUILD_ROOT = REPO / "build" / "tests-c"
COMMITTED = REPO / "generated" / "mini_cheetah_n10"
SOAK_SOLVES = 1000
INSTALL_HINT = "run `bash scripts/install-system-deps.sh` (as root) to install it"

# name -> spec of the problems generated for these tests (the committed one is used as is)
EXTRA_PROBLEMS = {
    "rt_n10_per_step": ProblemSpec(name="rt_n10_per_step", horizon=10, feet=FeetMode.PER_STEP),
    "rt_n10_admm": ProblemSpec(name="rt_n10_admm", horizon=10, solver=SolverKind.ADMM),
}
PROBLEMS = ["mini_cheetah_n10", *EXTRA_PROBLEMS]
TARGETS = ["test", "test-asan", "asan", "valgrind"]


# --------------------------------------------------------------------------
# tools
# --------------------------------------------------------------------------

def _require_tools() -> None:
    cc = os.environ.get("CC", "cc")
    for tool in (cc, "make", "valgrind"):
        if shutil.which(tool) is None:
            pytest.fail(f"`{tool}` not found: the C runtime tests need it; {INSTALL_HINT}", pytrace=False)
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "probe.c"
        src.write_text("#include <stdarg.h>\n#include <stddef.h>\n#include <stdint.h>\n#include <setjmp.h>\n"
                       "#include <cmocka.h>\nint main(void) { return 0; }\n")
        res = subprocess.run([cc, str(src), "-o", str(Path(tmp) / "probe"), "-lcmocka"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            pytest.fail(f"the cmocka C test framework is missing (libcmocka-dev): {res.stderr.strip()}; "
                        f"{INSTALL_HINT}", pytrace=False)


# --------------------------------------------------------------------------
# problems
# --------------------------------------------------------------------------

def _problem_folder(spec: ProblemSpec) -> Path:
    """Generate ``spec`` under build/tests-c/problems, unless the folder already holds it
    (same build.problem_key: options, and the generator's own files and version)."""
    folder = BUILD_ROOT / "problems" / spec.name
    key = build.problem_key(spec)
    stamp = folder / ".problem_key"
    if not (stamp.exists() and stamp.read_text() == key):
        if folder.exists():
            shutil.rmtree(folder)
        codegen.generate(spec, folder)
        build.atomic_write_text(stamp, key)
    return folder


def _folder_of(name: str) -> Path:
    return COMMITTED if name == "mini_cheetah_n10" else _problem_folder(EXTRA_PROBLEMS[name])


# --------------------------------------------------------------------------
# make, in parallel
# --------------------------------------------------------------------------

class Run:
    """One finished make invocation."""

    def __init__(self, cmd: list[str], res: subprocess.CompletedProcess, seconds: float):
        self.cmd, self.returncode, self.stdout, self.stderr = cmd, res.returncode, res.stdout, res.stderr
        self.seconds = seconds

    def describe(self) -> str:
        return (f"$ {' '.join(self.cmd)}\nexit {self.returncode} after {self.seconds:.1f} s\n"
                f"--- stdout (tail) ---\n{self.stdout[-6000:]}\n--- stderr (tail) ---\n{self.stderr[-6000:]}")


def _make(name: str, folder: Path, target: str, jobs: int = 1) -> Run:
    cmd = ["make", "--no-print-directory", "-C", str(TESTS_C), f"-j{jobs}", target,
           f"PROBLEM_DIR={folder}", f"PROBLEM={name}", f"BUILD_DIR={BUILD_ROOT / name}",
           f"SOAK_SOLVES={SOAK_SOLVES}", f"PYTHON={sys.executable}"]
    # a parent make (e.g. `make test`) must not pass its flags or overrides down
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES")}
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
    return Run(cmd, res, time.perf_counter() - t0)


@pytest.fixture(scope="module")
def c_runs():
    """{(problem, target): Future[Run]}: every problem built, then its unit tests, ASan
    soak and valgrind soak run, all on a pool as wide as the machine."""
    _require_tools()
    folders = {name: _folder_of(name) for name in PROBLEMS}
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2))
    builds = {name: pool.submit(_make, name, folder, "all", 2) for name, folder in folders.items()}

    def after_build(name: str, target: str) -> Run:
        b = builds[name].result()
        if b.returncode != 0:
            return b
        return _make(name, folders[name], target)

    # valgrind first: the slowest runs start as soon as their build is done
    order = [(n, t) for t in ("valgrind", "asan", "test-asan", "test") for n in PROBLEMS]
    futures = {key: pool.submit(after_build, *key) for key in order}
    yield futures
    pool.shutdown(wait=True)
    lines = [f"{name:20s} build {builds[name].result().seconds:6.1f} s" for name in PROBLEMS]
    lines += [f"{n:20s} {t:8s} {f.result().seconds:6.1f} s" for (n, t), f in futures.items()]
    (BUILD_ROOT / "timings.txt").write_text("\n".join(lines) + "\n")


def _run(c_runs, name: str, target: str) -> Run:
    run = c_runs[(name, target)].result()
    assert run.returncode == 0, run.describe()
    return run


@pytest.mark.parametrize("target", ["test", "test-asan"], ids=["plain", "asan_ubsan"])
@pytest.mark.parametrize("name", PROBLEMS)
def test_c_unit_tests(c_runs, name, target):
    """cmocka: MIT gait transcription, setter rejections, solves, reference rows; plain
    and built with -fsanitize=address,undefined -fno-sanitize-recover=all."""
    run = _run(c_runs, name, target)
    out = run.stdout + run.stderr
    for marker in ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:"):
        assert marker not in out, run.describe()
    ran = re.search(r"\[=+\] (\d+) test\(s\) run\.", out)
    passed = re.search(r"\[  PASSED  \] (\d+) test\(s\)\.", out)
    assert ran and passed, run.describe()
    assert int(ran.group(1)) >= 28 and passed.group(1) == ran.group(1), run.describe()
    assert "FAILED" not in out, run.describe()


def _check_soak(run: Run) -> None:
    out = run.stdout + run.stderr
    assert re.search(rf"^soak: {SOAK_SOLVES} passed, 0 failed$", run.stdout, re.M), run.describe()
    assert f"soak: {SOAK_SOLVES} updates on" in run.stdout, run.describe()
    for gait in ("trotting", "trot_running", "bounding", "pronking", "pacing", "galloping", "walking",
                 "standing", "custom"):
        assert re.search(rf"\b{gait} [1-9]", run.stdout), f"gait {gait} not used\n{run.describe()}"
    rejected = re.search(r"(\d+) invalid inputs rejected", run.stdout)
    assert rejected and int(rejected.group(1)) > 50, run.describe()
    for marker in ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:", "Invalid read",
                   "Invalid write", "uninitialised", "definitely lost"):
        assert marker not in out, run.describe()


@pytest.mark.parametrize("name", PROBLEMS)
def test_c_soak_asan_ubsan(c_runs, name):
    """1000 updates built with -fsanitize=address,undefined -fno-sanitize-recover=all."""
    _check_soak(_run(c_runs, name, "asan"))


@pytest.mark.parametrize("name", PROBLEMS)
def test_c_soak_valgrind(c_runs, name):
    """The same 1000 updates at -O1 -g under valgrind --error-exitcode=1 --leak-check=full."""
    run = _run(c_runs, name, "valgrind")
    _check_soak(run)
    # valgrind runs with -q: anything it prints (==pid== lines) is a finding
    assert not re.search(r"^==\d+==", run.stderr, re.M), run.describe()


# --------------------------------------------------------------------------
# Python binding: runtime gait table == mpcgen.gait
# --------------------------------------------------------------------------

ITERATIONS_PER_STEP = 13
FEET_STAND = np.array([[0.19, -0.11, -0.29], [0.19, 0.11, -0.29], [-0.19, -0.11, -0.29], [-0.19, 0.11, -0.29]])


def _runtime_lib(spec: ProblemSpec, folder: Path) -> Path:
    """The runtime and the problem in one shared library (-O0: quick to build; cached)."""
    rdir = runtime_dir()
    sources = [*build.problem_sources(folder), *(rdir / s for s in RUNTIME_SOURCES)]
    return build.compile_shared(sources, BUILD_ROOT / "python" / f"libmpcrt_{spec.name}.so",
                                include_dirs=[folder, rdir], cflags=(*build.STRICT_CFLAGS, "-O0"),
                                defines=[f"MPC_PROBLEM={spec.name}", f"MPC_PROBLEM_UPPER={spec.name.upper()}"])


@pytest.fixture(scope="module", params=[5, 10, 16], ids=lambda h: f"N{h}")
def runtime(request):
    horizon = request.param
    if horizon == 10:
        spec, folder = ProblemSpec(name="mini_cheetah_n10", horizon=10), COMMITTED
    else:
        spec = ProblemSpec(name=f"rt_gait_n{horizon}", horizon=horizon)
        folder = _problem_folder(spec)
    rt = Runtime(spec, lib_path=_runtime_lib(spec, folder))
    rt.set_state([0.0, 0.0, 0.29], np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(3))
    rt.set_feet(FEET_STAND)
    rt.set_command(vx=0.5, height=0.29)
    return rt


def _check_gait(rt: Runtime, gait: Gait, *, custom: bool) -> None:
    """Two full cycles, every control tick: the table of each solve is gait.table(N, segment)."""
    n = rt.horizon
    if custom:
        rt.set_custom_gait(gait.segments, gait.offsets, gait.durations)
    else:
        rt.set_gait(gait.name)
    for tick in range(2 * ITERATIONS_PER_STEP * gait.segments):
        segment = (tick // ITERATIONS_PER_STEP) % gait.segments
        assert rt.solve() == "solved"
        _, table = rt.reference()
        expected = gait.table(n, segment)
        assert np.array_equal(table, expected), (gait.name, tick, table, expected)
        assert rt.gait_state().segment == segment
        u = rt.solution()  # N x 4 x 3
        assert np.all(np.isfinite(u))
        assert np.all(u[table == 0] == 0.0), (gait.name, tick)
        rt.advance_gait()


@pytest.mark.parametrize("gait_name", list(GAITS))
def test_python_runtime_gait_table_matches_mpcgen_gait(runtime, gait_name):
    _check_gait(runtime, GAITS[gait_name], custom=False)


def test_python_runtime_custom_gait_table(runtime):
    for gait in (Gait("custom", 7, (0, 1, 3, 6), (3, 0, 7, 2)), Gait("custom", 16, (0, 8, 8, 0), (8, 8, 8, 8))):
        _check_gait(runtime, gait, custom=True)
