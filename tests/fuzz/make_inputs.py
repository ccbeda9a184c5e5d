"""Writes the committed seed corpus (corpus/<target>/) and the reproducers of fixed
findings (repro/<target>/) of the fuzz targets, in the input formats documented in
fuzz_solve.c and fuzz_runtime.c. Deterministic: re-running it rewrites the same bytes.

    .venv/bin/python tests/fuzz/make_inputs.py
"""
from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from mpcgen.bench.hard_sets import random_hard_params, spec_for
from mpcgen.cases import parse_case

HERE = Path(__file__).resolve().parent
MIT_SAMPLE = HERE.parents[1] / "tests" / "data" / "mit_reference_sample.json"
# offsets of the committed problem (generated/mini_cheetah_n10/mini_cheetah_n10.h)
OFF = {"position": 0, "velocity": 3, "quaternion": 6, "angular_velocity": 10, "feet": 13, "reference": 25,
       "contacts": 145, "mass": 185, "inertia": 186, "mu": 195, "f_max": 196, "weights": 197, "alpha": 209,
       "gravity": 210, "dt": 211}
NP = 212


def mit_params(index: int) -> np.ndarray:
    """Parameter vector of the index-th horizon-10 case of the MIT sample."""
    cases = [c for c in json.loads(MIT_SAMPLE.read_text())["cases"] if c["horizon"] == 10]
    case = parse_case(cases[index])
    p = case.params(case.spec("mini_cheetah_n10"))
    assert p.size == NP
    return p


def random_hard(count: int) -> np.ndarray:
    """Random hard cases (the bench's random_hard set, its own seed): each binds 39-69 rows
    at N = 10, so the exact solver spends it in its PDAS phase."""
    p = random_hard_params(spec_for("mini_cheetah", 10), count, seed=2026)
    assert p.shape[1] == NP
    return p


def solve_raw(p: np.ndarray, *, solves: int = 1, warm: bool = False, budget: int = 0, shift: int = 0) -> bytes:
    """fuzz_solve input: raw mode, the whole parameter vector."""
    assert 1 <= solves <= 4
    flags = (solves - 1) | (int(warm) << 4) | (budget << 5)
    return bytes([flags, 1 | (shift << 1)]) + struct.pack(f"<{p.size}d", *p)


def solve_edits(edits: list[tuple[int, int, float]], *, solves: int = 1, warm: bool = False,
                budget: int = 0) -> bytes:
    """fuzz_solve input: edits (offset, op, value) of the nominal standing case."""
    flags = (solves - 1) | (int(warm) << 4) | (budget << 5)
    return bytes([flags, 2]) + b"".join(struct.pack("<HBd", o, op, v) for o, op, v in edits)


def op(code: int, fmt: str = "", *args) -> bytes:
    return bytes([code]) + (struct.pack("<" + fmt, *args) if fmt else b"")


SOLVE = op(16)


def runtime_inputs() -> dict[str, bytes]:
    trot = op(11, "B", 2) + b"".join(op(14, "B", 13) + SOLVE for _ in range(4))
    return {
        "stand": b"\x01" + SOLVE + SOLVE,
        "trot": b"\x01" + op(9, "4d", 1.0, 0.0, 0.3, 0.29) + trot,
        "robot": b"\x01" + op(0, "7d", 12.0, 0.1, 0.3, 0.3, 0.0, 0.0, 0.0) + op(1, "d", 0.2)
        + op(2, "d", 60.0) + op(3, "d", 0.02) + op(4, "d", 9.7) + op(5, "Bdd", 5, 40.0, 1e-5) + SOLVE,
        "state": b"\x01" + op(6, "Bd", 3, 0.8) + op(6, "Bd", 7, 0.2) + op(6, "Bd", 12, 2.0) + op(7, "Bd", 2, -0.2)
        + SOLVE,
        "reference": b"\x01" + op(8, "Hd", 5, 0.35) + op(8, "Hd", 16, 0.5) + op(10, "HB", 3, 0) + op(10, "HB", 6, 0)
        + op(15, "BB", 12, 1) + SOLVE + op(14, "B", 1) + SOLVE,
        "custom_gait": b"\x01" + op(12, "B4B4B", 10, 0, 5, 5, 0, 5, 5, 5, 5) + op(13, "B", 9) + trot,
        "not_ready": b"\x00" + SOLVE + op(6, "Bd", 0, 0.1) + SOLVE,
    }


def solve_inputs() -> dict[str, bytes]:
    out = {f"mit{i}": solve_raw(mit_params(i)) for i in (0, 2, 5, 9)}
    out["mit2_warm"] = solve_raw(mit_params(2), solves=3, warm=True, shift=1)
    out["mit5_budget2"] = solve_raw(mit_params(5), budget=2)
    out["nominal"] = solve_edits([])
    out["push"] = solve_edits([(OFF["velocity"], 0, 1.5), (OFF["angular_velocity"] + 2, 0, 2.0),
                               (OFF["mu"], 0, 0.1)], solves=2, warm=True)
    out["trot"] = solve_edits([(4 * i + leg, 3, 0.0) for i in range(0, 10)
                               for leg in ((1, 2) if i % 10 < 5 else (0, 3))] + [(OFF["velocity"], 0, 1.0)])
    out["tight_fmax"] = solve_edits([(OFF["f_max"], 0, 25.0), (OFF["velocity"] + 2, 0, -1.0)])
    hard = random_hard(3)
    out.update({f"random_hard{i}": solve_raw(hard[i]) for i in range(2)})
    out["random_hard2_warm"] = solve_raw(hard[2], solves=3, warm=True)
    out["random_hard2_budget3"] = solve_raw(hard[2], budget=3)
    return out


def repro_inputs() -> dict[str, dict[str, bytes]]:
    """Findings of issue 10, each as an input of the target that reproduces it."""
    p_z = mit_params(0)
    p_z[OFF["position"] + 2] = 1.37e33   # step search kept t1 = big: drop of row -1 (segfault at -O2)
    p_x = mit_params(0)
    p_x[OFF["position"]] = -3.9266276924140956e34
    p_mu = mit_params(2)
    p_mu[OFF["mu"]] = 1e-200             # "solved" with fx = -23 N on unloaded feet
    solve = {"z_1e33": solve_raw(p_z), "x_m3.9e34": solve_raw(p_x, solves=3),
                        "mu_1e-200": solve_raw(p_mu), "huge_1e12": solve_edits(
                            [(OFF["position"], 0, 1e12), (OFF["velocity"] + 1, 0, -3e11), (OFF["f_max"], 0, 1e12)])}
    return {
        "solve_exact": solve, "solve_admm": solve,
        "runtime": {"z_1e50_x10": b"\x01" + op(6, "Bd", 2, 1e50) + SOLVE * 10,
                    "x_m3.9e34": b"\x01" + op(6, "Bd", 0, -3.9266276924140956e34) + op(6, "Bd", 3, 0.5) + SOLVE * 3,
                    "mu_1e-200": b"\x01" + op(1, "d", 1e-200) + op(6, "Bd", 3, 1.0) + SOLVE},
    }


def write(folder: Path, files: dict[str, bytes]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        (folder / name).write_bytes(data)


def main() -> None:
    write(HERE / "corpus" / "solve_exact", solve_inputs())
    write(HERE / "corpus" / "solve_admm", solve_inputs())
    write(HERE / "corpus" / "runtime", runtime_inputs())
    for target, files in repro_inputs().items():
        write(HERE / "repro" / target, files)


if __name__ == "__main__":
    main()
