"""The library's front door: ``mpcgen`` re-exports the public API, which takes enums (and
their values), reads status codes from the C enum and checks its ctypes mirrors."""
from __future__ import annotations

import ctypes
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mpcgen
from mpcgen import api, cases, status
from mpcgen.problem import Discretization, FeetMode, SolverKind

REPO = Path(__file__).resolve().parents[1]


def test_every_public_name_resolves():
    for name in mpcgen.__all__:
        assert getattr(mpcgen, name) is not None, name
    assert mpcgen.spec_for_robot is api.spec_for_robot
    assert mpcgen.build_problem.__module__ == "mpcgen.build"
    with pytest.raises(AttributeError):
        getattr(mpcgen, "no_such_name")


def test_light_modules_stay_light():
    """``import mpcgen`` and ``mpcgen.problem`` load neither CasADi nor Pinocchio (the API is
    imported on first use), so the CLIs start quickly and MUJOCO_GL stays settable."""
    code = "import sys, mpcgen, mpcgen.problem, mpcgen.cases, mpcgen.status; " \
           "print(sorted(m for m in ('casadi', 'pinocchio', 'mujoco') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO)
    assert out.stdout.strip() == "[]"


def test_spec_for_robot_takes_enums_or_their_values():
    a = api.spec_for_robot("mini_cheetah", horizon=6, dt=0.03, discretization=Discretization.EULER,
                           feet=FeetMode.PER_STEP, solver=SolverKind.ADMM)
    b = api.spec_for_robot("mini_cheetah", horizon=6, dt=0.03, discretization="euler", feet="per_step",
                           solver="admm")
    assert a == b and a.name == "mini_cheetah_n6" and a.mass == 9.0
    with pytest.raises(ValueError, match="horizon"):
        api.spec_for_robot("mini_cheetah", horizon=-1, dt=0.03)


def test_status_names_come_from_the_c_enums():
    """One source: the generator's enum; the runtime's enum has the same names and values."""
    rt = (REPO / "runtime" / "mpc_runtime.h").read_text()
    body = re.search(r"typedef enum mpc_status \{(.*?)\} mpc_status;", rt, re.S).group(1)
    runtime_enum = {int(c): n.lower() for n, c in re.findall(r"\bMPC_([A-Z_]+)\s*=\s*(-?\d+)", body)}
    assert status.STATUS_NAMES == runtime_enum
    assert status.STATUS_CODES == {n: c for c, n in runtime_enum.items()}
    assert status.status_name(99) == "unknown(99)"


def test_struct_mirrors_are_checked_against_the_library():
    class Lib:
        @staticmethod
        def good_size() -> int:
            return ctypes.sizeof(ctypes.c_double) * 2

        @staticmethod
        def bad_size() -> int:
            return 3

    class Two(ctypes.Structure):
        _fields_ = [("a", ctypes.c_double), ("b", ctypes.c_double)]

    status.check_struct_sizes(Lib(), {"good_size": Two, "not_exported": Two})
    with pytest.raises(RuntimeError, match="bad_size"):
        status.check_struct_sizes(Lib(), {"bad_size": Two})


def test_solve_cases_from_the_library():
    spec = api.spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    standing = cases.case_to_json(api.standing_case(spec))
    results = mpcgen.solve_cases([standing, {"horizon": 10}], solver=SolverKind.EXACT)
    assert [r["status"] for r in results] == ["solved", "invalid_input"]
    fz = np.array(results[0]["forces"])[:, 2]
    assert np.all(fz > 0) and abs(fz.sum() - spec.mass * spec.gravity) < 0.2 * spec.mass * spec.gravity
    assert "'dt'" in results[1]["error"] and results[1]["forces"] == [[0.0] * 3] * 4


def test_solve_builds_no_full_qp_export():
    """#10 item 5: what `mpcgen solve` builds for a case holds no *_qp_data.c."""
    spec = api.spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    case = api.standing_case(spec)
    folder, lib = mpcgen.build_problem(api.case_spec(case, SolverKind.EXACT))
    assert lib.exists() and (folder / "manifest.json").exists()
    assert not list(folder.glob("*_qp_data.c")) and not list(folder.glob("*qpd*"))


def test_cli_subcommands_are_wired():
    for command, option in (("sweep", "--resume"), ("check", "--reference"), ("solve", "--format"),
                            ("generate", "--export-full-qp")):
        res = subprocess.run([sys.executable, "-m", "mpcgen.cli", command, "--help"], capture_output=True,
                             text=True, cwd=REPO)
        assert res.returncode == 0 and option in res.stdout, (command, res.stderr)
