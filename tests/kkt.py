"""Independent KKT check of a QP solution: active rows from the primal point, multipliers
by non-negative least squares on them."""
from __future__ import annotations

import numpy as np
import scipy.optimize


def kkt_residuals(h: np.ndarray, g: np.ndarray, a: np.ndarray, lba: np.ndarray, uba: np.ndarray,
                  x: np.ndarray, active_tol: float = 1e-7) -> tuple[float, float]:
    """(primal violation, relative stationarity residual) of x.

    Stationarity: H x + g = A_l' lam_l - A_u' lam_u with lam >= 0 on rows at their lower
    (upper) bound; the residual is ||.||_inf / max(1, ||H x||_inf, ||g||_inf).
    """
    ax = a @ x
    viol = float(max(0.0, np.max(lba - ax), np.max(ax - uba)))
    low = np.where(ax - lba <= active_tol)[0]
    up = np.where(uba - ax <= active_tol)[0]
    grad = h @ x + g
    cols = np.hstack([a[low].T, -a[up].T]) if low.size + up.size else np.zeros((x.size, 0))
    if cols.shape[1]:
        lam, _ = scipy.optimize.nnls(cols, grad, maxiter=50 * cols.shape[1])
        res = grad - cols @ lam
    else:
        res = grad
    scale = max(1.0, float(np.max(np.abs(h @ x))), float(np.max(np.abs(g))))
    return viol, float(np.max(np.abs(res)) / scale)
