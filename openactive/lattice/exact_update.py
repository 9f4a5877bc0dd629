"""Exact one-step transitions of the linear SDEs of one lattice mode (science §3), for any step h.

Every Fourier mode of the harmonic lattice obeys ``du/dt = -Gamma u + y`` (science §3; see
:mod:`openactive.lattice.engine`), driven either by an OU process ``y`` of rate ``nu``
(stress and force noise) or by white noise (fdt). Both are linear Gaussian processes, so one
step of any length h is a Gaussian transition with a closed-form mean and covariance:

- :func:`ou_driven_update`: the pair ``(x, y)``, ``dx = (-rate x + y) dt``,
  ``dy = -nu y dt + sqrt(2 nu s^2) dW``: ``x(h) = e^{-rate h} x + phi y + n_x``,
  ``y(h) = e^{-nu h} y + n_y`` with the 2x2 covariance of ``(n_x, n_y)``;
- :func:`white_update`: ``dx = -rate x dt + sqrt(D) dW``: ``x(h) = e^{-rate h} x + n``,
  ``Var n = D h g(2 rate h)``, ``g(x) = (1 - e^{-x}) / x``.

They are evaluated without cancellation for every rate (including rate = 0 and rate = nu) and
checked against the matrix exponential of Van Loan's construction (tests/lattice).
"""

from __future__ import annotations

from math import factorial

import numpy as np
from scipy.special import gammainc

__all__ = ["ou_driven_update", "white_update"]


def _g(x: np.ndarray) -> np.ndarray:
    """``(1 - exp(-x)) / x`` for x >= 0, with g(0) = 1 (stable)."""
    x = np.asarray(x, dtype=np.float64)
    safe = np.where(x > 0, x, 1.0)
    return np.where(x > 0, -np.expm1(-safe) / safe, 1.0)


def _moment(n: int, c: np.ndarray, h: float) -> np.ndarray:
    """``M_n(c) = int_0^h r^n exp(-c r) dr`` for c > 0, stable for any c h."""
    x = c * h
    small = x < 1e-3
    xs = np.where(small, 1.0, x)
    # series h^(n+1) sum_j (-x)^j / (j! (n + j + 1)), five terms: error < x^5 / 120
    series = sum((-x) ** j / (factorial(j) * (n + j + 1)) for j in range(5))
    big = factorial(n) * gammainc(n + 1, xs) / xs ** (n + 1)
    return h ** (n + 1) * np.where(small, series, big)


def ou_driven_update(rate: np.ndarray, nu: float, h: float) -> dict[str, np.ndarray]:
    """Exact transition of ``dx = (-rate x + y) dt`` with ``y`` an OU process of rate ``nu``.

    ``dy = -nu y dt + sqrt(2 nu s^2) dW`` (stationary variance s^2). Over a time h::

        y(h) = e^{-nu h} y + n_y,   x(h) = e^{-rate h} x + phi y + n_x,
        phi = int_0^h e^{-rate (h-t)} e^{-nu t} dt,
        Var n_y = s^2 (1 - e^{-2 nu h}),  Cov(n_x, n_y) = 2 nu s^2 I1,  Var n_x = 2 nu s^2 I2,
        I1 = int_0^h psi(r) e^{-nu r} dr,  I2 = int_0^h psi(r)^2 dr,  psi(r) = phi with h -> r.

    Everything is evaluated without cancellation: for well-separated rates through
    ``E(a) = int_0^h e^{-a r} dr`` (I1 = [E(2 nu) - E(rate + nu)] / (rate - nu),
    I2 = [E(2 nu) - 2 E(rate + nu) + E(2 rate)] / (rate - nu)^2, relative error < 1e-11), and
    when ``|rate - nu| min(h, 1/(rate + nu)) <= 0.01`` through their series in ``rate - nu``
    whose coefficients are the moments ``int_0^h r^n e^{-(rate + nu) r} dr``.

    Args:
        rate: ``(...)`` relaxation rates >= 0 [1/time].
        nu: noise decay rate 1/tau > 0 [1/time].
        h: time step [time] > 0.

    Returns:
        dict with ``ex, ey, phi`` and the noise covariance per unit s^2: ``qyy, qxy, qxx``.
    """
    rate = np.atleast_1d(np.asarray(rate, dtype=np.float64))
    c = rate + nu
    delta = rate - nu
    rho = np.abs(delta) * np.minimum(h, 1.0 / c)
    series = rho <= 0.01

    def E(arg):
        return h * _g(arg * h)

    d_safe = np.where(series, 1.0, delta)
    I1 = (E(2 * nu) - E(c)) / d_safe
    I2 = (E(2 * nu) - 2 * E(c) + E(2 * rate)) / d_safe**2
    if np.any(series):
        cs, ds = c[series], delta[series]
        I1[series] = sum(ds**j / factorial(j + 1) * _moment(j + 1, cs, h) for j in range(9))
        I2[series] = sum(
            2 * ds ** (2 * j) / factorial(2 * j + 2) * _moment(2 * j + 2, cs, h) for j in range(5)
        )
    m = np.minimum(rate, nu)
    phi = h * np.exp(-m * h) * _g(np.abs(delta) * h)
    return {
        "ex": np.exp(-rate * h),
        "ey": np.full_like(rate, np.exp(-nu * h)),
        "phi": phi,
        "qyy": np.full_like(rate, -np.expm1(-2 * nu * h)),
        "qxy": 2 * nu * I1,
        "qxx": 2 * nu * I2,
    }


def white_update(rate: np.ndarray, h: float) -> dict[str, np.ndarray]:
    """Exact transition of ``dx = -rate x dt + sqrt(D) dW``: ``x(h) = e^{-rate h} x + n``,
    ``Var n = D int_0^h e^{-2 rate r} dr = D h g(2 rate h)``; returns ``ex`` and ``q`` (per D)."""
    rate = np.asarray(rate, dtype=np.float64)
    return {"ex": np.exp(-rate * h), "q": h * _g(2 * rate * h)}
