"""Validation sweeps on Dask: many closed-loop runs over a grid of scenario options.

A sweep spec (TOML or JSON) names ``axes`` (lists or ranges of values) and ``fixed``
options; every point of the axes' product is one :func:`~mpcgen.sim.simulate.simulate`
run, summarised by :func:`~mpcgen.sim.simulate.summarize` -- the path ``mpcgen sim``
takes. Runs are Dask tasks (a ``LocalCluster`` by default, any cluster by address); each
task hands its point to a long-lived simulation process of its worker (imports and the
built problems stay loaded, and a hung run is killed at its timeout without touching the
worker). Rows stream to a results folder as runs finish::

    RESULTS/sweep.json                   the spec and its expanded points
    RESULTS/part-<ms>-<pid>-<n>.parquet  rows, one file per flushed batch

Each batch is written to a temporary name and renamed, so a killed sweep leaves only whole
files (one appended Parquet file loses every row when its footer is never written), and
``resume`` reruns exactly the points whose run id is in none of them. Rows: ``run_id``
(hash of the point's settings), every axis value, ``status`` (ok / failed / timeout),
``error``, the summary's numeric metrics, ``run_wall_s`` (whole task) and ``settings``
(the point as JSON). See ``docs/sweep.md``.
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
import importlib
import itertools
import json
import math
import os
import select
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
import traceback
import typing
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from mpcgen.problem import MIT_ALPHA, MIT_WEIGHTS, SolverKind

from .gaits import gait_profile
from .mpc_stage import MpcStage, gait_name
from .simulate import SCENARIOS, Push, Scenario, simulate, summarize

__all__ = ["RunStatus", "SpecError", "SweepSpec", "SweepResult", "load_spec", "load_rows", "resolve",
           "run_id", "run_point", "run_sweep", "plot_maps", "sim_command", "sweepable_names",
           "write_summary"]

DEFAULT_TIMEOUT = 600.0  # s per run
DEFAULT_RUNNER = "mpcgen.sim.sweep:run_settings"
START_TIMEOUT = 300.0  # s for a simulation process to import everything
# Settings that are not Scenario fields: name -> what they set.
ALIASES = {
    "scenario": "preset of mpcgen sim --scenario (the base every other setting changes)",
    "dt": "MPC dt (Scenario.dt_mpc)",
    "solver": "embedded QP solver (exact | admm)",
    "mit_weights": "MIT's weights and alpha (mpcgen sim --mit-weights)",
    "push": "one push T:FX,FY,FZ:DURATION (mpcgen sim --push)",
    "push_t": "push start [s] on the gait clock",
    "push_force": "push magnitude [N]",
    "push_direction": "push direction [deg] in the floor plane, 0 = +x (world), 90 = +y",
    "push_duration": "push duration [s]",
}
NOT_SWEEPABLE = ("controller",)
# Scenario fields mpcgen sim has no flag for (reported beside the command).
NO_SIM_FLAG = ("name", "standup_time", "settle_time", "accel", "yaw_accel", "weights", "alpha", "f_max",
               "controller", "foot_friction", "dt_mpc", "payload_offset", "latency_compensation", "gait_settings")
METRIC_LABELS = {"velocity_error_abs_mean": "|v - command| [m/s]", "vx_error_mean": "|mean vx - vx cmd| [m/s]",
                 "height_error_mean": "|height error| [m]", "roll_max_deg": "max |roll| [deg]",
                 "pitch_max_deg": "max |pitch| [deg]", "solve_us_max": "max solve time [us]"}
TIMING_METRICS = ("solve_us_median", "solve_us_max", "wall_time_s", "real_time_factor")


class RunStatus(str, enum.Enum):
    OK = "ok"  #: the run finished (the robot may still have fallen: see ``fell``)
    FAILED = "failed"  #: the run raised, or its process died
    TIMEOUT = "timeout"  #: killed at the per-run timeout


class SpecError(ValueError):
    """A sweep spec that cannot be run (unknown option, bad range, ...)."""


def sweepable_names() -> list[str]:
    """Every name an axis or fixed option may use: Scenario's fields (so new fields are
    sweepable as soon as they exist) and :data:`ALIASES`."""
    fields = [f.name for f in dataclasses.fields(Scenario) if f.name not in NOT_SWEEPABLE]
    return sorted(set(fields) | set(ALIASES))


# spec ---------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """Axes (name -> values, in order) and fixed options; ``timeout`` s per run."""

    axes: dict[str, list]
    fixed: dict[str, Any]
    timeout: float = DEFAULT_TIMEOUT

    def points(self) -> list[dict]:
        """One settings dict per point of the axes' product (fixed options included),
        duplicates removed, in product order."""
        seen: set[str] = set()
        out = []
        for combo in itertools.product(*self.axes.values()):
            settings = {**self.fixed, **dict(zip(self.axes, combo))}
            rid = run_id(settings)
            if rid not in seen:
                seen.add(rid)
                out.append(settings)
        return out

    def to_json(self) -> dict:
        return {"axes": self.axes, "fixed": self.fixed, "timeout": self.timeout}


def _expand(name: str, values: Any) -> list:
    """A list as is; ``{start, stop, num}`` (linspace) or ``{start, stop, step}``, both
    ends included; a scalar as a one-value axis."""
    if isinstance(values, list):
        if not values:
            raise SpecError(f"axis {name!r} has no values")
        return values
    if not isinstance(values, dict):
        return [values]
    keys = set(values)
    try:
        start, stop = values["start"], values["stop"]
        if keys == {"start", "stop", "num"}:
            num = int(values["num"])
            if num < 1:
                raise SpecError(f"axis {name!r}: num must be >= 1")
            out = [start + (stop - start) * k / max(num - 1, 1) for k in range(num)]
        elif keys == {"start", "stop", "step"}:
            step = values["step"]
            if step == 0 or (stop - start) / step < 0:
                raise SpecError(f"axis {name!r}: step {step} does not go from {start} to {stop}")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            out = [start + k * step for k in range(n)]
        else:
            raise KeyError
    except (KeyError, TypeError) as exc:
        raise SpecError(f"axis {name!r}: a range is {{start, stop, num}} or {{start, stop, step}}, "
                        f"got {values!r}") from exc
    if all(isinstance(v, int) for v in (start, stop, values.get("step", 0))) and "num" not in values:
        return [int(v) for v in out]
    return [float(f"{v:.12g}") for v in out]


def spec_from_dict(data: dict) -> SweepSpec:
    """Validate and expand a parsed spec (``axes``, ``fixed``, ``timeout``)."""
    unknown = set(data) - {"axes", "fixed", "timeout", "description"}
    if unknown:
        raise SpecError(f"unknown top-level keys {sorted(unknown)} (expected axes, fixed, timeout, description)")
    axes_in, fixed = data.get("axes") or {}, dict(data.get("fixed") or {})
    allowed = set(sweepable_names())
    for name in [*axes_in, *fixed]:
        if name not in allowed:
            raise SpecError(f"unknown option {name!r}; sweepable: {', '.join(sorted(allowed))}")
    both = set(axes_in) & set(fixed)
    if both:
        raise SpecError(f"{sorted(both)} both an axis and fixed")
    axes = {name: [_coerce(name, v) for v in _expand(name, values)] for name, values in axes_in.items()}
    fixed = {name: _coerce(name, v) for name, v in fixed.items()}
    timeout = float(data.get("timeout", DEFAULT_TIMEOUT))
    if not timeout > 0:
        raise SpecError("timeout must be > 0")
    spec = SweepSpec(axes=axes, fixed=fixed, timeout=timeout)
    for settings in spec.points()[:1]:
        resolve(settings)  # fail early on values a Scenario cannot take
    return spec


def load_spec(path: str | Path) -> SweepSpec:
    """A sweep spec from a ``.toml`` or ``.json`` file."""
    path = Path(path)
    text = path.read_text()
    try:
        data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SpecError(f"{path}: {exc}") from exc
    return spec_from_dict(data)


# points -> scenarios -------------------------------------------------------------------
def _scenario_hints() -> dict[str, Any]:
    return typing.get_type_hints(Scenario)


def _coerce_hint(hint: Any, value: Any, name: str) -> Any:
    args = typing.get_args(hint)
    if value is None and type(None) in args:
        return None
    if typing.get_origin(hint) is tuple or any(typing.get_origin(a) is tuple for a in args):
        if not isinstance(value, (list, tuple)):
            raise SpecError(f"{name} must be a list, got {value!r}")
        return tuple(value) if name == "pushes" else tuple(float(v) for v in value)
    kinds = [hint] if not args else [a for a in args if a is not type(None)]
    for kind in (bool, int, float, str):
        if kind in kinds:
            if kind is int and not (isinstance(value, int) or float(value).is_integer()):
                raise SpecError(f"{name} must be an integer, got {value!r}")
            if kind is bool and not isinstance(value, bool):
                raise SpecError(f"{name} must be true or false, got {value!r}")
            return kind(value)
    return value


def _coerce(name: str, value: Any) -> Any:
    """``value`` as the type of setting ``name`` (so equal points hash equally)."""
    if name in ("dt", "push_t", "push_force", "push_direction", "push_duration"):
        return float(value)
    if name in ("scenario", "push", "solver"):
        return str(value)
    if name == "mit_weights":
        return _coerce_hint(bool, value, name)
    if name == "pushes":
        return [str(p) for p in value]
    try:
        return _coerce_hint(_scenario_hints()[name], value, name)
    except (TypeError, ValueError) as exc:
        raise SpecError(f"{name}: {exc}") from exc


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """What one point runs: the scenario and the embedded solver (None: the sim's)."""

    scenario: Scenario
    solver: SolverKind | None = None


def _push_of(settings: dict, scenario: Scenario) -> tuple[Push, ...]:
    base = scenario.pushes[0] if scenario.pushes else Push(t=0.5 * scenario.duration, force_w=(0.0, 0.0, 0.0),
                                                             duration=0.1)
    fx, fy, _ = base.force_w
    magnitude = math.hypot(fx, fy)
    direction = math.degrees(math.atan2(fy, fx)) if magnitude > 0 else 90.0
    magnitude = settings.get("push_force", magnitude)
    direction = math.radians(settings.get("push_direction", direction))
    force = tuple(round(v, 9) + 0.0 for v in (magnitude * math.cos(direction), magnitude * math.sin(direction),
                                                  base.force_w[2]))
    push = Push(t=settings.get("push_t", base.t), force_w=force, duration=settings.get("push_duration",
                                                                                         base.duration))
    return (push, *scenario.pushes[1:])


def _natural_speed(gait: str, robot: str) -> dict:
    """A gait given without a scenario: its name and natural speed (as mpcgen sim --gait)."""
    profile = gait_profile(gait)
    natural = profile.go1_natural_vx if robot == "go1" and profile.go1_natural_vx else profile.natural_vx
    return {"name": gait, "vx": natural, "vy": 0.0, "yaw_rate": 0.0}


def resolve(settings: dict) -> RunConfig:
    """The run a point describes: preset ``scenario`` (default trot; a ``gait`` without a
    scenario runs at its natural speed), then the settings applied over it the way
    mpcgen sim applies its options."""
    preset = settings.get("scenario", "trot")
    if preset not in SCENARIOS:
        raise SpecError(f"scenario {preset!r}: one of {', '.join(SCENARIOS)}")
    sc = SCENARIOS[preset]
    fields = {f.name for f in dataclasses.fields(Scenario)}
    changes = {k: v for k, v in settings.items() if k in fields}
    if "gait" in changes:
        changes["gait"] = gait_name(changes["gait"])
        if "scenario" not in settings:
            changes = {**_natural_speed(changes["gait"], changes.get("robot", sc.robot)), **changes}
    if "pushes" in changes:
        changes["pushes"] = tuple(Push.parse(p) for p in changes["pushes"])
    if "weights" in changes and changes["weights"] is not None:
        changes["weights"] = tuple(float(w) for w in changes["weights"])
    if "dt" in settings:
        changes["dt_mpc"] = settings["dt"]
    if settings.get("mit_weights"):
        changes["weights"], changes["alpha"] = MIT_WEIGHTS, MIT_ALPHA
    if "push" in settings:
        changes["pushes"] = (Push.parse(settings["push"]),)
    sc = sc.with_(**changes)
    if any(k in settings for k in ("push_t", "push_force", "push_direction", "push_duration")):
        sc = sc.with_(pushes=_push_of(settings, sc))
    solver = None
    if "solver" in settings:
        try:
            solver = SolverKind(settings["solver"])
        except ValueError as exc:
            raise SpecError(f"solver {settings['solver']!r}: one of {[s.value for s in SolverKind]}") from exc
    return RunConfig(scenario=sc, solver=solver)


def run_id(settings: dict) -> str:
    """16 hex digits of the SHA-256 of the point's settings (canonical JSON)."""
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _fmt(value: Any) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _push_text(p: Push) -> str:
    return f"{_fmt(p.t)}:{','.join(_fmt(f) for f in p.force_w)}:{_fmt(p.duration)}"


def sim_argv(settings: dict) -> tuple[list[str], list[str]]:
    """(``mpcgen sim`` options reproducing the point, settings no sim option expresses).
    Fields with no known flag are given as ``--field-name`` (the sim CLI's convention)."""
    cfg = resolve(settings)
    preset_name = settings.get("scenario", "trot")
    preset, sc = SCENARIOS[preset_name], cfg.scenario
    argv, notes = (["--scenario", preset_name] if "scenario" in settings or "gait" not in settings else []), []
    mit = sc.weights == tuple(MIT_WEIGHTS) and sc.alpha == MIT_ALPHA
    explicit = set(settings) | {"robot", "horizon"} | ({"dt_mpc"} if "dt" in settings else set())
    if any(k.startswith("push") for k in settings):
        explicit.add("pushes")
    for f in dataclasses.fields(Scenario):
        value, base = getattr(sc, f.name), getattr(preset, f.name)
        if (value == base and f.name not in explicit) or (f.name == "name" and "name" not in settings):
            continue
        if f.name == "pushes":
            if not value:
                notes.append("pushes=() (the preset's push removed)")
            for p in value:
                argv += ["--push", _push_text(p)]
        elif f.name in ("weights", "alpha") and mit:
            if "--mit-weights" not in argv:
                argv.append("--mit-weights")
        elif f.name in NO_SIM_FLAG:
            notes.append(f"{f.name}={value!r}")
        elif isinstance(value, bool):
            if value or base is not False:
                argv.append(f"--{'' if value else 'no-'}{f.name.replace('_', '-')}")
        else:
            argv += [f"--{f.name.replace('_', '-')}", _fmt(value)]
    if cfg.solver is not None:
        notes.append(f"solver={cfg.solver.value}")
    return argv, notes


def sim_command(settings: dict) -> str:
    """The ``mpcgen sim`` command line of a point (plus a comment for what it cannot say)."""
    argv, notes = sim_argv(settings)
    text = "mpcgen sim " + " ".join(argv)
    return text + (f"  # not sim options: {', '.join(notes)}" if notes else "")


# one run -------------------------------------------------------------------------------
def run_settings(settings: dict) -> dict:
    """Simulate one point and return its summary (in this process)."""
    cfg = resolve(settings)
    if cfg.solver is None:
        return summarize(simulate(cfg.scenario))

    def stage(spec):
        return MpcStage(dataclasses.replace(spec, solver=cfg.solver, factorization=None))

    return summarize(simulate(cfg.scenario, stage_factory=stage))


def _import_runner(runner: str) -> Callable[[dict], dict]:
    module, _, name = runner.partition(":")
    return getattr(importlib.import_module(module), name)


def serve(runner: str = DEFAULT_RUNNER) -> None:
    """The simulation process: one JSON request per stdin line, one reply per line on the
    original stdout (anything printed goes to stderr). ``runner`` ("module:function")
    maps a point's settings to its summary."""
    run = _import_runner(runner)
    proto = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    proto.write(json.dumps({"ready": os.getpid()}) + "\n")
    proto.flush()
    for line in sys.stdin:
        try:
            reply = {"summary": run(json.loads(line)["settings"])}
        except Exception:  # noqa: BLE001 - every failure of a run is a row, not a crash
            reply = {"error": traceback.format_exc(limit=8)}
        proto.write(json.dumps(reply) + "\n")
        proto.flush()


class _RunTimeout(Exception):
    pass


class _SimProcess:
    """A ``serve()`` child process; killed and replaced when a run times out or dies."""

    def __init__(self, runner: str) -> None:
        self.log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([sys.executable, "-c", f"from mpcgen.sim.sweep import serve; serve({runner!r})"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log)
        self._buf = b""
        t0 = time.perf_counter()
        try:
            self._read(time.monotonic() + START_TIMEOUT)  # the "ready" line
        except _RunTimeout as exc:
            self.kill()
            raise ChildProcessError(f"simulation process not ready after {START_TIMEOUT:g} s") from exc
        except ChildProcessError:
            self.kill()
            raise
        self.startup_s = time.perf_counter() - t0

    def _read(self, deadline: float) -> dict:
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise _RunTimeout
            ready, _, _ = select.select([fd], [], [], left)
            if ready:
                chunk = os.read(fd, 65536)
                if not chunk:
                    raise ChildProcessError(f"simulation process exited ({self.proc.wait()}): {self.stderr_tail()}")
                self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def request(self, settings: dict, timeout: float) -> dict:
        try:
            self.proc.stdin.write((json.dumps({"settings": settings}) + "\n").encode())
            self.proc.stdin.flush()
        except BrokenPipeError as exc:
            raise ChildProcessError(f"simulation process exited: {self.stderr_tail()}") from exc
        return self._read(time.monotonic() + timeout)

    def stderr_tail(self, n: int = 2000) -> str:
        self.log.seek(0, os.SEEK_END)
        size = self.log.tell()
        self.log.seek(max(0, size - n))
        return self.log.read().decode(errors="replace")

    def kill(self) -> None:
        self.proc.kill()
        self.proc.wait()
        self.log.close()


_LOCAL = threading.local()  # one simulation process per worker thread (and runner)


def _metrics(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if isinstance(v, (bool, int, float))}


def _drop_process() -> None:
    proc = getattr(_LOCAL, "proc", None)
    _LOCAL.proc = None
    if proc is not None:
        proc.kill()


def _process(runner: str) -> tuple[_SimProcess, float]:
    """This thread's simulation process for ``runner`` (and its start-up time, 0 if reused)."""
    if getattr(_LOCAL, "proc", None) is not None and _LOCAL.runner == runner:
        return _LOCAL.proc, 0.0
    _drop_process()
    _LOCAL.proc, _LOCAL.runner = _SimProcess(runner), runner
    return _LOCAL.proc, _LOCAL.proc.startup_s


def run_point(settings: dict, *, timeout: float, runner: str = DEFAULT_RUNNER) -> dict:
    """One row: run ``settings`` in this worker's simulation process (started on first
    use), killed after ``timeout`` s. Never raises for a failing run: the row says it.
    ``runner``: the function the process calls ("module:function", settings -> summary)."""
    t0 = time.perf_counter()
    status, error, summary, startup = RunStatus.OK, "", {}, 0.0
    try:
        proc, startup = _process(runner)
        reply = proc.request(settings, timeout)
        if "error" in reply:
            status, error = RunStatus.FAILED, reply["error"]
        else:
            summary = reply["summary"]
    except _RunTimeout:
        status, error = RunStatus.TIMEOUT, f"no result after {timeout:g} s (run killed)"
        _drop_process()
    except (ChildProcessError, OSError, ValueError) as exc:
        status, error = RunStatus.FAILED, f"{type(exc).__name__}: {exc}"
        _drop_process()
    metrics = {**_metrics(summary), "process_start_s": startup}
    return _row(settings, status=status, error=error, metrics=metrics, wall=time.perf_counter() - t0)


def _cell(value: Any) -> Any:
    """A setting as stored in its column (lists and tables as JSON)."""
    return value if isinstance(value, (bool, int, float, str)) else json.dumps(value)


def _row(settings: dict, *, status: RunStatus, error: str, metrics: dict, wall: float) -> dict:
    row: dict[str, Any] = {"run_id": run_id(settings)}
    for k, v in settings.items():
        row[k] = _cell(v)
    row.update({"status": status.value, "error": error})
    for k, v in metrics.items():
        row[k if k not in row else f"metric_{k}"] = v
    row.update({"run_wall_s": wall, "settings": json.dumps(settings, sort_keys=True)})
    return row


# results folder ------------------------------------------------------------------------
class _PartWriter:
    """Rows to ``part-*.parquet`` files, one per batch (``flush_seconds`` or 64 rows),
    each written under a temporary name and renamed."""

    def __init__(self, folder: Path, *, flush_seconds: float) -> None:
        self.folder, self.flush_seconds = folder, flush_seconds
        self.rows: list[dict] = []
        self.last = time.monotonic()
        self.seq = 0

    def add(self, row: dict) -> None:
        self.rows.append(row)
        if len(self.rows) >= 64 or time.monotonic() - self.last >= self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.last = time.monotonic()
        if not self.rows:
            return
        names = list(dict.fromkeys(k for r in self.rows for k in r))
        table = pa.table({k: [r.get(k) for r in self.rows] for k in names})
        path = self.folder / f"part-{int(time.time() * 1000):013d}-{os.getpid()}-{self.seq:05d}.parquet"
        tmp = path.with_name("." + path.name + ".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        self.seq += 1
        self.rows = []


def load_table(folder: str | Path):
    """Every row of a results folder as one ``pyarrow.Table`` (the last row of a run id
    wins; columns missing from a part are null)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = sorted(Path(folder).glob("part-*.parquet"))
    if not parts:
        return pa.table({"run_id": pa.array([], pa.string())})
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="permissive")
    ids = table.column("run_id").to_pylist()
    last = {rid: i for i, rid in enumerate(ids)}
    return table if len(last) == len(ids) else table.take(pa.array(sorted(last.values())))


def load_rows(folder: str | Path) -> list[dict]:
    """The rows of a results folder as dicts (see :func:`load_table`)."""
    return load_table(folder).to_pylist()


# the sweep -----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class SweepResult:
    folder: Path
    total: int  # points in the spec
    skipped: int  # already in the folder (resume)
    ran: int  # rows written by this call
    failed: int  # of those, failed or timed out
    wall_s: float


class _Progress:
    """One status line on stderr: done / failed / remaining, rate and time left."""

    def __init__(self, *, total: int, enabled: bool) -> None:
        self.total, self.enabled = total, enabled
        self.done = self.failed = 0
        self.t0 = time.monotonic()
        self.last_print = 0.0
        self.tty = sys.stderr.isatty()

    def update(self, status: RunStatus) -> None:
        self.done += 1
        self.failed += status is not RunStatus.OK
        now = time.monotonic()
        if self.enabled and (self.tty or now - self.last_print >= 10.0 or self.done == self.total):
            self.last_print = now
            elapsed = now - self.t0
            left = self.total - self.done
            eta = elapsed / self.done * left
            width = 30
            bar = "#" * int(width * self.done / max(self.total, 1))
            print(f"sweep [{bar:<{width}}] {self.done}/{self.total} done, {self.failed} failed, {left} remaining, "
                  f"{60 * self.done / max(elapsed, 1e-9):.1f} runs/min, ETA {_hms(eta)}",
                  end="\r" if self.tty and left else "\n", file=sys.stderr, flush=True)


def _hms(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}h{s // 60 % 60:02d}m{s % 60:02d}s" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def _client(scheduler: str | None, workers: int | None):
    """A distributed Client: to ``scheduler`` or a new LocalCluster (one single-thread
    worker process per core, or ``workers``)."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _prepare_folder(spec: SweepSpec, folder: Path, *, resume: bool) -> set[str]:
    """Run ids already in ``folder`` (resume), after checking it may be written."""
    folder.mkdir(parents=True, exist_ok=True)
    existing = {r for r in load_table(folder).column("run_id").to_pylist()}
    if existing and not resume:
        raise SpecError(f"{folder} already holds {len(existing)} rows: --resume to complete it, or another --out")
    meta = {"spec": spec.to_json(), "points": spec.points(), "created": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                                       time.gmtime())}
    tmp = folder / ".sweep.json.tmp"
    tmp.write_text(json.dumps(meta, indent=1))
    os.replace(tmp, folder / "sweep.json")
    return existing


def run_sweep(spec: SweepSpec, folder: str | Path, *, scheduler: str | None = None, workers: int | None = None,
              resume: bool = False, timeout: float | None = None, max_runs: int | None = None,
              flush_seconds: float = 10.0, progress: bool = True,
              on_row: Callable[[dict], None] | None = None, runner: str = DEFAULT_RUNNER) -> SweepResult:
    """Run the points of ``spec`` missing from ``folder`` on Dask, streaming rows to it.
    ``max_runs`` stops after that many new rows (a budget; resume continues); ``on_row``
    sees each row as it is written; ``runner`` ("module:function", settings -> summary,
    importable on the workers) replaces :func:`run_settings`."""
    from distributed import as_completed

    folder = Path(folder)
    t0 = time.monotonic()
    done = _prepare_folder(spec, folder, resume=resume)
    points = spec.points()
    todo = [p for p in points if run_id(p) not in done]
    if max_runs is not None:
        todo = todo[:max_runs]
    timeout = timeout or spec.timeout
    writer = _PartWriter(folder, flush_seconds=flush_seconds)
    bar = _Progress(total=len(todo), enabled=progress)
    failed = 0
    client, cluster = (None, None) if not todo else _client(scheduler, workers)
    try:
        futures = {client.submit(run_point, p, timeout=timeout, runner=runner, pure=False): p for p in todo}
        for fut in as_completed(futures) if futures else ():
            try:
                row = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker is a failed row
                row = _row(futures[fut], status=RunStatus.FAILED, error=f"{type(exc).__name__}: {exc}",
                           metrics={}, wall=float("nan"))
            writer.add(row)
            status = RunStatus(row["status"])
            failed += status is not RunStatus.OK
            bar.update(status)
            if on_row is not None:
                on_row(row)
    finally:
        writer.flush()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    skipped = sum(run_id(p) in done for p in points)
    return SweepResult(folder=folder, total=len(points), skipped=skipped, ran=len(todo), failed=failed,
                       wall_s=time.monotonic() - t0)


# maps and summary ----------------------------------------------------------------------
def _axes_of(folder: Path) -> dict[str, list]:
    meta = json.loads((folder / "sweep.json").read_text())
    return {name: [_cell(v) for v in values] for name, values in meta["spec"]["axes"].items()}


def _succeeded(row: dict) -> bool:
    return row.get("status") == RunStatus.OK.value and row.get("fell") is False


def _cell_stats(rows: Sequence[dict], x: str, y: str, xs: list, ys: list, metric: str):
    import numpy as np

    success = np.full((len(ys), len(xs)), np.nan)
    error = np.full((len(ys), len(xs)), np.nan)
    count = np.zeros((len(ys), len(xs)), dtype=int)
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            cell = [r for r in rows if r.get(x) == xv and r.get(y) == yv]
            count[j, i] = len(cell)
            if cell:
                success[j, i] = np.mean([_succeeded(r) for r in cell])
                vals = [r.get(metric) for r in cell if _succeeded(r)]
                vals = [v for v in vals if v is not None and math.isfinite(v)]
                error[j, i] = np.mean(vals) if vals else np.nan
    return success, error, count


def plot_maps(folder: str | Path, *, x: str, y: str, metric: str = "velocity_error_abs_mean",
              path: str | Path | None = None) -> Path:
    """Heat maps of the success rate (ok and not fallen) and the mean ``metric`` of the
    successful runs over the (``x``, ``y``) grid, every other axis aggregated; a PNG (default
    ``RESULTS/sweep_<x>_<y>.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    axes = _axes_of(folder)
    for name in (x, y):
        if name not in axes:
            raise SpecError(f"{name!r} is not an axis of this sweep ({', '.join(axes)})")
    rows = load_rows(folder)
    xs, ys = sorted(set(axes[x])), sorted(set(axes[y]))
    success, error, count = _cell_stats(rows, x, y, xs, ys, metric)
    others = [a for a in axes if a not in (x, y)]
    fig, panels = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    label = METRIC_LABELS.get(metric, metric)
    for ax, data, title, cmap, fmt in ((panels[0], 100 * success, "success rate [%] (finished, no fall)", "RdYlGn",
                                        "{:.0f}"),
                                       (panels[1], error, f"mean {label}, runs that did not fall", "viridis",
                                        "{:.3g}")):
        im = ax.imshow(data, origin="lower", cmap=cmap, aspect="auto",
                       vmin=0 if "success" in title else None, vmax=100 if "success" in title else None)
        ax.set_xticks(range(len(xs)), [f"{v:g}" if isinstance(v, float) else str(v) for v in xs])
        ax.set_yticks(range(len(ys)), [f"{v:g}" if isinstance(v, float) else str(v) for v in ys])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(title)
        for (j, i), v in _enumerate2(data):
            if math.isfinite(v):
                ax.text(i, j, fmt.format(v), ha="center", va="center", fontsize=8, color="black")
        fig.colorbar(im, ax=ax)
    fig.suptitle(f"{len(rows)} runs; {int(count.max()) if count.size else 0} per cell"
                 + (f" (aggregated over {', '.join(others)})" if others else ""))
    out = Path(path) if path else folder / f"sweep_{x}_{y}.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _enumerate2(data) -> Iterable:
    for j in range(data.shape[0]):
        for i in range(data.shape[1]):
            yield (j, i), float(data[j, i])


def _badness(row: dict, metric: str) -> tuple:
    status = row.get("status")
    value = row.get(metric)
    return (status != RunStatus.OK.value, bool(row.get("fell")),
            value if value is not None and math.isfinite(value) else -1.0)


def summary_markdown(folder: str | Path, *, metric: str = "velocity_error_abs_mean", worst: int = 10) -> str:
    """A one-page summary: counts, the axis values with failures, the worst runs and the
    ``mpcgen sim`` command reproducing each."""
    folder = Path(folder)
    axes = _axes_of(folder)
    rows = load_rows(folder)
    n = len(rows)
    by_status = {s.value: sum(r.get("status") == s.value for r in rows) for s in RunStatus}
    fell = sum(bool(r.get("fell")) for r in rows)
    ok = sum(_succeeded(r) for r in rows)
    lines = [f"# Sweep summary: {folder.name}", "",
             f"{n} runs: {ok} succeeded ({100 * ok / max(n, 1):.0f} %), {fell} fell, "
             f"{by_status['failed']} failed, {by_status['timeout']} timed out.", "",
             "## Axis values with failures", "", "| axis | value | runs | success | fell | failed / timeout |",
             "|---|---|---|---|---|---|"]
    any_bad = False
    for name, values in axes.items():
        for v in values:
            cell = [r for r in rows if r.get(name) == v]
            bad = [r for r in cell if not _succeeded(r)]
            if cell and bad:
                any_bad = True
                errs = sum(r.get("status") != RunStatus.OK.value for r in cell)
                lines.append(f"| {name} | {v} | {len(cell)} | {100 * (len(cell) - len(bad)) / len(cell):.0f} % | "
                             f"{sum(bool(r.get('fell')) for r in cell)} | {errs} |")
    if not any_bad:
        lines.append("| (none) | | | | | |")
    lines += ["", f"## Worst runs (errors, falls, then largest {metric})", ""]
    for r in sorted(rows, key=lambda r: _badness(r, metric), reverse=True)[:worst]:
        point = json.loads(r["settings"])
        what = r["status"] if r["status"] != RunStatus.OK.value else ("fell" if r.get("fell") else "ok")
        value = r.get(metric)
        lines.append(f"- `{r['run_id']}` {what}, {metric} = {value if value is not None else 'n/a'}; "
                     + ", ".join(f"{k} = {point[k]}" for k in axes if k in point))
        if r.get("error"):
            lines.append(f"  error: `{r['error'].strip().splitlines()[-1][:200]}`")
        lines.append(f"  `{sim_command(point)}`")
    return "\n".join(lines) + "\n"


def write_summary(folder: str | Path, *, metric: str = "velocity_error_abs_mean", path: str | Path | None = None,
                  worst: int = 10) -> Path:
    """:func:`summary_markdown` to ``path`` (default ``RESULTS/summary.md``)."""
    out = Path(path) if path else Path(folder) / "summary.md"
    out.write_text(summary_markdown(folder, metric=metric, worst=worst))
    return out
