"""Swing legs as in MIT's ConvexMPCLocomotion: foothold heuristic and Bezier swing.

* :func:`foothold_w` -- where a swinging foot should land (FORMULATION.md, "Foot
  placement and swing"): under the yaw-corrected nominal foot position, advanced by the
  commanded velocity over the remaining swing time, plus the Raibert term
  ``v * t_stance / 2``, a velocity-error term ``0.03 (v - v_cmd)`` and a capture-point
  style term ``(0.5 h / g) (v x yaw_rate)``, clamped to +-0.3 m; z = -0.003.
* :class:`SwingTrajectory` -- MIT's ``FootSwingTrajectory::computeSwingTrajectoryBezier``:
  x, y follow one cubic Bezier from lift-off to the foothold; z rises to ``height``
  above the lift-off point in the first half of the swing and comes down to the
  foothold in the second.
"""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["FOOTHOLD_Z", "MAX_FOOTHOLD_OFFSET", "SwingTrajectory", "cubic_bezier", "foothold_w"]

FOOTHOLD_Z = -0.003  # m, MIT's touchdown height (slightly into the ground)
MAX_FOOTHOLD_OFFSET = 0.3  # m, clamp of the Raibert / capture-point correction
GRAVITY = 9.81


def cubic_bezier(y0: np.ndarray | float, yf: np.ndarray | float, x: float):
    """MIT's ``Interpolate::cubicBezier`` with its first and second derivatives in x
    (x in [0, 1]): ``y0 + (yf - y0) (x^3 + 3 x^2 (1 - x))``."""
    diff = np.asarray(yf) - np.asarray(y0)
    value = np.asarray(y0) + diff * (x**3 + 3.0 * x**2 * (1.0 - x))
    first = diff * (6.0 * x * (1.0 - x))
    second = diff * (6.0 - 12.0 * x)
    return value, first, second


@dataclasses.dataclass
class SwingTrajectory:
    """One foot's swing from ``p0_w`` (lift-off) to ``pf_w`` (foothold), world frame."""

    p0_w: np.ndarray  # (3,)
    pf_w: np.ndarray  # (3,)
    height: float  # m, apex above the lift-off point

    def evaluate(self, phase: float, swing_time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, velocity, acceleration), each (3,), at swing ``phase`` in [0, 1] of a
        swing lasting ``swing_time`` seconds."""
        x = min(max(phase, 0.0), 1.0)
        diff = self.pf_w - self.p0_w
        s, ds, dds = x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x
        p = self.p0_w + diff * s
        v = diff * (ds / swing_time)
        a = diff * (dds / swing_time**2)
        z0 = float(self.p0_w[2])
        z_top = z0 + self.height
        if x < 0.5:
            y, y_from, y_to = 2.0 * x, z0, z_top
        else:
            y, y_from, y_to = 2.0 * x - 1.0, z_top, float(self.pf_w[2])
        dz = y_to - y_from
        p[2] = y_from + dz * y * y * (3.0 - 2.0 * y)
        v[2] = dz * 6.0 * y * (1.0 - y) * 2.0 / swing_time
        a[2] = dz * (6.0 - 12.0 * y) * 4.0 / swing_time**2
        return p, v, a


def foothold_w(*, p_base_w: np.ndarray, R_wb: np.ndarray, v_base_w: np.ndarray, p_nominal_b: np.ndarray,
               v_cmd_b: np.ndarray, v_cmd_w: np.ndarray, yaw_rate_cmd: float, stance_time: float,
               swing_time_remaining: float, predict_yaw: bool = True) -> np.ndarray:
    """MIT's foothold (3,) in the world frame for one swinging leg.

    ``p_nominal_b`` (3,): the nominal foot position in the base frame (MIT: hip location
    plus a lateral offset; z is irrelevant); ``v_cmd_b`` / ``v_cmd_w`` (3,): commanded
    velocity in base and world frames; ``stance_time`` / ``swing_time_remaining`` in s.

    ``predict_yaw`` (not in MIT): turn the hip offset by the yaw still to come before
    touchdown, ``R_z(yaw_rate t_swing_remaining)``, as MIT's ``v_cmd t_swing_remaining``
    does for the translation. Without it the foothold is carried round with the turning
    body until touchdown, so the foot lands with a sideways velocity of about
    ``yaw_rate x r_hip`` (0.2 m/s at 1 rad/s) that brakes the turn.
    """
    angle = yaw_rate_cmd * stance_time / 2.0
    c, s = np.cos(angle), np.sin(angle)
    x, y = p_nominal_b[0], p_nominal_b[1]
    p_yaw_corrected_b = np.array([c * x - s * y, s * x + c * y, p_nominal_b[2]])
    offset_w = R_wb @ p_yaw_corrected_b
    if predict_yaw:
        angle = yaw_rate_cmd * swing_time_remaining
        c, s = np.cos(angle), np.sin(angle)
        offset_w = np.array([c * offset_w[0] - s * offset_w[1], s * offset_w[0] + c * offset_w[1], offset_w[2]])
    p_f = p_base_w + offset_w + R_wb @ (v_cmd_b * swing_time_remaining)
    h_over_g = 0.5 * p_base_w[2] / GRAVITY
    dx = (v_base_w[0] * 0.5 * stance_time + 0.03 * (v_base_w[0] - v_cmd_w[0])
          + h_over_g * (v_base_w[1] * yaw_rate_cmd))
    dy = (v_base_w[1] * 0.5 * stance_time + 0.03 * (v_base_w[1] - v_cmd_w[1])
          + h_over_g * (-v_base_w[0] * yaw_rate_cmd))
    p_f[0] += min(max(float(dx), -MAX_FOOTHOLD_OFFSET), MAX_FOOTHOLD_OFFSET)
    p_f[1] += min(max(float(dy), -MAX_FOOTHOLD_OFFSET), MAX_FOOTHOLD_OFFSET)
    p_f[2] = FOOTHOLD_Z
    return p_f
