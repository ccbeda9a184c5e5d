"""Short runs of the simulation's gait, terrain and imperfect-robot options (issue 16).

The full-length matrix is ``make sim-validate`` (sim/validate.py); these check that each
option does what it says, from the logs of 2 s runs."""
from __future__ import annotations

import argparse

import numpy as np
import pytest

from mpcgen.api import spec_for_robot
from mpcgen.sim.cli import add_sim_arguments, scenario_from_args
from mpcgen.sim.models import build_sim_model
from mpcgen.sim.motors import MOTOR_MODELS, motor_model
from mpcgen.sim.simulate import SCENARIOS, Push, _robot_mpc_params, simulate, summarize
from mpcgen.status import STATUS_CODES
from mpcgen.sim.terrain import Terrain, TerrainKind


def _args(*argv: str) -> argparse.Namespace:
    return add_sim_arguments(argparse.ArgumentParser()).parse_args(list(argv))


def test_gait_alone_runs_at_its_natural_speed():
    sc = scenario_from_args(_args("--gait", "bound"))
    assert (sc.gait, sc.name, sc.vx) == ("bounding", "bounding", 1.5)
    assert scenario_from_args(_args("--gait", "gallop")).vx >= 2.0
    # an explicit velocity or preset wins
    assert scenario_from_args(_args("--gait", "bound", "--vx", "0.7")).vx == 0.7
    assert scenario_from_args(_args("--gait", "bound", "--scenario", "trot")).vx == SCENARIOS["trot"].vx


@pytest.mark.parametrize("gait, vx", [("galloping", 1.0), ("pacing", 0.5)])
def test_gallop_and_pace_do_not_fall(gait, vx):
    log = simulate(SCENARIOS["trot"].with_(gait=gait, vx=vx, duration=2.5))
    s = summarize(log)
    assert not s["fell"]
    assert s["roll_max_deg"] < 30.0
    assert s["vx_mean"] > 0.5 * vx  # it moves forward


def test_terrain_parse():
    assert Terrain.parse("flat").kind is TerrainKind.FLAT
    t = Terrain.parse("slope:15")
    assert t.kind is TerrainKind.SLOPE and t.height_at(100.0, 0.0) == pytest.approx(0.0)
    assert float(t.height_at(2.0, 0.0)) == pytest.approx(np.tan(np.radians(15.0)), rel=1e-9)
    for bad in ("slope", "hill:3", "step:1.0", "rough:-0.01", "flat:2"):
        with pytest.raises(ValueError):
            Terrain.parse(bad)


def test_step_terrain_builds_and_is_walked_onto():
    log = simulate(SCENARIOS["trot"].with_(vx=1.0, duration=2.5, terrain="step:0.05"))
    s = summarize(log)
    assert not s["fell"]
    # the base got over the block: the ground under it rose to 5 cm, and the feet found it
    assert np.max(log["ground_height"]) == pytest.approx(0.05)
    on_step = log["contact_actual"] & (log["p_foot_w"][..., 2] > 0.04)
    assert on_step.any()


def test_floor_friction_payload_and_inscribed_pyramid_reach_the_model():
    sim = build_sim_model("mini_cheetah", floor_friction=0.3, payload=2.5)
    plain = build_sim_model("mini_cheetah")
    assert sim.model.body_mass.sum() == pytest.approx(plain.model.body_mass.sum() + 2.5)
    assert np.all(sim.model.geom_friction[list(sim.ground_geom_ids), 0] == 0.3)
    assert np.all(sim.model.geom_friction[sim.foot_geom_ids, 0] == 0.3)
    spec = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    sc = SCENARIOS["trot"].with_(mu=0.3)
    assert _robot_mpc_params(sc.with_(inscribed_pyramid=True), spec)["mu"] == pytest.approx(0.3 / np.sqrt(2.0))
    assert _robot_mpc_params(sc, spec)["mu"] == pytest.approx(0.3)


def test_motor_model_limits_torque_at_speed():
    mc = motor_model("mini_cheetah")
    assert mc.tau_peak == pytest.approx((18.0, 18.0, 27.99))
    tau = np.full((4, 3), 100.0)
    at_rest = mc.limit(tau, np.zeros((4, 3)))
    assert np.allclose(at_rest, mc.tau_peak)
    fast = mc.limit(tau, np.full((4, 3), 30.0))  # rad/s, above the hip's 28.5 rad/s corner
    assert np.all(fast < at_rest - 1.0)
    # MIT ActuatorModel: 6 * 1.5 * 0.05 * (24 - 2 * 0.05 * 6 * 30) / 0.173 for the hip
    assert fast[0, 1] == pytest.approx(6 * 1.5 * 0.05 * (24 - 2 * 0.05 * 6 * 30) / 0.173)
    # braking gets the peak torque
    assert np.allclose(mc.limit(-tau, np.full((4, 3), 30.0)), -np.asarray(mc.tau_peak))
    assert set(MOTOR_MODELS) == {"mini_cheetah", "go1"}


def test_motor_model_and_latency_in_the_log():
    sc = SCENARIOS["trot"].with_(vx=1.0, duration=2.0, motor_model=True, latency_ms=2.0)
    log = simulate(sc)
    assert not summarize(log)["fell"]
    mc = motor_model("mini_cheetah")
    limits = build_sim_model("mini_cheetah").torque_limits
    # torque applied at tick i: the controller's (clipped) command of tick i - 1, limited at
    # the joint speed before step i (logged after step i - 1)
    expected = mc.limit(np.clip(log["tau_unclipped"][:-1], -limits, limits), log["qd_legs"][:-1])
    assert np.allclose(log["tau"][1:], expected, atol=1e-9)
    band_hi = mc.limit(np.full_like(log["qd_legs"], 1e3), log["qd_legs"])
    assert np.all(log["tau"][1:] <= band_hi[:-1] + 1e-9)


def test_float_problem_drives_the_trot_like_double():
    """Issue 13: the problem generated in float (runtime API double) trots 2 s without a
    fall, every solve solved, its forces within the float tolerance (1e-3 relative or
    0.05 N) of the double build's along the whole run, and not bit-identical to them
    (the float build is the one solving)."""
    assert scenario_from_args(_args("--float")).scalar == "float"
    assert scenario_from_args(_args("--scalar", "float")).scalar == "float"
    assert scenario_from_args(_args()).scalar == "double"
    base = SCENARIOS["trot"].with_(vx=1.0, duration=2.0)
    log_f, log_d = simulate(base.with_(scalar="float")), simulate(base)
    assert str(log_f["scalar"]) == "float" and str(log_d["scalar"]) == "double"
    s = summarize(log_f)
    assert not s["fell"] and s["vx_error_rel"] < 0.10
    assert np.all(log_f["solve_status"] == 0) and log_f["solve_status"].size > 50
    f, f_d = log_f["mpc_forces_w"], log_d["mpc_forces_w"]
    assert np.all(np.abs(f - f_d) <= np.maximum(0.05, 1e-3 * np.abs(f_d)))
    assert np.any(f != f_d)


def _row_summary(check: str, *, passed: bool, vx: float) -> dict:
    return {"check": check, "robot": "go1", "scalar": "float", "target_vx": vx, "target_vy": 0.0,
            "target_yaw_rate": 0.0, "passed": passed, "reason": "" if passed else "fell", "vx_mean": vx,
            "vx_error_rel": 0.0, "height_error_mean": 0.01, "height_error_max": 0.02, "roll_max_deg": 1.0,
            "pitch_max_deg": 1.0, "slip_cm_mean": 0.5, "slip_cm_p95": 1.0, "solve_us_median": 80.0,
            "solve_us_max": 90.0, "real_time_factor": 0.2}


def test_validation_report_merges_rerun_rows(tmp_path):
    """``--only ... --merge``: rows run now replace or join the report's, in matrix
    order; the others and the hand-written notes stay."""
    from mpcgen.sim.validate import NOTES_HEADER, Report, write_markdown

    out = tmp_path / "v.md"
    write_markdown([_row_summary("b", passed=False, vx=1.0), _row_summary("c", passed=True, vx=2.0)],
                   {"b": [str(tmp_path / "img" / "b.png")]}, out, order=("a", "b", "c"))
    out.write_text(out.read_text() + f"\n{NOTES_HEADER}\n\nb falls: roll.\n")
    write_markdown([_row_summary("b", passed=True, vx=1.5), _row_summary("a", passed=False, vx=0.5)], {}, out,
                   merge=True, order=("a", "b", "c"))
    text = out.read_text()
    report = Report.parse(text)
    assert list(report.rows) == ["a", "b", "c"]
    assert report.rows["b"][3] == "PASS" and report.rows["b"][1] == "go1 (float)" and "+1.500" in report.rows["b"][4]
    assert report.plots == {}  # b's old failure plot went with its old row
    assert report.summary() == "2/3 rows pass; failed: a (fell)"
    assert text.rstrip().endswith("b falls: roll.") and text.count(NOTES_HEADER) == 1


def test_go1_trot_running_gets_its_gait_alpha():
    """go1's trot-running uses its profile's alpha (sim/gaits.py); other gaits, the Mini
    Cheetah, an explicit alpha and gait_settings=False keep theirs."""
    from mpcgen.sim.gaits import GAIT_PROFILES
    from mpcgen.sim.simulate import SIM_COST

    go1 = spec_for_robot("go1", horizon=10, dt=0.026)
    run = SCENARIOS["trot"].with_(robot="go1", gait="trot_running", vx=1.5)
    assert _robot_mpc_params(run, go1)["alpha"] == GAIT_PROFILES["trot_running"].go1_alpha != SIM_COST["go1"][1]
    assert _robot_mpc_params(run.with_(gait="trotting"), go1)["alpha"] == SIM_COST["go1"][1]
    assert _robot_mpc_params(run.with_(gait_settings=False), go1)["alpha"] == SIM_COST["go1"][1]
    assert _robot_mpc_params(run.with_(alpha=2e-5), go1)["alpha"] == 2e-5
    mc = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    assert _robot_mpc_params(run.with_(robot="mini_cheetah"), mc)["alpha"] == SIM_COST["mini_cheetah"][1]


def test_go1_mpc_roll_inertia_is_scaled_and_the_mini_cheetahs_is_not():
    """The MPC (and its Smith predictor) gets go1's composite inertia with the roll
    axis scaled by MPC_INERTIA_SCALE (D^1/2 I D^1/2: still symmetric positive definite);
    the Mini Cheetah's is the spec's."""
    from mpcgen.sim.simulate import MPC_INERTIA_SCALE

    go1 = spec_for_robot("go1", horizon=10, dt=0.026)
    inertia = np.asarray(_robot_mpc_params(SCENARIOS["trot"].with_(robot="go1"), go1)["inertia"])
    spec_inertia = np.asarray(go1.inertia)
    scale = np.asarray(MPC_INERTIA_SCALE["go1"])
    np.testing.assert_allclose(np.diag(inertia), scale * np.diag(spec_inertia))
    assert inertia[0, 0] < 0.5 * spec_inertia[0, 0]
    np.testing.assert_allclose(inertia, inertia.T)
    assert np.all(np.linalg.eigvalsh(inertia) > 0.0)
    mc = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    np.testing.assert_array_equal(_robot_mpc_params(SCENARIOS["trot"], mc)["inertia"], np.asarray(mc.inertia))


def test_pace_and_gallop_settings_change_go1_but_not_the_mini_cheetah():
    """Pace and gallop weights are the Mini Cheetah's own SIM_COST values apart from the
    stiff roll (so its rows do not change); go1 gets them with its go1_weight_changes
    on top (the gallop's roll 8) and its pace plans with its go1_mu."""
    from mpcgen.sim.gaits import GAIT_PROFILES
    from mpcgen.sim.simulate import SIM_COST

    mc = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    go1 = spec_for_robot("go1", horizon=10, dt=0.026)
    for gait in ("pacing", "galloping"):
        sc = SCENARIOS["trot"].with_(gait=gait)
        weights = np.asarray(_robot_mpc_params(sc, mc)["weights"])
        expected = np.asarray(SIM_COST["mini_cheetah"][0])
        expected[[0, 6]] = 2.0, 0.2
        np.testing.assert_array_equal(weights, expected)
        assert _robot_mpc_params(sc, mc)["mu"] == sc.mu
        go1_weights = np.asarray(_robot_mpc_params(sc.with_(robot="go1"), go1)["weights"])
        for k, value in GAIT_PROFILES[gait].go1_weight_changes:  # go1's gallop: a stiffer roll
            expected[k] = value
        np.testing.assert_array_equal(go1_weights, expected)
        assert not np.array_equal(go1_weights, np.asarray(SIM_COST["go1"][0]))
    assert GAIT_PROFILES["galloping"].go1_weight_changes
    pace = SCENARIOS["trot"].with_(robot="go1", gait="pacing")
    assert _robot_mpc_params(pace, go1)["mu"] == GAIT_PROFILES["pacing"].go1_mu > pace.mu
    assert _robot_mpc_params(pace.with_(gait_settings=False), go1)["mu"] == pace.mu
    assert _robot_mpc_params(pace.with_(inscribed_pyramid=True), go1)["mu"] == pytest.approx(
        GAIT_PROFILES["pacing"].go1_mu / np.sqrt(2.0))


def test_go1_pace_footholds_use_its_go1_foot_y():
    """go1's pace puts its footholds at go1_foot_y; the Mini Cheetah's pace and go1's
    gallop (no go1_foot_y) use foot_y, gait_settings=False the standing feet."""
    from mpcgen.sim.gaits import GAIT_PROFILES
    from mpcgen.sim.simulate import _controller_config

    pace = SCENARIOS["trot"].with_(robot="go1", gait="pacing")
    assert _controller_config(pace, 0.27).foot_y == GAIT_PROFILES["pacing"].go1_foot_y != GAIT_PROFILES["pacing"].foot_y
    assert _controller_config(pace.with_(robot="mini_cheetah"), 0.29).foot_y == GAIT_PROFILES["pacing"].foot_y
    assert _controller_config(pace.with_(gait="galloping"), 0.27).foot_y == GAIT_PROFILES["galloping"].foot_y
    assert _controller_config(pace.with_(gait_settings=False), 0.27).foot_y is None


def test_go1_swing_apex_is_raised_in_the_terrain_mode_only():
    """go1 off flat ground (the ground-following terrain mode) swings to
    TERRAIN_SWING_HEIGHT; on flat ground, with follow_ground off, and on the Mini
    Cheetah the robot's default apex stays."""
    from mpcgen.sim.controller import default_config
    from mpcgen.sim.simulate import TERRAIN_SWING_HEIGHT, TERRAIN_SWING_LIFT, _controller_config

    step = SCENARIOS["trot"].with_(robot="go1", terrain="step:0.05")
    go1_default = default_config("go1", 0.27).swing_height
    assert _controller_config(step, 0.27).swing_height == TERRAIN_SWING_HEIGHT["go1"] > go1_default
    assert _controller_config(step.with_(terrain="flat"), 0.27).swing_height == go1_default
    assert _controller_config(step.with_(follow_ground=False), 0.27).swing_height == go1_default
    mc = step.with_(robot="mini_cheetah")
    assert _controller_config(mc, 0.29).swing_height == default_config("mini_cheetah", 0.29).swing_height
    assert _controller_config(step, 0.27).swing_lift_clearance == TERRAIN_SWING_LIFT["go1"] > 0.0
    assert _controller_config(step.with_(terrain="flat"), 0.27).swing_lift_clearance == 0.0
    assert _controller_config(mc, 0.29).swing_lift_clearance == 0.0


def test_swing_lift_clearance_holds_x_y_until_the_foot_is_up():
    """A go1 foot just lifted off (phase 0.25, still on the ground) gets its Bezier's x, y
    target without a clearance (pulled forward at 1 m/s) and stays where it is with one;
    z rises in both."""
    import mujoco

    from mpcgen.sim.controller import Controller, default_config
    from mpcgen.sim.kinematics import LegKinematics
    from mpcgen.sim.mpc_stage import GaitState
    from mpcgen.sim.simulate import crouch_qpos

    sim = build_sim_model("go1")
    data = mujoco.MjData(sim.model)
    data.qpos[:] = crouch_qpos(sim, sim.robot.q_legs_standing, clearance=0.0)
    mujoco.mj_forward(sim.model, data)
    ks = LegKinematics(sim).update(data.qpos, data.qvel)
    contact = np.array([False, True, True, False])
    z = np.zeros(4)
    targets = {}
    for clearance in (0.0, 0.02):
        cfg = default_config("go1", sim.robot.base_height).scaled(swing_lift_clearance=clearance)
        ctrl = Controller(sim, cfg, mass_total=sim.robot.mass)
        for phase in (0.0, 0.25):
            gs = GaitState(contact=contact, stance_phase=z, swing_phase=z + phase, stance_duration=z + 0.13,
                           swing_duration=z + 0.13, time_remaining=z + 0.13 * (1.0 - phase), cycle_phase=0.0,
                           segment=0)
            cmd = ctrl.locomotion_torques(ks, gs, np.zeros((4, 3)), np.array([1.0, 0.0, 0.0]), 0.0)
        targets[clearance] = cmd.p_des_w - ks.p_foot_w
    for leg in (0, 3):
        assert targets[0.0][leg, 0] > 0.005  # pulled forward
        assert np.abs(targets[0.02][leg, 0:2]).max() < 1e-12  # held
        assert targets[0.02][leg, 2] > 0.001 and targets[0.0][leg, 2] > 0.001  # lifting

def test_max_iter_budget_reaches_the_runtime_and_forces_stay_in_the_pyramid():
    """Issue 12 item 5: ``Scenario.max_iter`` (``--max-iter``) is the solver's budget. A
    15 N s push with a budget of 1 iteration: some solves stop at the budget (status
    max_iter, none with the default budget), their projected forces are applied and every
    applied force is inside the MPC's friction pyramid and force limit; no fall."""
    assert scenario_from_args(_args("--max-iter", "3")).max_iter == 3
    assert scenario_from_args(_args()).max_iter == 0
    push = (Push(t=0.3, force_w=(0.0, 150.0, 0.0), duration=0.1),)
    base = SCENARIOS["push"].with_(duration=1.2, pushes=push)
    log, log_default = simulate(base.with_(max_iter=1)), simulate(base)
    assert int(log["max_iter"]) == 1 and int(log_default["max_iter"]) == 0
    status = log["solve_status"]
    assert np.count_nonzero(status == STATUS_CODES["max_iter"]) > 0
    assert np.all(np.isin(status, (STATUS_CODES["solved"], STATUS_CODES["max_iter"])))
    assert np.all(log_default["solve_status"] == STATUS_CODES["solved"])
    s = summarize(log)
    assert s["solve_max_iter"] == np.count_nonzero(status == 1) and s["max_iter_budget"] == 1
    assert not s["fell"]
    p = _robot_mpc_params(base, spec_for_robot("mini_cheetah", horizon=10, dt=0.026))
    f = log["mpc_forces_w"][log["phase"] >= 1]
    fz = f[..., 2]
    assert np.all(fz >= -1e-9) and np.all(fz <= p["f_max"] + 1e-9)
    assert np.all(np.abs(f[..., 0]) <= p["mu"] * fz + 1e-9)
    assert np.all(np.abs(f[..., 1]) <= p["mu"] * fz + 1e-9)
