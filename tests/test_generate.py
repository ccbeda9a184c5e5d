"""Emission is deterministic and the committed generated/ folder is what it emits."""
from __future__ import annotations

import filecmp
import json
import subprocess
import sys
from pathlib import Path

from mpcgen import codegen
from mpcgen.cli import spec_for_robot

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
