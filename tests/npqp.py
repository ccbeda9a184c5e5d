"""An independent numpy construction of the convex MPC QP, straight from the formulas of
FORMULATION.md (scipy.linalg.expm for the zero-order hold). Used only by the tests."""
from __future__ import annotations

import numpy as np
import scipy.linalg


def rpy_from_quat(q: np.ndarray) -> tuple[float, float, float]:
    w, x, y, z = q
    roll = np.arctan2(2 * (y * z + w * x), w * w - x * x - y * y + z * z)
    pitch = np.arcsin(np.clip(-2 * (x * z - w * y), -0.99999, 0.99999))
    yaw = np.arctan2(2 * (x * y + w * z), w * w + x * x - y * y - z * z)
    return float(roll), float(pitch), float(yaw)


def skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def continuous(yaw: float, inertia: np.ndarray, mass: float, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(yaw), np.sin(yaw)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    a = np.zeros((13, 13))
    a[0:3, 6:9] = rz.T
    a[3:6, 9:12] = np.eye(3)
    a[11, 12] = 1.0
    i_inv = np.linalg.inv(rz @ inertia @ rz.T)
    b = np.zeros((13, 12))
    for leg in range(4):
        b[6:9, 3 * leg : 3 * leg + 3] = i_inv @ skew(feet[leg])
        b[9:12, 3 * leg : 3 * leg + 3] = np.eye(3) / mass
    return a, b


def discretize(a: np.ndarray, b: np.ndarray, dt: float, method: str) -> tuple[np.ndarray, np.ndarray]:
    if method == "euler":
        return np.eye(13) + a * dt, b * dt
    big = np.zeros((25, 25))
    big[:13, :13] = a * dt
    big[:13, 13:] = b * dt
    e = scipy.linalg.expm(big)
    return e[:13, :13], e[:13, 13:]


def build_qp(v: dict[str, np.ndarray], horizon: int, dt: float, method: str = "zoh"):
    """H, g, A, lba, uba of the condensed QP (dense numpy) from named parameters."""
    n = horizon
    roll, pitch, yaw = rpy_from_quat(v["quaternion"])
    x0 = np.concatenate([[roll, pitch, yaw], v["position"], v["angular_velocity"], v["velocity"],
                         [-float(np.ravel(v["gravity"])[0])]])
    mass = float(np.ravel(v["mass"])[0])
    feet = np.asarray(v["feet"])
    per_step = feet.ndim == 3
    a_c, _ = continuous(yaw, v["inertia"], mass, feet[0] if per_step else feet)
    bds = []
    for j in range(n):
        _, b_c = continuous(yaw, v["inertia"], mass, feet[j] if per_step else feet)
        a_d, b_d = discretize(a_c, b_c, dt, method)
        bds.append(b_d)
    a_qp = np.zeros((13 * n, 13))
    b_qp = np.zeros((13 * n, 12 * n))
    for i in range(n):
        a_qp[13 * i : 13 * i + 13] = np.linalg.matrix_power(a_d, i + 1)
        for j in range(i + 1):
            b_qp[13 * i : 13 * i + 13, 12 * j : 12 * j + 12] = np.linalg.matrix_power(a_d, i - j) @ bds[j]
    q = np.append(v["weights"], 0.0)
    s = np.diag(np.tile(q, n))
    x_ref = np.zeros(13 * n)
    for i in range(n):
        x_ref[13 * i : 13 * i + 12] = v["reference"][i]
    alpha = float(np.ravel(v["alpha"])[0])
    h = 2 * (b_qp.T @ s @ b_qp + alpha * np.eye(12 * n))
    g = 2 * b_qp.T @ s @ (a_qp @ x0 - x_ref)
    mu = float(np.ravel(v["mu"])[0])
    f_max = float(np.ravel(v["f_max"])[0])
    blk = np.array([[1 / mu, 0, 1], [-1 / mu, 0, 1], [0, 1 / mu, 1], [0, -1 / mu, 1], [0, 0, 1]])
    a = np.kron(np.eye(4 * n), blk)
    lba = np.zeros(20 * n)
    uba = np.full(20 * n, np.inf)
    for i in range(n):
        for leg in range(4):
            uba[5 * (4 * i + leg) + 4] = v["contacts"][i][leg] * f_max
    return h, g, a, lba, uba
