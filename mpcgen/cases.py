"""MPC cases: the JSON case schema of ``mpcgen solve`` (README), its validation, packing
into the runtime parameter vector, and random cases for tests and benchmarks."""
from __future__ import annotations

import dataclasses
import enum
import json
import math
from typing import Any, BinaryIO, Iterator, Mapping

import ijson

import numpy as np

from .gait import GAITS
from .problem import MIT_DT, MIT_HORIZON, Discretization, FeetMode, ProblemSpec

SCALAR_FIELDS = ("mass", "mu", "f_max", "gravity", "alpha")


class CaseError(ValueError):
    """A case with a missing, malformed or out-of-range field."""


@dataclasses.dataclass(frozen=True)
class Case:
    """One validated MPC case (arrays as numpy, shapes in comments)."""

    horizon: int
    dt: float
    discretization: Discretization
    values: dict[str, np.ndarray]  # parameter name -> array, ProblemSpec.layout shapes

    @property
    def key(self) -> tuple[int, float, str, str]:
        feet = FeetMode.PER_STEP if self.values["feet"].ndim == 3 else FeetMode.FIXED
        return (self.horizon, self.dt, self.discretization.value, feet.value)

    def spec(self, name: str | None = None) -> ProblemSpec:
        feet = FeetMode(self.key[3])
        disc = "z" if self.discretization is Discretization.ZOH else "e"
        default = f"case_n{self.horizon}_{disc}" + ("_ps" if feet is FeetMode.PER_STEP else "")
        return ProblemSpec(name=name or default, horizon=self.horizon, dt=self.dt,
                           discretization=self.discretization, feet=feet)

    def params(self, spec: ProblemSpec) -> np.ndarray:
        vals = dict(self.values)
        vals["dt"] = np.array([self.dt])
        return spec.layout.pack(vals)


#: How far from 1 a quaternion's norm may be; within it the quaternion is normalised,
#: beyond it the case is rejected (the C solver's own check uses the same 1e-2).
QUATERNION_NORM_TOL = 1e-2


def _numbers(value: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape``, read strictly: JSON numbers only (no
    strings, booleans or nulls), nested lists of exactly that shape. Iterative, so input
    nested deeper than ``shape`` costs nothing and raises no RecursionError."""
    flat: list[float] = []
    stack: list[tuple[Any, int, str]] = [(value, 0, "")]
    while stack:
        v, depth, where = stack.pop()
        if depth == len(shape):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                kind = "nested list" if isinstance(v, list) else type(v).__name__
                raise CaseError(f"'{name}'{where}: expected a number, got a {kind}"
                                + (f" (expected shape {list(shape)})" if isinstance(v, list) else ""))
            try:
                flat.append(float(v))
            except OverflowError:  # an integer beyond the double range
                raise CaseError(f"'{name}'{where}: not a finite number") from None
            continue
        if not isinstance(v, list):
            got = "a number" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"a {type(v).__name__}"
            raise CaseError(f"'{name}'{where}: expected a list of {shape[depth]}, got {got} "
                            f"(expected shape {list(shape)})")
        if len(v) != shape[depth]:
            raise CaseError(f"'{name}'{where}: {len(v)} entries, expected {shape[depth]} "
                            f"(expected shape {list(shape)})")
        stack.extend((item, depth + 1, f"{where}[{i}]") for i, item in reversed(list(enumerate(v))))
    a = np.array(flat, dtype=float).reshape(shape)
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise CaseError(f"'{name}'{''.join(f'[{i}]' for i in bad)}: not a finite number")
    return a


def _array(d: Mapping[str, Any], name: str, shape: tuple[int, ...]) -> np.ndarray:
    if name not in d:
        raise CaseError(f"'{name}': missing")
    return _numbers(d[name], name, shape)


def _feet_shape(value: Any, n: int) -> tuple[int, ...]:
    """(4, 3), or (N, 4, 3) when the feet are given per step (a list of lists of lists)."""
    per_step = isinstance(value, list) and bool(value) and isinstance(value[0], list) and bool(value[0]) \
        and isinstance(value[0][0], list)
    return (n, 4, 3) if per_step else (4, 3)


def _positive_scalars(d: Mapping[str, Any]) -> dict[str, np.ndarray]:
    v: dict[str, np.ndarray] = {}
    for name in SCALAR_FIELDS:
        v[name] = _array(d, name, ()).reshape(1)
        if not v[name][0] > 0:
            raise CaseError(f"'{name}': must be positive, got {v[name][0]}")
    return v


def _inertia(d: Mapping[str, Any]) -> np.ndarray:
    inertia = _array(d, "inertia", (3, 3))
    if not np.allclose(inertia, inertia.T, rtol=1e-9, atol=1e-12):
        raise CaseError("'inertia': not symmetric")
    if np.linalg.eigvalsh(inertia).min() <= 0:
        raise CaseError("'inertia': not positive definite")
    return inertia


def _quaternion(d: Mapping[str, Any]) -> np.ndarray:
    q = _array(d, "quaternion", (4,))
    norm = float(np.linalg.norm(q))
    if not abs(norm - 1.0) <= QUATERNION_NORM_TOL:
        raise CaseError(f"'quaternion': norm {norm:.6g} is not 1 (within {QUATERNION_NORM_TOL:g})")
    return q / norm


def _horizon(d: Mapping[str, Any]) -> int:
    n = d.get("horizon")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise CaseError(f"'horizon': must be a positive integer, got {n!r}")
    return n


def parse_case(d: Mapping[str, Any]) -> Case:
    """Validate one case dict (unknown extra fields are ignored).

    Numbers must be JSON numbers (strings and booleans are rejected everywhere); a
    quaternion whose norm is within :data:`QUATERNION_NORM_TOL` of 1 is normalised."""
    if not isinstance(d, Mapping):
        raise CaseError(f"case is a {type(d).__name__}, expected an object")
    n = _horizon(d)
    dt = float(_array(d, "dt", ()))
    if not dt > 0:
        raise CaseError(f"'dt': must be positive, got {dt}")
    disc_raw = d.get("discretization", "zoh")
    if disc_raw not in [m.value for m in Discretization]:
        raise CaseError(f"'discretization': must be 'zoh' or 'euler', got {disc_raw!r}")
    v = _positive_scalars(d)
    v["inertia"] = _inertia(d)
    weights = _array(d, "weights", (12,))
    if weights.min() < 0:
        raise CaseError("'weights': must be non-negative")
    v["weights"] = weights
    for name in ("position", "velocity", "angular_velocity"):
        v[name] = _array(d, name, (3,))
    v["quaternion"] = _quaternion(d)
    v["feet"] = _array(d, "feet", _feet_shape(d.get("feet"), n))
    v["reference"] = _array(d, "reference", (n, 12))
    c = _array(d, "contacts", (n, 4))
    if not np.all((c == 0) | (c == 1)):
        raise CaseError("'contacts': entries must be 0 or 1")
    v["contacts"] = c
    return Case(horizon=n, dt=dt, discretization=Discretization(disc_raw), values=v)


def field_of_offset(spec: ProblemSpec, offset: int) -> str:
    """The parameter (with its index) at ``offset`` of ``spec``'s parameter vector,
    e.g. "'position'[2]"; "" for an offset outside it."""
    for name, (off, shape) in spec.layout.offsets().items():
        size = int(np.prod(shape))
        if off <= offset < off + size:
            idx = np.unravel_index(offset - off, shape) if shape != (1,) else ()
            return f"'{name}'" + "".join(f"[{i}]" for i in idx)
    return ""


def largest_field(case: Case) -> str:
    """The case's entry of largest magnitude, e.g. "'position'[0] = 1e+308" (what to
    name when the solver rejects data that overflowed without pointing at a parameter)."""
    best, text = -1.0, ""
    for name, a in case.values.items():
        if name == "contacts":
            continue
        idx = np.unravel_index(int(np.argmax(np.abs(a))), a.shape)
        if abs(float(a[idx])) > best:
            best = abs(float(a[idx]))
            text = f"'{name}'" + "".join(f"[{i}]" for i in idx) + f" = {float(a[idx]):.6g}"
    return text


def case_to_json(case: Case) -> dict[str, Any]:
    """The schema form of a case (lists, not arrays)."""
    out: dict[str, Any] = {"horizon": case.horizon, "dt": case.dt, "discretization": case.discretization.value}
    for name, a in case.values.items():
        out[name] = a.tolist() if name not in SCALAR_FIELDS else float(a[0])
    return out


# --------------------------------------------------------------------------- random
def quat_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of Z-Y-X Euler angles."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])


RANDOM_KINDS = ("standing", "trotting", "bounding", "pronking", "galloping", "random", "flight")


def random_case(rng: np.random.Generator, *, horizon: int = MIT_HORIZON, dt: float = MIT_DT, kind: str | None = None,
                discretization: str = "zoh", per_step_feet: bool = False, mit: bool = False) -> Case:
    """A random but plausible Mini Cheetah case.

    ``kind`` picks the contact table (a named gait at a random phase, random contacts, or
    ``flight``: random contacts with at least one step of all feet in swing); ``mit``
    keeps MIT's robot and cost numbers instead of drawing mu, f_max and the rest.
    """
    kind = kind or str(rng.choice(RANDOM_KINDS))
    n = horizon
    if kind in GAITS:
        contacts = GAITS[kind].table(n, int(rng.integers(10)))
    elif kind == "standing":
        contacts = np.ones((n, 4), dtype=int)
    else:
        contacts = (rng.random((n, 4)) < 0.6).astype(int)
        if kind == "flight":
            contacts[rng.integers(n)] = 0
    yaw = float(rng.uniform(-math.pi, math.pi))
    roll, pitch = rng.normal(0, 0.08, 2)
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    hips_b = np.array([[0.19, -0.11, 0], [0.19, 0.11, 0], [-0.19, -0.11, 0], [-0.19, 0.11, 0]])
    height = 0.29 + rng.normal(0, 0.02)

    def feet_sample() -> np.ndarray:
        f = hips_b + rng.normal(0, 0.03, (4, 3))
        f[:, 2] = -height + rng.normal(0, 0.01, 4)
        return f @ rz.T

    feet = np.stack([feet_sample() for _ in range(n)]) if per_step_feet else feet_sample()
    v_cmd_b = np.array([rng.uniform(-1.5, 2.0), rng.uniform(-0.5, 0.5), 0.0])
    v_w = rz @ v_cmd_b
    yaw_rate = float(rng.uniform(-1.5, 1.5))
    pos = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), height])
    ref = np.zeros((n, 12))
    start = pos[:2] + rng.normal(0, 0.03, 2)
    for i in range(n):
        ref[i, 0:3] = [0.0, 0.0, yaw + (i + 1) * dt * yaw_rate]
        ref[i, 3:5] = start + (i + 1) * dt * v_w[:2]
        ref[i, 5] = 0.29
        ref[i, 8] = yaw_rate
        ref[i, 9:11] = v_w[:2]
    if kind == "standing":
        ref[:, 3:5] = start
        ref[:, 8:11] = 0
    vel = v_w + rng.normal(0, 0.2, 3)
    omega = np.array([0, 0, yaw_rate]) + rng.normal(0, 0.3, 3)
    if mit:
        mass, inertia, mu, f_max = 9.0, np.diag([0.07, 0.26, 0.242]), 0.4, 120.0
        weights = np.array([0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1])
        alpha, gravity = 4e-5, 9.81
    else:
        mass = float(rng.uniform(8, 14))
        inertia = np.diag(rng.uniform([0.05, 0.2, 0.2], [0.15, 0.45, 0.45]))
        mu, f_max = float(rng.uniform(0.2, 1.0)), float(rng.uniform(50, 250))
        weights = np.array([0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1]) * rng.uniform(0.5, 2.0, 12)
        alpha, gravity = float(10 ** rng.uniform(-5.5, -4)), 9.81
    values = {
        "position": pos, "velocity": vel, "quaternion": quat_from_rpy(roll, pitch, yaw),
        "angular_velocity": omega, "feet": feet, "reference": ref, "contacts": contacts.astype(float),
        "mass": np.array([mass]), "inertia": inertia, "mu": np.array([mu]), "f_max": np.array([f_max]),
        "weights": weights, "alpha": np.array([alpha]), "gravity": np.array([gravity]),
    }
    return Case(horizon=n, dt=dt, discretization=Discretization(discretization), values=values)


# --------------------------------------------------------------------------- case files
class CaseFileError(ValueError):
    """A case file that cannot be read as a whole (not JSON, not a case or array of cases)."""


class CaseFormat(str, enum.Enum):
    """How a case file is laid out."""

    AUTO = "auto"  #: JSON Lines for a .jsonl / .ndjson name, else JSON
    JSON = "json"  #: one case, an array of cases, or an object whose 'cases' is such an array
    JSONL = "jsonl"  #: JSON Lines: one case per line


def _build_value(first: tuple[str, Any], events: Iterator[tuple[str, Any]]) -> Any:
    """The value that starts with event ``first`` (ijson basic events), built iteratively."""
    ev, val = first
    if ev not in ("start_map", "start_array"):
        return val
    builder = ijson.ObjectBuilder()
    builder.event(ev, val)
    depth = 1
    for ev, val in events:
        builder.event(ev, val)
        depth += ev in ("start_map", "start_array")
        depth -= ev in ("end_map", "end_array")
        if depth == 0:
            return builder.value
    raise CaseFileError("unexpected end of the JSON text")


def _array_items(events: Iterator[tuple[str, Any]]) -> Iterator[Any]:
    for ev, val in events:
        if ev == "end_array":
            return
        yield _build_value((ev, val), events)
    raise CaseFileError("unexpected end of the JSON text")


def _top_object(events: Iterator[tuple[str, Any]]) -> Iterator[Any]:
    """Cases of a top-level object: its 'cases' array streamed, or the object itself."""
    rest: dict[str, Any] = {}
    found = False
    for ev, key in events:
        if ev == "end_map":
            break
        first = next(events)
        if key == "cases" and first[0] == "start_array":
            found = True
            yield from _array_items(events)
        elif key == "cases":
            raise CaseFileError("'cases' must be an array of cases")
        elif not found:
            rest[key] = _build_value(first, events)
        else:
            _build_value(first, events)
    if not found:
        yield rest


def _json_cases(stream: BinaryIO, backend: Any) -> Iterator[Any]:
    events = iter(backend.basic_parse(stream, use_float=True))
    first = next(events, None)
    if first is None:
        raise CaseFileError("empty file")
    if first[0] == "start_array":
        yield from _array_items(events)
    elif first[0] == "start_map":
        yield from _top_object(events)
    else:
        yield first[1]  # a lone number or string: one (invalid) case
    for _ in events:  # trailing text is an error of the parser
        pass


def _jsonl_cases(stream: BinaryIO) -> Iterator[Any]:
    """One case per non-blank line; a line that is not JSON becomes that case's error."""
    for lineno, line in enumerate(stream, 1):
        if not line.strip():
            continue
        try:
            yield json.loads(line)
        except json.JSONDecodeError as exc:
            yield CaseError(f"line {lineno} is not JSON: {exc.msg} at column {exc.colno}")
        except (RecursionError, UnicodeDecodeError) as exc:
            yield CaseError(f"line {lineno} cannot be read: {type(exc).__name__}")


def _streamed_json(stream: BinaryIO) -> Iterator[Any]:
    """:func:`_json_cases` with ijson's C parser (yajl), which cannot hold integers beyond
    64 bits: on such a number a seekable file is read again by ijson's Python parser
    (10x slower), skipping the cases already given."""
    done, backend = 0, ijson
    while True:
        try:
            for i, case in enumerate(_json_cases(stream, backend)):
                if i >= done:
                    done += 1
                    yield case
            return
        except ijson.JSONError as exc:
            if "integer overflow" not in str(exc) or backend is not ijson or not stream.seekable():
                raise
            stream.seek(0)
            backend = ijson.get_backend("python")


def iter_case_stream(stream: BinaryIO, *, fmt: CaseFormat = CaseFormat.JSON, name: str = "input") -> Iterator[Any]:
    """The raw cases of a binary stream, one at a time (memory: one case, not the file).

    Yields each case as parsed JSON (or a :class:`CaseError` for a JSON Lines line that
    is not JSON); raises :class:`CaseFileError` when the JSON text itself is broken."""
    gen = _jsonl_cases(stream) if CaseFormat(fmt) is CaseFormat.JSONL else _streamed_json(stream)
    try:
        yield from gen
    except ijson.JSONError as exc:
        msg = " ".join(str(exc).split())
        raise CaseFileError(f"{name} is not JSON: {msg}") from None
    except UnicodeDecodeError as exc:
        raise CaseFileError(f"{name} is not JSON: not UTF-8 text ({exc.reason})") from None


def case_format(path: str, fmt: CaseFormat | str = CaseFormat.AUTO) -> CaseFormat:
    """``fmt``, with AUTO resolved from the file name."""
    fmt = CaseFormat(fmt)
    if fmt is CaseFormat.AUTO:
        return CaseFormat.JSONL if str(path).endswith((".jsonl", ".ndjson")) else CaseFormat.JSON
    return fmt
