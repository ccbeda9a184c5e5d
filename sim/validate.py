"""Acceptance runs of the simulation: ``python -m mpcgen.sim.validate`` (``make sim-validate``).

Every check is computed by :func:`~mpcgen.sim.simulate.summarize` from the run's log;
tracking is averaged over the last 5 s of the gait phase. Exit code 0 when all pass.

=================  =======================================================================
stand              Mini Cheetah stands 3 s: base height within 1 cm of 0.29 m (mean and
                   max over the last 1.5 s), |roll|, |pitch| < 2 degrees throughout
trot 0.5/1.0/1.5   10 s forward trot without falling, |mean vx - cmd| < 10 % of cmd
lateral            10 s sideways trot at 0.4 m/s, |mean vy - cmd| < 10 %
turn               10 s trot turning at 1.0 rad/s, |mean yaw rate - cmd| < 15 %
bound, pronk       5 s in place without falling
push               1 m/s trot, 30 N lateral for 0.1 s (3 N s) at t = 5 s: no fall, and over
                   the last 3 s |mean vx - cmd| < 10 %, |mean vy| < 0.1 m/s
go1 stand / trot   go1 (its own Pinocchio mass / inertia and generated problem): stands
                   3 s (height within 1 cm), trots 10 s at 0.5 m/s (< 10 %)
real time          a 1 m/s trot (N = 10), run alone after the others, simulates faster
                   than real time (simulated / wall time > 1; the loop only: physics,
                   Pinocchio, the C MPC runtime, leg control and logging)
=================  =======================================================================
"""
from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import os
import sys
from typing import Callable, Sequence

from .simulate import SCENARIOS, Push, Scenario, save_log, simulate, summarize

__all__ = ["CHECKS", "Check", "run_checks", "format_table", "main"]


@dataclasses.dataclass(frozen=True)
class Check:
    """One acceptance run: a scenario, the figures' window and a pass criterion."""

    name: str
    scenario: Scenario
    passed: Callable[[dict], bool]
    criterion: str
    window: float | None = None


@dataclasses.dataclass(frozen=True)
class Below:
    """Passes when the robot did not fall and every ``summary[key] < limit``
    (``abs`` of the value for keys listed in ``absolute``)."""

    limits: tuple[tuple[str, float], ...] = ()
    absolute: tuple[str, ...] = ()

    def __call__(self, s: dict) -> bool:
        return (not s["fell"]) and all((abs(s[k]) if k in self.absolute else s[k]) < v for k, v in self.limits)


def _tracks(key: str, limit: float) -> Below:
    return Below(((key, limit),))


_stand_ok = Below((("height_error_max", 0.01), ("roll_max_deg", 2.0), ("pitch_max_deg", 2.0)))
_push_ok = Below((("vx_error_rel", 0.10), ("vy_mean", 0.1)), absolute=("vy_mean",))
_no_fall = Below()


def acceptance_checks(*, duration_scale: float = 1.0) -> list[Check]:
    """The acceptance list; ``duration_scale`` shortens every run (smoke tests)."""
    def d(seconds: float) -> float:
        return max(2.0, seconds * duration_scale)

    mc = SCENARIOS
    push_t = 0.5 * d(10.0)
    return [
        Check("stand", mc["stand"].with_(duration=d(3.0)), _stand_ok, "height err < 1 cm, |roll|,|pitch| < 2 deg",
              window=d(3.0)),
        Check("trot 0.5", mc["trot"].with_(name="trot 0.5", vx=0.5, duration=d(10.0)),
              _tracks("vx_error_rel", 0.10), "|mean vx - cmd| < 10 %"),
        Check("trot 1.0", mc["trot"].with_(name="trot 1.0", vx=1.0, duration=d(10.0)),
              _tracks("vx_error_rel", 0.10), "|mean vx - cmd| < 10 %"),
        Check("trot 1.5", mc["trot"].with_(name="trot 1.5", vx=1.5, duration=d(10.0)),
              _tracks("vx_error_rel", 0.10), "|mean vx - cmd| < 10 %"),
        Check("lateral 0.4", mc["lateral"].with_(duration=d(10.0)), _tracks("vy_error_rel", 0.10),
              "|mean vy - cmd| < 10 %"),
        Check("turn 1.0", mc["turn"].with_(duration=d(10.0)), _tracks("yaw_rate_error_rel", 0.15),
              "|mean yaw rate - cmd| < 15 %"),
        Check("bound", mc["bound"].with_(duration=d(5.0)), _no_fall, "no fall"),
        Check("pronk", mc["pronk"].with_(duration=d(5.0)), _no_fall, "no fall"),
        Check("push 3 N s", mc["push"].with_(duration=d(10.0),
                                             pushes=(Push(t=push_t, force_w=(0.0, 30.0, 0.0), duration=0.1),)),
              _push_ok, "no fall; after: vx err < 10 %, |vy| < 0.1", window=min(3.0, 0.4 * d(10.0))),
        Check("go1 stand", mc["stand"].with_(name="go1 stand", robot="go1", duration=d(3.0)),
              Below((("height_error_max", 0.01),)), "height err < 1 cm", window=d(3.0)),
        Check("go1 trot 0.5", mc["trot"].with_(name="go1 trot 0.5", robot="go1", vx=0.5, duration=d(10.0)),
              _tracks("vx_error_rel", 0.10), "|mean vx - cmd| < 10 %"),
    ]


CHECKS = acceptance_checks()


def _run_one(check: Check, log_dir: str | None) -> dict:
    log = simulate(check.scenario)
    if log_dir:
        save_log(log, os.path.join(log_dir, check.name.replace(" ", "_").replace(".", "p") + ".npz"))
    summary = summarize(log, window=check.window)
    summary["check"] = check.name
    summary["criterion"] = check.criterion
    summary["passed"] = bool(check.passed(summary))
    return summary


def run_checks(checks: Sequence[Check], *, workers: int | None = None, log_dir: str | None = None,
               progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Run ``checks`` in parallel processes; summaries in the order of ``checks``."""
    workers = workers or max(1, os.cpu_count() or 1)
    if workers == 1:
        results = []
        for check in checks:
            results.append(_run_one(check, log_dir))
            if progress:
                progress(results[-1])
        return results
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_run_one, check, log_dir): i for i, check in enumerate(checks)}
        results: list[dict | None] = [None] * len(checks)
        for future in concurrent.futures.as_completed(futures):
            results[futures[future]] = future.result()
            if progress:
                progress(results[futures[future]])
    return [r for r in results if r is not None]


def format_table(results: Sequence[dict]) -> str:
    head = (f"{'check':<13} {'robot':<12} {'command':<17} {'result':<6} {'tracking':>18} {'h err mm':>9} "
            f"{'roll/pitch':>11} {'solve us':>12} {'iter':>6} {'RTF':>5}")
    lines = [head, "-" * len(head)]
    for s in results:
        cmd = f"{s['target_vx']:+.1f},{s['target_vy']:+.1f},{s['target_yaw_rate']:+.1f}"
        if s["target_yaw_rate"]:
            track = f"wz {s['yaw_rate_mean']:+.3f} ({100 * s['yaw_rate_error_rel']:.1f}%)"
        elif s["target_vy"]:
            track = f"vy {s['vy_mean']:+.3f} ({100 * s['vy_error_rel']:.1f}%)"
        elif s["target_vx"]:
            track = f"vx {s['vx_mean']:+.3f} ({100 * s['vx_error_rel']:.1f}%)"
        else:
            track = f"|v| {s['velocity_error_abs_mean']:.3f} m/s"
        result = "PASS" if s["passed"] else ("FELL" if s["fell"] else "FAIL")
        lines.append(
            f"{s['check']:<13} {s['robot']:<12} {cmd:<17} {result:<6} {track:>18} "
            f"{1000 * s['height_error_mean']:4.1f}/{1000 * s['height_error_max']:4.1f} "
            f"{s['roll_max_deg']:5.1f}/{s['pitch_max_deg']:5.1f} "
            f"{s['solve_us_median']:5.0f}/{s['solve_us_max']:6.0f} "
            f"{s['iterations_median']:2.0f}/{s['iterations_max']:3d} {s['real_time_factor']:5.1f}")
    lines.append("tracking: mean over the window vs the command (relative error); h err: |base height - nominal| "
                 "mean/max in the window; roll/pitch: max |angle| [deg] in the MPC phases; solve: C runtime "
                 "time median/max (wall clock: the max includes preemption on a busy machine); iter: QP "
                 "iterations median/max; RTF: simulated / wall time (runs share the CPUs, except 'real time')")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen-sim-validate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shortened runs (about 1/3 of the durations)")
    parser.add_argument("--only", nargs="*", help="names of checks to run (default all)")
    parser.add_argument("--workers", type=int, help="parallel processes (default: CPU count)")
    parser.add_argument("--logs", metavar="DIR", help="save every run's log here")
    args = parser.parse_args(argv)
    checks = acceptance_checks(duration_scale=0.35 if args.quick else 1.0)
    if args.only:
        checks = [c for c in checks if c.name in args.only]
    if args.logs:
        os.makedirs(args.logs, exist_ok=True)

    def report(s: dict) -> None:
        print(f"  {s['check']}: {'pass' if s['passed'] else 'FAIL'}", file=sys.stderr, flush=True)

    results = run_checks(checks, workers=args.workers, log_dir=args.logs, progress=report)
    if not args.only or "real time" in args.only:
        timing = Check("real time", SCENARIOS["trot"].with_(name="real time", vx=1.0, duration=5.0 if not args.quick
                                                            else 3.0), _no_fall, "simulated / wall time > 1")
        summary = _run_one(timing, None)
        summary["passed"] = summary["passed"] and summary["real_time_factor"] > 1.0
        results.append(summary)
        report(summary)
    print(format_table(results))
    failed = [s["check"] for s in results if not s["passed"]]
    print(f"{len(results) - len(failed)}/{len(results)} passed" + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
