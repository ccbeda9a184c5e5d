"""Figures of a simulation log (matplotlib, Agg backend): velocity, height, attitude and
forces against time."""
from __future__ import annotations

from pathlib import Path

import numpy as np

LEGS = ("FR", "FL", "HR", "HL")


def log_title(log: dict) -> str:
    """What ran: robot, gait, command and conditions (terrain, ...) of a log."""
    if "conditions" in log:
        return f"{log['robot']} {log['gait']}: {log['conditions']}"
    vx, vy, wz = (float(v) for v in log["target"])
    return f"{log['robot']} {log['gait']}: vx {vx:+.2f} vy {vy:+.2f} m/s, yaw rate {wz:+.2f} rad/s"


def plot_log(log: dict, path: str | Path, *, title: str | None = None) -> Path:
    """Write a 5-panel figure of ``log`` to ``path`` (png, pdf, ...)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = log["t"]
    v_h = log["base_velocity_h"]
    cmd = log["command"]
    fig, axes = plt.subplots(5, 1, figsize=(11, 13), sharex=True)
    ax = axes[0]
    ax.plot(t, v_h[:, 0], label="vx (heading frame)", color="C0")
    ax.plot(t, cmd[:, 0], "--", color="C0", lw=1)
    ax.plot(t, v_h[:, 1], label="vy", color="C1")
    ax.plot(t, cmd[:, 1], "--", color="C1", lw=1)
    ax.plot(t, log["omega_w"][:, 2], label="yaw rate [rad/s]", color="C2")
    ax.plot(t, cmd[:, 2], "--", color="C2", lw=1)
    ax.set_ylabel("velocity [m/s]")
    ax.legend(loc="upper left", ncol=3, fontsize=8)

    ax = axes[1]
    ground = log["ground_height"] if "ground_height" in log else 0.0
    ax.plot(t, log["base_position_w"][:, 2] - ground, label="base height above the ground")
    ax.axhline(float(log["base_height_nominal"]), ls="--", color="k", lw=1, label="nominal")
    ax.set_ylabel("height [m]")
    ax.legend(loc="lower right", fontsize=8)

    ax = axes[2]
    rpy = np.degrees(log["rpy"])
    ax.plot(t, rpy[:, 0], label="roll")
    ax.plot(t, rpy[:, 1], label="pitch")
    ax.set_ylabel("attitude [deg]")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[3]
    for leg in range(4):
        ax.plot(t, log["mpc_forces_w"][:, leg, 2], label=f"{LEGS[leg]} MPC fz", color=f"C{leg}")
        ax.plot(t, log["grf_w"][:, leg, 2], ":", color=f"C{leg}", lw=1)
    ax.set_ylabel("vertical force [N]\n(dotted: simulated)")
    ax.legend(loc="upper left", ncol=4, fontsize=8)

    ax = axes[4]
    for leg in range(4):
        ax.plot(t, log["mpc_forces_w"][:, leg, 0], label=f"{LEGS[leg]} fx", color=f"C{leg}")
        ax.plot(t, log["mpc_forces_w"][:, leg, 1], "--", color=f"C{leg}", lw=1)
    push = log["push_force_w"]
    if np.any(push):
        ax.plot(t, push[:, 0], color="k", lw=1.5, label="push x")
        ax.plot(t, push[:, 1], color="0.4", lw=1.5, label="push y")
    ax.set_ylabel("MPC fx (solid), fy (dashed) [N]")
    ax.set_xlabel("time [s] (0 = gait starts)")
    ax.legend(loc="upper left", ncol=6, fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axvline(0.0, color="0.6", lw=0.8)
    fig.suptitle(title or log_title(log))
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
