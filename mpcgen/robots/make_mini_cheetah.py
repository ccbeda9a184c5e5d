"""Write the bundled MIT Mini Cheetah URDF and SRDF from the published parameters.

Run ``python -m mpcgen.robots.make_mini_cheetah`` to regenerate
``mini_cheetah.urdf`` and ``mini_cheetah.srdf`` next to this file. The output is
deterministic: the same parameters give byte-identical files.

Source: the open-source MIT controller's Mini Cheetah model (``MiniCheetah.h`` and
``Quadruped.cpp``; inertias from CAD), as collected in
``docs/mini_cheetah_parameters.md``.

Conventions of this URDF (a plain URDF, unlike MIT's model):

* Base link ``body``: x forward, y left, z up; the body CoM is the body origin.
* Legs FR, FL, HR, HL; side sign ``s = -1`` for right legs, ``+1`` for left legs.
* Joints ``{leg}_abad`` (axis +x), ``{leg}_hip`` (axis +y), ``{leg}_knee`` (axis +y)
  on every leg, no turned frames. All joint frames are parallel to the body frame
  at zero angles, where the leg hangs straight down. With these signs a positive hip
  angle swings the foot backwards, a negative knee angle folds the shank forwards
  (knee pointing backwards, as on the robot), and a positive ab/ad angle moves the
  foot towards +y (outwards on left legs, inwards on right legs). Same convention as
  Unitree go1/a1 in example-robot-data.
* MIT's hip frame is turned 180 degrees about z relative to the ab/ad frame, and the
  knee frame inherits that turn. The thigh CoM, thigh products of inertia and the
  4 mm foot offset are published in that turned frame; here they are rotated into
  the plain frame (x -> -x, y -> -y): for a left leg the thigh CoM is
  ``(0, -0.016, -0.02)``, its ``ixz``, ``iyz`` change sign, and the foot point is
  ``(0, +0.004, -0.195)`` in the shank frame, i.e. 4 mm *outboard*. That matches
  MIT's own leg kinematics (``LegController``: foot y = ``(l1 + l4) * sideSign``).
  The ab/ad link frame is not turned, so its numbers are used as published.
  Right legs mirror left legs across the x-z plane (CoM y and the xy, yz products
  change sign); hind legs use the front-leg inertias unchanged, as MIT does.
* The published thigh rotational inertia is not physically realisable (principal
  moments 407.9, 1790.8, 2295.3 e-6: A + B < C by 96.6e-6), and MuJoCo refuses it.
  Its smallest principal moment is raised to the bound (about 504.5e-6), principal
  axes kept (``_realisable_inertia``); the change to the whole robot's inertia is
  about 4e-4 kg m^2 about z.
* Masses: body 3.3 + 4 legs x (0.54 + 0.634 + 0.064) = 8.252 kg. The 12 rotors
  (0.055 kg each, 0.66 kg in all) are NOT included as bodies; their reflected
  inertia is listed in ``ROTOR_ARMATURE`` (gear ratio squared times 63e-6) for a
  simulator that supports joint armature. The foot links carry an explicit zero
  inertial (MuJoCo would otherwise give them the mass of their sphere).
* Foot: link ``{leg}_foot`` on a fixed joint at MIT's foot point; a collision sphere
  of radius 0.02 is centred on the foot frame (like go1), so the contact point is
  0.02 below the foot frame.
* Collision geometry is primitives only: a 0.38 x 0.098 x 0.10 box body, cylinders
  for ab/ad modules, thighs and shanks, and the foot sphere.

The SRDF ``standing`` state puts the body origin 0.29 m above the ground, level,
with the ab/ad joints at zero and the foot-sphere centres at z = 0.02 (spheres
resting on the ground) directly below the ab/ad joints in x; hip and knee angles are
solved numerically with Pinocchio.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

ROBOT_NAME = "mini_cheetah"
LEGS: tuple[str, str, str, str] = ("FR", "FL", "HR", "HL")
SIDE_SIGN: dict[str, int] = {"FR": -1, "FL": 1, "HR": -1, "HL": 1}
FRONT_SIGN: dict[str, int] = {"FR": 1, "FL": 1, "HR": -1, "HL": -1}

# --- published parameters (kg, m, kg m^2) ---
BODY_MASS = 3.3
BODY_INERTIA_DIAG = (11253e-6, 36203e-6, 42673e-6)
BODY_BOX_SIZE = (0.38, 0.098, 0.10)
ABAD_LOCATION = (0.19, 0.049, 0.0)  # front-left; x, y signs per leg
ABAD_MASS = 0.54
ABAD_COM_LEFT = (0.0, 0.036, 0.0)
# (ixx, ixy, ixz, iyy, iyz, izz), left leg, ab/ad frame (not turned in MIT's model)
ABAD_INERTIA_LEFT = (381e-6, 58e-6, 0.45e-6, 560e-6, 0.95e-6, 444e-6)
HIP_LOCATION_LEFT = (0.0, 0.062, 0.0)  # in the ab/ad frame
THIGH_MASS = 0.634
# MIT publishes CoM (0, 0.016, -0.02) and products (245, 13, 1.5) e-6 in its hip frame,
# turned 180 deg about z; rotated into the plain frame:
THIGH_COM_LEFT = (0.0, -0.016, -0.02)
THIGH_INERTIA_LEFT_PUBLISHED = (1983e-6, 245e-6, -13e-6, 2103e-6, -1.5e-6, 408e-6)
# The published thigh inertia is not physically realisable: its principal moments
# (407.9, 1790.8, 2295.3) e-6 violate A + B >= C by 96.6e-6, and MuJoCo refuses it.
# The URDF uses it with the smallest principal moment raised to the bound (plus
# INERTIA_MARGIN), principal axes kept: see _realisable_inertia.
INERTIA_MARGIN = 1e-8
KNEE_LOCATION = (0.0, 0.0, -0.209)  # in the thigh frame
SHANK_MASS = 0.064
SHANK_COM = (0.0, 0.0, -0.061)
SHANK_INERTIA = (245e-6, 0.0, 0.0, 248e-6, 0.0, 6e-6)  # diag(6, 248, 245) turned about y
# Foot point in the shank frame: MIT (0, -0.004, -0.195) left in its turned frame,
# i.e. 4 mm outboard in the plain frame.
FOOT_LOCATION_LEFT = (0.0, 0.004, -0.195)
FOOT_RADIUS = 0.02

# --- actuators ---
# (effort N m, lower rad, upper rad, velocity rad/s); efforts are 3 N m x gear ratio.
JOINT_LIMITS: dict[str, tuple[float, float, float, float]] = {
    "abad": (18.0, -1.0, 1.0, 30.0),
    "hip": (18.0, -1.6, 2.6, 30.0),
    "knee": (28.0, -2.7, -0.4, 20.0),
}
JOINT_DAMPING = 0.01
JOINT_FRICTION = 0.2
GEAR_RATIOS: dict[str, float] = {"abad": 6.0, "hip": 6.0, "knee": 9.33}
ROTOR_MASS = 0.055
ROTOR_INERTIA_AXIAL = 63e-6
# Reflected rotor inertia N^2 * I_rotor per joint (not in the URDF; for armature).
ROTOR_ARMATURE: dict[str, float] = {
    joint: ratio**2 * ROTOR_INERTIA_AXIAL for joint, ratio in GEAR_RATIOS.items()
}

# --- standing pose ---
STANDING_BASE_HEIGHT = 0.29

# --- collision primitives (radius, length) ---
ABAD_CYLINDER = (0.045, 0.03)
THIGH_CYLINDER = (0.015, 0.18)
SHANK_CYLINDER = (0.01, 0.165)

HERE = Path(__file__).resolve().parent
URDF_PATH = HERE / f"{ROBOT_NAME}.urdf"
SRDF_PATH = HERE / f"{ROBOT_NAME}.srdf"


def _fmt(value: float) -> str:
    """Format a float reproducibly (12 significant digits, no negative zero)."""
    text = f"{float(value) + 0.0:.12g}"
    return "0" if text == "-0" else text


def _vec(values: tuple[float, ...] | list[float]) -> str:
    return " ".join(_fmt(v) for v in values)


def _mirror_y(values: tuple[float, float, float], side: int) -> tuple[float, float, float]:
    """Flip the y component of a left-leg vector for a right leg (side = -1)."""
    return (values[0], side * values[1], values[2])


def _mirror_inertia(
    inertia: tuple[float, float, float, float, float, float], side: int
) -> tuple[float, float, float, float, float, float]:
    """Mirror (ixx, ixy, ixz, iyy, iyz, izz) across the x-z plane for side = -1."""
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return (ixx, side * ixy, ixz, iyy, side * iyz, izz)


def _realisable_inertia(
    inertia: tuple[float, float, float, float, float, float], *, margin: float = INERTIA_MARGIN
) -> tuple[float, float, float, float, float, float]:
    """Raise the smallest principal moment so that the triangle inequality holds.

    Returns (ixx, ixy, ixz, iyy, iyz, izz) unchanged if it already holds, else with the
    smallest principal moment set to ``largest - middle + margin`` (same principal axes).
    """
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    I_l = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])  # (3, 3)
    moments, axes = np.linalg.eigh(I_l)  # (3,) ascending, (3, 3) columns
    if moments[0] + moments[1] >= moments[2]:
        return inertia
    moments[0] = moments[2] - moments[1] + margin
    I_l = axes @ np.diag(moments) @ axes.T  # (3, 3)
    return (I_l[0, 0], I_l[0, 1], I_l[0, 2], I_l[1, 1], I_l[1, 2], I_l[2, 2])


THIGH_INERTIA_LEFT = _realisable_inertia(THIGH_INERTIA_LEFT_PUBLISHED)


def _inertial(mass: float, com: tuple[float, ...], inertia: tuple[float, ...]) -> list[str]:
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return [
        "    <inertial>",
        f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>',
        f'      <mass value="{_fmt(mass)}"/>',
        f'      <inertia ixx="{_fmt(ixx)}" ixy="{_fmt(ixy)}" ixz="{_fmt(ixz)}"'
        f' iyy="{_fmt(iyy)}" iyz="{_fmt(iyz)}" izz="{_fmt(izz)}"/>',
        "    </inertial>",
    ]


def _collision(xyz: tuple[float, ...], rpy: tuple[float, ...], geometry: str) -> list[str]:
    return [
        "    <collision>",
        f'      <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>',
        f"      <geometry>{geometry}</geometry>",
        "    </collision>",
    ]


def _cylinder(radius: float, length: float) -> str:
    return f'<cylinder radius="{_fmt(radius)}" length="{_fmt(length)}"/>'


def _revolute(name: str, parent: str, child: str, xyz: tuple[float, ...],
              axis: str, kind: str) -> list[str]:
    effort, lower, upper, velocity = JOINT_LIMITS[kind]
    return [
        f'  <joint name="{name}" type="revolute">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/>',
        f'    <axis xyz="{axis}"/>',
        f'    <limit effort="{_fmt(effort)}" lower="{_fmt(lower)}" upper="{_fmt(upper)}"'
        f' velocity="{_fmt(velocity)}"/>',
        f'    <dynamics damping="{_fmt(JOINT_DAMPING)}" friction="{_fmt(JOINT_FRICTION)}"/>',
        "  </joint>",
    ]


def _leg(leg: str) -> list[str]:
    side = SIDE_SIGN[leg]
    front = FRONT_SIGN[leg]
    abad_xyz = (front * ABAD_LOCATION[0], side * ABAD_LOCATION[1], ABAD_LOCATION[2])
    hip_xyz = _mirror_y(HIP_LOCATION_LEFT, side)
    foot_xyz = _mirror_y(FOOT_LOCATION_LEFT, side)
    half_pi = math.pi / 2.0
    lines = [f"  <!-- {leg} leg (side sign {side:+d}) -->"]
    lines += _revolute(f"{leg}_abad", "body", f"{leg}_abad_link", abad_xyz, "1 0 0", "abad")
    lines += [f'  <link name="{leg}_abad_link">']
    lines += _inertial(ABAD_MASS, _mirror_y(ABAD_COM_LEFT, side),
                       _mirror_inertia(ABAD_INERTIA_LEFT, side))
    lines += _collision(hip_xyz, (half_pi, 0.0, 0.0), _cylinder(*ABAD_CYLINDER))
    lines += ["  </link>"]
    lines += _revolute(f"{leg}_hip", f"{leg}_abad_link", f"{leg}_thigh", hip_xyz, "0 1 0", "hip")
    lines += [f'  <link name="{leg}_thigh">']
    lines += _inertial(THIGH_MASS, _mirror_y(THIGH_COM_LEFT, side),
                       _mirror_inertia(THIGH_INERTIA_LEFT, side))
    lines += _collision((0.0, 0.0, KNEE_LOCATION[2] / 2.0), (0.0, 0.0, 0.0),
                        _cylinder(*THIGH_CYLINDER))
    lines += ["  </link>"]
    lines += _revolute(f"{leg}_knee", f"{leg}_thigh", f"{leg}_shank", KNEE_LOCATION, "0 1 0",
                       "knee")
    shank_top = -0.015
    shank_centre_z = shank_top - SHANK_CYLINDER[1] / 2.0
    lines += [f'  <link name="{leg}_shank">']
    lines += _inertial(SHANK_MASS, SHANK_COM, SHANK_INERTIA)
    lines += _collision((0.0, 0.0, shank_centre_z), (0.0, 0.0, 0.0), _cylinder(*SHANK_CYLINDER))
    lines += ["  </link>"]
    lines += [
        f'  <joint name="{leg}_foot_fixed" type="fixed">',
        f'    <parent link="{leg}_shank"/>',
        f'    <child link="{leg}_foot"/>',
        f'    <origin xyz="{_vec(foot_xyz)}" rpy="0 0 0"/>',
        "  </joint>",
        f'  <link name="{leg}_foot">',
    ]
    # An explicit zero inertial: without one, MuJoCo gives the fused foot the mass of
    # its sphere (about 0.034 kg at density 1000).
    lines += _inertial(0.0, (0.0, 0.0, 0.0), (0.0,) * 6)
    lines += _collision((0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                        f'<sphere radius="{_fmt(FOOT_RADIUS)}"/>')
    lines += ["  </link>"]
    return lines


def urdf_text() -> str:
    """The Mini Cheetah URDF as a string."""
    armature = ", ".join(f"{j} {_fmt(a)}" for j, a in ROTOR_ARMATURE.items())
    header = [
        '<?xml version="1.0"?>',
        "<!-- Generated by `python -m mpcgen.robots.make_mini_cheetah`; do not edit. -->",
        "<!-- MIT Mini Cheetah from the open-source MIT controller's published parameters",
        "     (inertias from CAD). Plain URDF: every joint frame is parallel to the body",
        "     frame at zero angles, leg hanging straight down. Joint signs (all legs):",
        "       {leg}_abad about +x, {leg}_hip about +y (positive swings the foot",
        "       backwards), {leg}_knee about +y (negative folds the shank forwards;",
        "       standing knee angles are negative, knees point backwards).",
        "     MIT's 180-degree turned hip frame is rotated out: thigh CoM / products of",
        "     inertia and the 4 mm foot offset (outboard) are in this plain frame.",
        "     Right legs mirror left legs across the x-z plane. The published thigh",
        "     inertia violates the triangle inequality (MuJoCo refuses it); its smallest",
        "     principal moment is raised from 407.9e-6 to the bound (about 504.5e-6).",
        f"     Total mass {_fmt(total_mass())} kg: body + links, rotors NOT included",
        f"     (12 x {_fmt(ROTOR_MASS)} kg). Reflected rotor inertia (armature, kg m^2):",
        f"     {armature}.",
        f"     Foot: sphere of radius {_fmt(FOOT_RADIUS)} centred on the {{leg}}_foot frame. -->",
        f'<robot name="{ROBOT_NAME}">',
        '  <link name="body">',
    ]
    ixx, iyy, izz = BODY_INERTIA_DIAG
    lines = header
    lines += _inertial(BODY_MASS, (0.0, 0.0, 0.0), (ixx, 0.0, 0.0, iyy, 0.0, izz))
    lines += _collision((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), f'<box size="{_vec(BODY_BOX_SIZE)}"/>')
    lines += ["  </link>"]
    for leg in LEGS:
        lines += _leg(leg)
    lines += ["</robot>", ""]
    return "\n".join(lines)


def total_mass() -> float:
    """Sum of the link masses written to the URDF (kg)."""
    return BODY_MASS + 4 * (ABAD_MASS + THIGH_MASS + SHANK_MASS)


def solve_standing(*, urdf_path: Path, tol: float = 1e-12, max_iter: int = 50) -> dict[str, float]:
    """Solve the hip and knee angles of the standing pose with Pinocchio.

    Base level at ``STANDING_BASE_HEIGHT``, ab/ad angles zero; each foot frame (sphere
    centre) at ``z = FOOT_RADIUS`` and at the x of its ab/ad joint. Newton's method on
    the (x, z) foot position over (hip, knee), starting from a knee-backwards guess.
    Returns joint name -> angle (rad).
    """
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    data = model.createData()
    q = pin.neutral(model)  # (nq,)
    q[2] = STANDING_BASE_HEIGHT
    angles: dict[str, float] = {}
    for leg in LEGS:
        i_hip = model.getJointId(f"{leg}_hip")
        i_knee = model.getJointId(f"{leg}_knee")
        iq_hip, iv_hip = model.joints[i_hip].idx_q, model.joints[i_hip].idx_v
        iq_knee, iv_knee = model.joints[i_knee].idx_q, model.joints[i_knee].idx_v
        frame_id = model.getFrameId(f"{leg}_foot", pin.FrameType.BODY)
        pin.forwardKinematics(model, data, q)
        p_abad_w = data.oMi[model.getJointId(f"{leg}_abad")].translation.copy()  # (3,)
        target_xz = np.array([p_abad_w[0], FOOT_RADIUS])  # (2,)
        q[iq_hip], q[iq_knee] = 0.8, -1.6
        for _ in range(max_iter):
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            p_foot_w = data.oMf[frame_id].translation  # (3,)
            err_xz = p_foot_w[[0, 2]] - target_xz  # (2,)
            if np.linalg.norm(err_xz) < tol:
                break
            J_w = pin.computeFrameJacobian(model, data, q, frame_id,
                                           pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)  # (6, nv)
            J_xz = J_w[np.ix_([0, 2], [iv_hip, iv_knee])]  # (2, 2)
            dq = np.linalg.solve(J_xz, -err_xz)  # (2,)
            q[iq_hip] += dq[0]
            q[iq_knee] += dq[1]
        else:
            raise RuntimeError(f"standing pose of {leg} did not converge")
        angles[f"{leg}_abad"] = 0.0
        angles[f"{leg}_hip"] = float(q[iq_hip])
        angles[f"{leg}_knee"] = float(q[iq_knee])
    return angles


def srdf_text(*, angles: dict[str, float]) -> str:
    """The SRDF with leg groups and the ``standing`` reference configuration."""
    lines = [
        '<?xml version="1.0"?>',
        "<!-- Generated by `python -m mpcgen.robots.make_mini_cheetah`; do not edit.",
        f"     standing: body origin {_fmt(STANDING_BASE_HEIGHT)} m above the ground, level;",
        f"     ab/ad 0; foot-sphere centres at z = {_fmt(FOOT_RADIUS)} (spheres resting on the",
        "     ground), directly below the ab/ad joints in x; hip/knee solved numerically",
        "     with Pinocchio. -->",
        f'<robot name="{ROBOT_NAME}">',
    ]
    for leg in LEGS:
        lines.append(f'  <group name="{leg}_leg">')
        lines += [f'    <joint name="{leg}_{j}"/>' for j in ("abad", "hip", "knee")]
        lines.append("  </group>")
    lines.append('  <group name="all_legs">')
    lines += [f'    <group name="{leg}_leg"/>' for leg in LEGS]
    lines.append("  </group>")
    lines.append('  <group_state name="standing" group="all_legs">')
    lines.append(f'    <joint name="root_joint" value="0 0 {_fmt(STANDING_BASE_HEIGHT)} 0 0 0 1"/>')
    for leg in LEGS:
        for j in ("abad", "hip", "knee"):
            name = f"{leg}_{j}"
            lines.append(f'    <joint name="{name}" value="{angles[name] + 0.0:.10f}"/>')
    lines.append("  </group_state>")
    for leg in LEGS:
        lines.append(f'  <end_effector name="{leg}_foot" parent_link="{leg}_foot"'
                     f' group="{leg}_leg"/>')
    lines += ["</robot>", ""]
    return "\n".join(lines)


def write(*, out_dir: Path = HERE) -> tuple[Path, Path]:
    """Write ``mini_cheetah.urdf`` and ``mini_cheetah.srdf`` into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    urdf_path = out_dir / f"{ROBOT_NAME}.urdf"
    srdf_path = out_dir / f"{ROBOT_NAME}.srdf"
    urdf_path.write_text(urdf_text(), encoding="utf-8")
    srdf_path.write_text(srdf_text(angles=solve_standing(urdf_path=urdf_path)), encoding="utf-8")
    return urdf_path, srdf_path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=HERE,
                        help="folder to write the URDF and SRDF into (default: next to this file)")
    args = parser.parse_args(argv)
    for path in write(out_dir=args.out_dir):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
