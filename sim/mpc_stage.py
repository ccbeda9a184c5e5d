"""The simulation's single door to the MPC: problem, gait scheduler and reference.

Everything MPC-related the simulation does (robot parameters, state and feet in, gait
schedule, command -> reference, solve, forces out) goes through :class:`MpcStage`, a
thin wrapper of the C runtime binding :class:`mpcgen.runtime.Runtime` (the runtime
library built with the robot's generated problem). Frames are the runtime's: CoM
position / velocity and angular velocity in the world frame, quaternion (w, x, y, z),
feet = foot contact point minus CoM (world, (4, 3), legs FR FL HR HL), forces world
frame, ground on robot.

Timing (MIT ConvexMPCLocomotion): the controller reads ``gait_state()`` at every tick,
calls ``solve()`` at the last tick of every gait segment (``solve_due()``: tick
``13 k + 12``; the runtime's contact table then starts with the segment the forces
are applied in) and ``advance_gait()`` after the tick.
"""
from __future__ import annotations

import time

import numpy as np

from mpcgen.problem import ProblemSpec
from mpcgen.runtime import GaitState, Info, Runtime

__all__ = ["GAIT_ALIASES", "GaitState", "Info", "MpcStage", "gait_name"]

GAIT_ALIASES = {
    "trot": "trotting", "trot_run": "trot_running", "bound": "bounding", "pronk": "pronking",
    "pace": "pacing", "gallop": "galloping", "walk": "walking", "stand": "standing",
}


def gait_name(name: str) -> str:
    """The runtime's gait name of a CLI name ("trot" -> "trotting")."""
    return GAIT_ALIASES.get(name, name)


class MpcStage:
    """One MPC runtime (C) for one generated problem."""

    def __init__(self, spec: ProblemSpec, *, iterations_per_step: int = 13) -> None:
        self.spec = spec
        self.horizon = spec.horizon
        self.dt = spec.dt
        self.iterations_per_step = iterations_per_step
        self._rt = Runtime(spec)
        self._rt.set_iterations_per_step(iterations_per_step)
        self._tick = 0  # control ticks since the current gait started
        self.gait = "standing"
        self.last_wall_time_us = 0.0  # Python-side wall time of the last solve (ctypes included)

    # robot and cost -----------------------------------------------------------------
    def set_robot(self, *, mass: float, inertia: np.ndarray, mu: float, f_max: float,
                  weights: np.ndarray, alpha: float, dt: float) -> None:
        self.dt = float(dt)
        self._rt.set_robot(mass=mass, inertia=np.asarray(inertia, dtype=float).reshape(9), mu=mu, f_max=f_max,
                           weights=np.asarray(weights, dtype=float), alpha=alpha, dt=dt)

    # per update ---------------------------------------------------------------------
    def set_state(self, position: np.ndarray, velocity: np.ndarray, quaternion_wxyz: np.ndarray,
                  angular_velocity_world: np.ndarray) -> None:
        self._rt.set_state(position, velocity, quaternion_wxyz, angular_velocity_world)

    def set_feet(self, feet_w: np.ndarray) -> None:
        """(4, 3) foot contact point minus CoM, world."""
        self._rt.set_feet(feet_w)

    def set_command(self, vx: float, vy: float, yaw_rate: float, height: float) -> None:
        """Body-frame velocity command; the runtime generates the reference (MIT way)."""
        self._rt.set_command(vx=vx, vy=vy, yaw_rate=yaw_rate, height=height)

    def set_reference(self, reference: np.ndarray) -> None:
        """(N, 12) explicit reference instead of the command."""
        self._rt.set_reference(reference)

    # gait -----------------------------------------------------------------------
    def set_gait(self, name: str) -> None:
        self.gait = gait_name(name)
        self._rt.set_gait(self.gait)
        self._tick = 0

    def advance_gait(self) -> None:
        self._rt.advance_gait()
        self._tick += 1

    def gait_state(self) -> GaitState:
        return self._rt.gait_state()

    def solve_due(self) -> bool:
        """True at the last tick of a segment (MIT: solve after the counter increment)."""
        return self._tick % self.iterations_per_step == self.iterations_per_step - 1

    # solve ----------------------------------------------------------------------
    def set_solver(self, *, max_iter: int = 0, warm_start: bool = True) -> None:
        """Iteration budget (0: the solver's default; at the budget the status is
        ``max_iter`` and the forces are projected onto the friction pyramid) and warm start."""
        self._rt.set_solver(max_iter=max_iter, warm_start=warm_start)

    def solve(self) -> str:
        t0 = time.perf_counter()
        status = self._rt.solve()
        self.last_wall_time_us = (time.perf_counter() - t0) * 1e6
        return status

    def forces(self) -> np.ndarray:
        """(4, 3) first-step forces, world, ground on robot."""
        return self._rt.forces()

    def U(self) -> np.ndarray:
        """(N, 4, 3) whole-horizon forces."""
        return self._rt.solution()

    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """(reference (N, 12), contact table (N, 4)) of the last solve."""
        return self._rt.reference()

    def info(self) -> Info:
        """Status, iterations and the C-timed ``solve_time_us`` of the last solve."""
        return self._rt.info()
