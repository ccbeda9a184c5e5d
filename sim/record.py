"""Record the MPC parameter vectors a simulation run solves: ``python -m mpcgen.sim.record``.

:func:`record_params` runs :func:`~mpcgen.sim.simulate.simulate` with the simulation's
:class:`~mpcgen.sim.mpc_stage.MpcStage` subclass (``stage_factory``) that reads the C
runtime's ``Runtime.params()`` (the exact parameter vector of the problem just solved,
``ProblemSpec.layout``) after every solve: the MPC standing phase and the gait, in
order. The default (the 1 m/s Mini Cheetah trot, 6 s of gait, the default weights
``SIM_COST``) gives 251 vectors and is ``tests/data/trot_mujoco_sim.npz``::

    python -m mpcgen.sim.record tests/data/trot_mujoco_sim.npz

No constraint binds along that trot. Options change the run (any
:class:`~mpcgen.sim.simulate.Scenario` preset, command, friction, pushes, noise):
``--scenario`` (a ``SCENARIOS`` preset, default ``trot``; ``--vx`` / ``--duration``
still default to 1 m/s / 6 s), ``--vy``, ``--yaw-rate``, ``--mu`` (the MPC's friction
coefficient, default 0.4), ``--foot-friction`` (MuJoCo's foot and floor friction,
default 0.9), ``--f-max`` (N), ``--push T:FX,FY,FZ:DURATION`` (repeatable, as
``mpcgen sim``), ``--noise``, ``--seed``; ``--log RUN.npz`` also saves the simulation
log. The recording where friction rows bind over many consecutive solves,
``tests/data/trot_mujoco_binding.npz`` (its ``note`` holds the command), is the 1 m/s
trot on a slippery floor (MPC mu 0.3, MuJoCo friction 0.3) with five alternating 30 N
lateral pushes of 0.5 s, one a second (it recovers from each: no fall, no drift; the
lateral friction rows bind in 156 of the 251 solves, across the horizon)::

    python -m mpcgen.sim.record tests/data/trot_mujoco_binding.npz --mu 0.3 --foot-friction 0.3 \\
        --push 1:0,30,0:0.5 --push 2:0,-30,0:0.5 --push 3:0,30,0:0.5 --push 4:0,-30,0:0.5 \\
        --push 5:0,30,0:0.5

(keys ``params`` (M, NP) float64, ``source`` "mujoco", ``note``: what was run and the
command that re-creates it). The run's summary is printed; the exit code is 1 if the
robot fell. ``bench/record.py`` does the same for the benchmark's recording (from 2 s
after the trot starts, plus shadow runtimes at other horizons).
"""
from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from . import simulate as sim_mod
from .mpc_stage import MpcStage

__all__ = ["record_params", "recording_stage", "save_params", "main"]


def recording_stage(sink: list) -> type[MpcStage]:
    """An :class:`MpcStage` whose every solve appends ``Runtime.params()`` to ``sink``
    (pass it as ``simulate(..., stage_factory=recording_stage(sink))``)."""

    class RecordingStage(MpcStage):
        def solve(self) -> str:
            status = super().solve()
            sink.append(self._rt.params())
            return status

    return RecordingStage


def record_params(scenario: str = "trot", *, vx: float = 1.0, duration: float = 6.0,
                  **changes) -> tuple[np.ndarray, dict]:
    """(params (M, NP), log) of ``SCENARIOS[scenario]`` with ``vx``, ``duration`` s of
    gait and any other :class:`~mpcgen.sim.simulate.Scenario` ``changes`` (``vy``,
    ``yaw_rate``, ``mu``, ``foot_friction``, ``f_max``, ``pushes``, ``noise``, ``seed``,
    ...): one row per MPC solve (standing phase included), in order."""
    sc = sim_mod.SCENARIOS[scenario].with_(vx=vx, duration=duration, **changes)
    sink: list[np.ndarray] = []
    log = sim_mod.simulate(sc, stage_factory=recording_stage(sink))
    if len(sink) != len(log["solve_t"]):
        raise RuntimeError(f"{len(sink)} recorded solves but the log has {len(log['solve_t'])}")
    return np.stack(sink).astype(np.float64), log


def save_params(path: str | Path, params: np.ndarray, note: str) -> Path:
    path = Path(path)
    np.savez_compressed(path, params=params, source=np.array("mujoco"), note=np.array(note))
    return path


# options passed on to the Scenario (CLI name, Scenario field)
_SCENARIO_OPTIONS = (("--vy", "vy"), ("--yaw-rate", "yaw_rate"), ("--mu", "mu"),
                     ("--foot-friction", "foot_friction"), ("--f-max", "f_max"), ("--noise", "noise"),
                     ("--seed", "seed"))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mpcgen.sim.record", description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="output .npz")
    parser.add_argument("--scenario", choices=tuple(sim_mod.SCENARIOS), default="trot",
                        help="preset (gait, command, pushes); the options below override it")
    parser.add_argument("--vx", type=float, default=1.0, help="forward velocity command [m/s] (default 1)")
    parser.add_argument("--duration", type=float, default=6.0, help="seconds of gait (default 6)")
    parser.add_argument("--vy", type=float, help="lateral velocity command [m/s]")
    parser.add_argument("--yaw-rate", type=float, help="yaw rate command [rad/s]")
    parser.add_argument("--mu", type=float, help="the MPC's friction coefficient (default 0.4)")
    parser.add_argument("--foot-friction", type=float,
                        help="MuJoCo friction of the feet and the floor (default 0.9)")
    parser.add_argument("--f-max", type=float, help="the MPC's maximum vertical force [N] (default 120)")
    parser.add_argument("--push", action="append", metavar="T:FX,FY,FZ:DURATION",
                        help="external force [N] on the base, world frame, from T [s] (0 = gait start) for "
                             "DURATION [s]; repeatable; replaces the scenario's pushes")
    parser.add_argument("--noise", type=float, help="measurement noise scale (1 = NOISE_STD)")
    parser.add_argument("--seed", type=int, help="noise seed")
    parser.add_argument("--log", metavar="RUN.npz", help="also save the simulation log")
    args = parser.parse_args(argv)

    changes: dict = {}
    extra: list[str] = []  # the non-default options, as given
    if args.scenario != "trot":
        extra += ["--scenario", args.scenario]
    for flag, field in _SCENARIO_OPTIONS:
        value = getattr(args, field)
        if value is not None:
            changes[field] = value
            extra += [flag, f"{value:g}"]
    if args.push:
        changes["pushes"] = tuple(sim_mod.Push.parse(p) for p in args.push)
        for p in args.push:
            extra += ["--push", p]

    params, log = record_params(args.scenario, vx=args.vx, duration=args.duration, **changes)
    summary = sim_mod.summarize(log)
    sc = sim_mod.SCENARIOS[args.scenario].with_(vx=args.vx, duration=args.duration, **changes)
    w = sim_mod.SIM_COST["mini_cheetah"]
    if not extra:  # the default recording (tests/data/trot_mujoco_sim.npz)
        note = (f"{len(params)} consecutive MPC parameter vectors of mpcgen sim --scenario trot --vx {args.vx:g} "
                f"({args.duration:g} s, default weights {w[0]}, alpha {w[1]:g}), read with Runtime.params() after "
                f"each solve (standing phase included); made by python -m mpcgen.sim.record")
    else:
        options = []
        if args.vx != 1.0:
            options += ["--vx", f"{args.vx:g}"]
        if args.duration != 6.0:
            options += ["--duration", f"{args.duration:g}"]
        command = shlex.join(["python", "-m", "mpcgen.sim.record", args.out, *options, *extra])
        pushes = "; ".join(f"{p.force_w} N at {p.t:g} s for {p.duration:g} s" for p in sc.pushes) or "none"
        note = (f"{len(params)} consecutive MPC parameter vectors (standing phase included) of the closed-loop "
                f"MuJoCo Mini Cheetah {sc.gait} ({sc.name} preset), {sc.duration:g} s of gait, command vx "
                f"{sc.vx:g} vy {sc.vy:g} m/s yaw rate {sc.yaw_rate:g} rad/s, MPC mu {sc.mu:g}, MuJoCo foot/floor "
                f"friction {sc.foot_friction:g}, pushes {pushes}, noise {sc.noise:g}, default weights {w[0]}, "
                f"alpha {w[1]:g}; read with Runtime.params() after each solve; "
                f"{'FELL' if summary['fell'] else 'did not fall'}. Re-create (from the repository root): "
                f"{command}")
    save_params(args.out, params, note)
    if args.log:
        sim_mod.save_log(log, args.log)
    print(sim_mod.format_summary(summary))
    print(f"{args.out}: {params.shape[0]} x {params.shape[1]}; {note}")
    return 1 if summary["fell"] else 0


if __name__ == "__main__":
    sys.exit(main())
