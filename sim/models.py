"""MuJoCo models of the simulated robots, built from the same URDFs Pinocchio reads.

``build_sim_model("mini_cheetah" | "go1")`` parses the robot's URDF with
``mujoco.MjSpec.from_file``, adds a free joint on the root link, a floor plane, named
foot spheres (and a site at every foot frame), torque-limited joint motors (the URDF
effort limits) and, for the Mini Cheetah, the reflected rotor inertia as joint
armature. Physics runs at 0.002 s (the MIT control tick).

Contacts: robot geoms have ``contype=1, conaffinity=0`` and the floor ``1, 1``, so the
robot only collides with the floor (no self-collision jitter); feet and floor share the
friction coefficient ``FOOT_FRICTION``.

Joint order: everything per leg is a (4, 3) array in ``LEG_ORDER`` (FR, FL, HR, HL),
joints from the body outwards, matched to MuJoCo by *name* (never by index).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np

from mpcgen.model import LEG_ORDER, RobotModel, load_robot

from .terrain import Terrain

__all__ = ["FOOT_FRICTION", "SIM_ROBOTS", "TIMESTEP", "SimModel", "build_sim_model", "composite_inertia"]

TIMESTEP = 0.002  # s, physics step = control tick
FOOT_FRICTION = 0.9
SIM_ROBOTS = ("mini_cheetah", "go1")

# go1's URDF root ``base`` is a massless dummy (mass 1e-6, a singular 'inertia' with all
# six entries 1e-6) fixed to ``trunk``; MuJoCo rejects it. Replace it by a tiny valid one.
_DUMMY_MASS = 1e-6
_DUMMY_INERTIA = (1e-9, 1e-9, 1e-9, 0.0, 0.0, 0.0)  # fullinertia ixx iyy izz ixy ixz iyz

_ROBOT_RGBA = (0.75, 0.45, 0.15, 1.0)
_FOOT_RGBA = (0.15, 0.15, 0.15, 1.0)


@dataclasses.dataclass(frozen=True, eq=False)
class SimModel:
    """A compiled MuJoCo model with the robot bookkeeping the controller needs.

    Index arrays are (4, 3): [leg in LEG_ORDER][joint from the body outwards].
    """

    name: str
    robot: RobotModel  # Pinocchio-derived model of the same URDF (true mass / inertia)
    model: mujoco.MjModel
    joint_names: tuple[tuple[str, ...], ...]  # (4, 3) names
    qpos_adr: np.ndarray  # (4, 3) int, MuJoCo qpos address of each leg joint
    dof_adr: np.ndarray  # (4, 3) int, MuJoCo qvel / qfrc address of each leg joint
    actuator_ids: np.ndarray  # (4, 3) int, motor driving each leg joint
    torque_limits: np.ndarray  # (4, 3) N m, URDF effort limits
    joint_ranges: np.ndarray  # (4, 3, 2) rad, URDF joint limits
    foot_site_ids: np.ndarray  # (4,) int, sites at the foot frames (sphere centres)
    foot_geom_ids: np.ndarray  # (4,) int, foot collision spheres
    floor_geom_id: int
    base_body_id: int
    ground_geom_ids: tuple[int, ...] = ()  # floor plane and terrain height field
    terrain: Terrain = Terrain()
    payload_mass: float = 0.0  # kg, hidden payload on the base (not in ``robot``)

    def qpos_for(self, *, base_position: np.ndarray, base_quat_wxyz: np.ndarray,
                 q_legs: np.ndarray) -> np.ndarray:
        """A MuJoCo qpos (nq,) from base pose and (4, 3) leg joint angles."""
        qpos = np.zeros(self.model.nq)
        qpos[0:3] = base_position
        qpos[3:7] = base_quat_wxyz
        qpos[self.qpos_adr.ravel()] = np.asarray(q_legs, dtype=float).ravel()
        return qpos


def _find_body(spec: mujoco.MjSpec, name: str) -> mujoco.MjsBody:
    for body in spec.bodies:
        if body.name == name:
            return body
    raise ValueError(f"no body named {name!r} in the MuJoCo spec")


def _sphere_geom(body: mujoco.MjsBody) -> mujoco.MjsGeom:
    spheres = [g for g in body.geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
    if len(spheres) != 1:
        raise ValueError(f"foot body {body.name!r} needs exactly one collision sphere, has {len(spheres)}")
    return spheres[0]


def _armature(robot_name: str) -> dict[str, float]:
    """Joint name suffix -> reflected rotor inertia (kg m^2)."""
    if robot_name == "mini_cheetah":
        from mpcgen.robots.make_mini_cheetah import ROTOR_ARMATURE

        return dict(ROTOR_ARMATURE)
    return {}


def _add_payload(root: mujoco.MjsBody, robot: RobotModel, mass: float, offset_b: tuple[float, float, float]) -> None:
    """A point-like mass (a 10 cm cube's inertia) fixed to the base at the standing CoM
    plus ``offset_b``: the controller's models (Pinocchio, MPC) never see it."""
    body = root.add_body(name="payload", pos=(np.asarray(robot.com_b) + np.asarray(offset_b)).tolist())
    body.mass = float(mass)
    body.inertia = [mass * 0.1 ** 2 / 6.0] * 3
    body.explicitinertial = True


def build_spec(robot: RobotModel, *, foot_friction: float = FOOT_FRICTION, floor_friction: float | None = None,
               terrain: Terrain = Terrain(), payload: float = 0.0,
               payload_offset: tuple[float, float, float] = (0.03, 0.0, 0.0)) -> mujoco.MjSpec:
    """The uncompiled MjSpec of ``robot`` (floor and terrain, free joint, motors, foot
    sites, optional hidden payload). ``floor_friction`` (default ``foot_friction``)
    sets the ground's and the feet's friction (MuJoCo uses the larger of the two)."""
    if floor_friction is not None:
        foot_friction = floor_friction
    spec = mujoco.MjSpec.from_file(robot.urdf_path)
    spec.modelname = robot.name
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    # the URDF's visual meshes were already dropped while parsing; keep our floor material
    spec.compiler.discardvisual = False
    for mesh in spec.meshes:  # (visual meshes are discarded; keep any collision mesh)
        mesh_path = Path(mesh.file)
        if not mesh_path.is_absolute():
            mesh.file = str((Path(robot.urdf_path).parent / mesh_path).resolve())

    root = spec.worldbody.first_body()
    # a root link with a non-physical (dummy) inertia: go1, b1, anymal_b
    fullinertia = np.asarray(root.fullinertia, dtype=float)
    if root.mass < 1e-3 and np.all(np.isfinite(fullinertia)):
        inertia = np.array([[fullinertia[0], fullinertia[3], fullinertia[4]],
                            [fullinertia[3], fullinertia[1], fullinertia[5]],
                            [fullinertia[4], fullinertia[5], fullinertia[2]]])
        if np.min(np.linalg.eigvalsh(inertia)) <= 0.0:
            root.mass = _DUMMY_MASS
            root.fullinertia = _DUMMY_INERTIA
    root.add_freejoint(name="root")
    if payload > 0.0:
        _add_payload(root, robot, payload, payload_offset)

    for geom in spec.geoms:
        geom.contype = 1
        geom.conaffinity = 0
        geom.rgba = _ROBOT_RGBA
        geom.group = 1
    armature = _armature(robot.name)
    for leg_name, foot_frame, joints in zip(LEG_ORDER, robot.foot_frames, robot.leg_joints):
        foot_body = _find_body(spec, foot_frame)
        foot = _sphere_geom(foot_body)
        foot.name = f"{leg_name}_foot_geom"
        foot.friction = [foot_friction, 0.005, 0.0001]
        foot.condim = 3
        foot.rgba = _FOOT_RGBA
        foot_body.add_site(name=f"{leg_name}_foot_site", pos=[0.0, 0.0, 0.0], size=[0.005, 0.0, 0.0])
        for joint_name in joints:
            joint = spec.joint(joint_name)
            limit = float(joint.actfrcrange[1])
            if not limit > 0.0:
                raise ValueError(f"joint {joint_name!r} has no URDF effort limit")
            suffix = joint_name.split("_", 1)[1]
            if suffix in armature:
                joint.armature = armature[suffix]
            spec.add_actuator(name=joint_name, target=joint_name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              ctrllimited=1, ctrlrange=[-limit, limit], gear=[1, 0, 0, 0, 0, 0])

    tex = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                           builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=512, height=512,
                           rgb1=[0.42, 0.46, 0.52], rgb2=[0.26, 0.29, 0.34])
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, width=256, height=256,
                     rgb1=[0.55, 0.7, 0.9], rgb2=[0.1, 0.15, 0.25])
    mat = spec.add_material(name="grid", texrepeat=[2, 2], texuniform=True, reflectance=0.0)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    floor_z = terrain.add_to_spec(spec, friction=foot_friction, material="grid")
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                            pos=[0.0, 0.0, floor_z], contype=1, conaffinity=1,
                            friction=[foot_friction, 0.005, 0.0001], material="grid")
    spec.worldbody.add_light(name="sun", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             dir=[0.3, 0.3, -1.0], pos=[0, 0, 3], diffuse=[0.8, 0.8, 0.8],
                             castshadow=False)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    return spec


def build_sim_model(name: str, *, foot_friction: float = FOOT_FRICTION, floor_friction: float | None = None,
                    terrain: Terrain = Terrain(), payload: float = 0.0,
                    payload_offset: tuple[float, float, float] = (0.03, 0.0, 0.0)) -> SimModel:
    """Compile the MuJoCo model of built-in robot ``name`` (``SIM_ROBOTS``); options as
    :func:`build_spec`."""
    if name not in SIM_ROBOTS:
        raise ValueError(f"no simulation model for {name!r}; choose from {', '.join(SIM_ROBOTS)}")
    robot = load_robot(name)
    spec = build_spec(robot, foot_friction=foot_friction, floor_friction=floor_friction, terrain=terrain,
                      payload=payload, payload_offset=payload_offset)
    model = spec.compile()
    ground = tuple(int(model.geom(g).id) for g in ("floor", "terrain") if mujoco.mj_name2id(
        model, mujoco.mjtObj.mjOBJ_GEOM, g) >= 0)

    joint_names = tuple(tuple(j) for j in robot.leg_joints)
    qpos_adr = np.array([[model.joint(j).qposadr[0] for j in leg] for leg in joint_names], dtype=int)
    dof_adr = np.array([[model.joint(j).dofadr[0] for j in leg] for leg in joint_names], dtype=int)
    actuator_ids = np.array([[model.actuator(j).id for j in leg] for leg in joint_names], dtype=int)
    torque_limits = np.array([[model.actuator(j).ctrlrange[1] for j in leg] for leg in joint_names])
    joint_ranges = np.array([[model.joint(j).range for j in leg] for leg in joint_names])
    foot_site_ids = np.array([model.site(f"{leg}_foot_site").id for leg in LEG_ORDER], dtype=int)
    foot_geom_ids = np.array([model.geom(f"{leg}_foot_geom").id for leg in LEG_ORDER], dtype=int)
    root_joint = model.joint("root")
    return SimModel(
        name=name, robot=robot, model=model, joint_names=joint_names, qpos_adr=qpos_adr,
        dof_adr=dof_adr, actuator_ids=actuator_ids, torque_limits=torque_limits,
        joint_ranges=joint_ranges, foot_site_ids=foot_site_ids, foot_geom_ids=foot_geom_ids,
        floor_geom_id=int(model.geom("floor").id), base_body_id=int(root_joint.bodyid[0]),
        ground_geom_ids=ground, terrain=terrain, payload_mass=float(payload),
    )


def composite_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[float, np.ndarray, np.ndarray]:
    """(total mass, CoM (3,) world, inertia (3, 3) about the CoM, world axes) of all bodies,
    from a forward-computed ``data`` (for comparing against Pinocchio's ``ccrba``)."""
    masses = model.body_mass[1:]  # (nbody-1,)
    p_w = data.xipos[1:]  # (nbody-1, 3) body CoMs
    total = float(masses.sum())
    com_w = (masses[:, None] * p_w).sum(axis=0) / total
    inertia_w = np.zeros((3, 3))
    for i in range(1, model.nbody):
        R_wi = data.ximat[i].reshape(3, 3)
        d = data.xipos[i] - com_w
        inertia_w += R_wi @ np.diag(model.body_inertia[i]) @ R_wi.T
        inertia_w += model.body_mass[i] * (d @ d * np.eye(3) - np.outer(d, d))
    return total, com_w, inertia_w
