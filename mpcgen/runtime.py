"""Python binding of the C runtime (runtime/) over one generated problem, via ctypes.

    rt = Runtime(spec)                    # generates + builds problem and runtime (cached)
    rt.set_state(p, v, q_wxyz, w_world); rt.set_feet(feet_4x3)
    rt.set_gait("trotting"); rt.set_command(vx=1.0, height=0.29)
    status = rt.solve(); f = rt.forces()  # 4 x 3, world frame
"""
from __future__ import annotations

import ctypes
import dataclasses
from pathlib import Path
from typing import Sequence

import numpy as np

from . import build
from .problem import ProblemSpec
from .status import check_struct_sizes, status_name

_DP = ctypes.POINTER(ctypes.c_double)
_IP = ctypes.POINTER(ctypes.c_int)

GAIT_IDS = {"trotting": 0, "trot_running": 1, "bounding": 2, "pronking": 3, "pacing": 4, "galloping": 5,
            "walking": 6, "standing": 7}
ERRORS = {-1: "null pointer", -2: "non-finite value", -3: "out of range", -4: "state and feet not set",
          -5: "wrong size for this problem"}
RUNTIME_SOURCES = ("mpc_runtime.c", "mpc_gait.c", "mpc_reference.c", "mpc_clock_posix.c")


def runtime_dir() -> Path:
    """The C runtime sources (runtime/ of the source tree)."""
    return Path(__file__).resolve().parents[1] / "runtime"


class RuntimeError_(ValueError):
    """A setter rejected its input (the previous valid data is kept)."""


class _Info(ctypes.Structure):
    _fields_ = [("status", ctypes.c_int), ("iterations", ctypes.c_int), ("n_stance", ctypes.c_int),
                ("n_active", ctypes.c_int), ("bad_param", ctypes.c_int), ("solve_time_us", ctypes.c_double),
                ("primal_residual", ctypes.c_double), ("dual_residual", ctypes.c_double),
                ("objective", ctypes.c_double)]


class _GaitState(ctypes.Structure):
    _fields_ = [("contact", ctypes.c_int * 4), ("stance_phase", ctypes.c_double * 4),
                ("swing_phase", ctypes.c_double * 4), ("stance_duration", ctypes.c_double * 4),
                ("swing_duration", ctypes.c_double * 4), ("time_remaining", ctypes.c_double * 4),
                ("cycle_phase", ctypes.c_double), ("segment", ctypes.c_int)]


@dataclasses.dataclass(frozen=True)
class GaitState:
    contact: np.ndarray  # (4,) bool, FR FL HR HL
    stance_phase: np.ndarray  # (4,)
    swing_phase: np.ndarray  # (4,)
    stance_duration: np.ndarray  # (4,) s
    swing_duration: np.ndarray  # (4,) s
    time_remaining: np.ndarray  # (4,) s
    cycle_phase: float
    segment: int


@dataclasses.dataclass(frozen=True)
class Info:
    status: str
    iterations: int
    n_stance: int
    n_active: int
    bad_param: int
    solve_time_us: float
    primal_residual: float
    dual_residual: float
    objective: float


def build_runtime(spec: ProblemSpec) -> Path:
    """Compile the runtime with a generated problem into one shared library (cached)."""
    folder, _ = build.build_problem(spec)  # objects are cached: linking both is cheap
    rdir = runtime_dir()
    sources = [*build.problem_sources(folder), *(rdir / s for s in RUNTIME_SOURCES)]
    return build.compile_shared(sources, include_dirs=[folder, rdir], name=f"libmpcrt_{spec.name}",
                                defines=[f"MPC_PROBLEM={spec.name}", f"MPC_PROBLEM_UPPER={spec.name.upper()}"])


class Runtime:
    """One ``mpc_runtime`` of the C library, numpy arrays in and out."""

    def __init__(self, spec: ProblemSpec, *, lib_path: str | Path | None = None) -> None:
        self.spec = spec
        self.lib = ctypes.CDLL(str(lib_path or build_runtime(spec)))
        self.lib.mpc_runtime_size.restype = ctypes.c_ulong
        self._mem = (ctypes.c_char * int(self.lib.mpc_runtime_size()))()
        check_struct_sizes(self.lib, {"mpc_info_size": _Info, "mpc_gait_state_size": _GaitState})
        self._fns: dict[str, ctypes._CFuncPtr] = {}
        self._call("mpc_init")
        # The runtime has no clock of its own (no POSIX in it); hosted builds link the
        # monotonic one of mpc_clock_posix.c and hand it over here.
        self._call("mpc_set_clock", ctypes.cast(self.lib.mpc_clock_posix_us, ctypes.c_void_p))
        n = spec.horizon
        self.horizon = n
        self._u = np.zeros(12 * n)
        self._ref = np.zeros(12 * n)
        self._table = np.zeros(4 * n, dtype=np.int32)

    # plumbing ------------------------------------------------------------------
    def _call(self, name: str, *args) -> int:
        fn = self._fns.get(name)
        if fn is None:
            fn = getattr(self.lib, name)
            fn.restype = ctypes.c_int
            self._fns[name] = fn
        rc = fn(self._mem, *args)
        if rc < 0:
            raise RuntimeError_(f"{name}: {ERRORS.get(rc, rc)}")
        return rc

    @staticmethod
    def _vec(a, n: int, name: str):
        arr = np.ascontiguousarray(a, dtype=float).reshape(-1)
        if arr.size != n:
            raise ValueError(f"{name} needs {n} numbers, got {arr.size}")
        return arr.ctypes.data_as(_DP)  # keeps a reference to arr

    # setters -------------------------------------------------------------------
    def set_robot(self, *, mass: float | None = None, inertia=None, mu: float | None = None,
                  f_max: float | None = None, weights=None, alpha: float | None = None, dt: float | None = None,
                  gravity: float | None = None) -> None:
        if mass is not None or inertia is not None:
            if mass is None or inertia is None:
                raise ValueError("mass and inertia go together")
            self._call("mpc_set_robot", ctypes.c_double(mass), self._vec(inertia, 9, "inertia"))
        if mu is not None:
            self._call("mpc_set_friction", ctypes.c_double(mu))
        if f_max is not None:
            self._call("mpc_set_force_limit", ctypes.c_double(f_max))
        if weights is not None or alpha is not None:
            if weights is None or alpha is None:
                raise ValueError("weights and alpha go together")
            self._call("mpc_set_weights", self._vec(weights, 12, "weights"), ctypes.c_double(alpha))
        if dt is not None:
            self._call("mpc_set_dt", ctypes.c_double(dt))
        if gravity is not None:
            self._call("mpc_set_gravity", ctypes.c_double(gravity))

    def set_state(self, position, velocity, quaternion_wxyz, angular_velocity_world) -> None:
        self._call("mpc_set_state", self._vec(position, 3, "position"), self._vec(velocity, 3, "velocity"),
                   self._vec(quaternion_wxyz, 4, "quaternion"), self._vec(angular_velocity_world, 3, "omega"))

    def set_feet(self, feet) -> None:
        """Foot minus CoM, world (4 x 3), or per step (N x 4 x 3) for per-step problems."""
        a = np.asarray(feet, dtype=float)
        if a.size == 12:
            self._call("mpc_set_feet", self._vec(a, 12, "feet"))
        else:
            self._call("mpc_set_feet_horizon", self._vec(a, 12 * self.horizon, "feet"))

    def set_reference(self, reference) -> None:
        self._call("mpc_set_reference", self._vec(reference, 12 * self.horizon, "reference"))

    def set_command(self, vx: float = 0.0, vy: float = 0.0, yaw_rate: float = 0.0, height: float = 0.29) -> None:
        self._call("mpc_set_command", ctypes.c_double(vx), ctypes.c_double(vy), ctypes.c_double(yaw_rate),
                   ctypes.c_double(height))

    def set_contacts(self, table) -> None:
        t = np.asarray(table).reshape(-1)
        if t.size != 4 * self.horizon:
            raise ValueError(f"contact table needs {4 * self.horizon} entries")
        self._call("mpc_set_contacts", (ctypes.c_int * t.size)(*[int(v) for v in t]))

    def set_gait(self, gait: str) -> None:
        if gait not in GAIT_IDS:
            raise ValueError(f"unknown gait '{gait}' (known: {', '.join(GAIT_IDS)})")
        self._call("mpc_set_gait", ctypes.c_int(GAIT_IDS[gait]))

    def set_custom_gait(self, segments: int, offsets: Sequence[int], durations: Sequence[int]) -> None:
        self._call("mpc_set_custom_gait", ctypes.c_int(segments), (ctypes.c_int * 4)(*offsets),
                   (ctypes.c_int * 4)(*durations))

    def set_iterations_per_step(self, iterations: int) -> None:
        self._call("mpc_set_iterations_per_step", ctypes.c_int(iterations))

    def set_solver(self, *, max_iter: int = 0, warm_start: bool = True) -> None:
        self._call("mpc_set_solver", ctypes.c_int(max_iter), ctypes.c_int(int(warm_start)))

    # gait ----------------------------------------------------------------------
    def advance_gait(self, ticks: int = 1) -> None:
        for _ in range(ticks):
            self._call("mpc_advance")

    def gait_state(self) -> GaitState:
        s = _GaitState()
        self._call("mpc_get_gait_state", ctypes.byref(s))
        return GaitState(contact=np.array(s.contact[:], dtype=bool), stance_phase=np.array(s.stance_phase[:]),
                         swing_phase=np.array(s.swing_phase[:]), stance_duration=np.array(s.stance_duration[:]),
                         swing_duration=np.array(s.swing_duration[:]),
                         time_remaining=np.array(s.time_remaining[:]), cycle_phase=s.cycle_phase,
                         segment=s.segment)

    # solve ---------------------------------------------------------------------
    def solve(self) -> str:
        """One MPC update; returns the status name."""
        return status_name(self._call("mpc_solve"))

    def forces(self) -> np.ndarray:
        """First-step forces (4 x 3, world, ground on robot)."""
        f = np.empty(12)
        self._call("mpc_get_forces", f.ctypes.data_as(_DP))
        return f.reshape(4, 3)

    def solution(self) -> np.ndarray:
        """Whole U (N x 4 x 3)."""
        self._call("mpc_get_solution", self._u.ctypes.data_as(_DP))
        return self._u.reshape(self.horizon, 4, 3).copy()

    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """(reference N x 12, contact table N x 4) used by the last solve."""
        self._call("mpc_get_reference", self._ref.ctypes.data_as(_DP), self._table.ctypes.data_as(_IP))
        return self._ref.reshape(self.horizon, 12).copy(), self._table.reshape(self.horizon, 4).copy()

    def params(self) -> np.ndarray:
        """The problem's parameter vector of the last solve (spec.layout)."""
        p = np.zeros(self.spec.layout.size)
        self._call("mpc_get_params", p.ctypes.data_as(_DP))
        return p

    def info(self) -> Info:
        i = _Info()
        self._call("mpc_get_info", ctypes.byref(i))
        return Info(status="none" if i.status < 0 else status_name(i.status), iterations=i.iterations, n_stance=i.n_stance,
                    n_active=i.n_active, bad_param=i.bad_param, solve_time_us=i.solve_time_us,
                    primal_residual=i.primal_residual, dual_residual=i.dual_residual, objective=i.objective)
