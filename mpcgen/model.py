"""Robot models for the convex MPC, read from a URDF through Pinocchio.

The MPC treats the robot as one rigid body: it needs the total mass, the composite
rigid-body inertia about the CoM in the body frame, and the nominal hip and foot
positions. ``load_urdf`` computes them at a standing configuration (given, or the
``standing`` group_state of an SRDF); ``load_robot`` does it for the built-in robots.

Frames and conventions:

* Base frame ``b``: the frame of the URDF root link (Pinocchio's free-flyer joint).
  World frame ``w``: z up, the ground is horizontal.
* Legs are always ordered FR, FL, HR, HL (MIT's 0..3), whatever the URDF calls them.
  The order is decided by the signs of the foot positions in the base frame at
  standing: x > 0 front, y < 0 right.
* Foot frames of sphere feet (go1, a1, mini_cheetah) are the sphere centres.
  ``foot_radius`` is the radius of a collision sphere centred on every foot frame
  (read from the URDF collision geometry), else 0 and the foot frame is taken to be
  the contact point (solo12's mesh feet, anymal's offset spheres). Foot positions
  here are *contact points*: foot frame minus ``foot_radius`` along world z.
* The ground is the plane through the lowest contact point at standing; heights are
  measured from it along world z.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "BUILTIN_ROBOTS",
    "LEG_ORDER",
    "MIT_MINI_CHEETAH_INERTIA",
    "MIT_MINI_CHEETAH_MASS",
    "RobotModel",
    "RobotModelError",
    "example_robot_data_dir",
    "load_robot",
    "load_urdf",
]

LEG_ORDER: tuple[str, str, str, str] = ("FR", "FL", "HR", "HL")
BUILTIN_ROBOTS: tuple[str, ...] = ("mini_cheetah", "go1", "a1", "solo12")

# The rigid-body parameters MIT's Mini Cheetah controller uses in its MPC (they
# include rotors and electronics); use them with RobotModel.with_overrides.
MIT_MINI_CHEETAH_MASS = 9.0
MIT_MINI_CHEETAH_INERTIA = np.diag([0.07, 0.26, 0.242])  # (3, 3), body frame
MIT_MINI_CHEETAH_INERTIA.flags.writeable = False

_FOOT_KEYWORDS = ("foot", "toe")
_SPHERE_CENTRE_TOL = 1e-6  # m; a collision sphere this close to the frame is centred on it
_QUATERNION_NORM_TOL = 1e-6
_ERD_SUBDIR = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"
_BUNDLED_DIR = Path(__file__).resolve().parent / "robots"
# built-in name -> (URDF, SRDF), relative to the example-robot-data robots folder
_ERD_ROBOTS: dict[str, tuple[str, str]] = {
    "go1": ("go1_description/urdf/go1.urdf", "go1_description/srdf/go1.srdf"),
    "a1": ("a1_description/urdf/a1.urdf", "a1_description/srdf/a1.srdf"),
    "solo12": ("solo_description/robots/solo12.urdf", "solo_description/srdf/solo.srdf"),
}


class RobotModelError(ValueError):
    """The URDF / configuration cannot be turned into a quadruped model for the MPC."""


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Single-rigid-body parameters of a quadruped at its standing configuration.

    Immutable: the arrays are read-only copies. Rows of the (4, .) arrays and entries
    of the per-leg tuples are in ``LEG_ORDER`` (FR, FL, HR, HL).
    """

    name: str
    urdf_path: str
    srdf_path: str | None
    mass: float  # kg, total
    inertia_body: np.ndarray  # (3, 3) kg m^2, about the CoM, base-frame axes
    com_b: np.ndarray  # (3,) m, CoM relative to the base origin, base frame
    foot_frames: tuple[str, str, str, str]  # Pinocchio/URDF frame names, FR FL HR HL
    hip_positions_b: np.ndarray  # (4, 3) m, first (ab/ad) leg joint minus CoM, base frame
    foot_positions_b: np.ndarray  # (4, 3) m, foot contact point minus CoM, base frame
    foot_radius: float  # m, foot sphere radius (0: the foot frame is the contact point)
    standing_height: float  # m, CoM above the ground
    base_height: float  # m, base origin above the ground
    q_standing: np.ndarray  # (nq,) Pinocchio configuration, base quaternion (x, y, z, w)
    leg_joints: tuple[tuple[str, ...], ...]  # 4 legs x joint names from the base outwards
    q_legs_standing: np.ndarray  # (4, n_leg_joints) rad, standing angles of leg_joints

    def __post_init__(self) -> None:
        shapes = {
            "inertia_body": (3, 3),
            "com_b": (3,),
            "hip_positions_b": (4, 3),
            "foot_positions_b": (4, 3),
            "q_standing": None,
            "q_legs_standing": None,
        }
        for field_name, shape in shapes.items():
            value = np.array(getattr(self, field_name), dtype=float, copy=True)
            if shape is not None and value.shape != shape:
                raise ValueError(f"{field_name} must have shape {shape}, got {value.shape}")
            value.flags.writeable = False
            object.__setattr__(self, field_name, value)
        _check_mass(self.mass)
        _check_inertia(self.inertia_body)
        if len(self.foot_frames) != 4 or len(self.leg_joints) != 4:
            raise ValueError("foot_frames and leg_joints need one entry per leg (4)")

    def with_overrides(
        self, *, mass: float | None = None, inertia_body: Any = None
    ) -> RobotModel:
        """A copy with the MPC's mass and/or body inertia replaced.

        ``inertia_body`` is a (3, 3) symmetric positive definite matrix or the (3,)
        diagonal, body frame, about the CoM. Geometry (CoM, hips, feet) is unchanged.
        Example, MIT's Mini Cheetah MPC values:
        ``model.with_overrides(mass=9.0, inertia_body=[0.07, 0.26, 0.242])``.
        """
        changes: dict[str, Any] = {}
        if mass is not None:
            changes["mass"] = float(mass)
        if inertia_body is not None:
            inertia = np.asarray(inertia_body, dtype=float)
            if inertia.shape == (3,):
                inertia = np.diag(inertia)
            changes["inertia_body"] = inertia
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary for manifests (file names only, no absolute paths)."""
        return {
            "name": self.name,
            "urdf_file": Path(self.urdf_path).name,
            "srdf_file": None if self.srdf_path is None else Path(self.srdf_path).name,
            "mass": self.mass,
            "inertia_body": self.inertia_body.tolist(),
            "com_b": self.com_b.tolist(),
            "foot_frames": list(self.foot_frames),
            "hip_positions_b": self.hip_positions_b.tolist(),
            "foot_positions_b": self.foot_positions_b.tolist(),
            "foot_radius": self.foot_radius,
            "standing_height": self.standing_height,
            "base_height": self.base_height,
            "leg_joints": [list(joints) for joints in self.leg_joints],
            "q_legs_standing": self.q_legs_standing.tolist(),
        }


def _check_mass(mass: float) -> None:
    if not (math.isfinite(mass) and mass > 0.0):
        raise ValueError(f"mass must be finite and positive, got {mass}")


def _check_inertia(inertia: np.ndarray) -> None:
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ValueError(f"inertia must be a finite 3x3 matrix, got shape {inertia.shape}")
    scale = max(float(np.max(np.abs(inertia))), 1e-300)
    if np.max(np.abs(inertia - inertia.T)) > 1e-9 * scale:
        raise ValueError(f"inertia must be symmetric, got\n{inertia}")
    if np.min(np.linalg.eigvalsh(inertia)) <= 0.0:
        raise ValueError(f"inertia must be positive definite, got\n{inertia}")


def load_urdf(
    path: str | Path,
    *,
    srdf: str | Path | None = None,
    q_standing: Any = None,
    name: str | None = None,
) -> RobotModel:
    """Build the MPC robot model of a quadruped URDF with a free-flyer base.

    ``q_standing`` is a Pinocchio configuration (nq,) with base quaternion (x, y, z, w);
    without it the SRDF's ``standing`` group_state is used. The base should be level
    in it: heights are measured along world z. Raises RobotModelError when there is no
    standing configuration or not exactly four feet can be identified.
    """
    import pinocchio as pin

    urdf_path = Path(path).resolve()
    srdf_path = None if srdf is None else Path(srdf).resolve()
    model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    q = _standing_configuration(model, srdf_path=srdf_path, q_standing=q_standing)
    data = model.createData()

    foot_ids = _find_feet(model)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.ccrba(model, data, q, np.zeros(model.nv))
    R_wb = data.oMi[1].rotation.copy()  # (3, 3)
    p_base_w = data.oMi[1].translation.copy()  # (3,)
    p_com_w = data.com[0].copy()  # (3,)

    foot_ids = _sort_feet(model, data, foot_ids, R_wb=R_wb, p_base_w=p_base_w)
    foot_names = tuple(model.frames[i].name for i in foot_ids)
    leg_joint_ids = [_leg_chain(model, model.frames[i].parentJoint) for i in foot_ids]

    foot_radius = _foot_radius(urdf_path, foot_names)
    e_z = np.array([0.0, 0.0, 1.0])
    # contact points: foot frame (sphere centre) minus the radius along world z
    p_contact_w = np.array([data.oMf[i].translation - foot_radius * e_z for i in foot_ids])  # (4,3)
    p_hip_w = np.array([data.oMi[chain[0]].translation for chain in leg_joint_ids])  # (4, 3)
    ground_z = float(np.min(p_contact_w[:, 2]))

    I_com_w = data.Ig.inertia.copy()  # (3, 3) about the CoM, world axes
    inertia_b = R_wb.T @ I_com_w @ R_wb  # (3, 3)
    return RobotModel(
        name=name if name is not None else (model.name or urdf_path.stem),
        urdf_path=str(urdf_path),
        srdf_path=None if srdf_path is None else str(srdf_path),
        mass=float(data.Ig.mass),
        inertia_body=0.5 * (inertia_b + inertia_b.T),
        com_b=R_wb.T @ (p_com_w - p_base_w),
        foot_frames=foot_names,  # type: ignore[arg-type]
        hip_positions_b=(p_hip_w - p_com_w) @ R_wb,
        foot_positions_b=(p_contact_w - p_com_w) @ R_wb,
        foot_radius=foot_radius,
        standing_height=float(p_com_w[2] - ground_z),
        base_height=float(p_base_w[2] - ground_z),
        q_standing=q,
        leg_joints=tuple(tuple(model.names[j] for j in chain) for chain in leg_joint_ids),
        q_legs_standing=_leg_angles(model, q, leg_joint_ids),
    )


def load_robot(
    name: str, *, mass: float | None = None, inertia: Any = None
) -> RobotModel:
    """Load a built-in robot (``BUILTIN_ROBOTS``), optionally overriding mass / inertia.

    ``mini_cheetah`` is bundled with mpcgen; go1, a1 and solo12 come from the installed
    example-robot-data package (no network). ``inertia`` is (3, 3) or its (3,) diagonal.
    """
    if name == "mini_cheetah":
        urdf = _BUNDLED_DIR / "mini_cheetah.urdf"
        srdf = _BUNDLED_DIR / "mini_cheetah.srdf"
    elif name in _ERD_ROBOTS:
        root = example_robot_data_dir()
        urdf, srdf = (root / rel for rel in _ERD_ROBOTS[name])
    else:
        raise ValueError(f"unknown robot {name!r}; built-in robots: {', '.join(BUILTIN_ROBOTS)}")
    robot = load_urdf(urdf, srdf=srdf, name=name)
    if mass is not None or inertia is not None:
        robot = robot.with_overrides(mass=mass, inertia_body=inertia)
    return robot


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data (searched on sys.path)."""
    for entry in sys.path:
        candidate = Path(entry or ".") / _ERD_SUBDIR
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"example-robot-data not found: no '{_ERD_SUBDIR.as_posix()}' under any sys.path "
        "entry; install it with `pip install example-robot-data`"
    )


def _standing_configuration(
    model: Any, *, srdf_path: Path | None, q_standing: Any
) -> np.ndarray:
    """The standing configuration (nq,): given, else the SRDF's ``standing`` state."""
    if q_standing is None:
        if srdf_path is not None:
            import pinocchio as pin

            pin.loadReferenceConfigurations(model, str(srdf_path))
            if "standing" in model.referenceConfigurations:
                q_standing = model.referenceConfigurations["standing"]
        if q_standing is None:
            where = "no SRDF was given" if srdf_path is None else f"{srdf_path} has none"
            raise RobotModelError(
                f"no standing configuration for {model.name!r}: {where}. Pass "
                "q_standing=<Pinocchio configuration, nq values> or an SRDF with a "
                "'standing' group_state."
            )
    q = np.array(q_standing, dtype=float).reshape(-1)  # (nq,)
    if q.shape != (model.nq,) or not np.all(np.isfinite(q)):
        raise RobotModelError(
            f"q_standing must be {model.nq} finite values (Pinocchio order), got {q.shape}"
        )
    if abs(np.linalg.norm(q[3:7]) - 1.0) > _QUATERNION_NORM_TOL:
        raise RobotModelError(
            f"q_standing[3:7] must be a unit quaternion (x, y, z, w), got {q[3:7]}"
        )
    return q


def _farthest_frame(model: Any, frame_ids: list[int]) -> int:
    """The frame farthest from its parent joint's origin (the end of the link)."""
    def distance(i: int) -> float:
        return float(np.linalg.norm(model.frames[i].placement.translation))

    return max(frame_ids, key=distance)


def _find_feet(model: Any) -> list[int]:
    """Frame ids of the four feet (unordered).

    First the BODY frames named like feet (``foot``/``toe``) on a leg joint, one per
    joint (the one farthest from the joint if several); if that does not give four,
    the end links of the leaf joints (joints without children). Raises
    RobotModelError listing what was found otherwise.
    """
    import pinocchio as pin

    body_frames = [
        i for i, frame in enumerate(model.frames)
        if frame.type == pin.FrameType.BODY and frame.parentJoint > 1
    ]
    named: dict[int, list[int]] = {}
    for i in body_frames:
        if any(key in model.frames[i].name.lower() for key in _FOOT_KEYWORDS):
            named.setdefault(model.frames[i].parentJoint, []).append(i)
    if len(named) == 4:
        return [_farthest_frame(model, ids) for ids in named.values()]

    parents = set(model.parents[j] for j in range(2, model.njoints))
    leaves = [j for j in range(2, model.njoints) if j not in parents]
    leaf_ends = [
        _farthest_frame(model, ids)
        for ids in ([i for i in body_frames if model.frames[i].parentJoint == j] for j in leaves)
        if ids
    ]
    if len(leaf_ends) == 4:
        return leaf_ends

    named_list = sorted(model.frames[i].name for ids in named.values() for i in ids)
    leaf_list = sorted(model.frames[i].name for i in leaf_ends)
    raise RobotModelError(
        f"{model.name!r}: need exactly 4 feet. Found {len(named)} leg joint(s) carrying "
        f"frames named like feet ('foot'/'toe'): {named_list}; and {len(leaf_ends)} "
        f"end link(s) of leg chains: {leaf_list}."
    )


def _sort_feet(
    model: Any, data: Any, foot_ids: list[int], *, R_wb: np.ndarray, p_base_w: np.ndarray
) -> list[int]:
    """Order foot frame ids FR, FL, HR, HL by the signs of their base-frame positions."""
    p_feet_b = {i: R_wb.T @ (data.oMf[i].translation - p_base_w) for i in foot_ids}  # (3,) each
    slots: dict[str, list[int]] = {leg: [] for leg in LEG_ORDER}
    for i, p_b in p_feet_b.items():
        front = "F" if p_b[0] > 0.0 else "H"
        side = "R" if p_b[1] < 0.0 else "L"
        slots[front + side].append(i)
    if any(len(ids) != 1 for ids in slots.values()):
        found = ", ".join(
            f"{model.frames[i].name} at {np.round(p_b, 4).tolist()}" for i, p_b in p_feet_b.items()
        )
        raise RobotModelError(
            f"{model.name!r}: cannot order the feet FR/FL/HR/HL by sign (x > 0 front, "
            f"y < 0 right) at the standing configuration; base-frame positions: {found}"
        )
    return [slots[leg][0] for leg in LEG_ORDER]


def _leg_chain(model: Any, joint_id: int) -> list[int]:
    """Joint ids from the base (first joint after the free flyer) out to joint_id."""
    chain = []
    while joint_id > 1:
        chain.append(joint_id)
        joint_id = model.parents[joint_id]
    if not chain:
        raise RobotModelError(f"{model.name!r}: a foot is attached to the base, not to a leg")
    return chain[::-1]


def _leg_angles(model: Any, q: np.ndarray, chains: list[list[int]]) -> np.ndarray:
    """Standing angles of the leg joints, (4, n_leg_joints)."""
    if len({len(chain) for chain in chains}) != 1:
        raise RobotModelError(
            f"{model.name!r}: legs have different joint counts {[len(c) for c in chains]}"
        )
    for chain in chains:
        for j in chain:
            if model.joints[j].nq != 1:
                raise RobotModelError(
                    f"{model.name!r}: leg joint {model.names[j]!r} has nq = "
                    f"{model.joints[j].nq}; only one-degree-of-freedom leg joints are supported"
                )
    return np.array([[q[model.joints[j].idx_q] for j in chain] for chain in chains])


def _foot_radius(urdf_path: Path, foot_links: tuple[str, ...]) -> float:
    """Radius of the collision sphere centred on every foot link's frame, else 0.

    Pinocchio names BODY frames after their URDF links, so ``foot_links`` are link
    names. Returns 0 if any foot lacks such a sphere or the radii differ.
    """
    root = ET.parse(urdf_path).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    radii = []
    for link_name in foot_links:
        radius = None
        link = links.get(link_name)
        for collision in [] if link is None else link.findall("collision"):
            sphere = collision.find("geometry/sphere")
            origin = collision.find("origin")
            xyz = [0.0, 0.0, 0.0] if origin is None else [
                float(v) for v in origin.get("xyz", "0 0 0").split()
            ]
            if sphere is not None and np.linalg.norm(xyz) < _SPHERE_CENTRE_TOL:
                radius = float(sphere.get("radius", "0"))
        if radius is None:
            return 0.0
        radii.append(radius)
    return radii[0] if max(radii) - min(radii) < 1e-12 else 0.0
