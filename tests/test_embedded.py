"""The solver on emulated Cortex-M boards (issue #13): the generated problem + runtime
cross-compiled with the strict flags for the Cortex-M4F (float, QEMU mps2-an386) and the
Cortex-M7 (double, mps2-an500), the bare-metal harness of embedded/ solving the MIT
sample and a recorded closed-loop run, forces compared with the x86 double build."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "embedded"))
import emb  # noqa: E402
from mpcgen import build  # noqa: E402
from mpcgen.problem import Scalar  # noqa: E402

TARGETS = list(emb.Target)


@pytest.fixture(scope="module")
def root() -> Path:
    """Build folders are keyed by content: reused while nothing they compile changed."""
    assert emb.toolchain_missing() == [], "run scripts/install-system-deps.sh"
    return build.cache_dir() / "embedded"


#: Issue #13's RAM budget at N = 10: static RAM of the whole M4F float build (problem +
#: runtime + harness), and the double workspace (M7).
M4F_STATIC_RAM_MAX = 64 * 1024
DOUBLE_WORKSPACE_MAX = 100 * 1024


def _run(target: emb.Target, horizon: int, params: np.ndarray, root: Path) -> emb.Run:
    return _run_and_sizes(target, horizon, params, root)[0]


def _run_and_sizes(target: emb.Target, horizon: int, params: np.ndarray, root: Path) -> tuple[emb.Run, dict]:
    spec = emb.problem_spec(horizon=horizon, scalar=target.scalar)
    b = emb.make_build(target=target, opt=emb.Opt.O2, spec=spec, folder=emb.generate(spec, root), root=root)
    elf = emb.link(b, params, jobs=emb.env_jobs())
    return emb.run_elf(target, elf, timeout=300), emb.section_sizes(elf)


def _x86_double(horizon: int, params: np.ndarray, root: Path) -> tuple[list[str], np.ndarray]:
    spec = emb.problem_spec(horizon=horizon, scalar=Scalar.DOUBLE)
    return emb.x86_solve(spec, emb.generate(spec, root), params)


def _check(target: emb.Target, run: emb.Run, statuses: list[str], ref: np.ndarray) -> float:
    """Asserts the acceptance tolerances; returns the figure of merit for the log."""
    assert run.scalar_bytes == (4 if target.scalar is Scalar.FLOAT else 8)
    assert abs(run.instructions_per_tick - emb.INSTRUCTIONS_PER_TICK) <= 1e-3 * emb.INSTRUCTIONS_PER_TICK
    assert all(c.setter_error == 0 and c.params_equal for c in run.cases)
    assert [c.status for c in run.cases] == statuses
    assert all(c.instructions > 0 for c in run.cases)
    # the runtime times itself through its clock hook (the board's timer): whole microseconds of
    # the update, within 2 us of the harness's own reading around mpc_solve
    assert all(c.solve_us > 0 for c in run.cases if c.setter_error == 0)
    assert max(abs(c.solve_us - c.ticks / emb.TICKS_PER_US) for c in run.cases) <= 2.0
    if target is emb.Target.M7:
        worst = float(np.max(np.abs(run.forces - ref)))
        assert worst <= emb.DOUBLE_ATOL
    else:
        worst = float(np.max(emb.float_error(run.forces, ref)))
        assert worst <= 1.0
    return worst


@pytest.mark.parametrize("target", TARGETS, ids=[t.value for t in TARGETS])
def test_mit_sample_on_the_board(target, root):
    """All 40 MIT cases (horizons 5, 10, 16) solved on the board as on x86."""
    lines = []
    for horizon, (params, mit_forces) in emb.mit_params().items():
        statuses, ref = _x86_double(horizon, params, root)
        assert statuses == ["solved"] * len(params)
        assert np.max(np.abs(ref - mit_forces)) <= 1e-6  # the x86 reference is MIT's answer
        run = _run(target, horizon, params, root)
        worst = _check(target, run, statuses, ref)
        lines.append(f"N={horizon}: {len(params)} cases, worst {worst:.2e}, "
                     f"median {np.median(run.instructions):,.0f} instructions")
    print(f"{target.value}: " + "; ".join(lines))


@pytest.mark.parametrize("target", TARGETS, ids=[t.value for t in TARGETS])
def test_recorded_binding_trot_on_the_board(target, root):
    """The 251 updates of the pushed MuJoCo trot on a mu = 0.3 floor (friction rows bind)."""
    params = emb.recorded_params("binding")
    statuses, ref = _x86_double(10, params, root)
    run, sections = _run_and_sizes(target, 10, params, root)
    worst = _check(target, run, statuses, ref)
    assert max(c.n_active for c in run.cases) > 0  # the set exercises the active set on the board too
    # the RAM budget (the case table is in its own flash section, not in .data/.bss)
    if target is emb.Target.M4F:
        assert sections.get(".data", 0) + sections.get(".bss", 0) <= M4F_STATIC_RAM_MAX
    else:
        assert run.workspace_bytes <= DOUBLE_WORKSPACE_MAX
    print(f"{target.value}: {len(params)} updates, worst {worst:.2e}, instructions median "
          f"{np.median(run.instructions):,.0f} max {run.instructions.max():,}")
