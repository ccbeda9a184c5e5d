"""Shared fixtures: generated and compiled problems, cached per session."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from mpcgen import build, codegen  # noqa: E402
from mpcgen.problem import ProblemSpec  # noqa: E402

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
