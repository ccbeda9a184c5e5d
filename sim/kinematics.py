"""Pinocchio kinematics of the simulated robot, fed from MuJoCo's state.

Conventions (ENVIRONMENT.md): MuJoCo ``qpos[3:7]`` is (w, x, y, z) and ``qvel[0:3]``
the base linear velocity in the *world* frame; Pinocchio ``q[3:7]`` is (x, y, z, w) and
``v[0:3]`` is in the *base* frame; the angular velocity ``qvel[3:6]`` / ``v[3:6]`` is in
the base frame in both. Leg joints are mapped by name (Pinocchio orders go1's legs FL,
FR, RL, RR; MuJoCo keeps the URDF order).

Per tick, ``LegKinematics.update(qpos, qvel)`` fills :class:`KinematicState`: base pose,
foot contact points (foot frame minus the sphere radius along world z) and two leg
Jacobians in world axes (the base held fixed): ``J_foot_w`` of the contact point as a
geometric point (it moves with the sphere centre: what swing tracking needs) and
``J_contact_w`` of the shank's material point there (where the ground force acts: what
maps a contact force to joint torques).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from .models import SimModel

__all__ = ["KinematicState", "LegKinematics", "cross3", "quat_to_rotation", "rotation_to_rpy"]


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two (3,) vectors (np.cross is slow on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def quat_to_rotation(q_wxyz: np.ndarray) -> np.ndarray:
    """Body-to-world rotation (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q_wxyz
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def rotation_to_rpy(R_wb: np.ndarray) -> np.ndarray:
    """Z-Y-X Euler angles (roll, pitch, yaw) of a body-to-world rotation, yaw in (-pi, pi]."""
    pitch = float(np.arcsin(min(max(-R_wb[2, 0], -1.0), 1.0)))
    roll = float(np.arctan2(R_wb[2, 1], R_wb[2, 2]))
    yaw = float(np.arctan2(R_wb[1, 0], R_wb[0, 0]))
    return np.array([roll, pitch, yaw])


@dataclasses.dataclass
class KinematicState:
    """The robot's state at one tick (world frame w, base frame b)."""

    p_base_w: np.ndarray  # (3,) base origin
    R_wb: np.ndarray  # (3, 3) base to world
    v_base_w: np.ndarray  # (3,) base origin velocity
    omega_b: np.ndarray  # (3,) angular velocity, base frame
    omega_w: np.ndarray  # (3,) angular velocity, world frame
    rpy: np.ndarray  # (3,) roll, pitch, yaw
    q_legs: np.ndarray  # (4, 3) joint angles
    qd_legs: np.ndarray  # (4, 3) joint velocities
    p_foot_w: np.ndarray  # (4, 3) foot contact points
    v_foot_w: np.ndarray  # (4, 3) foot contact point velocities (full, base motion included)
    J_foot_w: np.ndarray  # (4, 3, 3) [leg] d p_foot_w / d q_leg (world axes, base fixed)
    J_contact_w: np.ndarray  # (4, 3, 3) the same for the shank's material point at p_foot_w
    p_com_w: np.ndarray  # (3,) body CoM (base + R com_b, the MPC's rigid body)
    v_com_w: np.ndarray  # (3,)
    g_legs: np.ndarray | None = None  # (4, 3) N m, gravity torques of the leg joints (dU / dq_leg)

    @property
    def quat_wxyz(self) -> np.ndarray:
        """(4,) base orientation (w, x, y, z), from R_wb."""
        return pin.Quaternion(self.R_wb).coeffs()[[3, 0, 1, 2]]


class LegKinematics:
    """Pinocchio model of the simulated robot plus the MuJoCo <-> Pinocchio joint map."""

    def __init__(self, sim: SimModel) -> None:
        robot = sim.robot
        self.model = pin.buildModelFromUrdf(robot.urdf_path, pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.foot_radius = float(robot.foot_radius)
        self.com_b = np.array(robot.com_b)  # (3,)
        self._foot_ids = [self.model.getFrameId(f) for f in robot.foot_frames]
        # per leg joint: Pinocchio idx_q / idx_v (revolute joints: one each)
        ids = [[self.model.getJointId(j) for j in leg] for leg in sim.joint_names]
        self._pin_q = np.array([[self.model.joints[i].idx_q for i in leg] for leg in ids], dtype=int)  # (4,3)
        self._pin_v = np.array([[self.model.joints[i].idx_v for i in leg] for leg in ids], dtype=int)  # (4,3)
        if not np.all(np.diff(self._pin_v, axis=1) == 1):
            raise ValueError("expected each leg's three joints to be consecutive in Pinocchio")
        # fancy indices picking each foot's own leg columns out of (4, 6, nv) Jacobians
        self._leg_rows = np.arange(4)[:, None, None]
        self._six_cols = np.arange(6)[None, :, None]
        self._leg_cols = self._pin_v[:, None, :]
        # (4, 3, 3) indices of each leg's block of the mass matrix, upper triangle only
        rows = self._pin_v[:, :, None] + 0 * self._pin_v[:, None, :]
        cols = self._pin_v[:, None, :] + 0 * self._pin_v[:, :, None]
        self._m_rows, self._m_cols = np.minimum(rows, cols), np.maximum(rows, cols)
        self._mj_q = sim.qpos_adr
        self._mj_v = sim.dof_adr
        # rotor inertia (joint armature) is not in the URDF: copy MuJoCo's, by joint name
        armature = np.array(self.model.armature)
        armature[self._pin_v.ravel()] = sim.model.dof_armature[self._mj_v.ravel()]
        self.model.armature = armature
        self._q = pin.neutral(self.model)
        self._v = np.zeros(self.model.nv)
        self._J = np.zeros((6, self.model.nv))

    def pin_configuration(self, qpos: np.ndarray, qvel: np.ndarray,
                          R_wb: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio (q, v) of a MuJoCo (qpos, qvel); ``R_wb`` the base rotation if known."""
        q = self._q
        v = self._v
        q[0:3] = qpos[0:3]
        q[3:6] = qpos[4:7]  # x, y, z
        q[6] = qpos[3]  # w
        if R_wb is None:
            R_wb = quat_to_rotation(qpos[3:7])
        v[0:3] = R_wb.T @ qvel[0:3]  # world -> base frame
        v[3:6] = qvel[3:6]
        q[self._pin_q.ravel()] = qpos[self._mj_q.ravel()]
        v[self._pin_v.ravel()] = qvel[self._mj_v.ravel()]
        return q, v

    def leg_dynamics(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Leg dynamics at the state of the last :meth:`update`, the base held fixed
        (``M qdd + h = tau`` per leg, ``p_foot_dd = J qdd + Jdot qd``):

        * ``M_legs`` (4, 3, 3): joint-space inertia of each leg (rotor armature included);
        * ``h_legs`` (4, 3): Coriolis, centrifugal and gravity torques ``C qd + g``;
        * ``jdot_qd_w`` (4, 3): the foot's velocity-product acceleration ``Jdot qd``,
          world axes.

        Call it after reading the :class:`KinematicState` of the same tick (it reuses
        Pinocchio's data).
        """
        model, data = self.model, self.data
        v_legs = self._v.copy()
        v_legs[0:6] = 0.0  # base held fixed
        M = pin.crba(model, data, self._q)  # (nv, nv), upper triangle filled
        h = pin.nonLinearEffects(model, data, self._q, v_legs)  # (nv,)
        pin.forwardKinematics(model, data, self._q, v_legs, np.zeros(model.nv))
        jdot_qd = np.array([
            pin.getFrameClassicalAcceleration(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).linear
            for fid in self._foot_ids])  # (4, 3)
        return M[self._m_rows, self._m_cols], h[self._pin_v], jdot_qd

    def update(self, qpos: np.ndarray, qvel: np.ndarray, gravity: bool = True) -> KinematicState:
        """Kinematics at the MuJoCo state (qpos (nq,), qvel (nv,)); ``gravity=False`` leaves
        ``g_legs`` None (the closed loop computes it only for ``ControllerConfig.stance_gravity``)."""
        R_wb = quat_to_rotation(qpos[3:7])
        q, v = self.pin_configuration(qpos, qvel, R_wb)
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        p_foot = np.array([data.oMf[fid].translation for fid in self._foot_ids])  # (4, 3) sphere centres
        J_all = np.array([pin.getFrameJacobian(model, data, fid, lwa) for fid in self._foot_ids])  # (4, 6, nv)
        J_legs = J_all[self._leg_rows, self._six_cols, self._leg_cols]  # (4, 6, 3) own-leg columns
        J_foot = J_legs[:, 0:3]  # (4, 3, 3)
        # the shank's material point d = (0, 0, -r) from the centre: J_lin - [d]x J_ang
        J_contact = J_foot.copy()
        J_contact[:, 0] -= self.foot_radius * J_legs[:, 4]
        J_contact[:, 1] += self.foot_radius * J_legs[:, 3]
        v_foot = J_all[:, 0:3] @ v  # (4, 3)
        p_foot[:, 2] -= self.foot_radius  # contact point below the sphere centre (world z)
        # gravity torques of the leg joints, dU / dq_leg of the whole robot (the links
        # beyond each joint: the same with the base floating or fixed)
        g_legs = pin.computeGeneralizedGravity(model, data, q)[self._pin_v] if gravity else None  # (4, 3)
        omega_b = qvel[3:6].copy()
        omega_w = R_wb @ omega_b
        r_com_w = R_wb @ self.com_b
        return KinematicState(
            p_base_w=qpos[0:3].copy(), R_wb=R_wb, v_base_w=qvel[0:3].copy(), omega_b=omega_b,
            omega_w=omega_w, rpy=rotation_to_rpy(R_wb),
            q_legs=qpos[self._mj_q].copy(), qd_legs=qvel[self._mj_v].copy(),
            p_foot_w=p_foot, v_foot_w=v_foot, J_foot_w=J_foot, J_contact_w=J_contact,
            p_com_w=qpos[0:3] + r_com_w, v_com_w=qvel[0:3] + cross3(omega_w, r_com_w), g_legs=g_legs,
        )
