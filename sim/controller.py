"""Leg control of the simulated robot: stand-up, then MIT's convex-MPC locomotion.

Stand-up (:meth:`Controller.standup_torques`): joint PD from a crouch to the standing
joint angles along a smoothstep, plus the static weight feed-forward ``-J^T f``.

Locomotion (:meth:`Controller.locomotion_torques`), MIT ConvexMPCLocomotion's leg
commands with the frames written out. Notation: ``R = R_wb`` (base to world; MIT's
``rBody`` is ``R^T``), ``J_w`` = d p_foot_w / d q_leg (3 x 3, world axes, base fixed),
``J_b = R^T J_w`` (MIT's leg Jacobian), ``f`` the MPC force (world, ground on robot).

* The torque that makes a foot push on the ground so that the ground pushes back with
  ``f`` is ``tau = -J_w^T f = J_b^T (-R^T f)``: statically the joints must balance the
  contact wrench ``J_w^T f`` (MIT: ``f_ff = -rBody * f``, ``tau = J^T f_ff``).
* Stance: ``F_b = -R^T f + Kd_stance (v_des_b - v_b)`` with ``v_des_b`` the foot
  velocity relative to the base that keeps the foot still in the world
  (``-R^T v_base - omega_b x r_b``; MIT drops the omega term), ``tau = J_b^T F_b -
  kd_joint qd``.
* Swing: ``F_b = Kp (p_des_b - p_b) + Kd (v_des_b - v_b)``, ``p`` and ``v`` relative
  to the base in the base frame, ``tau = J_b^T F_b``; the target comes from
  :mod:`.swing` (MIT foothold heuristic, Bezier swing with apex ``swing_height``).
  With ``swing_feedforward`` (not in MIT's controller) the swing force also gets the
  operational-space term ``Lambda a_des`` (``Lambda = (J M^-1 J^T)^-1``, the leg's
  apparent mass at the foot, base fixed) and the torque the leg links' gravity
  ``g_leg``: with the Mini Cheetah's rotor inertia (about 0.3 kg apparent mass at the
  foot) MIT's gains alone lag the 0.13 s swing by ~20 ms, the feet land late and the
  impacts pitch the body forward.

Torques are clipped to the joint limits.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .kinematics import KinematicState, cross3
from .models import SimModel
from .mpc_stage import GaitState
from .swing import SwingTrajectory, foothold_w, rot_z

__all__ = ["Controller", "ControllerConfig", "LegCommand", "smoothstep"]

GRAVITY = 9.81


def smoothstep(s: float) -> float:
    """3 s^2 - 2 s^3 on [0, 1], clamped."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


@dataclasses.dataclass(frozen=True)
class ControllerConfig:
    """Gains and geometry of the leg controller (MIT Mini Cheetah values by default)."""

    kp_swing: tuple[float, float, float] = (700.0, 700.0, 150.0)  # N/m, base frame
    kd_swing: tuple[float, float, float] = (7.0, 7.0, 7.0)  # N s/m
    kd_stance: tuple[float, float, float] = (7.0, 7.0, 7.0)  # N s/m (MIT Kp_stance = 0)
    kd_joint: float = 0.2  # N m s/rad, joint damping on stance legs
    swing_feedforward: bool = True  # add Lambda a_des + leg gravity in swing
    swing_height: float = 0.06  # m, Bezier apex above lift-off
    base_height: float = 0.29  # m, target base height
    # stand-up joint PD
    kp_joint_standup: float = 60.0  # N m/rad
    kd_joint_standup: float = 1.5  # N m s/rad
    crouch_scale: float = 1.45  # crouch angles = standing hip / knee angles x this

    def scaled(self, **changes) -> ControllerConfig:
        return dataclasses.replace(self, **changes)


def default_config(robot_name: str, base_height: float) -> ControllerConfig:
    """MIT's gains for the Mini Cheetah; go1 (heavier legs) gets a higher apex."""
    if robot_name == "mini_cheetah":
        return ControllerConfig(base_height=base_height)
    return ControllerConfig(base_height=base_height, swing_height=0.07, kd_joint=0.3,
                            kp_joint_standup=100.0, kd_joint_standup=2.5)


@dataclasses.dataclass
class LegCommand:
    """What the controller did at one tick (for the log)."""

    tau: np.ndarray  # (4, 3) N m, joint torques (clipped)
    p_des_w: np.ndarray  # (4, 3) foot target (swing target, or the foot itself in stance)


class Controller:
    """Turns MPC forces, the gait state and the command into joint torques."""

    def __init__(self, sim: SimModel, config: ControllerConfig, *, mass_total: float) -> None:
        self.sim = sim
        self.config = config
        self.mass_total = float(mass_total)
        robot = sim.robot
        self.tau_limit = sim.torque_limits  # (4, 3)
        self.q_stand = np.array(robot.q_legs_standing)  # (4, 3)
        q_crouch = self.q_stand.copy()
        q_crouch[:, 1:] *= config.crouch_scale
        lo, hi = sim.joint_ranges[..., 0], sim.joint_ranges[..., 1]
        self.q_crouch = np.clip(q_crouch, lo + 0.05, hi - 0.05)  # (4, 3)
        # nominal foothold in the base frame: hip x, standing foot y (MIT: hip + 0.065 m)
        hips_b = robot.hip_positions_b + robot.com_b  # (4, 3) rel. base origin
        feet_b = robot.foot_positions_b + robot.com_b  # (4, 3)
        self.p_nominal_b = np.column_stack([hips_b[:, 0], feet_b[:, 1], np.zeros(4)])  # (4, 3)
        self.kp_swing = np.diag(config.kp_swing)
        self.kd_swing = np.diag(config.kd_swing)
        self.kd_stance = np.diag(config.kd_stance)
        self._swing: list[SwingTrajectory | None] = [None] * 4
        self._first_swing = [True] * 4

    # ------------------------------------------------------------------------------
    def reset_swing(self) -> None:
        self._swing = [None] * 4
        self._first_swing = [True] * 4

    def static_forces_w(self) -> np.ndarray:
        """(4, 3) equal share of the weight on every foot (world, ground on robot)."""
        f = np.zeros((4, 3))
        f[:, 2] = self.mass_total * GRAVITY / 4.0
        return f

    def _clip(self, tau: np.ndarray) -> np.ndarray:
        return np.clip(tau, -self.tau_limit, self.tau_limit)

    def standup_torques(self, ks: KinematicState, progress: float, load: float) -> LegCommand:
        """Joint PD to ``crouch -> stand`` at ``progress`` (0..1) plus ``load`` (0..1) of
        the static weight feed-forward."""
        c = self.config
        s = smoothstep(progress)
        q_des = (1.0 - s) * self.q_crouch + s * self.q_stand  # (4, 3)
        tau = c.kp_joint_standup * (q_des - ks.q_legs) - c.kd_joint_standup * ks.qd_legs
        f = load * self.static_forces_w()
        for leg in range(4):
            tau[leg] -= ks.J_foot_w[leg].T @ f[leg]
        return LegCommand(tau=self._clip(tau), p_des_w=ks.p_foot_w.copy())

    def locomotion_torques(self, ks: KinematicState, gs: GaitState, f_mpc_w: np.ndarray,
                           v_cmd_b: np.ndarray, yaw_rate_cmd: float,
                           leg_dynamics: tuple[np.ndarray, np.ndarray] | None = None) -> LegCommand:
        """MIT's leg commands (see the module docstring). ``v_cmd_b`` (3,): commanded
        velocity in the base (heading) frame; ``leg_dynamics``: (M_legs (4, 3, 3),
        g_legs (4, 3)) from :meth:`LegKinematics.leg_dynamics`, needed for the swing
        feed-forward."""
        c = self.config
        R = ks.R_wb
        Rt = R.T
        yaw_R = rot_z(ks.rpy[2])
        v_cmd_w = yaw_R @ v_cmd_b
        tau = np.zeros((4, 3))
        p_des_w = ks.p_foot_w.copy()
        for leg in range(4):
            J_b = Rt @ ks.J_foot_w[leg]  # (3, 3)
            r_b = Rt @ (ks.p_foot_w[leg] - ks.p_base_w)  # foot rel. base, base frame
            v_b = J_b @ ks.qd_legs[leg]  # foot velocity rel. base, base frame
            if gs.contact[leg]:
                self._first_swing[leg] = True
                v_des_b = -Rt @ ks.v_base_w - cross3(ks.omega_b, r_b)
                F_b = -Rt @ f_mpc_w[leg] + self.kd_stance @ (v_des_b - v_b)
                tau[leg] = J_b.T @ F_b - c.kd_joint * ks.qd_legs[leg]
                continue
            swing_time = float(gs.swing_duration[leg])
            if self._first_swing[leg] or self._swing[leg] is None:
                self._first_swing[leg] = False
                self._swing[leg] = SwingTrajectory(p0_w=ks.p_foot_w[leg].copy(), pf_w=ks.p_foot_w[leg].copy(),
                                                   height=c.swing_height)
            traj = self._swing[leg]
            traj.pf_w = foothold_w(
                p_base_w=ks.p_base_w, R_wb=R, v_base_w=ks.v_base_w, p_nominal_b=self.p_nominal_b[leg],
                v_cmd_b=v_cmd_b, v_cmd_w=v_cmd_w, yaw_rate_cmd=yaw_rate_cmd,
                stance_time=float(gs.stance_duration[leg]), swing_time_remaining=float(gs.time_remaining[leg]))
            p_w, v_w, a_w = traj.evaluate(float(gs.swing_phase[leg]), swing_time)
            p_des_w[leg] = p_w
            p_des_b = Rt @ (p_w - ks.p_base_w)
            v_des_b = Rt @ (v_w - ks.v_base_w) - cross3(ks.omega_b, r_b)
            F_b = self.kp_swing @ (p_des_b - r_b) + self.kd_swing @ (v_des_b - v_b)
            tau[leg] = J_b.T @ F_b
            if c.swing_feedforward and leg_dynamics is not None:
                M_leg, g_leg = leg_dynamics[0][leg], leg_dynamics[1][leg]
                J_w = ks.J_foot_w[leg]
                # Lambda = (J M^-1 J^T)^-1, lightly regularised near a straight leg
                Lambda_w = np.linalg.inv(J_w @ np.linalg.solve(M_leg, J_w.T) + 1e-3 * np.eye(3))
                tau[leg] += J_w.T @ (Lambda_w @ a_w) + g_leg
        return LegCommand(tau=self._clip(tau), p_des_w=p_des_w)
