"""Sequences of consecutive MPC problems (parameter vectors) from a closed loop.

Two sources, always labelled in the recording (``Recording.source``):

- ``mujoco``: the closed-loop MuJoCo simulation (``mpcgen.sim``), the 1 m/s Mini Cheetah
  trot. The C runtime's ``params()`` is read after every MPC solve the controller makes.
- ``srb``: a stand-in used only when ``mpcgen.sim`` cannot run: the MPC in closed loop
  with its own single-rigid-body model (first-step forces applied to the rigid body for
  one dt_MPC, feet under the hips, the gait advanced one segment per solve).

Recordings are made at horizon 10. Other horizons are made from them by
:func:`rehorizon` (the MIT reference is linear in the step index and the gait table is
periodic); the MuJoCo recorder also runs shadow runtimes at the other horizons on the
same states and stores how far :func:`rehorizon` is from what the C runtime generates
(``meta["rehorizon_max_abs_diff"]``).

Command line: ``python -m mpcgen.bench.record [--source mujoco|srb] [--problems N]``
writes ``bench/data/trot_<source>.npz``.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from mpcgen.gait import GAITS
from mpcgen.problem import ProblemSpec

DATA_DIR = Path(__file__).resolve().parent / "data"
RECORD_HORIZON = 10
CHECK_HORIZONS = (5, 20, 30, 50)
SOURCES = ("mujoco", "srb")


@dataclasses.dataclass(frozen=True)
class Recording:
    """Consecutive MPC problems of one closed loop."""

    source: str  # "mujoco" or "srb"
    horizon: int
    params: np.ndarray  # (M, NP) float64, ProblemSpec(horizon).layout
    t: np.ndarray  # (M,) s, time of each solve on the loop's clock
    meta: dict

    @property
    def label(self) -> str:
        if self.source == "mujoco":
            return "closed-loop MuJoCo trot (mpcgen.sim)"
        return "closed-loop single-rigid-body model (stand-in: MuJoCo simulation not available)"


def spec_for(horizon: int, *, solver: str = "exact", suffix: str = "",
             factorization: str | None = None) -> ProblemSpec:
    """The Mini Cheetah problem of the bench at one horizon (MIT numbers)."""
    from mpcgen.api import spec_for_robot

    return spec_for_robot("mini_cheetah", horizon=horizon, dt=0.026, solver=solver,
                          factorization=factorization, name=f"bench_n{horizon}{suffix}")


def default_path(source: str) -> Path:
    return DATA_DIR / f"trot_{source}.npz"


def save(rec: Recording, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, params=rec.params.astype(np.float64), t=rec.t.astype(np.float64),
                        source=np.array(rec.source), horizon=np.array(rec.horizon),
                        meta=np.array(json.dumps(rec.meta, sort_keys=True)))
    return path


def load(path: str | Path) -> Recording:
    with np.load(path) as d:
        return Recording(source=str(d["source"]), horizon=int(d["horizon"]), params=np.array(d["params"]),
                         t=np.array(d["t"]), meta=json.loads(str(d["meta"])))


# ------------------------------------------------------------------ re-horizoning
def gait_segment(contacts: np.ndarray, gait: str) -> int:
    """The current segment k of ``gait`` whose table starts with ``contacts`` (n x 4)."""
    g = GAITS[gait]
    n = contacts.shape[0]
    for k in range(g.segments):
        if np.array_equal(g.table(n, k), contacts.astype(int)):
            return k
    raise ValueError(f"contact table is not a {gait} table")


def rehorizon(p: np.ndarray, spec_from: ProblemSpec, spec_to: ProblemSpec, *, gait: str = "trotting") -> np.ndarray:
    """The same state, feet and command at another horizon: the reference continued with
    its per-step increment (MIT's reference is linear in the step), the gait table
    re-generated from the same segment. Needs horizon >= 2."""
    v = spec_from.layout.unpack(p)
    n = spec_to.horizon
    ref = v["reference"]  # (n_from, 12)
    step = ref[1] - ref[0]
    i = np.arange(n)[:, None]
    new_ref = ref[0] + i * step  # rows 0.. n-1
    k = gait_segment(v["contacts"], gait)
    vals = {name: a for name, a in v.items() if name not in ("reference", "contacts")}
    vals["reference"] = new_ref
    vals["contacts"] = GAITS[gait].table(n, k).astype(float)
    return spec_to.layout.pack(vals)


# ------------------------------------------------------------------ MuJoCo recording
def sim_available() -> tuple[bool, str]:
    """(usable, reason) for ``mpcgen.sim``."""
    try:
        from mpcgen.sim import mpc_stage, simulate  # noqa: F401
    except Exception as exc:  # the sim is optional: any import failure means "not usable"
        return False, f"{type(exc).__name__}: {exc}"
    return True, "ok"


def _recording_stage(sink: list, shadows: dict, horizons: Sequence[int]) -> type:
    """An MpcStage for ``simulate(..., stage_factory=)`` that records ``params()`` after
    each solve (and runs shadow runtimes at other horizons on the same inputs)."""
    from mpcgen.runtime import Runtime
    from mpcgen.sim.mpc_stage import MpcStage

    class RecordingStage(MpcStage):
        def __init__(self, spec: ProblemSpec, **kw) -> None:
            super().__init__(spec, **kw)
            self._shadow = {h: Runtime(spec_for(h)) for h in horizons}
            for rt in self._shadow.values():
                rt.set_iterations_per_step(self.iterations_per_step)
                shadows.setdefault(rt.horizon, [])

        def set_robot(self, **kw) -> None:
            super().set_robot(**kw)
            for rt in self._shadow.values():
                rt.set_robot(**{**kw, "inertia": np.asarray(kw["inertia"], dtype=float).reshape(9)})

        def set_state(self, *args) -> None:
            super().set_state(*args)
            for rt in self._shadow.values():
                rt.set_state(*args)

        def set_feet(self, feet_w: np.ndarray) -> None:
            super().set_feet(feet_w)
            for rt in self._shadow.values():
                rt.set_feet(feet_w)

        def set_command(self, vx: float, vy: float, yaw_rate: float, height: float) -> None:
            super().set_command(vx, vy, yaw_rate, height)
            for rt in self._shadow.values():
                rt.set_command(vx=vx, vy=vy, yaw_rate=yaw_rate, height=height)

        def set_gait(self, name: str) -> None:
            super().set_gait(name)
            for rt in self._shadow.values():
                rt.set_gait(self.gait)

        def advance_gait(self) -> None:
            super().advance_gait()
            for rt in self._shadow.values():
                rt.advance_gait()

        def solve(self) -> str:
            status = super().solve()
            sink.append(self._rt.params())
            for h, rt in self._shadow.items():
                rt.solve()
                shadows[h].append(rt.params())
            return status

    return RecordingStage


def record_mujoco(n_problems: int = 520, *, vx: float = 1.0, settle: float = 2.0,
                  check_horizons: Sequence[int] = CHECK_HORIZONS,
                  progress: Callable[[str], None] | None = None) -> Recording:
    """``n_problems`` consecutive MPC problems of the MuJoCo trot at ``vx``, from
    ``settle`` s after the trot starts (the command ramps at 1 m/s^2)."""
    from mpcgen.sim.simulate import SCENARIOS, simulate

    dt = 0.026
    scenario = SCENARIOS["trot"].with_(vx=vx, duration=settle + (n_problems + 2) * dt, horizon=RECORD_HORIZON)
    sink: list[np.ndarray] = []
    shadows: dict[int, list[np.ndarray]] = {}
    t0 = time.perf_counter()
    log = simulate(scenario, progress=progress, stage_factory=_recording_stage(sink, shadows, check_horizons))
    solve_t = np.asarray(log["solve_t"])
    if len(solve_t) != len(sink):
        raise RuntimeError(f"{len(sink)} recorded solves but the log has {len(solve_t)}")
    keep = np.flatnonzero(solve_t >= settle)[:n_problems]
    if keep.size < n_problems:
        raise RuntimeError(f"only {keep.size} solves after t = {settle} s")
    params = np.stack([sink[i] for i in keep])
    spec10 = spec_for(RECORD_HORIZON)
    diffs = {}
    for h, ps in shadows.items():
        spec_h = spec_for(h)
        d = max(float(np.abs(rehorizon(params[j], spec10, spec_h) - ps[i]).max()) for j, i in enumerate(keep))
        diffs[str(h)] = d
    status = np.asarray(log["solve_status"])[keep]
    v_h = np.asarray(log["base_velocity_h"])
    t_log = np.asarray(log["t"])
    window = (t_log >= settle) & (t_log <= solve_t[keep[-1]])
    meta = {
        "source": "mujoco", "scenario": "trot", "robot": "mini_cheetah", "vx_command": vx,
        "gait": "trotting", "horizon": RECORD_HORIZON, "dt_mpc": dt, "settle_s": settle,
        "n_problems": int(n_problems), "solves_not_solved": int(np.count_nonzero(status != 0)),
        "mean_vx": float(v_h[window, 0].mean()), "min_height": float(np.asarray(log["base_position_w"])[window, 2].min()),
        "rehorizon_max_abs_diff": diffs, "wall_s": round(time.perf_counter() - t0, 2),
        "how": "mpcgen.sim.simulate(SCENARIOS['trot']) with MpcStage subclassed to read Runtime.params() "
               "after every solve; solves from settle_s on (sim clock, 0 = trot start).",
    }
    return Recording(source="mujoco", horizon=RECORD_HORIZON, params=params, t=solve_t[keep], meta=meta)


# ------------------------------------------------------------------ SRB stand-in
def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat_of(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (R close to identity is enough here)."""
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    return np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])


def _expm_so3(w: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(w))
    k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if th < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + math.sin(th) / th * k + (1 - math.cos(th)) / th ** 2 * k @ k


def record_srb(n_problems: int = 520, *, vx: float = 1.0, settle: float = 2.0) -> Recording:
    """The stand-in closed loop: runtime MPC + rigid-body integration (0.002 s steps)."""
    from mpcgen.runtime import Runtime

    spec = spec_for(RECORD_HORIZON)
    rt = Runtime(spec)
    m, g = spec.mass, spec.gravity
    I_b = np.array(spec.inertia)
    height = spec.standing_height
    hips_b = np.array([[0.19, -0.11, 0.0], [0.19, 0.11, 0.0], [-0.19, -0.11, 0.0], [-0.19, 0.11, 0.0]])
    p = np.array([0.0, 0.0, height])
    v = np.zeros(3)
    R = np.eye(3)
    w = np.zeros(3)
    rt.set_gait("trotting")
    dt, tick, ticks = spec.dt, 0.002, 13
    t_stance = 5 * dt
    out, ts = [], []
    k_settle = int(math.ceil(settle / dt - 1e-9))
    n_total = k_settle + n_problems
    cmd = 0.0
    for k in range(n_total):
        cmd = min(vx, cmd + 1.0 * dt)
        yaw = math.atan2(R[1, 0], R[0, 0])
        rz = _rot_z(yaw)
        feet = (hips_b + np.array([0.5 * t_stance * v[0], 0.5 * t_stance * v[1], 0.0])) @ rz.T
        feet[:, 2] = -p[2]
        rt.set_state(p, v, _quat_of(R), w)
        rt.set_feet(feet)
        rt.set_command(vx=cmd, height=height)
        rt.solve()
        if k >= k_settle:
            out.append(rt.params())
            ts.append(k * dt)
        f = rt.forces()  # (4, 3) world
        for _ in range(ticks):  # hold the forces for one MPC step
            force = f.sum(axis=0) + np.array([0.0, 0.0, -m * g])
            torque = sum(np.cross(feet[i], f[i]) for i in range(4))
            I_w = R @ I_b @ R.T
            w_dot = np.linalg.solve(I_w, torque - np.cross(w, I_w @ w))
            v = v + tick * force / m
            p = p + tick * v
            w = w + tick * w_dot
            R = _expm_so3(tick * w) @ R
        rt.advance_gait(ticks)
    params = np.stack(out)
    meta = {
        "source": "srb", "scenario": "trot", "robot": "mini_cheetah", "vx_command": vx, "gait": "trotting",
        "horizon": RECORD_HORIZON, "dt_mpc": dt, "settle_s": settle, "n_problems": int(n_problems),
        "how": "stand-in: MPC (C runtime) in closed loop with its single-rigid-body model, first-step forces "
               "held for one dt_MPC (13 x 0.002 s Euler steps), feet under the hips shifted by "
               "v t_stance / 2, gait advanced one segment per solve. NOT the MuJoCo simulation.",
    }
    return Recording(source="srb", horizon=RECORD_HORIZON, params=params, t=np.array(ts), meta=meta)


def record(n_problems: int = 520, *, source: str | None = None, check_horizons: Sequence[int] = CHECK_HORIZONS,
           progress: Callable[[str], None] | None = None) -> Recording:
    """MuJoCo when the simulation is usable (or ``source="mujoco"``), else the SRB stand-in."""
    if source is None:
        ok, _ = sim_available()
        source = "mujoco" if ok else "srb"
    if source == "mujoco":
        return record_mujoco(n_problems, check_horizons=check_horizons, progress=progress)
    if source == "srb":
        return record_srb(n_problems)
    raise ValueError(f"unknown source {source!r} (known: {', '.join(SOURCES)})")


def load_or_record(n_problems: int, *, path: str | Path | None = None, rerecord: bool = False,
                   progress: Callable[[str], None] | None = None) -> Recording:
    """The stored recording (MuJoCo preferred) if it has enough problems, else a new one."""
    if not rerecord:
        candidates = [Path(path)] if path else [default_path(s) for s in SOURCES]
        for c in candidates:
            if c.exists():
                rec = load(c)
                if rec.params.shape[0] >= n_problems:
                    if rec.source == "srb" and path is None and sim_available()[0]:
                        continue  # prefer a MuJoCo recording when the sim works
                    return rec
    rec = record(max(n_problems, 520), check_horizons=(), progress=progress)  # no shadow runtimes: fast
    save(rec, path or default_path(rec.source))
    return rec


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mpcgen.bench.record", description=__doc__.splitlines()[0])
    ap.add_argument("--source", choices=SOURCES, help="default: mujoco when mpcgen.sim works, else srb")
    ap.add_argument("--problems", type=int, default=520)
    ap.add_argument("--out", help="default bench/data/trot_<source>.npz")
    a = ap.parse_args(argv)
    rec = record(a.problems, source=a.source, progress=lambda s: print("  " + s, file=sys.stderr))
    out = save(rec, a.out or default_path(rec.source))
    print(f"recorded {rec.params.shape[0]} problems ({rec.label}) -> {out}")
    print(json.dumps(rec.meta, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
