"""The problem's defaults in its header and the runtime starting from them (issue #11, item 4):
``mpcgen.emit_defaults`` writes them as C macros that read back the spec's own doubles, and
``mpc_init`` of a go1 problem starts with go1's mass and inertia, not the Mini Cheetah's."""
from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from mpcgen import api, build, emit_defaults
from mpcgen.problem import MIT_INERTIA, MIT_MASS, ProblemSpec
from mpcgen.runtime import Runtime

SCALARS = ("MASS", "MU", "F_MAX", "ALPHA", "GRAVITY", "DT", "STANDING_HEIGHT")
ARRAYS = {"INERTIA": 9, "WEIGHTS": 12}


def _odd_spec() -> ProblemSpec:
    """Values whose shortest decimal forms are long and negative (off-diagonal inertia)."""
    inertia = ((0.1 + 1e-17, -1.0 / 3.0, 2e-7), (-1.0 / 3.0, 0.7000000000000001, -0.0), (2e-7, -0.0, 1e3 / 7.0))
    return ProblemSpec(name="odd_defaults", horizon=3, mass=12.345678901234567, inertia=inertia, mu=0.1 + 0.2,
                       f_max=1e300, gravity=9.80665, weights=tuple(1.0 / (k + 3) for k in range(12)),
                       alpha=1.2345e-13, dt=1.0 / 60.0, standing_height=0.31)


def _values(spec: ProblemSpec) -> dict[str, list[float]]:
    return {"MASS": [spec.mass], "MU": [spec.mu], "F_MAX": [spec.f_max], "ALPHA": [spec.alpha],
            "GRAVITY": [spec.gravity], "DT": [spec.dt], "STANDING_HEIGHT": [spec.standing_height],
            "INERTIA": [v for row in spec.inertia for v in row], "WEIGHTS": list(spec.weights)}


def test_block_is_documented_deterministic_and_narrow():
    spec = _odd_spec()
    block = emit_defaults.defaults_block(spec, "ODD_DEFAULTS")
    assert block == emit_defaults.defaults_block(spec, "ODD_DEFAULTS") and block.endswith("\n")
    assert max(len(line) for line in block.splitlines()) <= emit_defaults.MAX_COLUMNS
    lines = block.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("#define"):
            assert lines[i - 1].startswith("/**"), f"undocumented: {line}"
    names = re.findall(r"#define (ODD_DEFAULTS_DEFAULT_[A-Z_]+)", block)
    assert sorted(names) == sorted(f"ODD_DEFAULTS_DEFAULT_{n}" for n in (*SCALARS, *ARRAYS))


def test_c_reads_back_the_specs_doubles(tmp_path):
    """Every macro, compiled with the strict flags, is bit for bit the spec's value."""
    spec = _odd_spec()
    prints = []
    for name in SCALARS:
        prints.append(f'    printf("{name} %a\\n", (double)ODD_DEFAULTS_DEFAULT_{name});')
    for name, n in ARRAYS.items():
        prints.append(f"    {{ static const double v[{n}] = ODD_DEFAULTS_DEFAULT_{name}; int i;")
        prints.append(f'      for (i = 0; i < {n}; ++i) printf("{name} %a\\n", v[i]); }}')
    src = tmp_path / "defaults_main.c"
    src.write_text("#include <stdio.h>\n" + emit_defaults.defaults_block(spec, "ODD_DEFAULTS")
                   + "int main(void)\n{\n" + "\n".join(prints) + "\n    return ODD_DEFAULTS_HAS_DEFAULTS - 1;\n}\n")
    exe = build.compile_executable([src], name="defaults_main")
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    got: dict[str, list[float]] = {}
    for line in filter(None, out):
        key, hexval = line.split()
        got.setdefault(key, []).append(float.fromhex(hexval))
    want = _values(spec)
    assert got.keys() == want.keys()
    for key, values in want.items():
        assert [v.hex() for v in got[key]] == [float(v).hex() for v in values], key


def test_non_finite_default_is_refused():
    with pytest.raises(ValueError, match="finite"):
        emit_defaults.c_double(float("nan"))


def test_go1_runtime_starts_with_go1_mass_and_inertia():
    spec = api.spec_for_robot("go1", horizon=4, dt=0.02)
    assert spec.mass != MIT_MASS and spec.inertia != MIT_INERTIA  # else the test proves nothing
    rt = Runtime(spec)  # Runtime() calls mpc_init
    got = spec.layout.unpack(rt.params())
    assert float(got["mass"][0]) == spec.mass
    assert np.array_equal(np.asarray(got["inertia"]).reshape(3, 3), np.asarray(spec.inertia))
    assert float(got["dt"][0]) == spec.dt and float(got["mu"][0]) == spec.mu
    assert np.array_equal(np.asarray(got["weights"]).reshape(-1), np.asarray(spec.weights))
    # the reference generator holds the robot's own standing height
    feet = np.array([[0.19, -0.11, -1.0], [0.19, 0.11, -1.0], [-0.19, -0.11, -1.0], [-0.19, 0.11, -1.0]])
    rt.set_state([0.0, 0.0, spec.standing_height], np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(3))
    rt.set_feet(feet * np.array([1.0, 1.0, spec.standing_height]))
    assert rt.solve() == "solved"
    ref, _ = rt.reference()
    assert np.allclose(np.asarray(ref).reshape(-1, 12)[:, 5], spec.standing_height, rtol=0, atol=1e-12)
