"""Continuum linear theory of an active elastic solid (science §3, first half).

Equation of motion (science §3)::

    zeta du/dt = -D_el u + div sigma_act,     D_el(q) u = q^2 [(B + mu) u_par + mu u_perp],

with ``zeta`` the friction per area, ``B`` and ``mu`` the bulk and shear moduli and ``a`` the
microscopic length that fixes the noise amplitude and the ultraviolet cut-off ``2 pi / a``.

Noise (the convention of this module; dot products sum over the two Cartesian components):

* stress noise ``<lambda(r,t) . lambda(r',t')> = -sigma^2 a^2 exp(-|t-t'|/tau) lap delta(r-r')``,
  i.e. ``sigma^2 a^2 q^2 exp(-|t-t'|/tau)`` in Fourier space;
* force noise ``<lambda(r,t) . lambda(r',t')> = f^2 a^2 exp(-|t-t'|/tau) delta(r-r')``.

The noise is isotropic, so half of it drives each polarisation (u_par, u_perp), and every
"spectrum" below is the coefficient ``S(q)`` in ``<u(q) . u*(q')> = S(q) (2 pi)^2 delta(q - q')``
(science §3 writes ``(2 pi a)^2 delta(0)`` for ``a^2 (2 pi)^2 delta(0)``). Real-space variances are
``<u^2> = int d^2q / (2 pi)^2 S(q)`` between ``|q| = 2 pi / L`` and ``2 pi / a``.

Units: lengths [length], ``tau`` [time], ``zeta`` [friction/area], ``B`` and ``mu``
[energy/area], ``sigma`` and ``f`` such that the spectra are [length^4].
"""

from __future__ import annotations

import numpy as np

from openactive import checks

__all__ = [
    "correlation_lengths",
    "spectrum_stress",
    "spectrum_force",
    "u2_inf_stress",
    "u2_stress",
    "u2_force",
    "c_force",
    "u2_from_spectrum",
    "eta_exponent",
    "c_q0_long_range",
    "c_q0_power_law",
    "structure_factor_small_q",
]


def _check_material(tau: float, zeta: float, B: float, mu: float, a: float) -> None:
    for name, value in (("tau", tau), ("zeta", zeta), ("mu", mu), ("a", a)):
        checks.real(name, value, 0.0, low_open=True)
    checks.real("B", B, 0.0)


def correlation_lengths(tau: float, zeta: float, B: float, mu: float) -> tuple[float, float]:
    """Active correlation lengths ``(xi_par, xi_perp)`` [length] (science §3).

    ``xi_par = sqrt((B + mu) tau / zeta)``, ``xi_perp = sqrt(mu tau / zeta)``: the distance over
    which an elastic mode relaxes within one noise correlation time.
    """
    _check_material(tau, zeta, B, mu, 1.0)
    return float(np.sqrt((B + mu) * tau / zeta)), float(np.sqrt(mu * tau / zeta))


def _polarisation_sum(q2: np.ndarray, tau: float, zeta: float, B: float, mu: float) -> np.ndarray:
    """``sum_xi xi^-2 / (1 + q^2 xi^2)`` over xi_par, xi_perp."""
    total = np.zeros_like(q2)
    for xi in correlation_lengths(tau, zeta, B, mu):
        total = total + xi**-2 / (1.0 + q2 * xi**2)
    return total


def spectrum_stress(
    q: np.ndarray | float, sigma: float, tau: float, zeta: float, B: float, mu: float, a: float
) -> np.ndarray:
    """Displacement spectrum under OU stress noise (science §3, the ``<|u(q)|^2>`` formula).

    ``S(q) = sigma^2 tau^2 a^2 / (2 zeta^2) [xi_par^-2/(1 + q^2 xi_par^2)
    + xi_perp^-2/(1 + q^2 xi_perp^2)]`` [length^4]: finite as q -> 0.

    Args:
        q: wavenumber(s) |q| [1/length], any shape.
        sigma: stress-noise amplitude.
        tau: noise correlation time [time], > 0.
        zeta: friction per area, > 0.
        B: bulk modulus, >= 0.
        mu: shear modulus, > 0.
        a: microscopic length [length], > 0.

    Returns:
        numpy.ndarray of the shape of ``q``.
    """
    _check_material(tau, zeta, B, mu, a)
    q2 = np.square(np.asarray(q, dtype=np.float64))
    return sigma**2 * tau**2 * a**2 / (2.0 * zeta**2) * _polarisation_sum(q2, tau, zeta, B, mu)


def spectrum_force(
    q: np.ndarray | float, f: float, tau: float, zeta: float, B: float, mu: float, a: float
) -> np.ndarray:
    """Displacement spectrum under OU force noise (science §3: the stress result times 1/q^2).

    ``S(q) = f^2 tau^2 a^2 / (2 zeta^2 q^2) [xi_par^-2/(1 + q^2 xi_par^2) + (perp)]``
    [length^4]; ``inf`` at q = 0.
    """
    q2 = np.square(np.asarray(q, dtype=np.float64))
    base = spectrum_stress(q, f, tau, zeta, B, mu, a)
    with np.errstate(divide="ignore"):
        return np.where(q2 > 0, base / np.where(q2 > 0, q2, 1.0), np.inf)


def u2_from_spectrum(spectrum, q_min: float, q_max: float) -> float:
    """``<u^2> = int_{q_min}^{q_max} q dq / (2 pi) S(q)`` by adaptive quadrature [length^2].

    The numerical reference for the closed forms (science §3: "finite-L versions as integrals
    between 2 pi / L and 2 pi / a"); ``spectrum`` is a callable of |q|.
    """
    from scipy.integrate import quad

    if not 0 <= q_min < q_max:
        raise ValueError(f"need 0 <= q_min < q_max, got q_min={q_min!r}, q_max={q_max!r}")
    # integrate in log q where the lower bound is > 0, so the 1/q^2 force spectrum is tame
    if q_min > 0:
        value, _ = quad(
            lambda s: np.exp(2 * s) * float(spectrum(np.exp(s))) / (2 * np.pi),
            np.log(q_min),
            np.log(q_max),
            epsabs=0.0,
            epsrel=1e-12,
            limit=200,
        )
    else:
        value, _ = quad(
            lambda q: q * float(spectrum(q)) / (2 * np.pi),
            0.0,
            q_max,
            epsabs=0.0,
            epsrel=1e-12,
            limit=200,
        )
    return float(value)


def u2_stress(
    L: float, sigma: float, tau: float, zeta: float, B: float, mu: float, a: float
) -> float:
    """Finite-size ``<u^2>(L)`` under stress noise, closed form [length^2] (science §3).

    ``int_{2 pi/L}^{2 pi/a} q dq/(2 pi) S_sigma(q) = sigma^2 tau^2 a^2 / (8 pi zeta^2)
    sum_xi xi^-4 log[(1 + (2 pi xi/a)^2) / (1 + (2 pi xi/L)^2)]``,
    which tends to :func:`u2_inf_stress` as L -> inf. ``L = inf`` is allowed.
    """
    if not L > a:
        raise ValueError(f"L must be > a = {a!r} (box larger than the cut-off), got {L!r}")
    _check_material(tau, zeta, B, mu, a)
    q_hi, q_lo = 2 * np.pi / a, 2 * np.pi / L
    total = 0.0
    for xi in correlation_lengths(tau, zeta, B, mu):
        total += xi**-4 * (np.log1p((q_hi * xi) ** 2) - np.log1p((q_lo * xi) ** 2))
    return float(sigma**2 * tau**2 * a**2 / (8 * np.pi * zeta**2) * total)


def u2_inf_stress(sigma: float, tau: float, zeta: float, B: float, mu: float, a: float) -> float:
    """``<u^2>_inf^sigma``, the L -> inf displacement variance under stress noise (science §3).

    ``sigma^2 tau^2 a^2 / (8 pi zeta^2) sum_{xi in {xi_par, xi_perp}}
    xi^-4 log(1 + (2 pi)^2 xi^2/a^2)`` [length^2]. Finite: true long-range translational order.

    Args:
        sigma: stress-noise amplitude.
        tau: noise correlation time [time], > 0.
        zeta: friction per area, > 0.
        B: bulk modulus, >= 0.
        mu: shear modulus, > 0.
        a: microscopic length (UV cut-off 2 pi/a) [length], > 0.
    """
    _check_material(tau, zeta, B, mu, a)
    total = 0.0
    for xi in correlation_lengths(tau, zeta, B, mu):
        total += xi**-4 * np.log1p((2 * np.pi * xi / a) ** 2)
    return float(sigma**2 * tau**2 * a**2 / (8 * np.pi * zeta**2) * total)


def c_force(f: float, tau: float, zeta: float, B: float, mu: float, a: float) -> float:
    """``C^f``, the coefficient of ``log(L/a)`` in ``<u^2>(L)`` under force noise (science §3).

    ``C^f = f^2 tau^2 a^2 / (4 pi zeta^2) (xi_par^-2 + xi_perp^-2)
    = f^2 tau a^2 / (4 pi zeta) (1/(B + mu) + 1/mu)`` [length^2]: quasi-long-range order.
    """
    _check_material(tau, zeta, B, mu, a)
    xi_par, xi_perp = correlation_lengths(tau, zeta, B, mu)
    return float(f**2 * tau**2 * a**2 / (4 * np.pi * zeta**2) * (xi_par**-2 + xi_perp**-2))


def u2_force(L: float, f: float, tau: float, zeta: float, B: float, mu: float, a: float) -> float:
    """Finite-size ``<u^2>(L)`` under force noise, closed form [length^2] (science §3).

    ``int_{2 pi/L}^{2 pi/a} q dq/(2 pi) S_f(q) = f^2 tau^2 a^2/(4 pi zeta^2) sum_xi xi^-2
    {log(L/a) - (1/2) log[(1 + (2 pi xi/a)^2) / (1 + (2 pi xi/L)^2)]}``
    = ``C^f log(L/a) + const + O((xi/L)^2)``.
    """
    if not (np.isfinite(L) and L > a):
        raise ValueError(f"L must be finite and > a = {a!r}, got {L!r}")
    _check_material(tau, zeta, B, mu, a)
    q_hi, q_lo = 2 * np.pi / a, 2 * np.pi / L
    total = 0.0
    for xi in correlation_lengths(tau, zeta, B, mu):
        total += xi**-2 * (
            np.log(L / a) - 0.5 * (np.log1p((q_hi * xi) ** 2) - np.log1p((q_lo * xi) ** 2))
        )
    return float(f**2 * tau**2 * a**2 / (4 * np.pi * zeta**2) * total)


def eta_exponent(q0: float | np.ndarray, c_f: float) -> float:
    """Power-law exponent of ``C_q0(r) ~ r^-eta`` under force noise: ``eta = |q0|^2 C^f / 2``.

    Args:
        q0: the Bragg wavevector (2,) or its modulus [1/length].
        c_f: ``C^f`` of :func:`c_force` (or a fitted log-slope of ``<u^2>`` vs ``log L``)
            [length^2].
    """
    q0 = np.asarray(q0, dtype=np.float64)
    return float(np.sum(q0**2) * c_f / 2.0) if q0.ndim else float(q0**2 * c_f / 2.0)


def c_q0_long_range(q0: float | np.ndarray, u2_inf: float) -> float:
    """``lim_{r -> inf} C_q0(r) = exp(-|q0|^2 <u^2>_inf / 2)`` (science §3): stress noise, true
    long-range order. Gaussian, isotropic displacements assumed."""
    q0 = np.asarray(q0, dtype=np.float64)
    q0sq = float(np.sum(q0**2)) if q0.ndim else float(q0**2)
    return float(np.exp(-q0sq * u2_inf / 2.0))


def c_q0_power_law(
    r: np.ndarray | float, q0: float | np.ndarray, c_f: float, a: float
) -> np.ndarray:
    """Large-r ``C_q0(r) ~ (r/a)^-eta`` with ``eta = |q0|^2 C^f / 2`` (science §3): force noise,
    quasi-long-range order. The prefactor is set to 1 (it is not universal)."""
    return np.power(np.asarray(r, dtype=np.float64) / a, -eta_exponent(q0, c_f))


def structure_factor_small_q(q: np.ndarray | float, u_q2: np.ndarray | float, N: int) -> np.ndarray:
    """Small-q structure factor from the displacement spectrum (science §3).

    ``S(q) = |q|^2 <|u_q|^2> / (2 N)`` for ``|q| ~ 2 pi / L``, with
    ``u_q = sum_i exp(-i q . r_i^0) u_i`` and the isotropic split
    ``<|q . u_q|^2> = q^2 <|u_q|^2>/2``.
    Hence ``S ~ q^2`` under stress noise (hyperuniform) and ``S ~ const`` under force noise.

    Args:
        q: wavenumber(s) [1/length].
        u_q2: ``<|u_q|^2>`` at those q [length^2] (the sum convention, O(N)).
        N: number of particles.
    """
    q = np.asarray(q, dtype=np.float64)
    return q**2 * np.asarray(u_q2, dtype=np.float64) / (2.0 * N)
