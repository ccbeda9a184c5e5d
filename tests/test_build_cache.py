"""The build cache (mpcgen.build): keyed on everything that determines its content, safe
when several processes build the same problem at once."""
from __future__ import annotations

import multiprocessing
import os
import shutil
from pathlib import Path

import numpy as np

from mpcgen import build, cases, codegen
from mpcgen.binding import Solver
from specs import std_spec

SPEC = std_spec(3)


def _lib_of(folder: Path) -> Path:
    return build.compile_shared(build.problem_sources(folder), include_dirs=[folder], name="libcache_test")


def _objects() -> dict[str, int]:
    d = build.cache_dir() / "obj"
    return {p.name: p.stat().st_mtime_ns for p in d.glob("*.o")} if d.exists() else {}


def test_emitter_change_rebuilds_and_same_output_reuses(tmp_path, monkeypatch):
    """A change in what the emitter writes gives new object and library keys; the same
    output again reuses the cached library and objects without compiling."""
    lib_a = _lib_of(codegen.generate(SPEC, tmp_path / "a"))
    objs_a, mtime_a = _objects(), lib_a.stat().st_mtime_ns

    # An emitter constant that reaches the output: the version written into the header.
    monkeypatch.setattr(codegen, "__version__", "0.0.0+cache-test")
    folder_b = codegen.generate(SPEC, tmp_path / "b")
    header_b = (folder_b / f"{SPEC.name}.h").read_text()
    assert "0.0.0+cache-test" in header_b, "the patched constant no longer reaches the output"
    lib_b = _lib_of(folder_b)
    assert lib_b != lib_a
    new_objs = set(_objects()) - set(objs_a)
    assert new_objs, "no object was rebuilt after the header changed"
    monkeypatch.undo()

    # Unchanged input (same emitted bytes, another folder): same library, nothing compiled.
    folder_c = codegen.generate(SPEC, tmp_path / "c")
    assert (folder_c / f"{SPEC.name}.h").read_text() == (tmp_path / "a" / f"{SPEC.name}.h").read_text()
    lib_c = _lib_of(folder_c)
    assert lib_c == lib_a and lib_c.stat().st_mtime_ns == mtime_a
    assert {k: v for k, v in _objects().items() if k in objs_a} == objs_a


def test_library_at_a_fixed_path_is_relinked_when_its_content_changes(tmp_path, monkeypatch):
    """compile_shared(out=PATH): the .sha256 stamp follows the objects, so a changed
    problem written to the same path is relinked, an unchanged one is not."""
    out = tmp_path / "lib" / "libfixed.so"
    folder = codegen.generate(SPEC, tmp_path / "p")
    build.compile_shared(build.problem_sources(folder), out, include_dirs=[folder])
    stamp1, mtime1 = out.with_suffix(".so.sha256").read_text(), out.stat().st_mtime_ns
    build.compile_shared(build.problem_sources(folder), out, include_dirs=[folder])
    assert out.stat().st_mtime_ns == mtime1
    monkeypatch.setattr(codegen, "__version__", "0.0.0+stamp-test")
    codegen.generate(SPEC, folder)
    build.compile_shared(build.problem_sources(folder), out, include_dirs=[folder])
    assert out.with_suffix(".so.sha256").read_text() != stamp1
    assert not list(out.parent.glob(".*tmp*")), "a temporary file was left behind"


def test_generator_source_change_gives_a_new_problem_key(tmp_path, monkeypatch):
    """The folder key covers the package's files by content: a copy of the package has
    the same key, an edited emitter (or C template) a new one."""
    key = build.problem_key(SPEC)
    copy = tmp_path / "mpcgen"
    shutil.copytree(build.PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    monkeypatch.setattr(build, "PACKAGE_DIR", copy)
    assert build.problem_key(SPEC) == key
    with open(copy / "condense.py", "a") as fh:
        fh.write("\n# an emitter edit\n")
    key_py = build.problem_key(SPEC)
    assert key_py != key
    with open(copy / "csrc" / "mpcg_linalg.c", "a") as fh:
        fh.write("\n/* a template edit */\n")
    assert build.problem_key(SPEC) not in (key, key_py)
    assert build.problem_key(std_spec(4)) != key  # and the options, of course


def test_build_problem_generates_once_per_key(monkeypatch):
    folder, lib = build.build_problem(SPEC)
    assert folder.name == f"{SPEC.name}-{build.problem_key(SPEC)}"

    def no_generate(*a, **k):
        raise AssertionError("generated again for an unchanged key")

    monkeypatch.setattr(codegen, "generate", no_generate)
    assert build.build_problem(SPEC) == (folder, lib)


# --------------------------------------------------------------------------
# several processes building the same problem into one fresh cache
# --------------------------------------------------------------------------

def _build_and_solve(cache: str, barrier) -> tuple[str, str, str, bytes]:
    os.environ["MPCGEN_CACHE"] = cache
    barrier.wait(timeout=120)  # start together
    folder, lib = build.build_problem(SPEC)
    solver = Solver(lib, SPEC)
    p = cases.random_case(np.random.default_rng(3), horizon=SPEC.horizon, kind="trotting").params(SPEC)
    res = solver.solve(p, warm_start=False)
    return str(folder), str(lib), res.status, res.u.tobytes()


def test_concurrent_builds_give_one_valid_build(tmp_path, monkeypatch):
    """4 processes (spawned, so no state shared) build the same problem into one empty
    cache at the same moment: all succeed with the same folder and library, which loads
    and solves identically, and no temporary file is left."""
    cache = tmp_path / "cache"
    ctx = multiprocessing.get_context("spawn")
    barrier = ctx.Manager().Barrier(4)
    with ctx.Pool(4) as pool:
        results = pool.starmap(_build_and_solve, [(str(cache), barrier)] * 4)
    folders, libs, statuses, us = zip(*results)
    assert len(set(folders)) == 1 and len(set(libs)) == 1, results
    assert set(statuses) == {"solved"}
    assert len(set(us)) == 1
    assert [p.name for p in cache.iterdir() if p.name.startswith(SPEC.name)] == [Path(folders[0]).name]
    assert list(cache.rglob("*.tmp*")) == [] and list(cache.glob(f".{SPEC.name}*")) == []
    assert (Path(folders[0]) / "manifest.json").exists()
    # The same build seen from this process: reused as it is (not relinked), same answer.
    mtime = Path(libs[0]).stat().st_mtime_ns
    monkeypatch.setenv("MPCGEN_CACHE", str(cache))
    folder, lib = build.build_problem(SPEC)
    assert (str(folder), str(lib)) == (folders[0], libs[0]) and lib.stat().st_mtime_ns == mtime


def test_makefiles_read_the_flags_from_mpcgen_build():
    """tests/c/Makefile, tests/fuzz/Makefile and embedded/Makefile take their strict flags
    from `python -m mpcgen.build --print-cflags` (none of them spells a flag of its own)."""
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "mpcgen.build", "--print-cflags"], capture_output=True, text=True,
                         check=True)
    assert res.stdout.split() == list(build.STRICT_CFLAGS)
    root = Path(__file__).parent.parent
    for path in (root / "tests" / "c" / "Makefile", root / "tests" / "fuzz" / "Makefile",
                 root / "embedded" / "Makefile"):
        makefile = path.read_text()
        assert "-m mpcgen.build --print-cflags" in makefile and "-Wconversion" not in makefile, path


def test_the_strict_flags_are_written_once():
    """No source, script or build file spells the strict flag list but mpcgen/cflags.py
    (docs aside, and generated folders, which are written from it): the bench harness,
    the embedded report and the fuzz builds once kept copies of their own."""
    root = Path(__file__).parent.parent
    tail = build.STRICT_CFLAGS[-2:]  # the last two flags, as a Python list or a command line
    needles = (" ".join(tail), ", ".join(f'"{f}"' for f in tail))
    folders = ("mpcgen", "runtime", "sim", "bench", "embedded", "tests", "scripts", ".ci")
    files = [root / "Makefile", *(p for d in folders for p in (root / d).rglob("*") if p.is_file())]
    spelled = sorted(str(p.relative_to(root)) for p in files
                     if p.suffix not in {".md", ".pyc", ".npz", ".png", ".json", ".parquet", ".so", ".o", ".a"}
                     and p.name != "cflags.py" and any(n in p.read_text(errors="replace") for n in needles))
    assert len(files) > 100 and not spelled, spelled
