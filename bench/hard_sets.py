"""Hard problem sets: consecutive MPC problems of closed-loop runs where constraints
bind (recorded, ``bench/data/hard_<set>_n<N>.npz``) and a seeded random hard set
(generated at bench time).

Recorded sets (:data:`HARD_SETS`): each is one ``mpcgen.sim`` closed-loop MuJoCo run at
horizon N (the MPC in the loop solves at that N), the parameter vectors read with
``Runtime.params()`` after every solve (``mpcgen.sim.record.recording_stage``), kept
from the gait start on: :data:`N_PROBLEMS` consecutive solves. Record them with::

    python -m mpcgen.bench.hard_sets [--sets bound15 pronk ...] [--horizons 10 16]

(about a minute of CPU per run). The random hard set (:func:`random_hard_params`) is
the way issue #12 describes it: large velocity errors, tilts to 0.8 rad, mu 0.01-0.3,
f_max near the weight share, one to three contacts, deterministic from its seed.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from mpcgen.problem import ProblemSpec

DATA_DIR = Path(__file__).resolve().parent / "data"
N_PROBLEMS = 520
HARD_HORIZONS = (10, 16)
DT_MPC = 0.026


@dataclasses.dataclass(frozen=True)
class HardSet:
    """One closed-loop run: a ``mpcgen.sim`` scenario preset and its changes."""

    name: str
    scenario: str
    what: str
    robot: str = "mini_cheetah"
    vx: float = 0.0
    changes: tuple[tuple[str, object], ...] = ()

    def path(self, horizon: int) -> Path:
        return DATA_DIR / f"hard_{self.name}_n{horizon}.npz"


def _pushes(forces_y: Sequence[float], *, every: float, duration: float, first: float = 1.0) -> tuple:
    from mpcgen.sim.simulate import Push

    return tuple(Push(t=first + i * every, force_w=(0.0, float(f), 0.0), duration=duration)
                 for i, f in enumerate(forces_y))


def _changes(hs: HardSet) -> dict:
    ch = dict(hs.changes)
    if ch.get("pushes") == "lateral":  # 10-15 N s lateral pushes at 1 m/s, every 2 s
        ch["pushes"] = _pushes([100, -150, 125, -100, 150, -125], every=2.0, duration=0.1)
    elif ch.get("pushes") == "slippery":  # the binding recording's pushes (15 N s), one a second
        ch["pushes"] = _pushes([30, -30] * 6 + [30], every=1.0, duration=0.5)
    return ch


HARD_SETS: tuple[HardSet, ...] = (
    HardSet("bound15", "bound", "bound at 1.5 m/s", vx=1.5),
    HardSet("pronk", "pronk", "pronk at 0.5 m/s", vx=0.5),
    HardSet("trot3", "trot", "trot at 3 m/s", vx=3.0),
    HardSet("trot_push", "trot", "trot 1 m/s, lateral pushes 10-15 N s every 2 s", vx=1.0,
            changes=(("pushes", "lateral"),)),
    HardSet("slippery_push", "trot", "trot 1 m/s on mu = 0.3 (MPC and floor), 15 N s lateral pushes every 1 s",
            vx=1.0, changes=(("mu", 0.3), ("foot_friction", 0.3), ("pushes", "slippery"))),
    HardSet("turn3", "turn", "trot turning in place at 3 rad/s", changes=(("yaw_rate", 3.0),)),
    HardSet("go1_trot25", "trot", "go1 trot at 2.5 m/s", robot="go1", vx=2.5),
    HardSet("go1_turn", "turn", "go1 trot turning at 2 rad/s, 0.5 m/s", robot="go1", vx=0.5,
            changes=(("yaw_rate", 2.0),)),
)
HARD_BY_NAME = {h.name: h for h in HARD_SETS}
#: The closed-loop timing check (item 6 of issue #12): the 1 m/s trot, where nothing binds;
#: its recording keeps the in-loop C time of every solve (``sim_solve_us``).
CLOSED_LOOP = HardSet("trot1", "trot", "trot at 1 m/s (closed-loop timing check)", vx=1.0)
ALL_RECORDED = {**HARD_BY_NAME, CLOSED_LOOP.name: CLOSED_LOOP}


def spec_for(robot: str, horizon: int, *, factorization: str | None = None, suffix: str = "") -> ProblemSpec:
    """The bench's exact-solver problem for a robot (the Mini Cheetah one is
    ``record.spec_for``); ``factorization`` "dense" for the dense Cholesky variant."""
    from mpcgen.api import spec_for_robot

    if robot == "mini_cheetah":
        from .record import spec_for as mc_spec

        return mc_spec(horizon, suffix=suffix, factorization=factorization)
    return spec_for_robot(robot, horizon=horizon, dt=DT_MPC, solver="exact", factorization=factorization,
                          name=f"bench_{robot}_n{horizon}{suffix}")


def record_one(hs: HardSet, horizon: int, n_problems: int = N_PROBLEMS) -> Path:
    """Run the closed loop and save ``n_problems`` solves from the gait start."""
    rec = run_closed_loop(hs, horizon, n_problems)
    path = hs.path(horizon)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, params=rec["params"], t=rec["t"], robot=np.array(hs.robot), horizon=np.array(horizon),
                        sim_solve_us=rec["sim_solve_us"], sim_iterations=rec["sim_iterations"],
                        meta=np.array(json.dumps(rec["meta"], sort_keys=True)))
    return path


def run_closed_loop(hs: HardSet, horizon: int, n_problems: int = N_PROBLEMS) -> dict:
    """The closed loop of ``hs`` at ``horizon``: its first ``n_problems`` solves from the gait
    start (``params``, ``t``), each solve's in-loop C time (``sim_solve_us``) and iterations,
    and ``meta``."""
    from mpcgen.sim import simulate as sim_mod
    from mpcgen.sim.record import recording_stage

    duration = (n_problems + 3) * DT_MPC
    sc = sim_mod.SCENARIOS[hs.scenario].with_(robot=hs.robot, vx=hs.vx, duration=duration, horizon=horizon,
                                              **_changes(hs))
    sink: list[np.ndarray] = []
    t0 = time.perf_counter()
    log = sim_mod.simulate(sc, stage_factory=recording_stage(sink))
    solve_t = np.asarray(log["solve_t"])
    keep = np.flatnonzero(solve_t >= 0.0)[:n_problems]
    if keep.size < n_problems:
        raise RuntimeError(f"{hs.name} N={horizon}: only {keep.size} solves after the gait start")
    summary = sim_mod.summarize(log)
    its = np.asarray(log["solve_iterations"])[keep]
    sim_us = np.asarray(log["solve_time_us"], dtype=float)[keep]
    meta = {"set": hs.name, "what": hs.what, "robot": hs.robot, "scenario": hs.scenario, "horizon": horizon,
            "dt_mpc": DT_MPC, "vx": hs.vx, "changes": {k: str(v) for k, v in _changes(hs).items()},
            "fell": bool(summary["fell"]), "n_problems": int(keep.size),
            "sim_iterations_median": float(np.median(its)), "sim_iterations_max": int(its.max()),
            "sim_status_nonzero": int(np.count_nonzero(np.asarray(log["solve_status"])[keep] != 0)),
            "sim_solve_us_median": float(np.median(sim_us)), "sim_solve_us_p99": float(np.percentile(sim_us, 99)),
            "wall_s": round(time.perf_counter() - t0, 1),
            "how": "mpcgen.sim.simulate(SCENARIOS[scenario].with_(...), stage_factory=recording_stage(sink)); "
                   "solves from the gait start (solve_t >= 0) on; python -m mpcgen.bench.hard_sets"}
    return {"params": np.stack([sink[i] for i in keep]).astype(np.float64), "t": solve_t[keep].astype(np.float64),
            "sim_solve_us": sim_us, "sim_iterations": its.astype(np.int32), "meta": meta}


def load_hard(hs: HardSet, horizon: int) -> tuple[np.ndarray, dict, np.ndarray | None] | None:
    """(params (M, NP), meta, in-loop C time per solve or None) of a recorded set, or
    None if it was not recorded."""
    path = hs.path(horizon)
    if not path.exists():
        return None
    with np.load(path) as d:
        sim_us = np.array(d["sim_solve_us"]) if "sim_solve_us" in d.files else None
        return np.array(d["params"]), json.loads(str(d["meta"])), sim_us


# ------------------------------------------------------------------ random hard set
def random_hard_params(spec: ProblemSpec, count: int, *, seed: int = 1212) -> np.ndarray:
    """``count`` seeded hard cases (M, NP) for the Mini Cheetah problem ``spec``: the
    standing pose with velocity errors to 2 m/s and 4 rad/s, roll/pitch tilts to 0.8 rad,
    mu 0.01-0.3, f_max 0.6-1.5 x the weight share of the stance feet, 1-3 random contacts
    per step (at least one foot in stance at each step), a moving reference."""
    from mpcgen.cases import random_case

    rng = np.random.default_rng(seed + spec.horizon)
    n = spec.horizon
    out = []
    for _ in range(count):
        base = random_case(rng, horizon=n, kind=_first_kind(), mit=True).values
        v = {k: np.array(a, dtype=float, copy=True) for k, a in base.items()}
        contacts = np.zeros((n, 4))
        for k in range(n):
            legs = rng.choice(4, size=int(rng.integers(1, 4)), replace=False)
            contacts[k, legs] = 1.0
        v["contacts"] = contacts
        tilt = rng.uniform(-0.8, 0.8, size=2)
        v["quaternion"] = _quat_rpy(tilt[0], tilt[1], rng.uniform(-np.pi, np.pi))
        v["velocity"] = rng.uniform(-2.0, 2.0, size=3) * np.array([1.0, 1.0, 0.5])
        v["angular_velocity"] = rng.uniform(-4.0, 4.0, size=3)
        v["mu"] = np.array([rng.uniform(0.01, 0.3)])
        mass = float(v["mass"][0])
        share = mass * 9.81 / max(1.0, float(contacts.sum(axis=1).mean()))
        v["f_max"] = np.array([rng.uniform(0.6, 1.5) * share])
        v["dt"] = np.array([spec.dt])
        out.append(spec.layout.pack(v))
    return np.stack(out)


def _first_kind() -> str:
    from mpcgen.cases import RANDOM_KINDS

    return RANDOM_KINDS[0]


def _quat_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (np.cos(roll / 2), np.sin(roll / 2), np.cos(pitch / 2), np.sin(pitch / 2),
                              np.cos(yaw / 2), np.sin(yaw / 2))
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy])


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mpcgen.bench.hard_sets", description=__doc__.split("\n\n")[0])
    ap.add_argument("--sets", nargs="+", choices=tuple(ALL_RECORDED), default=[h.name for h in HARD_SETS])
    ap.add_argument("--missing", action="store_true", help="only the sets not recorded yet")
    ap.add_argument("--horizons", nargs="+", type=int, default=list(HARD_HORIZONS))
    ap.add_argument("--problems", type=int, default=N_PROBLEMS)
    a = ap.parse_args(argv)
    for name in a.sets:
        for n in a.horizons:
            if a.missing and ALL_RECORDED[name].path(n).exists():
                continue
            path = record_one(ALL_RECORDED[name], n, a.problems)
            with np.load(path) as d:
                meta = json.loads(str(d["meta"]))
            print(f"{path.name}: {meta['n_problems']} problems, fell {meta['fell']}, sim iterations median "
                  f"{meta['sim_iterations_median']:g} max {meta['sim_iterations_max']}, {meta['wall_s']} s",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
