"""Emission is deterministic and the committed generated/ folder is what it emits."""
from __future__ import annotations

import filecmp
import json
import re
import subprocess
import sys
from pathlib import Path

from mpcgen import codegen
from mpcgen.api import spec_for_robot

REPO = Path(__file__).resolve().parents[1]


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def test_generate_twice_is_byte_identical(tmp_path):
    spec = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    a = _files(codegen.generate(spec, tmp_path / "a"))
    b = _files(codegen.generate(spec, tmp_path / "b"))
    assert a == b
    assert "timestamp" not in json.loads(a["manifest.json"])


def test_committed_generated_folder_matches(tmp_path):
    """What `make generate` writes (the same CLI call) equals generated/ in git."""
    out = tmp_path / "mini_cheetah_n10"
    subprocess.run([sys.executable, "-m", "mpcgen.cli", "generate", "--robot", "mini_cheetah", "--horizon", "10",
                    "--dt", "0.026", "--out", str(out)], check=True, cwd=REPO)
    committed = REPO / "generated" / "mini_cheetah_n10"
    cmp = filecmp.dircmp(out, committed)
    assert not cmp.left_only and not cmp.right_only, (cmp.left_only, cmp.right_only)
    assert _files(out) == _files(committed)
    tracked = subprocess.run(["git", "ls-files", "--error-unmatch", "generated/mini_cheetah_n10"], cwd=REPO,
                             capture_output=True, text=True)
    assert tracked.returncode == 0, "generated/mini_cheetah_n10 is not tracked by git"


def test_manifest_describes_the_problem(tmp_path):
    spec = spec_for_robot("mini_cheetah", horizon=7, dt=0.03, discretization="euler", feet="per_step")
    folder = codegen.generate(spec, tmp_path / "p")
    man = json.loads((folder / "manifest.json").read_text())
    assert man["dimensions"] == {"N": 7, "nx": 13, "nu": 84, "nc": 140, "np": spec.layout.size, "nv_max": 84}
    assert man["options"]["discretization"] == "euler" and man["options"]["feet"] == "per_step"
    offs = {e["name"]: e["offset"] for e in man["parameters"]}
    assert offs == {k: v[0] for k, v in spec.layout.offsets().items()}
    header = (folder / f"{spec.name}.h").read_text()
    for name, off in offs.items():
        assert f"#define {spec.name.upper()}_P_{name.upper()} {off} " in header
    # every file is listed with its hash, and nothing else lies in the folder
    assert set(man["files"]) | {"manifest.json", "README.md"} == {p.name for p in folder.iterdir()}


def test_generate_from_any_urdf(tmp_path):
    """--urdf with an SRDF, and with an explicit standing configuration."""
    from mpcgen import model

    erd = model.example_robot_data_dir()
    urdf = erd / "go1_description" / "urdf" / "go1.urdf"
    srdf = erd / "go1_description" / "srdf" / "go1.srdf"
    out = tmp_path / "go1_custom"
    res = subprocess.run([sys.executable, "-m", "mpcgen.cli", "generate", "--urdf", str(urdf), "--srdf", str(srdf),
                          "--horizon", "12", "--name", "go1_custom", "--out", str(out)], cwd=REPO,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    man = json.loads((out / "manifest.json").read_text())
    assert man["dimensions"]["N"] == 12
    assert abs(man["defaults"]["mass"] - model.load_robot("go1").mass) < 1e-9
    q = model.load_robot("go1").q_standing
    spec = spec_for_robot("go1", horizon=5, dt=0.02, urdf=str(urdf), q_standing=list(q), name="go1_q")
    assert abs(spec.mass - model.load_robot("go1").mass) < 1e-9
    # a URDF without four feet is a clear error, not a crash
    bad = tmp_path / "arm.urdf"
    bad.write_text('<robot name="arm"><link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" '
                   'ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>')
    res = subprocess.run([sys.executable, "-m", "mpcgen.cli", "generate", "--urdf", str(bad), "--q-standing", "0", "0",
                          "0", "0", "0", "0", "1", "--out", str(tmp_path / "x")], cwd=REPO, capture_output=True,
                         text=True)
    assert res.returncode == 2, res.stderr
    assert "found" in res.stderr.lower() and ("feet" in res.stderr.lower() or "foot" in res.stderr.lower()), res.stderr


USER_FILES = {"my_main.c": "int main(void) { return 0; }\n", "config.h": "#define X 1\n",
              "settings.json": '{"a": 1}\n', "NOTES.md": "# notes\n"}


def _generate(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mpcgen.cli", "generate", *args], cwd=REPO, capture_output=True,
                          text=True)


def test_generate_never_deletes_user_files(tmp_path):
    """A non-empty folder that is not a generated problem is refused (nothing touched);
    with --force the problem is written beside the user's files, which survive it and
    every regeneration; only files of an earlier manifest are removed."""
    out = tmp_path / "proj"
    out.mkdir()
    for name, text in USER_FILES.items():
        (out / name).write_text(text)
    res = _generate("--horizon", "5", "--out", str(out))
    assert res.returncode == 2 and "--force" in res.stderr and "Traceback" not in res.stderr
    assert {p.name: p.read_text() for p in out.iterdir()} == USER_FILES
    assert _generate("--horizon", "5", "--out", str(out), "--force").returncode == 0
    first = json.loads((out / "manifest.json").read_text())["files"]
    # regenerate with another option set: the earlier problem's files go, the user's stay
    res = _generate("--horizon", "5", "--name", "other_n5", "--export-full-qp", "--out", str(out))
    assert res.returncode == 0, res.stderr
    names = {p.name for p in out.iterdir()}
    build_files = {"CMakeLists.txt", "Makefile"}  # same names in every folder: rewritten
    assert not (set(first) - build_files) & names  # every other file of the first generation removed ...
    assert "other_n5_casadi.c" in (out / "Makefile").read_text()
    assert "mini_cheetah_n5" not in (out / "Makefile").read_text() + (out / "CMakeLists.txt").read_text()
    for name, text in USER_FILES.items():  # ... and none of the user's
        assert (out / name).read_text() == text
    man = json.loads((out / "manifest.json").read_text())
    assert names == set(man["files"]) | {"manifest.json", "README.md"} | set(USER_FILES)
    assert "other_n5_qp_data.c" in names


def test_generate_rejects_bad_options_clearly(tmp_path):
    out = tmp_path / "x"
    cases = {("--dt", "inf"): "dt", ("--dt", "nan"): "dt", ("--horizon", "-1"): "horizon",
             ("--horizon", "0"): "horizon", ("--horizon", "501"): "at most 500",
             ("--name", "mpc"): "reserved", ("--name", "mpc_runtime"): "reserved",
             ("--name", "casadi"): "reserved", ("--name", "casadi_x"): "reserved", ("--name", "a" * 300): "64",
             ("--name", "Bad-Name"): "identifier", ("--mass", "inf"): "mass",
             ("--exact-pdas-dense", "-1"): "exact_pdas_dense", ("--exact-pdas-dense", "121"): "exact_pdas_dense"}
    for args, word in cases.items():
        res = _generate(*args, "--out", str(out))
        assert res.returncode == 2, (args, res.stderr)
        assert word in res.stderr and "Traceback" not in res.stderr, (args, res.stderr)
        assert "mini_cheetah_n-1" not in res.stderr
        assert not out.exists(), args  # nothing written for a rejected problem


def test_generate_states_the_pdas_options(tmp_path):
    """--exact-pdas-at and --exact-pdas-dense reach the generated config and the manifest."""
    out = tmp_path / "p"
    res = _generate("--horizon", "10", "--exact-pdas-at", "30", "--exact-pdas-dense", "8", "--out", str(out))
    assert res.returncode == 0, res.stderr
    header = (out / "mini_cheetah_n10.h").read_text()
    assert re.search(r"#define MINI_CHEETAH_N10_EXACT_PDAS_AT 30\b", header)
    assert re.search(r"#define MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY 8\b", header)
    opts = json.loads((out / "manifest.json").read_text())["options"]
    assert (opts["exact_pdas_at"], opts["exact_pdas_dense"]) == (30, 8)


def test_manifest_is_strict_json(tmp_path):
    spec = spec_for_robot("mini_cheetah", horizon=4, dt=0.03)
    folder = codegen.generate(spec, tmp_path / "m")

    def no_constants(name: str) -> None:
        raise AssertionError(f"manifest holds {name}")

    man = json.loads((folder / "manifest.json").read_text(), parse_constant=no_constants)
    assert man["defaults"]["dt"] == 0.03
    assert man["status"]["0"] == "solved" and man["options"]["export_full_qp"] is False


def test_options_left_out_mean_the_library_defaults():
    """`generate`, `demo` and `sim` without options ask for ProblemSpec's (and Scenario's)
    defaults: the CLIs read them from the dataclasses instead of spelling their own."""
    import dataclasses

    from mpcgen import cli
    from mpcgen.problem import ProblemSpec
    from mpcgen.sim.simulate import Scenario

    spec = {f.name: f.default for f in dataclasses.fields(ProblemSpec)}
    scenario = {f.name: f.default for f in dataclasses.fields(Scenario)}
    parser = cli.build_parser()
    gen = parser.parse_args(["generate"])
    assert (gen.robot, gen.horizon, gen.dt) == (spec["robot"], spec["horizon"], spec["dt"])
    assert (gen.discretization, gen.feet, gen.solver, gen.scalar) == tuple(
        spec[k].value for k in ("discretization", "feet", "solver", "scalar"))
    demo = parser.parse_args(["demo"])
    assert (demo.robot, demo.horizon, demo.dt) == (spec["robot"], spec["horizon"], spec["dt"])
    sim = parser.parse_args(["sim"])
    assert (sim.robot, sim.horizon) == (scenario["robot"], scenario["horizon"]) == (spec["robot"], spec["horizon"])
    assert sim.scalar == spec["scalar"].value
    assert (scenario["dt_mpc"], scenario["mu"]) == (spec["dt"], spec["mu"])
