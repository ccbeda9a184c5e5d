"""A closed loop of the MPC on its own single-rigid-body model (no MuJoCo): consecutive,
realistic MPC problems for warm-start tests. Each MPC step applies the first-step forces
to the discrete model for one dt_MPC and advances the gait by one segment."""
from __future__ import annotations

import numpy as np

from mpcgen import condense
from mpcgen.cases import quat_from_rpy
from mpcgen.runtime import Runtime

HIPS_B = np.array([[0.19, -0.11, 0.0], [0.19, 0.11, 0.0], [-0.19, -0.11, 0.0], [-0.19, 0.11, 0.0]])


def run_trot(rt: Runtime, *, steps: int = 120, vx: float = 1.0, yaw_rate: float = 0.0, gait: str = "trotting",
             height: float = 0.29, seed: int = 0, mu: float = 0.4, kick: float = 0.0) -> list[np.ndarray]:
    """Drive ``rt`` for ``steps`` MPC updates; returns the parameter vector of each.

    ``kick`` is the std. deviation of a random velocity disturbance [m/s, rad/s] added
    each step (model error, pushes), which makes friction constraints bind."""
    rng = np.random.default_rng(seed)
    spec = rt.spec
    model = condense.model_function(spec)
    x = np.zeros(13)  # roll pitch yaw p w v g
    x[5], x[12] = height, -9.81
    rt.set_gait(gait)
    rt.set_robot(mu=mu)
    ips = 13
    recorded = []
    for k in range(steps):
        ramp = min(1.0, k / 40)
        rt.set_command(vx=vx * ramp, yaw_rate=yaw_rate * ramp, height=height)
        yaw = x[2]
        rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        feet = (HIPS_B + [0.5 * 0.13 * vx * ramp, 0, 0]) @ rz.T + rng.normal(0, 0.01, (4, 3))
        feet[:, 2] = -x[5]
        rt.set_state(x[3:6], x[9:12], quat_from_rpy(x[0], x[1], x[2]), x[6:9])
        rt.set_feet(feet)
        assert rt.solve() == "solved"
        p = rt.params()
        recorded.append(p)
        out = dict(zip(condense.MODEL_OUTPUTS, (np.array(o.full()) for o in model(p))))
        u0 = rt.solution()[0].reshape(12)
        x = out["A_d"] @ out["x0"].ravel() + out["B_d"] @ u0
        x[12] = -9.81
        x[6:12] += rng.normal(0, kick, 6)
        rt.advance_gait(ips)
    return recorded
