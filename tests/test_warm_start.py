"""Issue #12 item 3, a warm start that always pays: on every recorded closed-loop hard set
(bench/data/hard_*_n10.npz, _n16.npz; 520 consecutive MPC problems each) the warm-started
exact solver, replayed in order through the bench's C harness as ``make bench`` does
(``bench_update.c`` mode warm: each problem warm-started from the previous one, shift 1),
takes in total no more iterations than cold, at least 40 % fewer on the binding sets
(an active constraint in >= 10 % of the problems, bench.hard.BINDING_SHARE), and returns
the same forces as cold to 1e-9 N (the minimiser is unique)."""
from __future__ import annotations

import numpy as np
import pytest

from mpcgen.bench import hard, hard_sets, harness
from mpcgen.bench.sets import problem_folder

#: trot3 at N = 16 is the tight one: 165 of its 256 binding problems need exactly one row
#: (one iteration warm or cold), and 77 bind row 0 of one leg on four consecutive steps, the
#: last of which is violated only once the others hold. The warm start adds that neighbour
#: in round 0 (mpcg_exact_set_feet), which takes the set from 34 % to 48.5 % saved.
CASES = [pytest.param(hs.name, n) for n in hard_sets.HARD_HORIZONS for hs in hard_sets.HARD_SETS]
_BINARIES: dict[str, object] = {}


def _binary(spec):
    if spec.name not in _BINARIES:
        _BINARIES[spec.name] = harness.compile_harness(spec, problem_folder(spec), "O2")
    return _BINARIES[spec.name]


@pytest.mark.parametrize(("name", "horizon"), CASES)
def test_warm_start_pays_on_recorded_set(name: str, horizon: int) -> None:
    hs = hard_sets.HARD_BY_NAME[name]
    loaded = hard_sets.load_hard(hs, horizon)
    assert loaded is not None, f"{hs.path(horizon)} is part of the repository"
    params = loaded[0]
    spec = hard_sets.spec_for(hs.robot, horizon)
    binary = _binary(spec)
    # reps=2: the last repetition is warm-started as in every repetition of the bench
    cold = harness.run_harness(binary, params, reps=2, mode="cold", nu=spec.nu)
    warm = harness.run_harness(binary, params, reps=2, mode="warm", nu=spec.nu)
    assert np.all(cold.status == 0) and np.all(warm.status == 0)
    assert float(np.max(np.abs(warm.u - cold.u))) <= 1e-9
    it_cold, it_warm = int(cold.iterations.sum()), int(warm.iterations.sum())
    assert it_warm <= it_cold, (it_warm, it_cold)
    if np.mean(cold.n_active > 0) >= hard.BINDING_SHARE:
        assert it_warm <= 0.6 * it_cold, (it_warm, it_cold)
