"""The simulation loop: MuJoCo physics, ground-truth state, the C MPC runtime, leg control.

One run (:func:`simulate`) goes through three phases on a 0.002 s tick:

0. stand-up (``Scenario.standup_time``): joint PD from a crouch to the standing pose;
1. MPC standing (``Scenario.settle_time``): the runtime's standing gait;
2. the scenario's gait for ``Scenario.duration`` seconds, the command ramping up with
   bounded acceleration. The log's clock ``t`` is 0 when this phase starts
   (negative before); pushes are timed on that clock.

The MPC (``MpcStage``: the C runtime) is solved every 13 ticks at the last tick of each
gait segment, and once when a gait starts; its forces are held in between.

The log (:func:`simulate` return value, saved by :func:`save_log` as ``.npz``) holds, per
tick (T rows), with frames in the names (``_w`` world, ``_b`` base):

=====================  ===========  ==================================================
t                      (T,)         s, 0 at the start of the gait phase
phase                  (T,) int     0 stand-up, 1 MPC standing, 2 gait
base_position_w        (T, 3)       m, base origin
base_quat_wxyz         (T, 4)       base orientation, w x y z (base to world)
base_velocity_w        (T, 3)       m/s, base origin linear velocity, world frame
base_velocity_h        (T, 3)       m/s, the same in the heading frame (yaw only)
omega_b / omega_w      (T, 3)       rad/s, angular velocity, base / world frame
rpy                    (T, 3)       rad, roll pitch yaw (Z-Y-X)
command                (T, 3)       commanded (ramped) vx, vy [m/s] heading frame, yaw rate
contact_plan           (T, 4) bool  gait stance flags, FR FL HR HL
contact_actual         (T, 4) bool  foot sphere touching the floor
body_contact           (T,) bool    a geom of the base body (trunk) touching the floor
mpc_forces_w           (T, 4, 3)    N, MPC first-step forces being applied (held)
grf_w                  (T, 4, 3)    N, simulated contact forces on the feet
tau                    (T, 4, 3)    N m, joint torques applied (after clipping, the leg-
                                    command delay and the motor model)
tau_unclipped          (T, 4, 3)    N m, the controller's torque command before clipping
q_legs / qd_legs       (T, 4, 3)    rad, rad/s, leg joints (legs x joints from body)
p_foot_w / p_foot_des_w (T, 4, 3)   m, foot contact points and their targets
push_force_w           (T, 3)       N, external force on the base
mpc_reference          (T, 12)      first row of the last solve's reference (MPC state
                                    order: rpy, CoM position, omega_w, CoM velocity)
ground_height          (T,)         m, terrain height under the base (0 on flat ground)
=====================  ===========  ==================================================

and per MPC solve (M rows): ``solve_t`` (s), ``solve_status`` (0 solved, 1 max_iter,
2 numerical error, 3 invalid input), ``solve_iterations``, ``solve_time_us`` (the C
runtime's own timing of the whole update), ``solve_wall_us`` (Python call, ctypes
included); and scalars: ``robot``, ``gait``, ``scenario``, ``target`` (vx, vy, yaw
rate), ``base_height_nominal``, ``dt``, ``wall_time`` (s, loop only), ``sim_time``,
``terrain`` (the ``--terrain`` text), ``conditions`` (command, terrain and imperfections
in words, as titles show them), ``scalar`` (``double`` or ``float``: the problem's C type),
``max_iter`` (the solver's iteration budget, 0 its default).
"""
from __future__ import annotations

import collections
import dataclasses
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import mujoco
import numpy as np

from mpcgen.api import spec_for_robot
from mpcgen.problem import DEFAULT_ROBOT, MIT_ALPHA, MIT_DT, MIT_HORIZON, MIT_MU, MIT_WEIGHTS, ProblemSpec, Scalar
from mpcgen.status import STATUS_CODES

from .controller import Controller, ControllerConfig, LegCommand, default_config
from .gaits import gait_profile
from .ground import GroundPlane, ReferenceState, ground_reference
from .kinematics import KinematicState, LegKinematics, quat_to_rotation
from .models import TIMESTEP, SimModel, build_sim_model
from .motors import motor_model
from .mpc_stage import MpcStage, gait_name
from .terrain import Terrain, TerrainKind

__all__ = ["Push", "Scenario", "SCENARIOS", "load_log", "save_log", "simulate", "summarize"]

# MPC cost used by the simulation (per robot), and MIT's (mpcgen.problem.MIT_WEIGHTS).
# Weights: roll, pitch, yaw, x, y, z, roll rate, pitch rate, yaw rate, vx, vy, vz.
# Mini Cheetah: MIT's weights with pitch 3, height 100 and yaw rate 2 (MIT 0.25, 50,
# 0.3), roll and alpha MIT's. With MIT's values it runs 4-6 degrees nose-down at
# 1-1.5 m/s (the attitude weight is weak against the unmodelled leg dynamics), turns
# ~13 % slower than commanded and stands 1.5 cm high (alpha's bias on the vertical
# force, FORMULATION.md; the height weight brings it to ~1 cm). Roll weight and alpha stay
# MIT's: a roll weight of 2 on the small roll inertia (0.07 kg m^2) with alpha 1e-5 is
# a near-deadbeat roll loop that chatters at the MPC rate (roll rate and first-step
# forces flip sign every solve, |roll rate| ~5 rad/s at 1 m/s); roll-rate damping
# weights (0.05-0.2) remove it without noise but it comes back with measurement noise
# or sideways. go1 takes the Mini Cheetah's weights too (with MIT's, before the roll
# inertia fix below, its trot went unstable with them; after it they are what its pace
# and gallop needed, and with MIT's the non-ideal trot at 2 m/s rolled 29-38 deg and fell
# at 6.4 s: with these vx 1.998, roll 17.4 deg, and every other go1 row still passes,
# turning 3 rad/s to 2.6 % instead of 11 %); alpha 1e-5 (MIT 4e-5) keeps it at the
# reference height (trot-running: 4e-5, its gait profile's ``go1_alpha``).
# ``--mit-weights`` restores MIT's weights and alpha.
MIT_COST = (MIT_WEIGHTS, MIT_ALPHA)
_SIM_WEIGHTS = (0.25, 3.0, 10.0, 2.0, 2.0, 100.0, 0.0, 0.0, 2.0, 0.2, 0.2, 0.1)
SIM_COST: dict[str, tuple[tuple[float, ...], float]] = {
    "mini_cheetah": (_SIM_WEIGHTS, 4e-5),
    "go1": (_SIM_WEIGHTS, 1e-5),
}
# Scale of the MPC's roll, pitch, yaw inertia (the robot spec's composite inertia of the
# standing robot; scaled as D^1/2 I D^1/2). go1's legs are 57 % of its mass (7.5 of
# 13.1 kg; the Mini Cheetah's 40 %) and its standing roll inertia 0.128 kg m^2 is mostly
# theirs (trunk alone 0.020): with the stance feet held on the ground the legs do not
# roll with the trunk, and the trunk rolls about 3 x faster under the MPC's forces than
# the MPC predicts (measured with the Smith predictor's prediction against the state one
# MPC step later: roll-rate changes of 1.3 / 7.7 / 7.5 rad/s where it predicted 0.4 / 2.6 /
# 2.0). The MPC's roll gain is then ~3 x too high: with one MPC step of latency roll
# oscillates at ~10 Hz while standing (+-43 deg, go1 non-ideal trot 1). Roll x 0.4
# (0.051 kg m^2) matches the measured response; pitch and yaw stay.
MPC_INERTIA_SCALE: dict[str, tuple[float, float, float]] = {"go1": (0.4, 1.0, 1.0)}
# Swing apex [m] per robot off flat ground (the terrain mode: ``follows_ground``, on by
# default when the terrain is not flat; still blind, no map). go1's 7 cm apex caught the
# 5 cm step's face at 1 m/s (front foot on the edge, pitch 57 deg, fall at 1.7 s); 9 cm
# too (1.7 s); 10 and 11 cm take it (vx 1.006 / 0.986, roll 12.9 / 11.1 deg). The Mini
# Cheetah keeps its 6 cm.
TERRAIN_SWING_HEIGHT: dict[str, float] = {"go1": 0.10}
# Lift-off clearance [m] per robot in the terrain mode (ControllerConfig.swing_lift_clearance):
# in the first half of a swing a foot still within it of its lift-off height gets no x, y
# pull, only the lift. go1 slope 15 1 fell where the plateau drops onto the down ramp: a
# hind foot due to swing was pulled forward while on the ground (hip torque at its limit,
# the foot held by friction, 0.1 s), then roll 30 deg. When it was chosen, 2 cm passed all
# six go1 terrain rows and 1, 1.5, 3 cm failed slope 15 1. Since then the outcome has proved
# chaotic in this knob: on 2026-12-22 (mujoco 4.2.0), over 0-4 cm, slope 15 1 fell at 2 and
# 4 cm only. With ControllerConfig.stance_gravity on it fell at none (the roll overshoot
# behind it: controller.py's docstring).
TERRAIN_SWING_LIFT: dict[str, float] = {"go1": 0.02}


@dataclasses.dataclass(frozen=True)
class Push:
    """An external force on the base (at its CoM, world frame) from ``t`` for ``duration`` s."""

    t: float
    force_w: tuple[float, float, float]
    duration: float

    @classmethod
    def parse(cls, text: str) -> Push:
        """``T:FX,FY,FZ:DURATION``, e.g. ``3:0,30,0:0.1``."""
        try:
            t, f, d = text.split(":")
            fx, fy, fz = (float(v) for v in f.split(","))
            return cls(t=float(t), force_w=(fx, fy, fz), duration=float(d))
        except ValueError as exc:
            raise ValueError(f"push must be T:FX,FY,FZ:DURATION, got {text!r}") from exc


@dataclasses.dataclass(frozen=True)
class Scenario:
    """What to simulate. Commands are body (heading) frame, reached with bounded
    acceleration after the gait starts."""

    name: str = "custom"
    robot: str = DEFAULT_ROBOT
    gait: str = "trotting"
    vx: float = 0.0  # m/s
    vy: float = 0.0  # m/s
    yaw_rate: float = 0.0  # rad/s
    duration: float = 10.0  # s of gait
    pushes: tuple[Push, ...] = ()
    noise: float = 0.0  # scale of the measurement noise (1 = NOISE_STD)
    seed: int = 0
    horizon: int = MIT_HORIZON
    dt_mpc: float = MIT_DT
    standup_time: float = 1.2  # s
    settle_time: float = 0.5  # s
    accel: float = 1.0  # m/s^2, command ramp
    yaw_accel: float = 2.0  # rad/s^2
    weights: tuple[float, ...] | None = None  # MPC state weights (None: SIM_COST[robot])
    alpha: float | None = None  # MPC force weight (None: SIM_COST[robot])
    f_max: float | None = None
    mu: float = MIT_MU
    controller: ControllerConfig | None = None
    foot_friction: float = 0.9
    # ground and robot imperfections (all off by default)
    terrain: str = "flat"  # flat | slope:DEG | step:HEIGHT | rough:AMPLITUDE (mpcgen.sim.terrain)
    floor_friction: float | None = None  # ground (and foot) friction; None: foot_friction
    inscribed_pyramid: bool = False  # MPC friction pyramid inscribed in the cone: mu / sqrt(2)
    motor_model: bool = False  # torque-speed limits of the actuators (mpcgen.sim.motors)
    payload: float = 0.0  # kg on the base, not told to the controller or the MPC
    payload_offset: tuple[float, float, float] = (0.03, 0.0, 0.0)  # m from the standing CoM, base frame
    latency_ms: float = 0.0  # delay of the leg torque commands (multiple of 2 ms)
    mpc_latency_ticks: int = 0  # the MPC solves with the state this many control ticks old (13: one MPC step)
    latency_compensation: bool = True  # predict an old MPC state forward by its age (constant velocity)
    follow_ground: bool | None = None  # reference on the estimated ground plane (None: when terrain is not flat)
    gait_settings: bool = True  # apply the gait's settings of mpcgen.sim.gaits (stance width, weights, mu)
    scalar: str = "double"  # the generated problem's C type (mpcgen.problem.Scalar); the runtime API stays double
    max_iter: int = 0  # the solver's iteration budget (0: its default); warm start stays on

    def with_(self, **changes) -> Scenario:
        return dataclasses.replace(self, **changes)


GRAVITY = 9.81

# Standard deviations at noise = 1: base position m, attitude rad, linear velocity m/s,
# angular velocity rad/s, joint angle rad, joint velocity rad/s.
NOISE_STD = {"position": 0.003, "attitude": 0.005, "velocity": 0.03, "omega": 0.03,
             "joint": 0.001, "joint_velocity": 0.03}

SCENARIOS: dict[str, Scenario] = {
    "stand": Scenario(name="stand", gait="standing", duration=3.0),
    "trot": Scenario(name="trot", gait="trotting", vx=1.0, duration=10.0),
    "turn": Scenario(name="turn", gait="trotting", yaw_rate=1.0, duration=10.0),
    "lateral": Scenario(name="lateral", gait="trotting", vy=0.4, duration=10.0),
    "bound": Scenario(name="bound", gait="bounding", duration=5.0),
    "pronk": Scenario(name="pronk", gait="pronking", duration=5.0),
    "push": Scenario(name="push", gait="trotting", vx=1.0, duration=10.0,
                     pushes=(Push(t=5.0, force_w=(0.0, 30.0, 0.0), duration=0.1),)),
}


def _rotation_from_small_angle(theta: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a small rotation vector."""
    angle = float(np.linalg.norm(theta))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = theta / angle
    return np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


class _Measurement:
    """Ground truth plus optional Gaussian noise (``noise`` x NOISE_STD)."""

    def __init__(self, sim: SimModel, noise: float, seed: int) -> None:
        self.noise = float(noise)
        self.rng = np.random.default_rng(seed)
        self.q_idx = sim.qpos_adr.ravel()
        self.v_idx = sim.dof_adr.ravel()

    def __call__(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.noise <= 0.0:
            return qpos, qvel
        s, rng = self.noise, self.rng
        qpos = qpos.copy()
        qvel = qvel.copy()
        qpos[0:3] += s * NOISE_STD["position"] * rng.standard_normal(3)
        qpos[3:7] = _quat_mul(qpos[3:7], _rotation_from_small_angle(s * NOISE_STD["attitude"] * rng.standard_normal(3)))
        qvel[0:3] += s * NOISE_STD["velocity"] * rng.standard_normal(3)
        qvel[3:6] += s * NOISE_STD["omega"] * rng.standard_normal(3)
        qpos[self.q_idx] += s * NOISE_STD["joint"] * rng.standard_normal(self.q_idx.size)
        qvel[self.v_idx] += s * NOISE_STD["joint_velocity"] * rng.standard_normal(self.v_idx.size)
        return qpos, qvel


def crouch_qpos(sim: SimModel, q_legs: np.ndarray, clearance: float = 0.002) -> np.ndarray:
    """qpos (nq,) with a level base and the lowest foot ``clearance`` above the floor."""
    data = mujoco.MjData(sim.model)
    data.qpos[:] = sim.qpos_for(base_position=np.zeros(3), base_quat_wxyz=np.array([1.0, 0, 0, 0]), q_legs=q_legs)
    mujoco.mj_kinematics(sim.model, data)
    lowest = float(np.min(data.site_xpos[sim.foot_site_ids, 2])) - sim.robot.foot_radius
    qpos = data.qpos.copy()
    qpos[2] = -lowest + clearance
    return qpos


def _ramp(current: float, target: float, rate: float, dt: float) -> float:
    step = rate * dt
    return current + min(max(target - current, -step), step)


def _robot_mpc_params(scenario: Scenario, spec) -> dict:
    """MPC robot/cost parameters: the spec's mass and inertia (MIT's for the Mini
    Cheetah, Pinocchio's otherwise; the inertia scaled by MPC_INERTIA_SCALE), the
    scenario's weights (else the robot's with the gait's changes), alpha and mu (the
    gait's if it has them, on go1 its go1_* ones first; mu / sqrt 2 for the inscribed
    pyramid); f_max MIT's 120 N scaled with mass for heavier robots."""
    f_max = scenario.f_max if scenario.f_max is not None else 120.0 * max(1.0, spec.mass / 9.0)
    weights, alpha = SIM_COST.get(scenario.robot, MIT_COST)
    weights = list(weights)
    mu = scenario.mu
    if scenario.gait_settings:
        profile = gait_profile(gait_name(scenario.gait))
        for k, value in profile.weight_changes + (profile.go1_weight_changes if scenario.robot == "go1" else ()):
            weights[k] = value
        mu = profile.mu if profile.mu is not None else mu
        if scenario.robot == "go1":
            alpha = profile.go1_alpha if profile.go1_alpha is not None else alpha
            mu = profile.go1_mu if profile.go1_mu is not None else mu
    if scenario.inscribed_pyramid:
        mu /= np.sqrt(2.0)
    d = np.diag(np.sqrt(MPC_INERTIA_SCALE.get(scenario.robot, (1.0, 1.0, 1.0))))
    return {
        "mass": spec.mass, "inertia": d @ np.array(spec.inertia) @ d, "mu": mu, "f_max": f_max,
        "weights": np.array(scenario.weights if scenario.weights is not None else weights),
        "alpha": scenario.alpha if scenario.alpha is not None else alpha, "dt": scenario.dt_mpc,
    }


def _controller_config(scenario: Scenario, base_height: float) -> ControllerConfig:
    """The scenario's controller config, else the robot's default with the gait's stance
    width (on go1 its ``go1_foot_y`` first) and, in the terrain mode, the robot's
    :data:`TERRAIN_SWING_HEIGHT`."""
    if scenario.controller is not None:
        return scenario.controller
    config = default_config(scenario.robot, base_height)
    if scenario.robot in TERRAIN_SWING_HEIGHT and follows_ground(scenario):
        config = config.scaled(swing_height=TERRAIN_SWING_HEIGHT[scenario.robot],
                               swing_lift_clearance=TERRAIN_SWING_LIFT.get(scenario.robot, 0.0))
    profile = gait_profile(gait_name(scenario.gait))
    foot_y = profile.go1_foot_y if scenario.robot == "go1" and profile.go1_foot_y is not None else profile.foot_y
    if scenario.gait_settings and foot_y is not None:
        config = config.scaled(foot_y=foot_y)
    return config


class _Contacts:
    """Foot / body contacts with the ground (floor plane, terrain), and contact forces on the feet."""

    def __init__(self, sim: SimModel) -> None:
        self.sim = sim
        self.foot_of_geom = {int(g): leg for leg, g in enumerate(sim.foot_geom_ids)}
        self.ground = set(sim.ground_geom_ids) or {sim.floor_geom_id}
        # a fall: the trunk touches the floor (shanks may brush it at touchdown)
        self.body_geoms = set(int(g) for g in np.flatnonzero(sim.model.geom_bodyid == sim.base_body_id))
        self._wrench = np.zeros(6)

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, bool, np.ndarray]:
        touching = np.zeros(4, dtype=bool)
        grf = np.zeros((4, 3))
        body = False
        for i in range(data.ncon):
            con = data.contact[i]
            g1, g2 = int(con.geom1), int(con.geom2)
            if g1 not in self.ground and g2 not in self.ground:
                continue
            other = g2 if g1 in self.ground else g1
            leg = self.foot_of_geom.get(other)
            if leg is None:
                body = body or other in self.body_geoms
                continue
            touching[leg] = True
            mujoco.mj_contactForce(model, data, i, self._wrench)
            frame = con.frame.reshape(3, 3)  # rows: contact normal, tangents (world)
            # the normal points from geom1 to geom2: this is the force on geom2
            f_w = frame.T @ self._wrench[0:3]
            grf[leg] += f_w if other == g2 else -f_w
        return touching, body, grf


HookFactory = Callable[[mujoco.MjModel, mujoco.MjData], Callable[[mujoco.MjModel, mujoco.MjData, float], None]]


def _new_log(T: int) -> dict[str, np.ndarray]:
    """The per-tick arrays of the log (module docstring), zeroed."""
    def z(*shape, dtype=float):
        return np.zeros((T, *shape), dtype=dtype)

    return {
        "t": z(), "phase": z(dtype=np.int8), "base_position_w": z(3), "base_quat_wxyz": z(4),
        "base_velocity_w": z(3), "base_velocity_h": z(3), "omega_b": z(3), "omega_w": z(3), "rpy": z(3),
        "command": z(3), "contact_plan": z(4, dtype=bool), "contact_actual": z(4, dtype=bool),
        "body_contact": z(dtype=bool), "mpc_forces_w": z(4, 3), "grf_w": z(4, 3), "tau": z(4, 3),
        "tau_unclipped": z(4, 3), "q_legs": z(4, 3), "qd_legs": z(4, 3), "p_foot_w": z(4, 3),
        "p_foot_des_w": z(4, 3), "push_force_w": z(3), "mpc_reference": z(12), "ground_height": z(),
    }


def scenario_terrain(scenario: Scenario) -> Terrain:
    return Terrain.parse(scenario.terrain)


def follows_ground(scenario: Scenario) -> bool:
    """Whether the run uses the ground-following reference (default: off terrain only)."""
    if scenario.follow_ground is not None:
        return bool(scenario.follow_ground)
    return scenario_terrain(scenario).kind is not TerrainKind.FLAT


def command_text(scenario: Scenario) -> str:
    """The command and conditions of a run, as the progress line, summary and titles say it."""
    parts = [f"vx {scenario.vx:+.2f} vy {scenario.vy:+.2f} m/s, yaw rate {scenario.yaw_rate:+.2f} rad/s",
             scenario_terrain(scenario).label]
    if scenario.floor_friction is not None:
        parts.append(f"floor mu {scenario.floor_friction:g}")
    if scenario.scalar != Scalar.DOUBLE.value:
        parts.append(f"{scenario.scalar} solver")
    if scenario.inscribed_pyramid:
        parts.append("inscribed pyramid")
    if scenario.max_iter:
        parts.append(f"max_iter {scenario.max_iter}")
    if scenario.motor_model:
        parts.append("motor model")
    if scenario.payload:
        parts.append(f"payload {scenario.payload:g} kg")
    if scenario.latency_ms or scenario.mpc_latency_ticks:
        parts.append(f"latency {scenario.latency_ms:g} ms legs / {scenario.mpc_latency_ticks} ticks MPC")
    if scenario.pushes:
        parts.append(f"{len(scenario.pushes)} push(es)")
    if scenario.noise:
        parts.append(f"noise {scenario.noise:g}")
    return ", ".join(parts)


class _Loop:
    """The parts of one run and the steps of its tick (:func:`simulate`)."""

    def __init__(self, scenario: Scenario, stage_factory: Callable[[ProblemSpec], MpcStage]) -> None:
        self.scenario = sc = scenario
        terrain = scenario_terrain(sc)
        self.sim = sim = build_sim_model(sc.robot, foot_friction=sc.foot_friction, floor_friction=sc.floor_friction,
                                         terrain=terrain, payload=sc.payload, payload_offset=sc.payload_offset)
        self.model, self.data = sim.model, mujoco.MjData(sim.model)
        spec = spec_for_robot(sc.robot, horizon=sc.horizon, dt=sc.dt_mpc, scalar=Scalar(sc.scalar))
        self.stage = stage_factory(spec)
        if sc.max_iter:
            self.stage.set_solver(max_iter=sc.max_iter, warm_start=True)
        mpc_params = _robot_mpc_params(sc, spec)
        self.stage.set_robot(**mpc_params)
        self.mpc_mass, self.mpc_inertia = float(mpc_params["mass"]), np.asarray(mpc_params["inertia"])
        self.kin = LegKinematics(sim)
        self.config = config = _controller_config(sc, sim.robot.base_height)
        self.ctrl = Controller(sim, config, mass_total=sim.robot.mass)
        self.measure = _Measurement(sim, sc.noise, sc.seed)
        self.contacts = _Contacts(sim)
        self.com_height = config.base_height + float(sim.robot.com_b[2])  # MPC height reference (CoM)
        self.motors = motor_model(sc.robot) if sc.motor_model else None
        self.leg_delay: collections.deque = collections.deque(maxlen=int(round(sc.latency_ms / (1e3 * TIMESTEP))) + 1)
        self.mpc_delay: collections.deque = collections.deque(maxlen=sc.mpc_latency_ticks + 1)
        self.ground = GroundPlane(np.zeros((4, 3))) if follows_ground(sc) else None
        self.ref_state = ReferenceState()
        self.f_mpc = np.zeros((4, 3))
        self.ref0 = np.zeros(12)
        self.cmd = np.zeros(3)  # ramped vx, vy, yaw rate
        self.target = np.array([sc.vx, sc.vy, sc.yaw_rate])
        self.loco_gait = gait_name(sc.gait)
        self.solves: dict[str, list] = {"solve_t": [], "solve_status": [], "solve_iterations": [],
                                        "solve_time_us": [], "solve_wall_us": []}
        dt = TIMESTEP
        self.n_standup = int(round(sc.standup_time / dt))
        self.n_pre = self.n_standup + int(round(sc.settle_time / dt))
        self.n_total = self.n_pre + int(round(sc.duration / dt))
        self.data.qpos[:] = crouch_qpos(sim, self.ctrl.q_crouch)
        mujoco.mj_forward(self.model, self.data)

    # one tick ------------------------------------------------------------------------
    def leg_command(self, i: int, t: float) -> tuple[int, LegCommand, np.ndarray, KinematicState]:
        """(phase, leg command, planned contacts, measured state) of tick ``i``."""
        ks = self.kin.update(*self.measure(self.data.qpos, self.data.qvel), gravity=self.config.stance_gravity)
        if i < self.n_standup:
            sc, dt = self.scenario, TIMESTEP
            hold, rise = 0.25 * sc.standup_time, 0.6 * sc.standup_time  # settle in the crouch, then rise
            cmd = self.ctrl.standup_torques(ks, progress=(i * dt - hold) / rise, load=min(1.0, i * dt / hold))
            self.mpc_delay.append((ks, ks.p_foot_w))
            return 0, cmd, np.ones(4, dtype=bool), ks
        force_solve = i in (self.n_standup, self.n_pre)
        if i == self.n_standup:
            self.stage.set_gait("standing")
            if self.ground is not None:
                self.ground = GroundPlane(ks.p_foot_w)
        if i == self.n_pre:
            self.stage.set_gait(self.loco_gait)
            self.ctrl.reset_swing()
        phase = 1 if i < self.n_pre else 2
        if phase == 2:
            self._ramp_command()
        gs = self.stage.gait_state()
        # what an MPC solving late knows: the state then, and the feet then (a swinging
        # foot at its planned foothold: it will be on the ground when the forces act)
        self.mpc_delay.append((ks, self.ctrl.footholds_w(ks.p_foot_w, gs.contact) if self.mpc_delay.maxlen > 1
                               else ks.p_foot_w))
        if self.ground is not None:
            self.ground.update(ks.p_foot_w, gs.contact, gs.stance_phase)
        if force_solve or self.stage.solve_due():
            self._solve(*self.mpc_delay[0], t, phase)
        v_cmd_b = np.array([self.cmd[0], self.cmd[1], 0.0])
        dyn = self.kin.leg_dynamics() if self.config.swing_feedforward else None
        cmd = self.ctrl.locomotion_torques(ks, gs, self.f_mpc, v_cmd_b, self.cmd[2], dyn, ground=self.ground)
        self.stage.advance_gait()
        return phase, cmd, np.asarray(gs.contact, dtype=bool), ks

    def _ramp_command(self) -> None:
        sc, dt = self.scenario, TIMESTEP
        for k, rate in enumerate((sc.accel, sc.accel, sc.yaw_accel)):
            self.cmd[k] = _ramp(self.cmd[k], self.target[k], rate, dt)

    def _solve(self, ks: KinematicState, feet_w: np.ndarray, t: float, phase: int) -> None:
        """One MPC update from state ``ks`` and feet ``feet_w`` (world; the latest, or older
        ones with MPC latency)."""
        stage = self.stage
        p_com, v_com, quat, omega = ks.p_com_w, ks.v_com_w, ks.quat_wxyz, ks.omega_w
        age = (len(self.mpc_delay) - 1) * TIMESTEP
        if age > 0.0 and self.scenario.latency_compensation:
            p_com, v_com, quat, omega = self._predict(ks, feet_w, age)
        yaw = float(np.arctan2(2.0 * (quat[1] * quat[2] + quat[0] * quat[3]),
                               quat[0] ** 2 + quat[1] ** 2 - quat[2] ** 2 - quat[3] ** 2))
        stage.set_state(p_com, v_com, quat, omega)
        stage.set_feet(feet_w - p_com)
        if self.ground is not None and phase == 2:
            stage.set_reference(ground_reference(
                self.ref_state, self.ground, command=self.cmd, height=self.com_height, position=p_com,
                yaw=yaw, dt=self.scenario.dt_mpc, horizon=stage.horizon))
        else:
            height = self.com_height + (self.ground.height(*p_com[0:2]) if self.ground is not None else 0.0)
            stage.set_command(self.cmd[0], self.cmd[1], self.cmd[2], height)
        status = stage.solve()
        info = stage.info()
        self.f_mpc = stage.forces() if status in ("solved", "max_iter") else np.zeros((4, 3))
        self.ref0 = stage.reference()[0][0]
        for key, value in (("solve_t", t), ("solve_status", STATUS_CODES.get(status, -1)),
                           ("solve_iterations", info.iterations), ("solve_time_us", info.solve_time_us),
                           ("solve_wall_us", stage.last_wall_time_us)):
            self.solves[key].append(value)

    def _predict(self, ks: KinematicState, feet_w: np.ndarray, age: float):
        """The state ``age`` s after ``ks`` under the forces being applied (the MPC's own
        single-rigid-body model, the MPC's mass and inertia): a Smith predictor for
        the MPC's latency. Returns (p_com, v_com, quat, omega_w)."""
        f = self.f_mpc
        acc = f.sum(axis=0) / self.mpc_mass + np.array([0.0, 0.0, -GRAVITY])
        torque = np.cross(feet_w - ks.p_com_w, f).sum(axis=0)
        R = ks.R_wb
        alpha = R @ np.linalg.solve(self.mpc_inertia, R.T @ torque)
        p = ks.p_com_w + age * ks.v_com_w + 0.5 * age**2 * acc
        theta = age * ks.omega_w + 0.5 * age**2 * alpha
        return p, ks.v_com_w + age * acc, _quat_mul(_rotation_from_small_angle(theta), ks.quat_wxyz), \
            ks.omega_w + age * alpha

    def actuate(self, cmd: LegCommand, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Send the (delayed, motor-limited) torques and the pushes; (torque applied, push)."""
        self.leg_delay.append(cmd.tau)
        tau = self.leg_delay[0]
        if self.motors is not None:
            tau = self.motors.limit(tau, self.data.qvel[self.sim.dof_adr])
        self.data.ctrl[self.sim.actuator_ids.ravel()] = tau.ravel()
        push = np.zeros(3)
        for p in self.scenario.pushes:
            if p.t <= t < p.t + p.duration:
                push += np.asarray(p.force_w)
        self.data.xfrc_applied[self.sim.base_body_id, 0:3] = push
        return tau, push

    def record(self, log: dict, i: int, t: float, phase: int, cmd: LegCommand, tau: np.ndarray,
               contact_plan: np.ndarray, ks: KinematicState, push: np.ndarray) -> None:
        """Log the state after the step with the command that produced it."""
        data, sim = self.data, self.sim
        R_wb = quat_to_rotation(data.qpos[3:7])
        yaw = float(np.arctan2(R_wb[1, 0], R_wb[0, 0]))
        c, s = np.cos(yaw), np.sin(yaw)
        v_w = data.qvel[0:3]
        touching, body_contact, grf = self.contacts.read(self.model, data)
        row = {
            "t": t + TIMESTEP, "phase": phase, "base_position_w": data.qpos[0:3], "base_quat_wxyz": data.qpos[3:7],
            "base_velocity_w": v_w, "base_velocity_h": (c * v_w[0] + s * v_w[1], -s * v_w[0] + c * v_w[1], v_w[2]),
            "omega_b": data.qvel[3:6], "omega_w": R_wb @ data.qvel[3:6],
            "rpy": (np.arctan2(R_wb[2, 1], R_wb[2, 2]), np.arcsin(min(max(-R_wb[2, 0], -1.0), 1.0)), yaw),
            "command": self.cmd, "contact_plan": contact_plan, "contact_actual": touching,
            "body_contact": body_contact, "mpc_forces_w": self.f_mpc if phase > 0 else 0.0, "grf_w": grf,
            "tau": tau, "tau_unclipped": cmd.tau_unclipped if cmd.tau_unclipped is not None else cmd.tau,
            "q_legs": data.qpos[sim.qpos_adr], "qd_legs": data.qvel[sim.dof_adr], "p_foot_w": ks.p_foot_w,
            "p_foot_des_w": cmd.p_des_w, "push_force_w": push, "mpc_reference": self.ref0,
            "ground_height": float(sim.terrain.height_at(data.qpos[0], data.qpos[1])),
        }
        for key, value in row.items():
            log[key][i] = value

    def scalars(self, wall: float) -> dict:
        sc = self.scenario
        return {
            "robot": np.array(sc.robot), "gait": np.array(self.loco_gait), "scenario": np.array(sc.name),
            "target": self.target, "base_height_nominal": np.array(self.config.base_height),
            "dt": np.array(TIMESTEP), "wall_time": np.array(wall), "sim_time": np.array(self.n_total * TIMESTEP),
            "terrain": np.array(sc.terrain), "conditions": np.array(command_text(sc)),
            "scalar": np.array(sc.scalar), "max_iter": np.array(sc.max_iter),
        }


def simulate(scenario: Scenario, *, progress: Callable[[str], None] | None = None,
             hooks: Sequence[HookFactory] = (),
             stage_factory: Callable[[ProblemSpec], MpcStage] = MpcStage) -> dict:
    """Run ``scenario``; returns the log (see the module docstring). ``progress`` gets a
    status line about once per simulated second. Each of ``hooks`` is called with
    (model, data) once the model is built and returns a callable ``hook(model, data, t)``
    run after every physics step (video, viewer); a hook's ``close()`` is called at the
    end. ``stage_factory`` builds the MPC stage from the problem spec (a subclass of
    :class:`MpcStage` can observe every solve, as the recorders do)."""
    loop = _Loop(scenario, stage_factory)
    model, data = loop.model, loop.data
    step_hooks = [make(model, data) for make in hooks]
    dt = TIMESTEP
    T = loop.n_total
    t0_pre = -loop.n_pre * dt
    log = _new_log(T)
    wall0 = time.perf_counter()
    next_report = 0
    for i in range(T):
        t = t0_pre + i * dt
        phase, cmd, contact_plan, ks = loop.leg_command(i, t)
        tau, push = loop.actuate(cmd, t)
        mujoco.mj_step(model, data)
        for hook in step_hooks:
            hook(model, data, t + dt)
        loop.record(log, i, t, phase, cmd, tau, contact_plan, ks, push)
        if progress is not None and i >= next_report:
            next_report += int(round(1.0 / dt))
            progress(_progress_line(log, i, scenario, (i + 1) * dt / max(time.perf_counter() - wall0, 1e-9)))
        if not np.all(np.isfinite(data.qpos)):
            raise FloatingPointError(f"simulation diverged at t = {t:.3f} s")
    wall = time.perf_counter() - wall0
    for hook in step_hooks:
        close = getattr(hook, "close", None)
        if close is not None:
            close()
    out = dict(log)
    out.update({key: np.array(values) for key, values in loop.solves.items()})
    out.update(loop.scalars(wall))
    return out


def _progress_line(log: dict, i: int, scenario: Scenario, rtf: float) -> str:
    c = log["command"][i]
    v = log["base_velocity_h"][i]
    return (f"t {log['t'][i]:6.2f} / {scenario.duration:.1f} s  cmd {c[0]:+.2f} {c[1]:+.2f} {c[2]:+.2f}  "
            f"vx {v[0]:+.2f} vy {v[1]:+.2f} wz {log['omega_w'][i, 2]:+.2f}  "
            f"h {log['base_position_w'][i, 2] - log['ground_height'][i]:.3f}  [{rtf:.1f}x real time]")


def save_log(log: dict, path: str | Path) -> Path:
    path = Path(path)
    np.savez_compressed(path, **log)
    return path


def load_log(path: str | Path) -> dict:
    with np.load(path, allow_pickle=False) as f:
        return {k: f[k] for k in f.files}


def summarize(log: dict, *, window: float | None = None) -> dict:
    """Scenario figures computed from a log alone (so a saved ``.npz`` reproduces them).

    ``window``: seconds at the end of the gait phase over which tracking is averaged
    (default: the last 5 s, or the last half of a shorter run). Velocity errors compare
    the heading-frame base velocity with the target command: ``*_error_mean`` is
    |mean(v) - target| (the average speed), ``*_error_abs_mean`` / ``_max`` the mean / max
    of |v - commanded| sample by sample. Attitude extremes and the fall check cover the
    MPC phases (standing and gait).
    """
    t = log["t"]
    phase = log["phase"]
    mpc = phase >= 1
    gait = phase == 2
    t_end = float(t[gait][-1]) if gait.any() else float(t[-1])
    duration = t_end - float(t[gait][0]) if gait.any() else 0.0
    if window is None:
        window = min(5.0, 0.5 * duration) if duration > 0 else 0.0
    win = gait & (t > t_end - window)
    if not win.any():
        win = mpc
    target = np.asarray(log["target"], dtype=float)
    v_h = log["base_velocity_h"]
    wz = log["omega_w"][:, 2]
    cmd = log["command"]
    h_nom = float(log["base_height_nominal"])
    ground = log["ground_height"] if "ground_height" in log else np.zeros_like(t)
    height = log["base_position_w"][:, 2] - ground
    rpy = log["rpy"]

    def rel(err: float, ref: float) -> float:
        return err / abs(ref) if abs(ref) > 1e-9 else float("nan")

    vx_err = abs(float(v_h[win, 0].mean()) - target[0])
    vy_err = abs(float(v_h[win, 1].mean()) - target[1])
    wz_err = abs(float(wz[win].mean()) - target[2])
    v_sample_err = np.linalg.norm(v_h[win, 0:2] - cmd[win, 0:2], axis=1)
    fell = bool(mpc.any() and (np.min(height[mpc]) < 0.5 * h_nom or np.max(np.abs(rpy[mpc, 0:2])) > 1.0
                               or np.any(log["body_contact"][mpc])))
    solve_us = np.asarray(log["solve_time_us"], dtype=float)
    iters = np.asarray(log["solve_iterations"], dtype=float)
    status = np.asarray(log["solve_status"])
    sim_time = float(log["sim_time"])
    wall = float(log["wall_time"])
    slip = foot_slip(log, gait)
    return {
        "robot": str(log["robot"]), "scenario": str(log["scenario"]), "gait": str(log["gait"]),
        "conditions": str(log["conditions"]) if "conditions" in log else "",
        "slip_cm_mean": slip["mean"], "slip_cm_p95": slip["p95"], "stances": slip["count"],
        "target_vx": target[0], "target_vy": target[1], "target_yaw_rate": target[2],
        "window_s": float(window),
        "vx_mean": float(v_h[win, 0].mean()), "vy_mean": float(v_h[win, 1].mean()),
        "yaw_rate_mean": float(wz[win].mean()),
        "vx_error_mean": vx_err, "vx_error_rel": rel(vx_err, target[0]),
        "vy_error_mean": vy_err, "vy_error_rel": rel(vy_err, target[1]),
        "yaw_rate_error_mean": wz_err, "yaw_rate_error_rel": rel(wz_err, target[2]),
        "velocity_error_abs_mean": float(v_sample_err.mean()), "velocity_error_abs_max": float(v_sample_err.max()),
        "height_error_mean": float(np.abs(height[win] - h_nom).mean()),
        "height_error_max": float(np.abs(height[win] - h_nom).max()),
        "roll_max_deg": float(np.degrees(np.abs(rpy[mpc, 0]).max())) if mpc.any() else 0.0,
        "pitch_max_deg": float(np.degrees(np.abs(rpy[mpc, 1]).max())) if mpc.any() else 0.0,
        "fell": fell,
        "solves": int(solve_us.size),
        "solve_failures": int(np.count_nonzero(status != 0)),
        "solve_max_iter": int(np.count_nonzero(status == STATUS_CODES["max_iter"])),
        "max_iter_budget": int(log["max_iter"]) if "max_iter" in log else 0,
        "solve_us_median": float(np.median(solve_us)) if solve_us.size else float("nan"),
        "solve_us_max": float(solve_us.max()) if solve_us.size else float("nan"),
        "iterations_median": float(np.median(iters)) if iters.size else float("nan"),
        "iterations_max": int(iters.max()) if iters.size else 0,
        "sim_time_s": sim_time, "wall_time_s": wall,
        "real_time_factor": sim_time / wall if wall > 0 else float("inf"),
    }


def foot_slip(log: dict, mask: np.ndarray) -> dict:
    """Horizontal foot slip per stance [cm]: for every contiguous run of ticks (inside
    ``mask``) where a foot is both planned in stance and touching the ground, the
    horizontal distance its contact point moved from the first to the last tick;
    mean, 95th percentile and count over all legs."""
    on = log["contact_plan"] & log["contact_actual"] & mask[:, None]
    p = log["p_foot_w"]
    slips = []
    for leg in range(4):
        edges = np.diff(np.r_[0, on[:, leg].astype(np.int8), 0])
        for start, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            if stop - start >= 5:  # at least 10 ms of contact
                slips.append(100.0 * float(np.linalg.norm(p[stop - 1, leg, 0:2] - p[start, leg, 0:2])))
    if not slips:
        return {"mean": 0.0, "p95": 0.0, "count": 0}
    return {"mean": float(np.mean(slips)), "p95": float(np.percentile(slips, 95)), "count": len(slips)}


def format_summary(summary: dict) -> str:
    """A few human-readable lines of a :func:`summarize` result."""
    s = summary
    lines = [
        f"{s['robot']} {s['gait']} ({s['scenario']}): {'FELL' if s['fell'] else 'did not fall'}",
        f"  {s['conditions']}" if s.get("conditions") else "",
        f"  command vx {s['target_vx']:+.2f} vy {s['target_vy']:+.2f} m/s, yaw rate {s['target_yaw_rate']:+.2f} rad/s;"
        f" over the last {s['window_s']:.1f} s: vx {s['vx_mean']:+.3f} vy {s['vy_mean']:+.3f} m/s,"
        f" yaw rate {s['yaw_rate_mean']:+.3f} rad/s",
        f"  mean velocity error |mean v - cmd|: vx {s['vx_error_mean']:.3f} vy {s['vy_error_mean']:.3f} m/s,"
        f" yaw rate {s['yaw_rate_error_mean']:.3f} rad/s; sample |v - cmd| mean {s['velocity_error_abs_mean']:.3f}"
        f" max {s['velocity_error_abs_max']:.3f} m/s",
        f"  height error mean {1000 * s['height_error_mean']:.1f} mm, max {1000 * s['height_error_max']:.1f} mm;"
        f" |roll| max {s['roll_max_deg']:.2f} deg, |pitch| max {s['pitch_max_deg']:.2f} deg",
        f"  MPC: {s['solves']} solves ({s['solve_failures']} not solved, {s['solve_max_iter']} of them at the"
        f" iteration budget), C time median {s['solve_us_median']:.0f} us,"
        f" max {s['solve_us_max']:.0f} us; iterations median {s['iterations_median']:.0f}, max {s['iterations_max']}",
        f"  foot slip per stance: mean {s['slip_cm_mean']:.2f} cm, 95th percentile {s['slip_cm_p95']:.2f} cm"
        f" ({s['stances']} stances)",
        f"  {s['sim_time_s']:.1f} s simulated in {s['wall_time_s']:.1f} s: {s['real_time_factor']:.1f}x real time",
    ]
    return "\n".join(line for line in lines if line)


def print_progress(line: str) -> None:
    """A progress line rewritten in place on a terminal."""
    end = "\r" if sys.stderr.isatty() else "\n"
    print(line, end=end, file=sys.stderr, flush=True)


def run_many(scenarios: Sequence[Scenario]) -> list[dict]:
    """Simulate and summarise several scenarios."""
    return [summarize(simulate(s)) for s in scenarios]
