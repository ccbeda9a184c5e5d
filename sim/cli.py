"""``mpcgen sim``: simulate a robot walking with the generated MPC in MuJoCo.

Hook into an argparse CLI with::

    p = subparsers.add_parser("sim", help="...")
    from mpcgen.sim.cli import add_sim_arguments, run_from_args
    add_sim_arguments(p)
    p.set_defaults(func=run_from_args)    # returns the exit code

Import this module lazily (inside the command): ``--video`` needs ``MUJOCO_GL`` set
before anything imports ``mujoco``; this module imports nothing heavy at load time.

Examples::

    mpcgen sim --scenario trot --vx 1.5 --log run.npz --plot run.png
    mpcgen sim --robot go1 --scenario trot --vx 0.5 --video go1.mp4
    mpcgen sim --scenario push --push 5:0,30,0:0.1
    mpcgen sim --gait gallop                      # the gallop at its natural speed (2 m/s)
    mpcgen sim --terrain slope:15 --vx 0.5 --floor-friction 0.6
    mpcgen sim --float --scenario push           # the problem solved in float (issue 13)
    mpcgen sim --scenario push --max-iter 3       # an iteration budget of 3 (issue 12)
    mpcgen sim --motor-model --payload 2.5 --latency-ms 2 --mpc-latency-ticks 13 --vx 2
"""
from __future__ import annotations

import argparse
import sys
from typing import Sequence

from mpcgen.problem import DEFAULT_ROBOT, MIT_HORIZON, MIT_MU, ProblemSpec, Scalar

__all__ = ["add_sim_arguments", "main", "run_from_args", "scenario_from_args"]

SCENARIO_NAMES = ("stand", "trot", "turn", "lateral", "bound", "pronk", "push")
GAIT_CHOICES = ("trot", "trotting", "trot_running", "bound", "bounding", "pronk", "pronking", "pace", "pacing",
                "gallop", "galloping", "walk", "walking", "stand", "standing")


def add_sim_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the simulation options to ``parser`` (a sub-command parser)."""
    parser.add_argument("--robot", choices=("mini_cheetah", "go1"), default=DEFAULT_ROBOT)
    parser.add_argument("--scenario", choices=SCENARIO_NAMES,
                        help="preset (gait, command, duration, push); explicit options override it "
                             "(default: trot, or with --gait alone that gait at its natural speed)")
    parser.add_argument("--gait", choices=GAIT_CHOICES,
                        help="gait (default: the scenario's); given without --scenario and without a "
                             "velocity it runs at the gait's natural speed (mpcgen.sim.gaits)")
    parser.add_argument("--vx", type=float, help="forward velocity command [m/s], body frame")
    parser.add_argument("--vy", type=float, help="lateral velocity command [m/s], body frame")
    parser.add_argument("--yaw-rate", type=float, help="yaw rate command [rad/s]")
    parser.add_argument("--duration", type=float, help="seconds of gait after stand-up (default: the scenario's)")
    parser.add_argument("--push", action="append", metavar="T:FX,FY,FZ:DURATION",
                        help="external force [N] on the base, world frame, from T [s] (0 = gait start) "
                             "for DURATION [s]; repeatable")
    parser.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                        help="measurement noise scale (1 = 3 mm, 0.005 rad, 0.03 m/s, 0.03 rad/s, ...)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--terrain", default="flat", metavar="flat|slope:DEG|step:HEIGHT|rough:AMPLITUDE",
                        help="ground: a ramp up and down at DEG degrees, a block HEIGHT m high (step up and "
                             "down), random heights +-AMPLITUDE m; all 1 m ahead of the start, walked blind")
    parser.add_argument("--floor-friction", type=float, metavar="MU", help="ground friction (default 0.9)")
    parser.add_argument("--mu", type=float, help=f"the MPC's friction coefficient (default {MIT_MU})")
    parser.add_argument("--inscribed-pyramid", action="store_true",
                        help="MPC friction pyramid inscribed in the cone (mu / sqrt 2 to the runtime)")
    parser.add_argument("--motor-model", action="store_true",
                        help="actuator torque-speed limits (back-EMF on the 24 V bus; mpcgen.sim.motors)")
    parser.add_argument("--payload", type=float, default=0.0, metavar="KG",
                        help="hidden mass on the base, 3 cm ahead of the CoM (not told to the MPC)")
    parser.add_argument("--latency-ms", type=float, default=0.0, metavar="MS",
                        help="delay of the leg torque commands (2 ms = one control tick)")
    parser.add_argument("--mpc-latency-ticks", type=int, default=0, metavar="TICKS",
                        help="the MPC solves with the state this many 2 ms ticks old (13 = one MPC step)")
    parser.add_argument("--follow-ground", action=argparse.BooleanOptionalAction, default=None,
                        help="MPC reference on the ground plane estimated from the feet (default: on when "
                             "--terrain is not flat)")
    parser.add_argument("--horizon", type=int, default=MIT_HORIZON, help="MPC horizon N")
    parser.add_argument("--scalar", choices=[s.value for s in Scalar], default=ProblemSpec.scalar.value,
                        help="C type of the generated problem (the runtime's API stays double)")
    parser.add_argument("--float", dest="scalar", action="store_const", const="float",
                        help="the problem built in float (same as --scalar float)")
    parser.add_argument("--max-iter", type=int, default=0, metavar="N",
                        help="solver iteration budget (default 0: the solver's own); at the budget the "
                             "forces are projected onto the friction pyramid (status max_iter)")
    parser.add_argument("--mit-weights", action="store_true",
                        help="MIT's MPC weights and alpha instead of the simulation's tuned ones")
    parser.add_argument("--log", metavar="RUN.npz", help="save the log (documented in mpcgen.sim.simulate)")
    parser.add_argument("--plot", metavar="RUN.png", help="velocity, height, attitude and forces against time")
    parser.add_argument("--video", metavar="RUN.mp4", help="offscreen MP4 (MUJOCO_GL=egl by default)")
    parser.add_argument("--viewer", action="store_true", help="interactive viewer (needs a display)")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    return parser


def scenario_from_args(args: argparse.Namespace):
    """The :class:`~mpcgen.sim.simulate.Scenario` the options describe."""
    from mpcgen.problem import MIT_ALPHA, MIT_WEIGHTS

    from .gaits import gait_profile
    from .mpc_stage import gait_name
    from .simulate import SCENARIOS, Push
    from .terrain import Terrain

    Terrain.parse(args.terrain)  # fail early on a bad --terrain
    preset = args.scenario or "trot"
    sc = SCENARIOS[preset].with_(robot=args.robot, noise=args.noise, seed=args.seed, horizon=args.horizon,
                                 scalar=args.scalar, max_iter=args.max_iter)
    changes = {"terrain": args.terrain, "floor_friction": args.floor_friction,
               "inscribed_pyramid": args.inscribed_pyramid, "motor_model": args.motor_model,
               "payload": args.payload, "latency_ms": args.latency_ms,
               "mpc_latency_ticks": args.mpc_latency_ticks, "follow_ground": args.follow_ground}
    if args.mu is not None:
        changes["mu"] = args.mu
    if args.gait is not None:
        changes["gait"] = gait_name(args.gait)
        if args.scenario is None:  # a gait given alone: its own name and natural speed
            profile = gait_profile(changes["gait"])
            natural = profile.go1_natural_vx if args.robot == "go1" and profile.go1_natural_vx else profile.natural_vx
            changes.update(name=changes["gait"], vx=natural, vy=0.0, yaw_rate=0.0)
    for name in ("vx", "vy", "yaw_rate", "duration"):
        value = getattr(args, name)
        if value is not None:
            changes[name] = value
    if args.push:
        changes["pushes"] = tuple(Push.parse(p) for p in args.push)
    if args.mit_weights:
        changes["weights"], changes["alpha"] = MIT_WEIGHTS, MIT_ALPHA
    return sc.with_(**changes)


def run_from_args(args: argparse.Namespace) -> int:
    """Run the simulation the options describe; prints the summary. Exit code 0, or 1 if
    the robot fell."""
    if args.video:
        from .render import prepare_offscreen

        prepare_offscreen()
    from .simulate import command_text, format_summary, print_progress, save_log, simulate, summarize

    scenario = scenario_from_args(args)
    hooks = []
    video = None
    if args.video:
        from .render import VideoRecorder

        def make_video(model, data):
            nonlocal video
            video = VideoRecorder(model, args.video)
            return video

        hooks.append(make_video)
    if args.viewer:
        from .render import ViewerHook, display_available

        if display_available():
            hooks.append(ViewerHook)
        else:
            print("mpcgen sim: no display (DISPLAY unset), --viewer ignored", file=sys.stderr)
    print(f"mpcgen sim: {scenario.robot}, {scenario.gait}, {command_text(scenario)}, {scenario.duration:.1f} s",
          file=sys.stderr)
    log = simulate(scenario, progress=None if args.quiet else print_progress, hooks=hooks)
    if not args.quiet and sys.stderr.isatty():
        print(file=sys.stderr)
    summary = summarize(log)
    print(format_summary(summary))
    if args.log:
        print(f"log: {save_log(log, args.log)}")
    if args.plot:
        from .plotting import plot_log

        print(f"plot: {plot_log(log, args.plot)}")
    if video is not None:
        print(f"video: {video.path} ({video.frames} frames)")
    return 1 if summary["fell"] else 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen-sim", description=__doc__.split("\n\n")[0])
    add_sim_arguments(parser)
    return run_from_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
