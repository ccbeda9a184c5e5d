"""Two generated problems and their runtimes in one C program (issue #11, item 4).

Each problem's runtime is compiled with -DMPC_PREFIX=<problem> (symbols <problem>_mpc_...);
the problem-independent runtime files (gait, reference, POSIX clock) are linked once. The
program solves a standing case on each problem and prints status, forces and the parameters
mpc_init started from; the forces must be those of each problem's own Python Runtime. The
clock hook is checked there too: no clock gives 0, a clock that wraps gives the true span.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from mpcgen import api, build
from mpcgen.problem import ProblemSpec
from mpcgen.runtime import Runtime, runtime_dir

SHARED_RUNTIME = ("mpc_gait.c", "mpc_reference.c", "mpc_clock_posix.c")

SIDE_C = """\
#define MPC_PROBLEM {name}
#define MPC_PROBLEM_UPPER {upper}
#define MPC_PREFIX {name}
#include "mpc_runtime.h"
#include "mpc_clock_posix.h"

#include <stdio.h>

static mpc_runtime rt;
static const double feet[12] = {{{feet}}};
static uint32_t fake_now = 0xFFFFFFF0u;

/* A clock that wraps during the solve: 0xFFFFFFF0, then 0x00000020 (a span of 48 us). */
static uint32_t fake_clock(void)
{{
    uint32_t t = fake_now;
    fake_now += 0x30u;
    return t;
}}

/* Solves the standing case three times (no clock, the fake clock, the POSIX clock). */
int side_{name}(void)
{{
    const double zero[3] = {{0.0, 0.0, 0.0}}, q[4] = {{1.0, 0.0, 0.0, 0.0}};
    double pos[3] = {{0.0, 0.0, {height}}}, f[12], p[{upper}_NP];
    mpc_info info;
    int i, status;
    if (mpc_init(&rt) != MPC_OK) return 1;
    if (mpc_set_state(&rt, pos, zero, q, zero) != MPC_OK || mpc_set_feet(&rt, feet) != MPC_OK) return 1;
    status = mpc_solve(&rt);
    (void)mpc_get_info(&rt, &info);
    printf("{name} no_clock %.17g\\n", info.solve_time_us);
    (void)mpc_set_clock(&rt, fake_clock);
    (void)mpc_solve(&rt);
    (void)mpc_get_info(&rt, &info);
    printf("{name} fake_clock %.17g\\n", info.solve_time_us);
    (void)mpc_set_clock(&rt, mpc_clock_posix_us);
    (void)mpc_solve(&rt);
    (void)mpc_get_info(&rt, &info);
    printf("{name} posix_clock %.17g\\n", info.solve_time_us);
    (void)mpc_get_forces(&rt, f);
    (void)mpc_get_params(&rt, p);
    printf("{name} status %d horizon %d\\n", status, mpc_horizon());
    printf("{name} mass %.17g gravity %.17g\\n", p[{upper}_P_MASS], p[{upper}_P_GRAVITY]);
    printf("{name} forces");
    for (i = 0; i < 12; ++i) printf(" %a", f[i]);
    printf("\\n");
    return 0;
}}
"""


def _specs() -> list[ProblemSpec]:
    return [ProblemSpec(name="two_mc_n10", horizon=10),
            api.spec_for_robot("go1", horizon=16, dt=0.02, name="two_go1_n16")]


def _feet(spec: ProblemSpec) -> np.ndarray:
    return np.array([[0.19, -0.11, -1.0], [0.19, 0.11, -1.0], [-0.19, -0.11, -1.0], [-0.19, 0.11, -1.0]]) \
        * np.array([1.0, 1.0, spec.standing_height])


def _sources(spec: ProblemSpec, folder: Path, tmp: Path) -> list[Path]:
    """The problem's .c files, its prefixed runtime and its side of the program."""
    name = spec.name
    runtime = tmp / f"rt_{name}.c"  # the runtime's text, so that the object key follows it
    runtime.write_text(f"#define MPC_PROBLEM {name}\n#define MPC_PROBLEM_UPPER {name.upper()}\n"
                       f"#define MPC_PREFIX {name}\n" + (runtime_dir() / "mpc_runtime.c").read_text())
    side = tmp / f"side_{name}.c"
    side.write_text(SIDE_C.format(name=name, upper=name.upper(), height=repr(spec.standing_height),
                                  feet=", ".join(repr(float(v)) for v in _feet(spec).reshape(-1))))
    return [*build.problem_sources(folder), runtime, side]


def _parse(text: str) -> dict[str, dict[str, list[str]]]:
    out: dict[str, dict[str, list[str]]] = {}
    for line in text.splitlines():
        name, key, *rest = line.split()
        out.setdefault(name, {})[key] = rest
    return out


def _python_forces(spec: ProblemSpec) -> np.ndarray:
    rt = Runtime(spec)
    rt.set_state([0.0, 0.0, spec.standing_height], np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(3))
    rt.set_feet(_feet(spec))
    assert rt.solve() == "solved"
    return rt.forces().reshape(-1)


@pytest.fixture(scope="module")
def program_output(tmp_path_factory) -> dict[str, dict[str, list[str]]]:
    tmp = tmp_path_factory.mktemp("two_problems")
    specs = _specs()
    folders = [build.build_problem(s)[0] for s in specs]
    sources = [src for s, f in zip(specs, folders) for src in _sources(s, f, tmp)]
    main = tmp / "two_main.c"
    main.write_text("".join(f"int side_{s.name}(void);\n" for s in specs) + "int main(void)\n{\n    return "
                    + " + ".join(f"side_{s.name}()" for s in specs) + ";\n}\n")
    rdir = runtime_dir()
    exe = build.compile_executable([*sources, *(rdir / f for f in SHARED_RUNTIME), main], name="two_problems",
                                   include_dirs=[*folders, rdir])
    res = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    return _parse(res.stdout)


@pytest.mark.parametrize("index", [0, 1], ids=["mini_cheetah_n10", "go1_n16"])
def test_each_problem_solves_as_its_own_runtime(program_output, index):
    spec = _specs()[index]
    got = program_output[spec.name]
    assert got["status"] == ["0", "horizon", str(spec.horizon)]
    forces = np.array([float.fromhex(v) for v in got["forces"]])
    mass, gravity = float(got["mass"][0]), float(got["mass"][2])
    # standing on the reference: the feet carry about the weight the runtime was given (the first
    # step of a horizon without terminal cost carries more: 1.09 m g at N = 10, 1.30 at N = 16,
    # as in the Python Runtime) and push no net sideways
    total = forces.reshape(4, 3).sum(axis=0)
    assert 0.8 * mass * gravity <= total[2] <= 1.5 * mass * gravity
    assert np.max(np.abs(total[:2])) <= 1e-6 * mass * gravity
    assert np.max(np.abs(forces - _python_forces(spec))) <= 1e-9


def test_the_two_problems_differ(program_output):
    """The program holds two different problems (else one could stand in for both)."""
    a, b = (program_output[s.name] for s in _specs())
    assert a["status"][2] != b["status"][2] and a["forces"] != b["forces"]


@pytest.mark.parametrize("index", [0, 1], ids=["mini_cheetah_n10", "go1_n16"])
def test_clock_hook(program_output, index):
    got = program_output[_specs()[index].name]
    assert float(got["no_clock"][0]) == 0.0  # mpc_init leaves no clock
    assert float(got["fake_clock"][0]) == 48.0  # 0xFFFFFFF0 -> 0x20 across the wrap
    posix = float(got["posix_clock"][0])  # links and runs; whole microseconds
    assert posix >= 0.0 and posix == int(posix)
