"""The MuJoCo simulation: models, kinematics, frames and signs, swing legs, and short
versions of the acceptance runs (the full ones: ``python -m mpcgen.sim.validate``)."""
from __future__ import annotations

import argparse

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from mpcgen.sim import simulate as S
from mpcgen.sim.controller import Controller, default_config
from mpcgen.sim.kinematics import LegKinematics, quat_to_rotation, rotation_to_rpy
from mpcgen.sim.models import build_sim_model, composite_inertia
from mpcgen.sim.mpc_stage import GaitState
from mpcgen.sim.swing import FOOTHOLD_Z, SwingTrajectory, cubic_bezier, foothold_w

ROBOTS = ("mini_cheetah", "go1")


@pytest.fixture(scope="module", params=ROBOTS)
def sim_model(request):
    return build_sim_model(request.param)


def _standing_data(sim):
    q = sim.robot.q_standing  # Pinocchio: base quaternion x, y, z, w
    data = mujoco.MjData(sim.model)
    data.qpos[:] = sim.qpos_for(base_position=q[0:3], base_quat_wxyz=np.r_[q[6], q[3:6]],
                                q_legs=sim.robot.q_legs_standing)
    mujoco.mj_forward(sim.model, data)
    return data


def _random_state(sim, seed=0):
    rng = np.random.default_rng(seed)
    quat = rng.standard_normal(4)
    data = mujoco.MjData(sim.model)
    data.qpos[:] = sim.qpos_for(base_position=rng.uniform(-1, 1, 3), base_quat_wxyz=quat / np.linalg.norm(quat),
                                q_legs=sim.robot.q_legs_standing + 0.3 * rng.standard_normal((4, 3)))
    data.qvel[:] = rng.standard_normal(sim.model.nv)
    mujoco.mj_forward(sim.model, data)
    return data


# --- models ------------------------------------------------------------------------------
def test_mujoco_mass_and_inertia_match_pinocchio(sim_model):
    """Total mass, CoM and composite inertia at standing: MuJoCo's model vs Pinocchio's
    ccrba on the same URDF (computed two ways)."""
    sim = sim_model
    data = _standing_data(sim)
    mass, com_w, inertia_w = composite_inertia(sim.model, data)
    model = pin.buildModelFromUrdf(sim.robot.urdf_path, pin.JointModelFreeFlyer())
    pdata = model.createData()
    pin.ccrba(model, pdata, sim.robot.q_standing, np.zeros(model.nv))
    assert mass == pytest.approx(pdata.Ig.mass, rel=1e-9)
    np.testing.assert_allclose(com_w, pdata.com[0], atol=1e-9)
    # go1's dummy root link: Pinocchio keeps its singular 1e-6 'inertia', MuJoCo needs a valid one
    np.testing.assert_allclose(inertia_w, pdata.Ig.inertia, atol=1e-5)
    assert mass == pytest.approx(sim.robot.mass)


def test_actuators_are_urdf_effort_limits(sim_model):
    expected = {"mini_cheetah": (18.0, 18.0, 28.0), "go1": (23.7, 23.7, 35.55)}[sim_model.name]
    np.testing.assert_allclose(sim_model.torque_limits, np.tile(expected, (4, 1)))
    assert sim_model.model.opt.timestep == pytest.approx(0.002)
    # the robot collides with the floor only
    robot_geoms = [g for g in range(sim_model.model.ngeom) if g != sim_model.floor_geom_id]
    assert np.all(sim_model.model.geom_conaffinity[robot_geoms] == 0)


def test_pinocchio_kinematics_match_mujoco(sim_model):
    """Foot positions, leg Jacobians and foot velocities from Pinocchio (joints mapped by
    name, quaternion and base-velocity frames converted) equal MuJoCo's site values."""
    sim = sim_model
    data = _random_state(sim, seed=3)
    ks = LegKinematics(sim).update(data.qpos, data.qvel)
    jac = np.zeros((3, sim.model.nv))
    for leg, site in enumerate(sim.foot_site_ids):
        p = data.site_xpos[site] - np.array([0, 0, sim.robot.foot_radius])
        np.testing.assert_allclose(ks.p_foot_w[leg], p, atol=1e-12)
        mujoco.mj_jacSite(sim.model, data, jac, None, site)
        np.testing.assert_allclose(ks.J_foot_w[leg], jac[:, sim.dof_adr[leg]], atol=1e-12)
        np.testing.assert_allclose(ks.v_foot_w[leg], jac @ data.qvel, atol=1e-12)
    R = data.xmat[sim.base_body_id].reshape(3, 3)
    np.testing.assert_allclose(ks.R_wb, R, atol=1e-12)
    np.testing.assert_allclose(quat_to_rotation(ks.quat_wxyz), R, atol=1e-12)


def test_leg_dynamics_match_mujoco(sim_model):
    """Pinocchio's leg inertia (with MuJoCo's rotor armature) and gravity torques equal
    MuJoCo's mass matrix blocks and bias forces at rest."""
    sim = sim_model
    data = _random_state(sim, seed=5)
    data.qvel[:] = 0.0
    mujoco.mj_forward(sim.model, data)
    kin = LegKinematics(sim)
    kin.update(data.qpos, data.qvel)
    M_legs, h_legs, _ = kin.leg_dynamics()
    M = np.zeros((sim.model.nv, sim.model.nv))
    mujoco.mj_fullM(sim.model, data, M)
    for leg in range(4):
        idx = sim.dof_adr[leg]
        np.testing.assert_allclose(M_legs[leg], M[np.ix_(idx, idx)], atol=1e-12)
    np.testing.assert_allclose(h_legs.ravel(), data.qfrc_bias[sim.dof_adr.ravel()], atol=1e-10)
    # at rest the bias is gravity alone: the stance legs' gravity torques of the state
    np.testing.assert_allclose(kin.update(data.qpos, data.qvel).g_legs.ravel(),
                               data.qfrc_bias[sim.dof_adr.ravel()], atol=1e-10)


def test_rpy_convention():
    roll, pitch, yaw = 0.1, -0.2, 2.5
    c, s = np.cos, np.sin
    Rz = np.array([[c(yaw), -s(yaw), 0], [s(yaw), c(yaw), 0], [0, 0, 1]])
    Ry = np.array([[c(pitch), 0, s(pitch)], [0, 1, 0], [-s(pitch), 0, c(pitch)]])
    Rx = np.array([[1, 0, 0], [0, c(roll), -s(roll)], [0, s(roll), c(roll)]])
    np.testing.assert_allclose(rotation_to_rpy(Rz @ Ry @ Rx), [roll, pitch, yaw], atol=1e-12)


# --- frames and signs ------------------------------------------------------------------------
def _stance_gait() -> GaitState:
    z = np.zeros(4)
    return GaitState(contact=np.ones(4, dtype=bool), stance_phase=z, swing_phase=z, stance_duration=z + 0.13,
                     swing_duration=z + 0.13, time_remaining=z + 0.1, cycle_phase=0.0, segment=0)


def test_stance_torque_balances_ground_force(sim_model):
    """Static check of ``tau = g_leg(q) - J^T f``: with the ground pushing each foot's
    contact point with f (world, ground on robot, applied with mj_applyFT), gravity, and
    the controller's stance torques for f, the leg joints feel no net generalized force
    (the robot at rest: MuJoCo's bias force is gravity); ``+J^T f`` would double the
    ground's part, and without ``g_leg`` the ground would push each foot J^-T g_leg more
    than f (the MPC's mass already holds the legs)."""
    sim = sim_model
    data = _standing_data(sim)
    kin = LegKinematics(sim)
    ks = kin.update(data.qpos, data.qvel)
    base_cfg = default_config(sim.name, sim.robot.base_height).scaled(kd_joint=0.0, friction_compensation=0.0)
    cfg = base_cfg.scaled(stance_gravity=True)
    ctrl = Controller(sim, cfg, mass_total=sim.robot.mass)
    f = np.array([[5.0, -3.0, 20.0], [-4.0, 2.0, 25.0], [3.0, 1.0, 30.0], [-2.0, -2.0, 18.0]])
    cmd = ctrl.locomotion_torques(ks, _stance_gait(), f, np.zeros(3), 0.0)
    np.testing.assert_allclose(cmd.tau, ks.g_legs - np.einsum("lji,lj->li", ks.J_contact_w, f), atol=1e-9)
    # the closed loop skips g_leg unless stance_gravity asks for it; asking without it is an error
    bare = kin.update(data.qpos, data.qvel, gravity=False)
    assert bare.g_legs is None
    np.testing.assert_array_equal(bare.J_contact_w, ks.J_contact_w)
    with pytest.raises(ValueError, match="gravity=True"):
        ctrl.locomotion_torques(bare, _stance_gait(), f, np.zeros(3), 0.0)
    qfrc = np.zeros(sim.model.nv)
    for leg, site in enumerate(sim.foot_site_ids):
        point = ks.p_foot_w[leg]  # contact point, 2 cm below the sphere centre (on the shank)
        mujoco.mj_applyFT(sim.model, data, f[leg], np.zeros(3), point, sim.model.site_bodyid[site], qfrc)
    legs = sim.dof_adr.ravel()
    gravity = data.qfrc_bias[legs]  # at rest (qvel = 0): the gravity torques alone
    assert np.abs(gravity).max() > 0.1
    np.testing.assert_allclose(qfrc[legs] + cmd.tau.ravel() - gravity, 0.0, atol=1e-9)
    assert np.abs(qfrc[legs] - cmd.tau.ravel()).max() > 1.0
    # the default is MIT's stance torque (no gravity term): the legs' weight stays on the joints
    cmd_mit = Controller(sim, base_cfg, mass_total=sim.robot.mass).locomotion_torques(
        ks, _stance_gait(), f, np.zeros(3), 0.0)
    np.testing.assert_allclose(cmd_mit.tau, -np.einsum("lji,lj->li", ks.J_contact_w, f), atol=1e-9)


def test_standing_weight_feedforward_holds_the_robot():
    """The stand-up feed-forward alone (-J^T of the weight share, no PD) keeps a standing
    Mini Cheetah up for 0.3 s: the sign makes the legs push down."""
    sim = build_sim_model("mini_cheetah")
    data = mujoco.MjData(sim.model)
    data.qpos[:] = S.crouch_qpos(sim, sim.robot.q_legs_standing, clearance=0.0)
    mujoco.mj_forward(sim.model, data)
    kin = LegKinematics(sim)
    cfg = default_config(sim.name, sim.robot.base_height).scaled(kp_joint_standup=0.0, kd_joint_standup=0.3)
    ctrl = Controller(sim, cfg, mass_total=sim.robot.mass)
    z0 = data.qpos[2]
    for _ in range(150):
        ks = kin.update(data.qpos, data.qvel)
        data.ctrl[sim.actuator_ids.ravel()] = ctrl.standup_torques(ks, progress=1.0, load=1.0).tau.ravel()
        mujoco.mj_step(sim.model, data)
    assert abs(data.qpos[2] - z0) < 0.03


# --- swing legs ------------------------------------------------------------------------------
def test_bezier_swing():
    p0, pf = np.array([0.0, 0.0, 0.0]), np.array([0.2, 0.05, -0.003])
    traj = SwingTrajectory(p0_w=p0, pf_w=pf, height=0.06)
    T = 0.13
    np.testing.assert_allclose(traj.evaluate(0.0, T)[0], p0, atol=1e-12)
    np.testing.assert_allclose(traj.evaluate(1.0, T)[0], pf, atol=1e-12)
    assert traj.evaluate(0.5, T)[0][2] == pytest.approx(0.06)
    np.testing.assert_allclose(traj.evaluate(0.0, T)[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(traj.evaluate(1.0, T)[1], 0.0, atol=1e-12)
    h = 1e-6
    for phase in (0.2, 0.4, 0.7, 0.9):
        p_a, v, a = traj.evaluate(phase, T)
        p_b, v_b, _ = traj.evaluate(phase + h, T)
        np.testing.assert_allclose((p_b - p_a) / (h * T), v, rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose((v_b - v) / (h * T), a, rtol=1e-3, atol=1e-3)
    y, dy, ddy = cubic_bezier(1.0, 3.0, 0.5)
    assert (y, dy, ddy) == pytest.approx((2.0, 3.0, 0.0))


def test_foothold_heuristic():
    R = np.eye(3)
    p = np.array([1.0, 2.0, 0.29])
    nominal = np.array([0.19, -0.115, 0.0])
    zero = np.zeros(3)
    pf = foothold_w(p_base_w=p, R_wb=R, v_base_w=zero, p_nominal_b=nominal, v_cmd_b=zero, v_cmd_w=zero,
                    yaw_rate_cmd=0.0, stance_time=0.13, swing_time_remaining=0.1)
    np.testing.assert_allclose(pf, [1.19, 1.885, FOOTHOLD_Z])
    v = np.array([1.0, 0.0, 0.0])
    pf = foothold_w(p_base_w=p, R_wb=R, v_base_w=v, p_nominal_b=nominal, v_cmd_b=v, v_cmd_w=v,
                    yaw_rate_cmd=0.0, stance_time=0.13, swing_time_remaining=0.1)
    # hip + v_cmd t_remaining + v t_stance / 2 (the 0.03 (v - v_cmd) term is 0)
    assert pf[0] == pytest.approx(1.19 + 0.1 + 0.065)
    # Raibert / capture offsets are clamped to 0.3 m
    fast = np.array([10.0, 0.0, 0.0])
    pf = foothold_w(p_base_w=p, R_wb=R, v_base_w=fast, p_nominal_b=nominal, v_cmd_b=zero, v_cmd_w=zero,
                    yaw_rate_cmd=0.0, stance_time=0.13, swing_time_remaining=0.0)
    assert pf[0] == pytest.approx(1.19 + 0.3)


# --- runs ------------------------------------------------------------------------------------
def _short(name: str, **changes) -> S.Scenario:
    return S.SCENARIOS[name].with_(**changes)


def test_stand_short(tmp_path):
    """Mini Cheetah stands: height within 1 cm of 0.29 m, |roll|, |pitch| < 2 deg; the
    summary recomputed from the saved npz is the same."""
    log = S.simulate(_short("stand", duration=2.0))
    s = S.summarize(log, window=2.0)
    assert not s["fell"]
    assert s["height_error_max"] < 0.01
    assert s["roll_max_deg"] < 2.0 and s["pitch_max_deg"] < 2.0
    assert s["solve_failures"] == 0
    path = S.save_log(log, tmp_path / "stand.npz")
    again = S.summarize(S.load_log(path), window=2.0)
    for key in ("height_error_max", "roll_max_deg", "vx_mean", "solve_us_median", "fell"):
        assert again[key] == s[key]
    for key in ("t", "base_position_w", "base_quat_wxyz", "base_velocity_w", "omega_w", "command", "contact_plan",
                "mpc_forces_w", "tau"):
        assert key in log
    np.testing.assert_allclose(np.linalg.norm(log["base_quat_wxyz"], axis=1), 1.0, atol=1e-9)


def test_trot_short():
    """Mini Cheetah trots at 1 m/s: no fall, mean forward velocity within 10 %, every MPC
    update solved, the commanded torques (before clipping) within the joint limits, forces
    only on stance feet and inside the friction pyramid on x and y."""
    sc = _short("trot", vx=1.0, duration=4.0)
    log = S.simulate(sc)
    s = S.summarize(log, window=2.0)
    assert not s["fell"]
    assert s["vx_error_rel"] < 0.10
    assert s["solves"] > 100 and s["solve_failures"] == 0
    assert np.all(np.asarray(log["solve_status"]) == 0)
    gait = np.flatnonzero(log["phase"] == 2)[:-1]
    # the controller never asks for more torque than the motors have (the logged "tau"
    # is clipped to the limits, so the unclipped command is what is checked)
    limits = np.array([18.0, 18.0, 28.0])
    saturated = np.abs(log["tau_unclipped"][gait]) > limits
    assert not saturated.any(), f"{saturated.sum()} saturated joint torques"
    # The MPC solves at the last tick of each gait segment for the segment that follows:
    # the forces held at tick i are applied at tick i + 1 and are non-zero exactly on the
    # feet in stance there (a swing foot gets none; a stance foot carries load).
    f = log["mpc_forces_w"]
    has_force = np.abs(f).max(axis=2) > 1e-9
    stance_next = log["contact_plan"][gait + 1]
    assert not (has_force[gait] & ~stance_next).any(), "MPC force on a swing foot"
    assert stance_next.any(axis=1).all() and (~stance_next).any(), "not a trot"
    solved_rows = gait[np.any(f[gait] != f[gait - 1], axis=(1, 2))]
    assert len(solved_rows) > 100
    assert np.all(has_force[solved_rows] == log["contact_plan"][solved_rows + 1])
    # friction pyramid of the MPC (mu = the scenario's 0.4) on both axes, fz >= 0
    g = f[gait]
    assert np.all(g[..., 2] >= -1e-9)
    assert np.all(np.abs(g[..., 0]) <= sc.mu * g[..., 2] + 1e-6)
    assert np.all(np.abs(g[..., 1]) <= sc.mu * g[..., 2] + 1e-6)


def test_push_recovery_short():
    """A 3 N s lateral push during the 1 m/s trot does not topple the robot."""
    log = S.simulate(_short("push", duration=4.5, pushes=(S.Push(t=2.0, force_w=(0.0, 30.0, 0.0), duration=0.1),)))
    s = S.summarize(log, window=1.5)
    assert not s["fell"]
    assert abs(s["vy_mean"]) < 0.15
    assert np.max(log["push_force_w"][:, 1]) == pytest.approx(30.0)


def test_go1_trot_short():
    """go1, with its own Pinocchio mass / inertia and generated problem, trots at 0.5 m/s."""
    log = S.simulate(_short("trot", robot="go1", vx=0.5, duration=4.0))
    s = S.summarize(log, window=2.0)
    assert not s["fell"]
    assert s["vx_error_rel"] < 0.10


def test_cli_runs(tmp_path):
    from mpcgen.sim.cli import add_sim_arguments, run_from_args, scenario_from_args

    parser = add_sim_arguments(argparse.ArgumentParser())
    args = parser.parse_args(["--scenario", "turn", "--yaw-rate", "0.5", "--push", "1:0,10,0:0.2",
                              "--noise", "0.5", "--gait", "trot"])
    sc = scenario_from_args(args)
    assert (sc.gait, sc.yaw_rate, sc.noise) == ("trotting", 0.5, 0.5)
    assert sc.pushes == (S.Push(t=1.0, force_w=(0.0, 10.0, 0.0), duration=0.2),)
    args = parser.parse_args(["--scenario", "stand", "--duration", "1", "--quiet", "--log", str(tmp_path / "r.npz"),
                              "--plot", str(tmp_path / "r.png")])
    assert run_from_args(args) == 0
    assert (tmp_path / "r.npz").exists() and (tmp_path / "r.png").stat().st_size > 10_000
