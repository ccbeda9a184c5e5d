"""The structured C condensing (reduced QP, swing feet removed) equals the CasADi QP."""
from __future__ import annotations

import numpy as np
import pytest

from mpcgen import cases, condense, reference
from mpcgen.binding import Solver
from specs import std_spec
from mpcgen.problem import FeetMode

SPECS = [
    std_spec(10),
    std_spec(5, discretization="euler"),
    std_spec(16, feet="per_step"),
    std_spec(30),
]


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_reduced_qp_equals_casadi(spec, problem_builder):
    _, lib = problem_builder(spec)
    solver = Solver(lib, spec)
    qp = condense.condensed_qp(spec)
    rng = np.random.default_rng(11)
    worst_h = worst_g = 0.0
    for _ in range(60):
        case = cases.random_case(rng, horizon=spec.horizon, discretization=spec.discretization.value,
                                 per_step_feet=spec.feet is FeetMode.PER_STEP)
        p = case.params(spec)
        status, feet, h_c, g_c = solver.build_qp(p)
        assert status == "solved"
        contacts = case.values["contacts"]
        assert list(feet) == [k for k in range(4 * spec.horizon) if contacts.reshape(-1)[k] == 1]
        h, g = (np.array(o.full()) for o in qp(p)[:2])
        h_r, g_r, _ = reference.reduce_swing(h, g.ravel(), contacts)
        if h_r.size:
            worst_h = max(worst_h, np.max(np.abs(h_c - h_r)) / np.max(np.abs(h_r)))
            worst_g = max(worst_g, np.max(np.abs(g_c - g_r)) / np.max(np.abs(g_r)))
    assert worst_h <= 1e-12 and worst_g <= 1e-12, (worst_h, worst_g)


def test_float_build_reduced_qp(problem_builder):
    spec = std_spec(10, scalar="float")
    _, lib = problem_builder(spec)
    solver = Solver(lib, spec)
    qp = condense.condensed_qp(spec)
    rng = np.random.default_rng(12)
    for _ in range(20):
        case = cases.random_case(rng, horizon=10)
        p = case.params(spec)
        _, _, h_c, g_c = solver.build_qp(p)
        h, g = (np.array(o.full()) for o in qp(p)[:2])
        h_r, g_r, _ = reference.reduce_swing(h, g.ravel(), case.values["contacts"])
        assert np.max(np.abs(h_c - h_r)) <= 1e-5 * np.max(np.abs(h_r))
        assert np.max(np.abs(g_c - g_r)) <= 1e-5 * np.max(np.abs(g_r))
