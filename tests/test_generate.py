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
