"""Validation matrix of the simulation: ``python -m mpcgen.sim.validate`` (``make sim-validate``).

Every row is one run; its figures come from :func:`~mpcgen.sim.simulate.summarize` of
the run's log, and a row that fails says why: ``fell`` (trunk on the ground, tilt over
57 degrees or base below half height), ``tracking`` (mean velocity / yaw rate error
over the window), ``drift`` (sideways velocity while turning or after a push),
``height`` / ``attitude`` (standing) or ``slip``. Rows (Mini Cheetah, and every one of
them again for go1, named ``go1 <row>``; the float rows are the Mini Cheetah's only):

* stand 3 s; every MIT gait (trot, trot_running, walk, bound, pronk, pace, gallop) at
  its low and natural speed (mpcgen.sim.gaits), 10 s, < 10 % velocity error; lateral
  0.4 m/s; turning at 1 and 3 rad/s (< 15 %, |vy| < 0.1 m/s); 3 N s lateral pushes at
  1 and 2.5 m/s; the 5 N s push at 1 m/s with a solver budget of 3 iterations
  (issue 12 item 5: ``max_iter 3 push 5Ns at 1``, the count of solves at the budget shown)
  and with a 15 N s push (where the budget binds);
* terrain, blind, 0.5 and 1 m/s: ramp 15 deg up and down, 5 cm step up and down, rough
  +-2 cm; trot at 1 m/s on a mu = 0.3 floor with the MPC's outer and inscribed
  pyramid (foot slip per stance reported): no fall, < 15 %;
* not ideal: motor model + payload (30 % of the robot's mass, 3 cm ahead of the CoM,
  not told to the MPC) + 2 ms leg-command latency + the MPC one step (13 ticks) late +
  measurement noise 1: trot 1 and 2 m/s, turn 1 rad/s, 5 N s push: no fall.
* float (issue 13): stand, trot 1 m/s, bound 1.5 m/s and the 3 N s push again with the
  problem generated in float (:data:`FLOAT_ROWS`), the double rows' criteria.

``--out FILE.md`` writes the table with a plot per row (``--plots DIR``) and a filmstrip
per terrain row (PNG key frames, rendered offscreen by ``python -m mpcgen.sim.render``
with ``MUJOCO_GL=egl``). Runs go in parallel over ``--workers`` processes (default 2).
``--only NAME... --merge`` reruns a few rows into the existing report (other rows,
their pictures and its hand-written ``## Notes`` section stay).
"""
from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Callable, Sequence

from mpcgen.problem import Scalar

from .gaits import GAIT_PROFILES
from .simulate import SCENARIOS, Push, Scenario, load_log, save_log, simulate, summarize

__all__ = ["Check", "Criterion", "format_table", "main", "rows", "run_checks"]

DEFAULT_OUT = Path(__file__).resolve().parent / "validation.md"
GAITS = ("trotting", "trot_running", "walking", "bounding", "pronking", "pacing", "galloping")
# rows of the Mini Cheetah's run again with the problem in float (issue 13: stand, trot
# 1 m/s, bound at its natural speed, the 3 N s push), named "float <row>"
FLOAT_ROWS = ("stand", "trotting 1", "bounding 1.5", "push 3Ns at 1")


@dataclasses.dataclass(frozen=True)
class Criterion:
    """Pass when the robot did not fall and every limit holds; else the first failed
    limit's reason. ``limits``: (summary key, bound, reason, absolute value?)."""

    limits: tuple[tuple[str, float, str, bool], ...] = ()
    text: str = "no fall"

    def verdict(self, s: dict) -> tuple[bool, str]:
        if s["fell"]:
            return False, "fell"
        for key, bound, reason, absolute in self.limits:
            value = abs(s[key]) if absolute else s[key]
            if not value < bound:  # NaN fails
                return False, f"{reason} ({key} {value:.3g} >= {bound:g})"
        return True, ""


@dataclasses.dataclass(frozen=True)
class Check:
    """One row: a scenario, its criterion and the tracking window (None: summarize's)."""

    name: str
    scenario: Scenario
    criterion: Criterion
    window: float | None = None
    filmstrip: bool = False


def _track(key: str, limit: float, **extra) -> Criterion:
    limits = [(key, limit, "tracking", False)]
    text = f"no fall, {key.split('_error')[0]} err < {100 * limit:.0f} %"
    if "drift" in extra:
        limits.append(("vy_mean", extra["drift"], "drift", True))
        text += f", |vy| < {extra['drift']} m/s"
    return Criterion(tuple(limits), text)


_STAND = Criterion((("height_error_max", 0.01, "height", False), ("roll_max_deg", 2.0, "attitude", False),
                    ("pitch_max_deg", 2.0, "attitude", False)), "height err < 1 cm, |roll|,|pitch| < 2 deg")
_NO_FALL = Criterion()


def _gait_rows(robot: str, d: Callable[[float], float]) -> list[Check]:
    base = SCENARIOS["trot"].with_(robot=robot)
    out = []
    for gait in GAITS:
        p = GAIT_PROFILES[gait]
        natural = p.go1_natural_vx if robot == "go1" and p.go1_natural_vx else p.natural_vx
        for label, vx in (("low", p.low_vx), ("natural", natural)):
            out.append(Check(f"{gait} {vx:g}", base.with_(name=f"{gait} {label}", gait=gait, vx=vx, duration=d(10.0)),
                             _track("vx_error_rel", 0.10)))
    return out


def _terrain_rows(robot: str, d: Callable[[float], float]) -> list[Check]:
    base = SCENARIOS["trot"].with_(robot=robot)
    out = []
    for terrain, label in (("slope:15", "slope 15"), ("step:0.05", "step 5cm"), ("rough:0.02", "rough 2cm")):
        for vx in (0.5, 1.0):
            duration = d(12.0 if vx == 0.5 else 8.0)
            out.append(Check(f"{label} {vx:g}", base.with_(name=f"{label} {vx:g}", vx=vx, terrain=terrain,
                                                           duration=duration),
                             _track("vx_error_rel", 0.15), window=duration - 1.5, filmstrip=vx == 1.0))
    for inscribed in (False, True):
        name = "mu 0.3 " + ("inscribed" if inscribed else "outer")
        out.append(Check(name, base.with_(name=name, vx=1.0, floor_friction=0.3, mu=0.3, inscribed_pyramid=inscribed,
                                          duration=d(8.0)), _track("vx_error_rel", 0.15), window=d(8.0) - 1.5))
    return out


def _nonideal_rows(robot: str, d: Callable[[float], float], mass: float) -> list[Check]:
    worst = SCENARIOS["trot"].with_(robot=robot, motor_model=True, payload=round(0.3 * mass, 2), latency_ms=2.0,
                                    mpc_latency_ticks=13, noise=1.0)
    push_t = 0.5 * d(10.0)
    return [
        Check("non-ideal trot 1", worst.with_(name="non-ideal trot 1", vx=1.0, duration=d(10.0)), _NO_FALL),
        Check("non-ideal trot 2", worst.with_(name="non-ideal trot 2", vx=2.0, duration=d(10.0)), _NO_FALL),
        Check("non-ideal turn 1", worst.with_(name="non-ideal turn 1", yaw_rate=1.0, duration=d(10.0)), _NO_FALL),
        Check("non-ideal push 5Ns", worst.with_(name="non-ideal push", vx=1.0, duration=d(10.0),
                                                pushes=(Push(t=push_t, force_w=(0.0, 50.0, 0.0), duration=0.1),)),
              _NO_FALL),
    ]


def _flat_rows(robot: str, d: Callable[[float], float]) -> list[Check]:
    mc = {k: v.with_(robot=robot) for k, v in SCENARIOS.items()}
    push_t = 0.5 * d(10.0)
    push = (Push(t=push_t, force_w=(0.0, 30.0, 0.0), duration=0.1),)
    after = min(3.0, 0.4 * d(10.0))
    return [
        Check("stand", mc["stand"].with_(duration=d(3.0)), _STAND, window=d(3.0)),
        Check("lateral 0.4", mc["lateral"].with_(duration=d(10.0)), _track("vy_error_rel", 0.10)),
        Check("turn 1", mc["turn"].with_(duration=d(10.0)), _track("yaw_rate_error_rel", 0.15, drift=0.1)),
        Check("turn 3", mc["turn"].with_(name="turn 3", yaw_rate=3.0, duration=d(10.0)),
              _track("yaw_rate_error_rel", 0.15, drift=0.1)),
        Check("push 3Ns at 1", mc["push"].with_(duration=d(10.0), pushes=push),
              _track("vx_error_rel", 0.10, drift=0.1), window=after),
        Check("push 3Ns at 2.5", mc["push"].with_(name="push 2.5", vx=2.5, duration=d(10.0), pushes=push),
              _track("vx_error_rel", 0.10, drift=0.1), window=after),
        # issue 12 item 5: the non-ideal push row's command and push, ideal robot, a budget
        # of 3 solver iterations (forces projected onto the pyramid when it runs out); the
        # warm-started solver needs at most 1 iteration there, so 15 N s too, where it binds
        *(Check(f"max_iter 3 push {impulse}Ns at 1",
                mc["push"].with_(name=f"max_iter 3 push {impulse}", duration=d(10.0), max_iter=3,
                                 pushes=(Push(t=push_t, force_w=(0.0, 10.0 * impulse, 0.0), duration=0.1),)),
                _track("vx_error_rel", 0.10, drift=0.1), window=after) for impulse in (5, 15)),
    ]


def rows(*, robots: Sequence[str] = ("mini_cheetah", "go1"), duration_scale: float = 1.0) -> list[Check]:
    """The validation matrix; ``duration_scale`` shortens every run (smoke tests)."""
    from mpcgen.model import load_robot

    def d(seconds: float) -> float:
        return max(2.0, seconds * duration_scale)

    out = []
    for robot in robots:
        group = (_flat_rows(robot, d) + _gait_rows(robot, d) + _terrain_rows(robot, d)
                 + _nonideal_rows(robot, d, load_robot(robot).mass))
        if robot == "mini_cheetah":
            out += group + _float_rows(group)
        else:
            out += [dataclasses.replace(c, name="go1 " + c.name) for c in group]
    return out


def _float_rows(group: Sequence[Check]) -> list[Check]:
    """Issue 13: the problem generated in float (runtime API still double) drives the
    rows :data:`FLOAT_ROWS` of ``group`` with the double rows' criteria."""
    return [dataclasses.replace(c, name="float " + c.name, scenario=c.scenario.with_(scalar=Scalar.FLOAT.value))
            for c in group if c.name in FLOAT_ROWS]


def _judge(check: Check, log: dict) -> dict:
    summary = summarize(log, window=check.window)
    summary["check"] = check.name
    summary["scalar"] = str(log.get("scalar", "double"))  # logs older than the float option: double
    summary["criterion"] = check.criterion.text
    summary["passed"], summary["reason"] = check.criterion.verdict(summary)
    return summary


def from_logs(checks: Sequence[Check], log_dir: str) -> list[dict]:
    """The rows' summaries from logs saved by an earlier run (``--logs DIR``); rows
    without a log are left out."""
    out = []
    for check in checks:
        path = os.path.join(log_dir, _slug(check.name) + ".npz")
        if os.path.exists(path):
            out.append(dict(_judge(check, load_log(path)), log=path))
    return out


def _run_one(check: Check, log_dir: str | None) -> dict:
    log = simulate(check.scenario)
    summary = _judge(check, log)
    if log_dir:
        path = os.path.join(log_dir, _slug(check.name) + ".npz")
        save_log(log, path)
        summary["log"] = path
    return summary


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_")


def run_checks(checks: Sequence[Check], *, workers: int = 2, log_dir: str | None = None,
               progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Run ``checks`` over ``workers`` processes; summaries in the order of ``checks``."""
    if workers <= 1:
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


def _tracking_text(s: dict) -> str:
    if s["target_yaw_rate"]:
        return f"wz {s['yaw_rate_mean']:+.2f} ({100 * s['yaw_rate_error_rel']:.1f}%) vy {s['vy_mean']:+.2f}"
    if s["target_vy"]:
        return f"vy {s['vy_mean']:+.3f} ({100 * s['vy_error_rel']:.1f}%)"
    if s["target_vx"]:
        return f"vx {s['vx_mean']:+.3f} ({100 * s['vx_error_rel']:.1f}%)"
    return f"|v| {s['velocity_error_abs_mean']:.3f} m/s"


COLUMNS = ("row", "robot", "command", "result", "tracking", "h err mm", "roll/pitch", "slip cm", "solve us", "RTF")


def _cells(s: dict) -> tuple[str, ...]:
    result = "PASS" if s["passed"] else f"FAIL: {s['reason']}"
    robot = s["robot"] + (f" ({s['scalar']})" if s.get("scalar", "double") != "double" else "")
    return (s["check"], robot, f"{s['target_vx']:+.1f},{s['target_vy']:+.1f},{s['target_yaw_rate']:+.1f}",
            result, _tracking_text(s), f"{1000 * s['height_error_mean']:.1f}/{1000 * s['height_error_max']:.1f}",
            f"{s['roll_max_deg']:.1f}/{s['pitch_max_deg']:.1f}", f"{s['slip_cm_mean']:.2f}/{s['slip_cm_p95']:.2f}",
            _solve_text(s), f"{s['real_time_factor']:.1f}")


def _solve_text(s: dict) -> str:
    """C solve time median/max, and how many solves ran out of iterations if any did."""
    text = f"{s['solve_us_median']:.0f}/{s['solve_us_max']:.0f}"
    at_budget, budget = s.get("solve_max_iter", 0), s.get("max_iter_budget", 0)
    if not (at_budget or budget):
        return text
    return text + (f" ({at_budget}/{s['solves']} at max_iter{f' {budget}' if budget else ''}, "
                   f"max {s['iterations_max']} it)")


def _markdown_row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(v.replace("|", "\\|") for v in cells) + " |"


def format_table(results: Sequence[dict], *, markdown: bool = False) -> str:
    """One row per run: result and reason, tracking, height error, attitude, slip, solves."""
    body = [_cells(s) for s in results]
    if markdown:
        lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
        lines += [_markdown_row(r) for r in body]
    else:
        widths = [max(len(c), *(len(r[k]) for r in body)) if body else len(c) for k, c in enumerate(COLUMNS)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(COLUMNS, widths))]
        lines.append("-" * len(lines[0]))
        lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)) for r in body]
    lines.append("")
    lines.append("command: target vx, vy [m/s], yaw rate [rad/s]; tracking: mean over the window (relative error); "
                 "h err: |height above the ground - nominal| mean/max [mm]; roll/pitch: max |angle| [deg]; slip: "
                 "horizontal foot motion per stance, mean/95th percentile [cm]; solve: C runtime time median/max "
                 "[us] (a busy shared CPU inflates the max), with the share of solves that stopped at the iteration "
                 "budget (status max_iter) where any did; RTF: simulated / wall time.")
    return "\n".join(lines)


def summary_line(results: Sequence[dict]) -> str:
    failed = [f"{s['check']} ({s['reason']})" for s in results if not s["passed"]]
    return f"{len(results) - len(failed)}/{len(results)} rows pass" + (f"; failed: {', '.join(failed)}" if failed else "")


def _render(results: Sequence[dict], checks: Sequence[Check], plots: Path, *,
            all_plots: bool = False) -> dict[str, list[str]]:
    """Plots (of failed and terrain rows, or of every row) and a filmstrip of every
    terrain row; paths per row (plot first, or None)."""
    from .plotting import plot_log

    plots.mkdir(parents=True, exist_ok=True)
    out: dict[str, list[str]] = {}
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    by_name = {c.name: c for c in checks}
    for s in results:
        check = by_name[s["check"]]
        if "log" not in s or not (all_plots or check.filmstrip or not s["passed"]):
            continue
        slug = _slug(s["check"])
        paths = [str(plot_log(load_log(s["log"]), plots / f"{slug}.png"))]
        if check.filmstrip:
            strip = plots / f"{slug}_filmstrip.png"
            done = subprocess.run([sys.executable, "-m", "mpcgen.sim.render", s["log"], str(strip)], env=env,
                                  capture_output=True, text=True, check=False)
            if done.returncode == 0:
                paths.append(str(strip))
            else:
                print(f"filmstrip of {s['check']} failed: {done.stderr.strip()[-300:]}", file=sys.stderr)
        out[s["check"]] = paths
    return out


NOTES_HEADER = "## Notes"


@dataclasses.dataclass
class Report:
    """The markdown report's parts: table rows (cells) and pictures (relative paths)
    per row name; :meth:`parse` reads them back from a written report (``--merge``)."""

    rows: dict[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)
    strips: dict[str, list[str]] = dataclasses.field(default_factory=dict)
    plots: dict[str, str] = dataclasses.field(default_factory=dict)
    notes: str = ""  # the hand-written section ``## Notes`` (the report's end), kept as it is

    @classmethod
    def parse(cls, text: str) -> Report:
        text, sep, notes = text.partition(NOTES_HEADER)
        out = cls(notes=sep + notes)
        name = None
        for line in text.splitlines():
            if line.startswith("| ") and not line.startswith("| row |"):
                cells = tuple(c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1])
                out.rows[cells[0]] = cells
            elif line.startswith("**") and line.endswith("**"):
                name = line[2:-2]
            elif line.startswith("![") and name is not None:
                out.strips.setdefault(name, []).append(line[line.index("](") + 2:-1])
            elif (m := re.fullmatch(r"- \[(.+)\]\((.+)\)", line)):
                out.plots[m.group(1)] = m.group(2)
        return out

    def add(self, results: Sequence[dict], pictures: dict[str, list[str]], rel: Callable[[str], str]) -> None:
        for s in results:
            self.rows[s["check"]] = _cells(s)
            self.strips.pop(s["check"], None)
            self.plots.pop(s["check"], None)
        for name, paths in pictures.items():
            self.plots[name] = rel(paths[0])
            if paths[1:]:
                self.strips[name] = [rel(p) for p in paths[1:]]

    def summary(self) -> str:
        failed = [f"{c[0]} ({c[3].removeprefix('FAIL: ')})" for c in self.rows.values() if c[3] != "PASS"]
        return (f"{len(self.rows) - len(failed)}/{len(self.rows)} rows pass"
                + (f"; failed: {', '.join(failed)}" if failed else ""))


def write_markdown(results: Sequence[dict], pictures: dict[str, list[str]], path: Path, *,
                   merge: bool = False, order: Sequence[str] = ()) -> Path:
    """The report at ``path``; ``merge``: the rows (and pictures) of ``results`` replace
    or join those of the report already there, in the order of ``order`` (row names)."""
    report = Report.parse(path.read_text()) if merge and path.exists() else Report()
    report.add(results, pictures, lambda p: os.path.relpath(p, path.parent))
    rank = {name: i for i, name in enumerate(order)}
    names = sorted(report.rows, key=lambda n: rank.get(n, len(rank)))
    table = format_table([], markdown=True).splitlines()
    lines = ["# Simulation validation (`make sim-validate`)", "",
             "Generated by `python -m mpcgen.sim.validate --out sim/validation.md` (rows run later merged in "
             "with `--only ... --merge`); every figure is computed from the run's log. Rows and criteria: "
             "`sim/validate.py`.", "", report.summary(), "",
             *table[:2], *(_markdown_row(report.rows[n]) for n in names), *table[2:], "",
             "## Filmstrips (terrain rows, key frames of the gait phase)", ""]
    for name in (n for n in names if n in report.strips):
        for p in report.strips[name]:
            lines += [f"**{name}**", "", f"![{name}]({p})", ""]
    lines += ["## Plots (failed and terrain rows)", ""]
    lines += [f"- [{name}]({report.plots[name]})" for name in names if name in report.plots]
    path.write_text("\n".join(lines) + "\n" + ("\n" + report.notes if report.notes else ""))
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpcgen-sim-validate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shortened runs (about 1/3 of the durations)")
    parser.add_argument("--only", nargs="*", help="names of rows to run (default all)")
    parser.add_argument("--robot", action="append", choices=("mini_cheetah", "go1"), help="default both")
    parser.add_argument("--workers", type=int, default=2, help="parallel processes (default 2)")
    parser.add_argument("--logs", metavar="DIR", help="save every run's log here (default: a temporary folder "
                                                      "with --out)")
    parser.add_argument("--out", metavar="FILE.md", default=str(DEFAULT_OUT),
                        help="write the table, plots and filmstrips here (default: sim/validation.md, "
                             "pictures in sim/img/); '' for the table on stdout only")
    parser.add_argument("--plots", metavar="DIR", help="plots and filmstrips (default: img/ next to --out)")
    parser.add_argument("--all-plots", action="store_true", help="a plot of every row (default: failed and "
                                                                 "terrain rows)")
    parser.add_argument("--merge", action="store_true", help="rows run now replace or join those of the --out "
                                                             "file already there (with --only: rerun a few rows)")
    parser.add_argument("--from-logs", metavar="DIR", help="no runs: judge the logs an earlier --logs DIR saved")
    args = parser.parse_args(argv)
    checks = rows(robots=args.robot or ("mini_cheetah", "go1"), duration_scale=0.35 if args.quick else 1.0)
    if args.only:
        checks = [c for c in checks if c.name in args.only]
    log_dir = args.logs or (tempfile.mkdtemp(prefix="mpcgen-validate-") if args.out else None)
    if log_dir:
        os.makedirs(log_dir, exist_ok=True)

    def report(s: dict) -> None:
        print(f"  {s['check']}: {'pass' if s['passed'] else 'FAIL: ' + s['reason']}", file=sys.stderr, flush=True)

    if args.from_logs:
        results = from_logs(checks, args.from_logs)
    else:
        results = run_checks(checks, workers=args.workers, log_dir=log_dir, progress=report)
    print(format_table(results))
    print(summary_line(results))
    if args.out:
        out = Path(args.out)
        pictures = _render(results, checks, Path(args.plots) if args.plots else out.parent / "img",
                           all_plots=args.all_plots)
        order = [c.name for c in rows(robots=("mini_cheetah", "go1"))]
        print(f"wrote {write_markdown(results, pictures, out, merge=args.merge, order=order)}")
    return 0 if all(s["passed"] for s in results) else 1


if __name__ == "__main__":
    sys.exit(main())
