"""The overdamped active schemes of ``_overdamped.py`` as Numba kernels (the ``numba`` route).

Same equations (science §1), same schemes, no OpenMM:

    zeta dr_mu/dt = G_mu = F_mu + lambda_mu,        dtheta_mu/dt = sqrt(2 D_r) eta_mu

* Euler–Maruyama: r_{n+1} = r_n + h G(r_n, theta_n), theta_{n+1} = theta_n + s xi_n;
* stochastic Heun: r* = r_n + h G(r_n, theta_n), r_{n+1} = r_n + (h/2) [G(r_n, theta_n) +
  G(r*, theta_{n+1})] (the angle noise is additive);

with h = dt/zeta and s = sqrt(2 D_r dt). The caller owns the force pass and the noise (one
standard normal per disk per step, drawn in order by a NumPy ``Generator``, so a trajectory
does not depend on the number of threads or on how a run is cut into chunks). Each kernel
also refreshes what the next force pass reads: the positions wrapped into the box and
cos/sin theta. Every loop is elementwise (``prange``), so the results are bit-identical on
any number of threads. The bodies are plain functions: the engine compiles each serial and
threaded (``openactive.jit.serial_and_threaded``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["drift_body", "drift2_body", "rotate_body", "rotate_gather_body", "wrap"]


def drift_body(xb, yb, gx, gy, h, xo, yo, Lx, Ly, xw, yw):  # pragma: no cover - numba
    """(xo, yo) = (xb, yb) + h (gx, gy), and its wrap into [0, L) in (xw, yw)."""
    for i in numba.prange(xb.shape[0]):
        xi = xb[i] + h * gx[i]
        yi = yb[i] + h * gy[i]
        xo[i] = xi
        yo[i] = yi
        xw[i] = xi - Lx * math.floor(xi / Lx)
        yw[i] = yi - Ly * math.floor(yi / Ly)


def drift2_body(xb, yb, gx, gy, g2x, g2y, h, xo, yo, Lx, Ly, xw, yw):  # pragma: no cover
    """(xo, yo) = (xb, yb) + h [(gx, gy) + (g2x, g2y)] (Heun's corrector with h = dt/(2 zeta)),
    and its wrap into [0, L) in (xw, yw)."""
    for i in numba.prange(xb.shape[0]):
        xi = xb[i] + h * (gx[i] + g2x[i])
        yi = yb[i] + h * (gy[i] + g2y[i])
        xo[i] = xi
        yo[i] = yi
        xw[i] = xi - Lx * math.floor(xi / Lx)
        yw[i] = yi - Ly * math.floor(yi / Ly)


#: |delta| up to which the rotation uses the Taylor series of cos and sin (error < 1e-19)
TAYLOR_MAX = 0.25


@numba.njit(cache=True, inline="always")
def _turn(theta, cth, sth, i, d):  # pragma: no cover - numba
    """Disk i turned by d: theta += d, (cos, sin) rotated by the angle-addition formulas."""
    theta[i] += d
    cd, sd = _cos_sin_small(d)
    c = cth[i]
    sn = sth[i]
    cth[i] = c * cd - sn * sd
    sth[i] = sn * cd + c * sd


@numba.njit(cache=True, inline="always")
def _cos_sin_small(d):  # pragma: no cover - numba
    """cos d and sin d by their Taylor series to d^12 / d^13 (|d| <= TAYLOR_MAX), else libm."""
    if abs(d) > TAYLOR_MAX:
        return math.cos(d), math.sin(d)
    q = d * d
    c = 1.0 - q / 2.0 * (1.0 - q / 12.0 * (1.0 - q / 30.0 * (1.0 - q / 56.0 * (
        1.0 - q / 90.0 * (1.0 - q / 132.0)))))
    s = d * (1.0 - q / 6.0 * (1.0 - q / 20.0 * (1.0 - q / 42.0 * (1.0 - q / 72.0 * (
        1.0 - q / 110.0 * (1.0 - q / 156.0))))))
    return c, s


def rotate_body(theta, noise, s, cth, sth):  # pragma: no cover - numba
    """theta += delta = s * noise, and (cth, sth) rotated by delta:
    u(theta + delta) = R(delta) u(theta), with cos/sin delta from a series (delta is small).

    The unit vector then carries the rounding of its rotations (|u| - 1 and u - u(theta) grow
    like 1e-16 sqrt(steps), 1e-13 after 10^6 steps) and is part of the state (checkpointed);
    setting theta recomputes it exactly. This saves a libm cos and sin per disk per step."""
    for i in numba.prange(theta.shape[0]):
        _turn(theta, cth, sth, i, s * noise[i])


def rotate_gather_body(theta, noise, order, s, cth, sth):  # pragma: no cover - numba
    """:func:`rotate_body` with disk i's normal read at ``noise[order[i]]``: the disks stored
    in another order than the one the noise is drawn in (``order[i]`` = disk i's index in
    the draw), so that each disk gets the same normal whatever the storage order."""
    for i in numba.prange(theta.shape[0]):
        _turn(theta, cth, sth, i, s * noise[order[i]])


def wrap(x: np.ndarray, L: float) -> np.ndarray:
    """``x`` wrapped into [0, L) exactly as the kernels wrap it."""
    return x - L * np.floor(x / L)
