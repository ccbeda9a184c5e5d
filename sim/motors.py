"""Actuator torque-speed limits (``--motor-model``).

MIT's simulator (Cheetah-Software ``sim/include/ActuatorModel.h``, parameters in
``MiniCheetah.h``) models each joint as a geared three-phase motor on a 24 V bus:

    i_des = tau_des / (gr 1.5 K_t),  v_des = i_des R + 2 K_t gr qd  (back-EMF)
    v = clip(v_des, -V, V),  tau = gr clip(1.5 K_t (v - 2 K_t gr qd) / R, -tau_m, tau_m)

which is a clip of the commanded joint torque to the band
``[-tau_stall (1 + qd / w_free), tau_stall (1 - qd / w_free)]`` and to
``+-tau_peak = gr tau_m``, with ``tau_stall = 1.5 K_t V gr / R`` and ``w_free = V / (2
K_t gr)``: the torque available in the direction of motion falls with speed, braking
gets more.

Mini Cheetah (MIT ``MiniCheetah.h``; ``../shared/docs/mini_cheetah_parameters.md``):
K_t = 0.05 N m/A, R = 0.173 ohm, V = 24 V, tau_m = 3 N m, gear ratios 6, 6, 9.33:
tau_peak 18, 18, 28 N m; tau_stall 62.4, 62.4, 97.1 N m; w_free 40.0, 40.0, 25.7
rad/s: the ab/ad and hip joints lose torque above 28.5 rad/s, the knee above 18.3 rad/s.

go1: Unitree publishes the joints' peak torque and top speed (URDF ``effort`` /
``velocity``: 23.7 N m and 30.1 rad/s for ab/ad and hip, 35.55 N m and 20.06 rad/s for
the knee), not the winding constants. We take the top speed as the no-load speed and
assume the same shape as the Mini Cheetah's hip drive (stall torque about 3.5 x
peak, so the peak holds to 71 % of the top speed): tau_stall 82.2, 82.2, 123.2 N m.
"""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["MOTOR_MODELS", "MotorModel", "motor_model"]


@dataclasses.dataclass(frozen=True)
class MotorModel:
    """Per joint (ab/ad, hip, knee): peak torque, voltage-limited stall torque, no-load
    speed (all at the joint)."""

    tau_peak: tuple[float, float, float]  # N m
    tau_stall: tuple[float, float, float]  # N m
    omega_free: tuple[float, float, float]  # rad/s

    @classmethod
    def from_winding(cls, *, kt: float, resistance: float, voltage: float, tau_motor: float,
                     gear: tuple[float, float, float]) -> MotorModel:
        """MIT's ActuatorModel constants -> joint figures."""
        g = np.asarray(gear, dtype=float)
        return cls(tau_peak=tuple(g * tau_motor), tau_stall=tuple(1.5 * kt * voltage * g / resistance),
                   omega_free=tuple(voltage / (2.0 * kt * g)))

    def limit(self, tau: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Torque (4, 3) the joints deliver for commanded ``tau`` at speed ``qd`` (4, 3)."""
        stall = np.asarray(self.tau_stall)
        w = np.asarray(qd) / np.asarray(self.omega_free)
        hi = np.minimum(stall * (1.0 - w), self.tau_peak)
        lo = np.maximum(-stall * (1.0 + w), -np.asarray(self.tau_peak))
        return np.clip(tau, lo, np.maximum(lo, hi))


_GO1_PEAK = (23.7, 23.7, 35.55)
_GO1_FREE = (30.1, 30.1, 20.06)
_STALL_OVER_PEAK = 62.4 / 18.0  # the Mini Cheetah hip drive's shape

MOTOR_MODELS: dict[str, MotorModel] = {
    "mini_cheetah": MotorModel.from_winding(kt=0.05, resistance=0.173, voltage=24.0, tau_motor=3.0,
                                            gear=(6.0, 6.0, 9.33)),
    "go1": MotorModel(tau_peak=_GO1_PEAK, tau_stall=tuple(_STALL_OVER_PEAK * p for p in _GO1_PEAK),
                      omega_free=_GO1_FREE),
}


def motor_model(robot: str) -> MotorModel:
    """The motor model of built-in robot ``robot``."""
    try:
        return MOTOR_MODELS[robot]
    except KeyError as exc:
        raise ValueError(f"no motor model for {robot!r}") from exc
