"""Leg control of the simulated robot: stand-up, then MIT's convex-MPC locomotion.

Stand-up (:meth:`Controller.standup_torques`): joint PD from a crouch to the standing
joint angles along a smoothstep, plus the static weight feed-forward ``-J^T f``.

Locomotion (:meth:`Controller.locomotion_torques`), MIT ConvexMPCLocomotion's leg
commands with the frames written out. Notation: ``R = R_wb`` (base to world; MIT's
``rBody`` is ``R^T``), ``J_w`` = d p_foot_w / d q_leg (3 x 3, world axes, base fixed),
``J_b = R^T J_w`` (MIT's leg Jacobian), ``f`` the MPC force (world, ground on robot).

* The torque that makes a foot push on the ground so that the ground pushes back with
  ``f`` is ``tau = -J_w^T f = J_b^T (-R^T f)``: statically the joints must balance the
  contact wrench ``J_w^T f`` (MIT: ``f_ff = -rBody * f``, ``tau = J^T f_ff``). The
  force acts at the shank's contact point, 2 cm below the foot sphere's centre, so
  the stance feed-forward uses that material point's Jacobian ``J_contact_w``.
* Stance gravity (``stance_gravity``, not in MIT's controller): the MPC's mass is the
  whole robot's, so its forces already carry the legs' weight, and the static leg rows
  of the floating-base dynamics ask ``tau = g_leg(q) - J^T f`` (``g_leg`` the gravity
  torques of the links beyond each joint). Without ``g_leg`` the ground pushes each
  stance foot ``J^-T g_leg`` harder than the MPC planned: on go1 (legs 57 % of the
  mass) +2.1 N up, 2.1 N outwards and 1.4 N backwards per foot while standing (8.5 N,
  6.6 % of the weight, on four feet), so the MPC stood 2.4 mm and trotted 6 mm above
  its CoM reference to ask for less than the weight (121.5 N of 128.5 N standing).
  Off by default, as in MIT's controller. On, measured with `mpcgen.sim.validate`
  (2026-12-22): go1 slope 15 deg at 1 m/s stops falling (0 falls in 8 shifts of the ramp and
  in 8 swing lift-off heights, against 3 and 2 without), the height error drops on almost
  every row, and the pace rolls less (13.7 -> 4.1 deg Mini Cheetah). But the Mini Cheetah
  5 cm step at 1 m/s falls: a front foot stubs the step's face. That row falls at 7 of 16
  step positions either way, so it is fragile rather than made worse, but it would fail
  the table and tests/test_sim_scenarios.py as they stand.
* Stance: ``F_b = -R^T f + Kd_stance (v_des_b - v_b)`` with ``v_des_b`` the foot
  velocity relative to the base that keeps the foot still in the world
  (``-R^T v_base - omega_b x r_b``; MIT drops the omega term), ``tau = J_b^T F_b +
  kd_joint (qd_des - qd)`` with ``qd_des = J_b^-1 v_des_b``. MIT damps towards
  ``qd_des = 0`` (kdJoint 0.2): a stance leg sweeps at ~5 rad/s at 1 m/s, so that
  damping (like the joints' dry friction) brakes the body and its reaction pitches the
  nose down by several degrees, which the MPC only fights through its small attitude
  weight.
* Swing: ``F_b = Kp (p_des_b - p_b) + Kd (v_des_b - v_b)``, ``p`` and ``v`` relative
  to the base in the base frame, ``tau = J_b^T F_b``; the target comes from
  :mod:`.swing` (MIT foothold heuristic, Bezier swing with apex ``swing_height``).
  With ``swing_feedforward`` (not in MIT's controller) the swing torque also gets the
  operational-space feed-forward ``J^T Lambda (a_des - Jdot qd) + C qd + g`` of the leg
  with its base held fixed (``Lambda = (J M^-1 J^T)^-1``, the leg's apparent mass at the
  foot): with the Mini Cheetah's rotor inertia (about 0.3 kg apparent mass at the foot)
  and a foot moving 2-3 m/s relative to the hip, MIT's PD gains alone lag the 0.13 s
  swing by 20 ms and more; the feet land late, the MPC's planned support is missing
  for the first ticks of every stance and the touchdown impacts brake and pitch the
  body.

* Friction (not in MIT's controller): the joints' dry friction (0.2 N m in both URDFs)
  is fed forward, ``friction_compensation tanh(qd / 0.5 rad/s)``: a stance hip
  turns continuously, and its friction brakes the body and pitches it nose-down by
  about 2 degrees at 1 m/s.

Torques are clipped to the joint limits.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .ground import GroundPlane
from .kinematics import KinematicState
from .models import SimModel
from .mpc_stage import GaitState
from .swing import SwingTrajectory, foothold_w

__all__ = ["Controller", "ControllerConfig", "LegCommand", "smoothstep"]

GRAVITY = 9.81
GROUND_MARGIN = 0.02  # m, footholds on an estimated ground aim this far below it
FRICTION_VELOCITY = 0.5  # rad/s, smoothing of the friction feed-forward sign(qd) ~ tanh(qd / this)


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
    damp_to_stance_motion: bool = True  # damp towards the foot-still joint velocity (MIT: 0)
    swing_feedforward: bool = True  # add the leg's operational-space feed-forward in swing
    stance_gravity: bool = False  # add the leg joints' gravity torques in stance (MIT: no; see the docstring)
    predict_yaw: bool = True  # foothold turned by the yaw to come before touchdown
    friction_compensation: float | None = None  # N m, joint dry friction fed forward (None: the model's)
    swing_height: float = 0.06  # m, Bezier apex above lift-off
    swing_lift_clearance: float = 0.0  # m, in the first half of a swing x, y wait until the foot is this high (MIT: 0)
    foot_y: float | None = None  # m, nominal |y| of the footholds from the base centre line (None: standing feet)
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
    tau_unclipped: np.ndarray | None = None  # (4, 3) N m, before clipping to the joint limits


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
        foot_y = feet_b[:, 1] if config.foot_y is None else np.sign(feet_b[:, 1]) * config.foot_y
        self.p_nominal_b = np.column_stack([hips_b[:, 0], foot_y, np.zeros(4)])  # (4, 3)
        self.kp_swing_diag = np.array(config.kp_swing)  # (3,) diagonal gains, base frame
        self.kd_swing_diag = np.array(config.kd_swing)
        self.kd_stance_diag = np.array(config.kd_stance)
        fc = config.friction_compensation
        self.friction_comp = float(np.mean(sim.model.dof_frictionloss[sim.dof_adr])) if fc is None else float(fc)
        self._swing: list[SwingTrajectory | None] = [None] * 4
        self._first_swing = [True] * 4

    # ------------------------------------------------------------------------------
    def reset_swing(self) -> None:
        self._swing = [None] * 4
        self._first_swing = [True] * 4

    def footholds_w(self, feet_w: np.ndarray, stance: np.ndarray) -> np.ndarray:
        """(4, 3) where each foot is or will be: ``feet_w`` for stance legs, the planned
        foothold of the current swing for swinging legs."""
        out = np.array(feet_w, dtype=float)
        for leg in range(4):
            if not stance[leg] and self._swing[leg] is not None:
                out[leg] = self._swing[leg].pf_w
        return out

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
            tau[leg] -= ks.J_contact_w[leg].T @ f[leg]
        return LegCommand(tau=self._clip(tau), p_des_w=ks.p_foot_w.copy(), tau_unclipped=tau)

    def locomotion_torques(self, ks: KinematicState, gs: GaitState, f_mpc_w: np.ndarray,
                           v_cmd_b: np.ndarray, yaw_rate_cmd: float,
                           leg_dynamics: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                           ground: GroundPlane | None = None) -> LegCommand:
        """MIT's leg commands (see the module docstring). ``v_cmd_b`` (3,): commanded
        velocity in the base (heading) frame; ``leg_dynamics``: (M_legs, h_legs,
        jdot_qd_w) from :meth:`LegKinematics.leg_dynamics`, needed for the swing
        feed-forward; ``ground``: the estimated ground plane (footholds on it instead of
        at z = 0). All legs are computed at once (arrays are [leg][axis])."""
        c = self.config
        R = ks.R_wb
        J_w = ks.J_foot_w  # (4, 3, 3)
        J_b = np.matmul(R.T, J_w)  # (4, 3, 3) R^T J_w
        r_b = (ks.p_foot_w - ks.p_base_w) @ R  # (4, 3) foot rel. base, base frame (rows: R^T x)
        v_b = _mv(J_b, ks.qd_legs)  # (4, 3) foot velocity rel. base, base frame
        v_base_b = ks.v_base_w @ R  # (3,)
        omega_x_r = _cross_rows(ks.omega_b, r_b)  # (4, 3)
        stance = np.asarray(gs.contact, dtype=bool)  # (4,)
        swing = ~stance

        # stance: F_b = -R^T f + Kd (v_des - v), v_des keeps the foot still in the world
        v_still_b = -v_base_b - omega_x_r  # (4, 3)
        F_b = -(f_mpc_w @ R) + self.kd_stance_diag * (v_still_b - v_b)  # (4, 3)
        p_des_w = ks.p_foot_w.copy()
        a_des_w = np.zeros((4, 3))
        any_swing = bool(swing.any())
        if any_swing:
            yaw = float(ks.rpy[2])
            cy, sy = np.cos(yaw), np.sin(yaw)
            v_cmd_w = np.array([cy * v_cmd_b[0] - sy * v_cmd_b[1], sy * v_cmd_b[0] + cy * v_cmd_b[1], v_cmd_b[2]])
            v_des_w = np.zeros((4, 3))
            for leg in range(4):
                if not swing[leg]:
                    continue
                if self._first_swing[leg] or self._swing[leg] is None:
                    self._first_swing[leg] = False
                    self._swing[leg] = SwingTrajectory(p0_w=ks.p_foot_w[leg].copy(),
                                                       pf_w=ks.p_foot_w[leg].copy(), height=c.swing_height)
                traj = self._swing[leg]
                pf = foothold_w(
                    p_base_w=ks.p_base_w, R_wb=R, v_base_w=ks.v_base_w, p_nominal_b=self.p_nominal_b[leg],
                    v_cmd_b=v_cmd_b, v_cmd_w=v_cmd_w, yaw_rate_cmd=yaw_rate_cmd,
                    stance_time=float(gs.stance_duration[leg]),
                    swing_time_remaining=float(gs.time_remaining[leg]), predict_yaw=c.predict_yaw)
                if ground is not None:  # lift-off height plus the plane's rise from there (the
                    # plane's slope, not its offset: at a step the fit's offset puts the hind
                    # footholds in the air), aimed GROUND_MARGIN low to land rather than hover
                    p0 = traj.p0_w
                    pf[2] += float(p0[2]) - GROUND_MARGIN + ground.height(float(pf[0]), float(pf[1])) - ground.height(
                        float(p0[0]), float(p0[1]))
                traj.pf_w = pf
                p_des_w[leg], v_des_w[leg], a_des_w[leg] = traj.evaluate(
                    float(gs.swing_phase[leg]), float(gs.swing_duration[leg]))
                if _still_low(c, float(gs.swing_phase[leg]), float(ks.p_foot_w[leg, 2] - traj.p0_w[2])):
                    p_des_w[leg, 0:2], v_des_w[leg, 0:2], a_des_w[leg, 0:2] = ks.p_foot_w[leg, 0:2], 0.0, 0.0
            p_des_b = (p_des_w - ks.p_base_w) @ R
            v_des_b = v_des_w @ R - v_base_b - omega_x_r
            F_swing = self.kp_swing_diag * (p_des_b - r_b) + self.kd_swing_diag * (v_des_b - v_b)
            F_b[swing] = F_swing[swing]
        else:
            F_swing = None
        self._first_swing = [True if st else fs for fs, st in zip(self._first_swing, stance)]
        tau = _mtv(J_b, F_b)  # (4, 3) J_b^T F_b
        # the MPC force acts at the contact point of the shank (2 cm below the sphere
        # centre): map it with that point's Jacobian, -J_contact^T f
        tau[stance] += _mtv(J_w - ks.J_contact_w, f_mpc_w)[stance]
        if c.stance_gravity:
            if ks.g_legs is None:
                raise ValueError("stance_gravity needs the legs' gravity torques: "
                                 "LegKinematics.update(..., gravity=True)")
            # the MPC's mass is the whole robot's, legs included, so its forces already
            # carry the legs' weight: the joints must hold the links beyond them on top
            # of passing f on (static leg rows of the floating-base dynamics:
            # tau = g_leg(q) - J^T f). Without g_leg every stance foot pushes
            # J^-T g_leg more than f (go1 standing: +2.1 N up, 2.1 N out, 1.4 N back)
            tau[stance] += ks.g_legs[stance]
        if c.kd_joint > 0.0 and stance.any():
            qd_des = _mv(_inv3(J_b), v_still_b) if c.damp_to_stance_motion else 0.0
            tau[stance] += (c.kd_joint * (qd_des - ks.qd_legs))[stance]
        if c.swing_feedforward and leg_dynamics is not None and any_swing:
            M_legs, h_legs, jdot_qd_w = leg_dynamics
            inv_lambda = np.matmul(np.matmul(J_w, _inv3(M_legs)), np.transpose(J_w, (0, 2, 1)))
            # Lambda = (J M^-1 J^T)^-1, lightly regularised near a straight leg
            Lambda = _inv3(inv_lambda + 1e-3 * np.eye(3))
            tau_ff = _mtv(J_w, _mv(Lambda, a_des_w - jdot_qd_w)) + h_legs
            tau[swing] += tau_ff[swing]
        if self.friction_comp > 0.0:
            tau += self.friction_comp * np.tanh(ks.qd_legs / FRICTION_VELOCITY)
        return LegCommand(tau=self._clip(tau), p_des_w=p_des_w, tau_unclipped=tau)


def _still_low(config: ControllerConfig, phase: float, rise: float) -> bool:
    """True while a swing foot risen ``rise`` above its lift-off point in the first half
    of its swing is below ``config.swing_lift_clearance``: it gets no x, y pull yet (a
    foot pulled forward while still on the ground is pressed on it and held by friction)."""
    return config.swing_lift_clearance > 0.0 and phase < 0.5 and rise < config.swing_lift_clearance


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a (3,) x every row of b (n, 3) (plain floats: numpy is slow on tiny arrays)."""
    a0, a1, a2 = a.tolist()
    return np.array([(a1 * z - a2 * y, a2 * x - a0 * z, a0 * y - a1 * x) for x, y, z in b.tolist()])


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A x: (n, 3, 3), (n, 3) -> (n, 3)."""
    return np.matmul(A, x[..., None])[..., 0]


def _mtv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A^T x: (n, 3, 3), (n, 3) -> (n, 3)."""
    return np.matmul(x[..., None, :], A)[..., 0, :]


def _inv3(A: np.ndarray) -> np.ndarray:
    """Batched inverse of (n, 3, 3) matrices."""
    return np.linalg.inv(A)
