"""Blind ground estimate from the feet and an MPC reference that follows it.

:class:`GroundPlane` keeps each foot's last stance position (the planned stance,
after ``SETTLED_PHASE`` of it, when the foot has landed) and fits the plane
``z = a + b x + c y`` through the four by least squares, as MIT's Cheetah 3 estimates
the slope from its footholds (Bledt et al. 2018). Nothing about the terrain is given
to the controller.

:func:`ground_reference` is the runtime's MIT reference generator
(``runtime/mpc_reference.c``: desired x, y integrated from the command and clamped to
0.1 m of the measured CoM; yaw from the measured yaw) with three changes that make it
follow that plane: each row's CoM height is the plane under the row's x, y plus the
commanded height, its vertical velocity is the plane's rise along the command, and
its pitch is the plane's along the heading (a body parallel to the ground). Roll stays
MIT's 0: across the body the feet are only 0.23 m apart, and one foot landing on a
step's edge or a bump tilts the fitted plane by tens of degrees sideways (a 5 cm step
gave +-40 degrees of roll when the reference followed it).
"""
from __future__ import annotations

import numpy as np

__all__ = ["GroundPlane", "ReferenceState", "ground_reference"]

SETTLED_PHASE = 0.2  # of a stance: from then on the foot is taken as being on the ground
MAX_POS_ERROR = 0.1  # m, MIT's clamp of the desired position (MPC_REFERENCE_MAX_POS_ERROR)


class GroundPlane:
    """Least-squares plane through the feet's last stance positions (world)."""

    def __init__(self, feet_w: np.ndarray) -> None:
        self.feet = np.array(feet_w, dtype=float)  # (4, 3)
        self.coef = np.zeros(3)  # a, b, c of z = a + b x + c y
        self._fit()

    def update(self, feet_w: np.ndarray, stance: np.ndarray, stance_phase: np.ndarray) -> None:
        settled = np.asarray(stance, dtype=bool) & (np.asarray(stance_phase) >= SETTLED_PHASE)
        if settled.any():
            self.feet[settled] = feet_w[settled]
            self._fit()

    def _fit(self) -> None:
        A = np.column_stack([np.ones(4), self.feet[:, 0], self.feet[:, 1]])
        self.coef = np.linalg.lstsq(A, self.feet[:, 2], rcond=None)[0]

    def height(self, x: float, y: float) -> float:
        a, b, c = self.coef
        return float(a + b * x + c * y)

    def attitude(self, yaw: float) -> tuple[float, float]:
        """(roll, pitch) [rad] of a body lying on the plane with heading ``yaw``."""
        _, b, c = self.coef
        cy, sy = np.cos(yaw), np.sin(yaw)
        along, across = b * cy + c * sy, -b * sy + c * cy
        return float(np.arctan(across)), float(-np.arctan(along))


class ReferenceState:
    """The desired x, y the reference integrates (MIT's ``world_position_desired``)."""

    def __init__(self) -> None:
        self.p_des: np.ndarray | None = None


def ground_reference(state: ReferenceState, plane: GroundPlane, *, command: np.ndarray, height: float,
                     position: np.ndarray, yaw: float, dt: float, horizon: int) -> np.ndarray:
    """(horizon, 12) reference rows (state order rpy, p, omega, v) for body-frame
    ``command`` (vx, vy, yaw rate) at CoM ``height`` above the estimated plane."""
    c, s = np.cos(yaw), np.sin(yaw)
    vx, vy, wz = (float(v) for v in command)
    v_w = np.array([c * vx - s * vy, s * vx + c * vy])
    if state.p_des is None:
        state.p_des = np.array(position[0:2], dtype=float)
    state.p_des = np.clip(state.p_des + dt * v_w, position[0:2] - MAX_POS_ERROR, position[0:2] + MAX_POS_ERROR)
    _, pitch = plane.attitude(yaw)
    _, b, cc = plane.coef
    ref = np.zeros((horizon, 12))
    steps = np.arange(horizon)
    ref[:, 1] = pitch
    ref[:, 2] = yaw + dt * wz * steps
    ref[:, 3] = state.p_des[0] + dt * v_w[0] * steps
    ref[:, 4] = state.p_des[1] + dt * v_w[1] * steps
    ref[:, 5] = [plane.height(x, y) + height for x, y in zip(ref[:, 3], ref[:, 4])]
    ref[:, 8] = wz
    ref[:, 9], ref[:, 10] = v_w
    ref[:, 11] = b * v_w[0] + cc * v_w[1]
    return ref
