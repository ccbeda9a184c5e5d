"""Validation sweeps on Dask (mpcgen.sim.sweep): a LocalCluster and a real
``dask scheduler`` / ``dask worker`` cluster give the rows of the same runs made one by
one the way ``mpcgen sim`` makes them; a killed sweep resumes with the missing rows
only; failing and hung runs become rows; maps and summary come from the table."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mpcgen.problem import MIT_WEIGHTS
from mpcgen.sim import sweep as SW
from mpcgen.sim.cli import add_sim_arguments, scenario_from_args
from mpcgen.sim.simulate import Scenario, simulate, summarize

DURATION = 0.5  # s of gait (2.2 s simulated with stand-up and settling)
SPEC8 = {"fixed": {"duration": DURATION},
         "axes": {"vx": [0.0, 0.5], "push_force": [0.0, 40.0], "noise": [0.0, 0.5]}}
SPEC4 = {"fixed": {"duration": DURATION, "noise": 0.0}, "axes": {"vx": [0.0, 0.5], "push_force": [0.0, 40.0]}}
_REFERENCE: dict[str, dict] = {}


def _sim_parser():
    import argparse

    return add_sim_arguments(argparse.ArgumentParser())


def reference(settings: dict) -> dict:
    """The point run alone through mpcgen sim's own option parsing, in this process."""
    rid = SW.run_id(settings)
    if rid not in _REFERENCE:
        argv, notes = SW.sim_argv(settings)
        assert notes == []
        scenario = scenario_from_args(_sim_parser().parse_args(argv))
        assert scenario == SW.resolve(settings).scenario
        _REFERENCE[rid] = summarize(simulate(scenario))
    return _REFERENCE[rid]


def check_rows(rows: list[dict], spec: SW.SweepSpec) -> None:
    points = spec.points()
    assert sorted(r["run_id"] for r in rows) == sorted(SW.run_id(p) for p in points)
    by_id = {r["run_id"]: r for r in rows}
    for p in points:
        row, ref = by_id[SW.run_id(p)], reference(p)
        assert row["status"] == "ok" and row["error"] == ""
        for axis in spec.axes:
            assert row[axis] == p[axis]
        for key, value in ref.items():
            if isinstance(value, str) or key in SW.TIMING_METRICS:
                continue
            assert (math.isnan(value) and math.isnan(row[key])) if isinstance(value, float) and math.isnan(
                value) else row[key] == value, key
        assert row["run_wall_s"] > 0 and row["wall_time_s"] > 0


def test_spec_axes_ranges_and_names():
    spec = SW.spec_from_dict({"axes": {"vx": {"start": 0.0, "stop": 1.0, "num": 3},
                                       "seed": {"start": 1, "stop": 5, "step": 2},
                                       "dt": [0.02, 0.026]}, "fixed": {"duration": 1}})
    assert spec.axes == {"vx": [0.0, 0.5, 1.0], "seed": [1, 3, 5], "dt": [0.02, 0.026]}
    points = spec.points()
    assert len(points) == 18 and len({SW.run_id(p) for p in points}) == 18
    assert SW.resolve(points[-1]).scenario == Scenario(name="trot", vx=1.0, seed=5, dt_mpc=0.026, duration=1.0)
    assert {f.name for f in dataclasses.fields(Scenario)} - {"controller"} <= set(SW.sweepable_names())
    for bad in ({"axes": {"no_such_option": [1]}}, {"axes": {"vx": {"start": 0, "stop": 1}}},
                {"axes": {"seed": [0.5]}}, {"axes": {"vx": [1]}, "fixed": {"vx": 2}}, {"axez": {}}):
        with pytest.raises(SW.SpecError):
            SW.spec_from_dict(bad)


def test_sim_command_reproduces_the_point():
    points = [{"scenario": "push", "push_force": 50.0, "push_direction": 0.0, "push_t": 1.0},
              {"scenario": "trot", "gait": "bound", "vy": 0.2, "seed": 3, "noise": 1.0, "horizon": 12,
               "mit_weights": True},
              {"scenario": "stand", "push": "0.5:1,2,3:0.2", "duration": 2.0},
              {"gait": "pace"}, {"gait": "trot", "robot": "go1", "vx": 0.3},
              {"motor_model": True, "follow_ground": False, "payload": 2.0, "terrain": "slope:5", "mu": 0.6,
               "inscribed_pyramid": False, "latency_ms": 4.0, "mpc_latency_ticks": 13, "floor_friction": 0.5}]
    parser = _sim_parser()
    for p in points:
        p = SW.spec_from_dict({"fixed": p}).points()[0]  # typed as a spec types it
        argv, notes = SW.sim_argv(p)
        assert notes == []
        assert scenario_from_args(parser.parse_args(argv)) == SW.resolve(p).scenario, p
    # every Scenario field has a sim flag of its name, or the sweep knows it has none
    flags = {o for a in parser._actions for o in a.option_strings}
    for f in dataclasses.fields(Scenario):
        if f.name not in SW.NO_SIM_FLAG and f.name != "pushes":
            assert f"--{f.name.replace('_', '-')}" in flags, f.name
    assert SW.resolve(points[1]).scenario.weights == tuple(MIT_WEIGHTS)
    assert SW.resolve(points[3]).scenario.vx > 0  # a gait alone runs at its natural speed
    assert SW.resolve(points[0]).scenario.pushes[0].force_w == (50.0, 0.0, 0.0)
    argv, notes = SW.sim_argv({"dt": 0.02, "foot_friction": 0.5})
    assert sorted(notes) == ["dt_mpc=0.02", "foot_friction=0.5"]


def test_local_cluster_rows_equal_single_runs(tmp_path):
    spec = SW.spec_from_dict(SPEC8)
    res = SW.run_sweep(spec, tmp_path / "r", workers=2, progress=False)
    assert (res.total, res.ran, res.failed, res.skipped) == (8, 8, 0, 0)
    table = SW.load_table(tmp_path / "r")
    for column in ("run_id", "vx", "push_force", "noise", "status", "error", "fell", "vx_error_mean",
                   "height_error_mean", "roll_max_deg", "solve_us_median", "solve_us_max", "iterations_max",
                   "solve_failures", "wall_time_s", "run_wall_s"):
        assert column in table.column_names
    check_rows(table.to_pylist(), spec)
    png = SW.plot_maps(tmp_path / "r", x="vx", y="push_force")
    assert png.stat().st_size > 10_000
    text = SW.summary_markdown(tmp_path / "r")
    assert "8 runs" in text
    worst = max(table.to_pylist(), key=lambda r: r["velocity_error_abs_mean"])
    assert SW.sim_command(json.loads(worst["settings"])) in text.split("## Worst runs")[1].split("\n- ")[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_dask_scheduler_and_workers(tmp_path):
    dask = str(Path(sys.executable).with_name("dask"))
    address = f"tcp://127.0.0.1:{_free_port()}"
    log = open(tmp_path / "dask.log", "w")
    procs = []
    try:
        procs.append(subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                                       "--no-dashboard"], stdout=log, stderr=log))
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"],
                                          stdout=log, stderr=log))
        spec = SW.spec_from_dict(SPEC4)
        res = SW.run_sweep(spec, tmp_path / "r", scheduler=address, progress=False)
        assert (res.ran, res.failed) == (4, 0)
        rows = SW.load_rows(tmp_path / "r")
        check_rows(rows, spec)
    finally:
        _stop(procs)
        log.close()
    assert all(p.returncode is not None for p in procs)


def test_killed_sweep_resumes_with_missing_rows_only(tmp_path):
    spec_path = tmp_path / "spec.json"
    spec_path.write_text(json.dumps(SPEC4))
    out = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "mpcgen.sim.sweep_cli", str(spec_path), "--out", str(out),
                             "--workers", "2", "--flush-seconds", "0", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        while not (out.exists() and SW.load_rows(out)) and proc.poll() is None:
            time.sleep(0.1)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = {r["run_id"]: r for r in SW.load_rows(out)}
    spec = SW.spec_from_dict(SPEC4)
    assert 1 <= len(before) < 4
    new: list[dict] = []
    res = SW.run_sweep(spec, out, resume=True, workers=2, progress=False, on_row=new.append)
    assert (res.skipped, res.ran) == (len(before), 4 - len(before))
    assert {r["run_id"] for r in new} == {SW.run_id(p) for p in spec.points()} - set(before)
    rows = SW.load_rows(out)
    kept = {r["run_id"]: json.dumps(r, sort_keys=True) for r in rows if r["run_id"] in before}
    assert kept == {k: json.dumps(r, sort_keys=True) for k, r in before.items()}  # untouched (NaN-safe)
    check_rows(rows, spec)
    with pytest.raises(SW.SpecError):
        SW.run_sweep(spec, out, workers=1, progress=False)  # a full folder without resume


def injected_runner(settings: dict) -> dict:
    """A run function with injected faults (seed 1 raises, 2 hangs, 3 kills its process)."""
    seed = settings["seed"]
    if seed == 1:
        raise RuntimeError("injected failure")
    if seed == 2:
        time.sleep(3600)
    if seed == 3:
        os._exit(3)
    return {"fell": False, "velocity_error_abs_mean": 0.01 * seed}


def test_failures_and_timeouts_are_rows(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")]))
    spec = SW.spec_from_dict({"fixed": {"duration": DURATION}, "axes": {"seed": [0, 1, 2, 3, 4]}, "timeout": 5})
    res = SW.run_sweep(spec, tmp_path / "r", workers=2, progress=False, runner="test_sweep:injected_runner")
    assert (res.ran, res.failed) == (5, 3)
    rows = {r["seed"]: r for r in SW.load_rows(tmp_path / "r")}
    assert [rows[s]["status"] for s in range(5)] == ["ok", "failed", "timeout", "failed", "ok"]
    assert "RuntimeError: injected failure" in rows[1]["error"]
    assert "after 5 s" in rows[2]["error"]
    assert "exited (3)" in rows[3]["error"]
    assert rows[4]["velocity_error_abs_mean"] == 0.04 and rows[4]["error"] == ""
    text = SW.summary_markdown(tmp_path / "r")
    assert "| seed | 1 | 1 | 0 % |" in text and "injected failure" in text
