"""Shared fixtures: generated and compiled problems, cached per session.

The suite builds into a fresh cache folder of its own (``MPCGEN_CACHE``, set here before
any test module is imported, removed at the end), so a run never reuses a build made by
another version of the generator, and never fills the user's ~/.cache/mpcgen.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from mpcgen import build, codegen  # noqa: E402
from mpcgen.problem import ProblemSpec  # noqa: E402

_SESSION_CACHE = tempfile.mkdtemp(prefix="mpcgen-test-cache-")
os.environ["MPCGEN_CACHE"] = _SESSION_CACHE


def pytest_unconfigure(config):
    shutil.rmtree(_SESSION_CACHE, ignore_errors=True)


_BUILT: dict[ProblemSpec, tuple[Path, Path]] = {}


def built_problem(spec: ProblemSpec, tmp_root: Path) -> tuple[Path, Path]:
    """(folder, shared library) of ``spec``, generated and compiled with strict flags."""
    if spec not in _BUILT:
        folder = codegen.generate(spec, tmp_root / spec.name)
        lib = build.compile_shared(build.problem_sources(folder), tmp_root / f"lib{spec.name}.so",
                                   include_dirs=[folder])
        _BUILT[spec] = (folder, lib)
    return _BUILT[spec]


@pytest.fixture(scope="session")
def build_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("problems")


@pytest.fixture(scope="session")
def problem_builder(build_root):
    def make(spec: ProblemSpec) -> tuple[Path, Path]:
        return built_problem(spec, build_root)
    return make
