"""Tests of mpcgen.model and the bundled Mini Cheetah URDF/SRDF."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from mpcgen.model import (
    BUILTIN_ROBOTS,
    MIT_MINI_CHEETAH_INERTIA,
    MIT_MINI_CHEETAH_MASS,
    RobotModel,
    RobotModelError,
    example_robot_data_dir,
    load_robot,
    load_urdf,
)
from mpcgen.robots import make_mini_cheetah

ROBOTS_DIR = Path(make_mini_cheetah.__file__).resolve().parent


@pytest.fixture(scope="module")
def robots() -> dict[str, RobotModel]:
    return {name: load_robot(name) for name in BUILTIN_ROBOTS}


# ---------------------------------------------------------------------------
# Independent reference: URDF parsed by hand, forward kinematics in numpy.
# ---------------------------------------------------------------------------

def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(v) for v in (text or default).split()])


def _rot_rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    R_x = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    R_y = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    R_z = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return R_z @ R_y @ R_x


def _rot_axis(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula."""
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _origin(elem: ET.Element | None) -> tuple[np.ndarray, np.ndarray]:
    if elem is None:
        return np.eye(3), np.zeros(3)
    return _rot_rpy(_floats(elem.get("rpy"), "0 0 0")), _floats(elem.get("xyz"), "0 0 0")


def _srdf_standing(srdf_path: Path) -> dict[str, float]:
    root = ET.parse(srdf_path).getroot()
    state = next(s for s in root.iter("group_state") if s.get("name") == "standing")
    return {j.get("name"): float(j.get("value")) for j in state.iter("joint")
            if len(j.get("value").split()) == 1}


def _hand_mass_properties(urdf_path: Path, q_joints: dict[str, float]):
    """Mass, CoM (root-link frame) and inertia about the CoM (root-link axes)."""
    root = ET.parse(urdf_path).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints = root.findall("joint")
    children = {j.find("child").get("link") for j in joints}
    (root_link,) = [name for name in links if name not in children]
    pose_b = {root_link: (np.eye(3), np.zeros(3))}  # link -> (R_b_link, p_b_link)
    pending = list(joints)
    while pending:
        for joint in list(pending):
            parent = joint.find("parent").get("link")
            if parent not in pose_b:
                continue
            R_bp, p_bp = pose_b[parent]
            R_po, p_po = _origin(joint.find("origin"))
            R_bc, p_bc = R_bp @ R_po, p_bp + R_bp @ p_po
            angle = q_joints.get(joint.get("name"), 0.0)
            axis = _floats(joint.find("axis").get("xyz") if joint.find("axis") is not None
                           else None, "1 0 0")
            if joint.get("type") in ("revolute", "continuous"):
                R_bc = R_bc @ _rot_axis(axis, angle)
            elif joint.get("type") == "prismatic":
                p_bc = p_bc + R_bc @ (axis * angle)
            pose_b[joint.find("child").get("link")] = (R_bc, p_bc)
            pending.remove(joint)
    bodies = []  # (mass, CoM in b, inertia about own CoM in b axes)
    for name, link in links.items():
        inertial = link.find("inertial")
        if inertial is None:
            continue
        R_bl, p_bl = pose_b[name]
        R_li, p_li = _origin(inertial.find("origin"))
        e = inertial.find("inertia")
        v = {k: float(e.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        I_i = np.array([[v["ixx"], v["ixy"], v["ixz"]],
                        [v["ixy"], v["iyy"], v["iyz"]],
                        [v["ixz"], v["iyz"], v["izz"]]])
        R_bi = R_bl @ R_li
        bodies.append((float(inertial.find("mass").get("value")), p_bl + R_bl @ p_li,
                       R_bi @ I_i @ R_bi.T))
    mass = sum(m for m, _, _ in bodies)
    com_b = sum(m * c for m, c, _ in bodies) / mass
    inertia_b = np.zeros((3, 3))
    for m, c, I_c in bodies:
        d = c - com_b
        inertia_b += I_c + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com_b, inertia_b


def test_go1_mass_properties_match_hand_computation(robots):
    go1 = robots["go1"]
    erd = example_robot_data_dir()
    q_joints = _srdf_standing(erd / "go1_description/srdf/go1.srdf")
    assert len(q_joints) == 12
    mass, com_b, inertia_b = _hand_mass_properties(erd / "go1_description/urdf/go1.urdf", q_joints)
    assert abs(go1.mass - mass) < 1e-9
    np.testing.assert_allclose(go1.com_b, com_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(go1.inertia_body, inertia_b, rtol=0, atol=1e-9)
    # ENVIRONMENT.md's checked figures
    assert abs(go1.mass - 13.10) < 0.005
    np.testing.assert_allclose(np.diag(go1.inertia_body), [0.128, 0.396, 0.426], atol=1e-3)


def test_mini_cheetah_mass_properties_match_hand_computation(robots):
    mc = robots["mini_cheetah"]
    q_joints = _srdf_standing(ROBOTS_DIR / "mini_cheetah.srdf")
    mass, com_b, inertia_b = _hand_mass_properties(ROBOTS_DIR / "mini_cheetah.urdf", q_joints)
    assert abs(mc.mass - mass) < 1e-9
    np.testing.assert_allclose(mc.com_b, com_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(mc.inertia_body, inertia_b, rtol=0, atol=1e-9)


# ---------------------------------------------------------------------------
# Every built-in robot
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", BUILTIN_ROBOTS)
def test_builtin_leg_order_and_physics(robots, name):
    robot = robots[name]
    p_b = robot.foot_positions_b  # (4, 3) FR FL HR HL
    assert np.all(p_b[:2, 0] > 0) and np.all(p_b[2:, 0] < 0), "front legs first"
    assert p_b[0, 1] < 0 and p_b[2, 1] < 0 and p_b[1, 1] > 0 and p_b[3, 1] > 0, "R, L, R, L"
    # hips on the same sides as their feet
    assert np.all(np.sign(robot.hip_positions_b[:, :2]) == np.sign(p_b[:, :2]))
    assert robot.mass > 0
    I_b = robot.inertia_body
    np.testing.assert_allclose(I_b, I_b.T, rtol=0, atol=1e-15)
    assert np.min(np.linalg.eigvalsh(I_b)) > 0
    assert 0.1 < robot.standing_height < 0.6
    assert abs(robot.base_height - robot.standing_height) < 0.05
    # the contact points are the ground: lowest at -standing_height, all four within 5 mm
    assert abs(np.min(p_b[:, 2]) + robot.standing_height) < 1e-12
    assert np.ptp(p_b[:, 2]) < 5e-3
    assert len(robot.leg_joints) == 4 and all(len(j) == 3 for j in robot.leg_joints)
    assert robot.q_legs_standing.shape == (4, 3)


def test_builtin_foot_frames_and_joints(robots):
    assert robots["go1"].foot_frames == ("FR_foot", "FL_foot", "RR_foot", "RL_foot")
    assert robots["go1"].leg_joints[2] == ("RR_hip_joint", "RR_thigh_joint", "RR_calf_joint")
    assert robots["solo12"].foot_frames == ("FR_FOOT", "FL_FOOT", "HR_FOOT", "HL_FOOT")
    assert robots["mini_cheetah"].leg_joints[1] == ("FL_abad", "FL_hip", "FL_knee")
    assert robots["go1"].foot_radius == 0.02 and robots["a1"].foot_radius == 0.02
    assert robots["solo12"].foot_radius == 0.0  # mesh feet: foot frame taken as contact


def test_body_frame_quantities_do_not_depend_on_base_yaw(robots):
    go1 = robots["go1"]
    q = go1.q_standing.copy()
    q[3:7] = [0.0, 0.0, math.sin(0.5), math.cos(0.5)]  # yaw 1 rad, (x, y, z, w)
    q[0:2] = [0.3, -0.2]
    turned = load_urdf(go1.urdf_path, q_standing=q)
    for field in ("inertia_body", "com_b", "hip_positions_b", "foot_positions_b"):
        np.testing.assert_allclose(getattr(turned, field), getattr(go1, field), atol=1e-12)
    assert abs(turned.standing_height - go1.standing_height) < 1e-12


@pytest.mark.parametrize("urdf, srdf, feet", [
    ("go2_description/urdf/go2.urdf", "go2_description/srdf/go2.srdf",
     ("FR_foot", "FL_foot", "RR_foot", "RL_foot")),
    ("anymal_b_simple_description/robots/anymal.urdf",
     "anymal_b_simple_description/srdf/anymal.srdf", ("RF_FOOT", "LF_FOOT", "RH_FOOT", "LH_FOOT")),
    ("anymal_c_simple_description/urdf/anymal.urdf", "anymal_c_simple_description/srdf/anymal.srdf",
     ("RF_FOOT", "LF_FOOT", "RH_FOOT", "LH_FOOT")),
    ("b1_description/urdf/b1.urdf", "b1_description/srdf/b1.srdf",
     ("FR_foot", "FL_foot", "RR_foot", "RL_foot")),
    ("laikago_description/urdf/laikago.urdf", None, ("FR_foot", "FL_foot", "RR_foot", "RL_foot")),
])
def test_other_quadrupeds_feet_found(urdf, srdf, feet):
    erd = example_robot_data_dir()
    q = None if srdf else np.r_[0, 0, 0.5, 0, 0, 0, 1, np.zeros(12)]
    robot = load_urdf(erd / urdf, srdf=None if srdf is None else erd / srdf, q_standing=q)
    assert robot.foot_frames == feet


def test_no_standing_configuration_is_a_clear_error():
    erd = example_robot_data_dir()
    with pytest.raises(RobotModelError, match="q_standing"):
        load_urdf(erd / "laikago_description/urdf/laikago.urdf")


# ---------------------------------------------------------------------------
# Mini Cheetah
# ---------------------------------------------------------------------------

def test_mini_cheetah_published_figures(robots):
    mc = robots["mini_cheetah"]
    # The parameters sum to 8.252 kg (rotors excluded); the published figure is 8.25.
    assert abs(mc.mass - 8.25) < 0.01
    assert abs(mc.base_height - 0.29) < 1e-6
    # the legs pull the CoM about 1 cm below the body origin
    assert abs(mc.standing_height - 0.29) < 0.02
    # feet under the ab/ad joints in x; laterally 0.066 m outboard (under the hip joint)
    np.testing.assert_allclose(mc.foot_positions_b[:, 0], mc.hip_positions_b[:, 0], atol=1e-6)
    np.testing.assert_allclose(np.abs(mc.foot_positions_b[:, 1] - mc.hip_positions_b[:, 1]),
                               0.066, atol=1e-9)
    # all four contact points on the ground
    np.testing.assert_allclose(mc.foot_positions_b[:, 2], -mc.standing_height, atol=1e-9)
    assert mc.foot_radius == 0.02
    # right legs mirror left legs: no xy / yz products, CoM on the sagittal plane
    assert abs(mc.inertia_body[0, 1]) < 1e-12 and abs(mc.inertia_body[1, 2]) < 1e-12
    assert abs(mc.com_b[1]) < 1e-12


def test_mini_cheetah_files_are_regenerated_identically(tmp_path):
    assert make_mini_cheetah.urdf_text() == (ROBOTS_DIR / "mini_cheetah.urdf").read_text()
    urdf_path, srdf_path = make_mini_cheetah.write(out_dir=tmp_path)
    assert urdf_path.read_bytes() == (ROBOTS_DIR / "mini_cheetah.urdf").read_bytes()
    assert srdf_path.read_bytes() == (ROBOTS_DIR / "mini_cheetah.srdf").read_bytes()


def test_realisable_inertia_fix():
    published = make_mini_cheetah.THIGH_INERTIA_LEFT_PUBLISHED
    fixed = make_mini_cheetah.THIGH_INERTIA_LEFT

    def moments(v):
        ixx, ixy, ixz, iyy, iyz, izz = v
        return np.linalg.eigvalsh([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])

    before, after = moments(published), moments(fixed)
    assert before[0] + before[1] < before[2]  # the published one is not realisable
    assert after[0] + after[1] >= after[2]
    np.testing.assert_allclose(after[1:], before[1:], rtol=1e-12)
    abad = make_mini_cheetah.ABAD_INERTIA_LEFT
    assert make_mini_cheetah._realisable_inertia(abad) == abad


def test_mini_cheetah_loads_in_mujoco_with_same_mass_properties(robots):
    import mujoco

    mc = robots["mini_cheetah"]
    spec = mujoco.MjSpec.from_file(mc.urdf_path)
    spec.worldbody.first_body().add_freejoint()
    m = spec.compile()
    d = mujoco.MjData(m)
    import pinocchio as pin

    pin_model = pin.buildModelFromUrdf(mc.urdf_path, pin.JointModelFreeFlyer())
    q = mc.q_standing
    d.qpos[0:3] = q[0:3]
    d.qpos[3:7] = [q[6], q[3], q[4], q[5]]  # MuJoCo (w, x, y, z)
    for leg_joints in mc.leg_joints:
        for joint in leg_joints:
            idx_q = pin_model.joints[pin_model.getJointId(joint)].idx_q
            d.qpos[m.joint(joint).qposadr[0]] = q[idx_q]
    mujoco.mj_forward(m, d)

    mass = float(np.sum(m.body_mass))
    com_w = np.sum(m.body_mass[:, None] * d.xipos, axis=0) / mass
    inertia_w = np.zeros((3, 3))
    for i in range(1, m.nbody):
        R_wi = d.ximat[i].reshape(3, 3)
        r = d.xipos[i] - com_w
        inertia_w += R_wi @ np.diag(m.body_inertia[i]) @ R_wi.T
        inertia_w += m.body_mass[i] * (r @ r * np.eye(3) - np.outer(r, r))
    body = m.body("body").id
    R_wb = d.xmat[body].reshape(3, 3)
    assert abs(mass - mc.mass) < 1e-9
    np.testing.assert_allclose(R_wb.T @ inertia_w @ R_wb, mc.inertia_body, rtol=0, atol=1e-9)
    np.testing.assert_allclose(R_wb.T @ (com_w - d.xpos[body]), mc.com_b, rtol=0, atol=1e-9)
    spheres = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
    assert len(spheres) == 4
    np.testing.assert_allclose(d.geom_xpos[spheres, 2] - m.geom_size[spheres, 0], 0.0, atol=1e-9)


# ---------------------------------------------------------------------------
# Errors and overrides
# ---------------------------------------------------------------------------

def test_quadruped_with_a_leg_removed_is_rejected(tmp_path):
    root = ET.parse(ROBOTS_DIR / "mini_cheetah.urdf").getroot()
    for elem in list(root):
        if elem.get("name", "").startswith("HL_"):
            root.remove(elem)
    path = tmp_path / "three_legs.urdf"
    ET.ElementTree(root).write(path)
    q = np.r_[0, 0, 0.3, 0, 0, 0, 1, np.zeros(9)]
    with pytest.raises(RobotModelError, match=r"Found 3 leg joint") as info:
        load_urdf(path, q_standing=q)
    for foot in ("FR_foot", "FL_foot", "HR_foot"):
        assert foot in str(info.value)


def test_single_arm_is_rejected(tmp_path):
    links = "".join(
        f'<link name="{n}"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
        for n in ("base", "l1", "l2", "l3", "tool0")
    )
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
        f'<origin xyz="0 0 0.3"/><axis xyz="{ax}"/>'
        '<limit effort="10" lower="-3" upper="3" velocity="5"/></joint>'
        for i, (p, c, ax) in enumerate([("base", "l1", "0 0 1"), ("l1", "l2", "0 1 0"),
                                         ("l2", "l3", "0 1 0")])
    ) + ('<joint name="tool" type="fixed"><parent link="l3"/><child link="tool0"/>'
         '<origin xyz="0 0 0.2"/></joint>')
    path = tmp_path / "arm.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="arm">{links}{joints}</robot>')
    with pytest.raises(RobotModelError, match=r"Found 0 leg joint.*1 end link.*tool0"):
        load_urdf(path, q_standing=np.r_[0, 0, 0, 0, 0, 0, 1, 0, 0, 0])


def test_overrides(robots):
    mc = robots["mini_cheetah"]
    mit = mc.with_overrides(mass=MIT_MINI_CHEETAH_MASS, inertia_body=[0.07, 0.26, 0.242])
    assert mit.mass == 9.0
    np.testing.assert_array_equal(mit.inertia_body, MIT_MINI_CHEETAH_INERTIA)
    np.testing.assert_array_equal(mit.foot_positions_b, mc.foot_positions_b)
    assert mc.mass == pytest.approx(8.252) and mc.inertia_body[0, 0] != 0.07  # original kept
    only_mass = mc.with_overrides(mass=10.0)
    np.testing.assert_array_equal(only_mass.inertia_body, mc.inertia_body)
    loaded = load_robot("mini_cheetah", mass=9.0, inertia=MIT_MINI_CHEETAH_INERTIA)
    assert loaded.mass == 9.0 and loaded.inertia_body[2, 2] == 0.242
    with pytest.raises(ValueError, match="positive"):
        mc.with_overrides(mass=-1.0)
    with pytest.raises(ValueError, match="symmetric"):
        mc.with_overrides(inertia_body=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="positive definite"):
        mc.with_overrides(inertia_body=[0.1, -0.2, 0.3])


def test_model_is_immutable(robots):
    mc = robots["mini_cheetah"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        mc.mass = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        mc.com_b[0] = 1.0
    with pytest.raises(ValueError):
        mc.q_standing[0] = 1.0


def test_unknown_robot():
    with pytest.raises(ValueError, match="mini_cheetah"):
        load_robot("cheetah_9000")


def test_to_dict_is_json_ready(robots):
    import json

    summary = json.loads(json.dumps(robots["go1"].to_dict()))
    assert summary["urdf_file"] == "go1.urdf" and summary["foot_frames"][3] == "RL_foot"
