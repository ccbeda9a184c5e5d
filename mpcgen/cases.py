"""MPC cases: the JSON case schema of ``mpcgen solve`` (README), its validation, packing
into the runtime parameter vector, and random cases for tests and benchmarks."""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping

import numpy as np

from .gait import GAITS
from .problem import Discretization, FeetMode, ProblemSpec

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


def _array(d: Mapping[str, Any], name: str, shape: tuple[int, ...]) -> np.ndarray:
    if name not in d:
        raise CaseError(f"'{name}': missing")
    try:
        a = np.asarray(d[name], dtype=float)
    except (TypeError, ValueError) as exc:
        raise CaseError(f"'{name}': not numeric ({exc})") from None
    if a.shape != shape:
        raise CaseError(f"'{name}': shape {list(a.shape)}, expected {list(shape)}")
    if not np.all(np.isfinite(a)):
        raise CaseError(f"'{name}': contains a non-finite value")
    return a


def parse_case(d: Mapping[str, Any]) -> Case:
    """Validate one case dict (unknown extra fields are ignored)."""
    if not isinstance(d, Mapping):
        raise CaseError(f"case is a {type(d).__name__}, expected an object")
    n = d.get("horizon")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise CaseError(f"'horizon': must be a positive integer, got {n!r}")
    dt = _array(d, "dt", ())
    if not dt > 0:
        raise CaseError(f"'dt': must be positive, got {float(dt)}")
    try:
        disc = Discretization(d.get("discretization", "zoh"))
    except ValueError:
        raise CaseError(f"'discretization': must be 'zoh' or 'euler', got {d.get('discretization')!r}") from None
    v: dict[str, np.ndarray] = {}
    for name in SCALAR_FIELDS:
        v[name] = _array(d, name, ()).reshape(1)
    for name in ("mass", "mu", "f_max", "gravity"):
        if not v[name][0] > 0:
            raise CaseError(f"'{name}': must be positive, got {v[name][0]}")
    if not v["alpha"][0] > 0:
        raise CaseError(f"'alpha': must be positive, got {v['alpha'][0]}")
    inertia = _array(d, "inertia", (3, 3))
    if not np.allclose(inertia, inertia.T, rtol=1e-9, atol=1e-12):
        raise CaseError("'inertia': not symmetric")
    if np.linalg.eigvalsh(inertia).min() <= 0:
        raise CaseError("'inertia': not positive definite")
    v["inertia"] = inertia
    weights = _array(d, "weights", (12,))
    if weights.min() < 0:
        raise CaseError("'weights': must be non-negative")
    v["weights"] = weights
    for name in ("position", "velocity", "angular_velocity"):
        v[name] = _array(d, name, (3,))
    q = _array(d, "quaternion", (4,))
    if abs(np.linalg.norm(q) - 1.0) > 1e-2:
        raise CaseError(f"'quaternion': norm {np.linalg.norm(q):.6g} is not 1")
    v["quaternion"] = q
    feet = np.asarray(d.get("feet"), dtype=float) if "feet" in d else None
    if feet is not None and feet.ndim == 3:
        v["feet"] = _array(d, "feet", (n, 4, 3))
    else:
        v["feet"] = _array(d, "feet", (4, 3))
    v["reference"] = _array(d, "reference", (n, 12))
    c = _array(d, "contacts", (n, 4))
    if not np.all((c == 0) | (c == 1)):
        raise CaseError("'contacts': entries must be 0 or 1")
    v["contacts"] = c
    return Case(horizon=n, dt=float(dt), discretization=disc, values=v)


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


def random_case(rng: np.random.Generator, *, horizon: int = 10, dt: float = 0.026, kind: str | None = None,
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
