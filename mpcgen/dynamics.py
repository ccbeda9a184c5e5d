"""Single-rigid-body dynamics of the convex MPC, symbolic in CasADi (FORMULATION.md).

State x (13) = [roll, pitch, yaw, p (3), w_world (3), v_world (3), g]; input u (12) =
ground reaction forces, leg-major, world frame.
"""
from __future__ import annotations

import casadi as ca

from .problem import NX, NU_STEP, N_LEGS, Discretization

Sym = ca.SX


def quat_to_rpy(q_wxyz: Sym) -> tuple[Sym, Sym, Sym]:
    """Z-Y-X Euler angles (roll, pitch, yaw) of a unit quaternion (w, x, y, z), as MIT's
    ``quat_to_rpy`` computes them (the asin argument clamped to +-0.99999)."""
    w, x, y, z = q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]
    s = -2.0 * (x * z - w * y)
    s = ca.fmin(ca.fmax(s, -0.99999), 0.99999)
    yaw = ca.atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z)
    pitch = ca.asin(s)
    roll = ca.atan2(2.0 * (y * z + w * x), w * w - x * x - y * y + z * z)
    return roll, pitch, yaw


def rot_z(yaw: Sym) -> Sym:
    """Rotation about world z by yaw (3 x 3)."""
    c, s = ca.cos(yaw), ca.sin(yaw)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def skew(r: Sym) -> Sym:
    """Cross-product matrix [r]_x (3 x 3)."""
    out = Sym(3, 3)
    out[0, 1], out[0, 2] = -r[2], r[1]
    out[1, 0], out[1, 2] = r[2], -r[0]
    out[2, 0], out[2, 1] = -r[1], r[0]
    return out


def continuous_a(yaw: Sym) -> Sym:
    """A_c (13 x 13) of the small-roll-pitch model."""
    a = Sym(NX, NX)
    a[0:3, 6:9] = rot_z(yaw).T
    a[3:6, 9:12] = Sym.eye(3)
    a[11, 12] = 1
    return a


def continuous_b(yaw: Sym, inertia_b: Sym, mass: Sym, r_feet_w: Sym) -> Sym:
    """B_c (13 x 12) for foot vectors ``r_feet_w`` (4 x 3, leg-major rows, world frame)."""
    rz = rot_z(yaw)
    i_world = rz @ inertia_b @ rz.T
    i_world_inv = ca.inv(i_world)
    b = Sym(NX, NU_STEP)
    for leg in range(N_LEGS):
        r = r_feet_w[leg, :].T
        b[6:9, 3 * leg : 3 * leg + 3] = i_world_inv @ skew(r)
        b[9:12, 3 * leg : 3 * leg + 3] = Sym.eye(3) / mass
    return b


def discretize(a_c: Sym, b_c: Sym, dt: Sym, method: Discretization) -> tuple[Sym, Sym]:
    """Discrete (A_d, B_d).

    ZOH uses the closed form of ``expm(dt [[A_c, B_c], [0, 0]])``, exact because A_c is
    nilpotent (A_c^3 = 0): A_d = I + A_c dt + A_c^2 dt^2 / 2 and
    B_d = (I dt + A_c dt^2 / 2 + A_c^2 dt^3 / 6) B_c.
    """
    eye = Sym.eye(NX)
    if method is Discretization.EULER:
        return eye + a_c * dt, b_c * dt
    a2 = a_c @ a_c
    a_d = eye + a_c * dt + a2 * (dt**2 / 2)
    b_d = (eye * dt + a_c * (dt**2 / 2) + a2 * (dt**3 / 6)) @ b_c
    return a_d, b_d


def zoh_offset(method: Discretization) -> float:
    """c0 in A_d^k B_d = P1 + (k + c0) P2: 1/2 for ZOH, 0 for Euler."""
    return 0.5 if method is Discretization.ZOH else 0.0


def power_factors(a_c: Sym, b_c: Sym, dt: Sym) -> tuple[Sym, Sym]:
    """P1 = dt B_c and P2 = dt^2 A_c B_c, with which A_d^k B_d = P1 + (k + c0) P2.

    This holds for both discretizations because A_c^2 B_c = 0 (angles and positions are
    driven only through rates and velocities); :func:`check_power_factors` verifies it.
    The structured C condensing is built on it.
    """
    return b_c * dt, (a_c @ b_c) * dt**2


def check_power_factors(a_c: Sym, b_c: Sym) -> None:
    """Raise if A_c^2 B_c is not structurally zero (the structured condensing needs it)."""
    a2b = a_c @ (a_c @ b_c)
    if any(not a2b.nz[i].is_zero() for i in range(a2b.nnz())):
        raise ValueError("A_c^2 B_c is not zero: the structured condensing does not apply")
