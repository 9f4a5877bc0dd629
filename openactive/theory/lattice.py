"""The harmonic triangular lattice of science §3: kernel, exact spectra and exact lattice sums.

Model (science §3, discrete triangular lattice; sites, numbering, bond vectors and mode grid of
:mod:`openactive.crystal`)::

    zeta du_i/dt - gamma lap du_i/dt = k lap u_i + lambda_i,
    lap w_i = sum_{alpha=1..3} (w_{i+alpha} + w_{i-alpha} - 2 w_i),

bond vectors ``e_alpha = a (cos((alpha-1) pi/3), sin((alpha-1) pi/3))``. With
``u_q = sum_i exp(-i q . r_i^0) u_i`` every Fourier mode obeys
``(zeta + gamma Q^2) du_q/dt = -k Q^2 u_q + lambda_q``, where

    Q(q)^2 = 2 sum_alpha (1 - cos(q . e_alpha))   (~ (3/2) a^2 |q|^2 as q -> 0).

Both Cartesian components of ``u`` obey the same scalar equation. Noise conventions (dot
products sum over the two Cartesian components, so every spectrum below is the total
``<|u_q|^2> = <|u_q,x|^2> + <|u_q,y|^2>``):

* ``"stress"``: link stresses ``sigma_{i->alpha}`` (one per bond, 3 per site), independent OU
  processes with ``<sigma . sigma> = sigma^2 a^-2 exp(-|t-t'|/tau)``, and
  ``lambda_i = sum_alpha [sigma_{i->alpha} - sigma_{(i-alpha)->alpha}]`` (action = reaction:
  the centre of mass never moves);
* ``"force"``: site forces, independent OU processes with ``<f_i . f_i> = f^2 exp(-|t-t'|/tau)``
  (the particle-wise analogue of ABP, whose ``<lambda . lambda> = f^2``);
* ``"fdt"``: particle white noise at temperature T1 plus link white noise at T2 that matches the
  pair friction gamma, ``<xi_i(t) . xi_j(t')> = 2 kB T1 zeta delta_ij delta(t-t')`` per site and
  ``2 kB T2 gamma delta(t-t')`` per link, summed over the two components. This is the
  normalisation in which science §3's formula is the *total* ``<|u_q|^2>``; each Cartesian
  component then equilibrates at ``kB T/2`` (pass ``T = 2 T_bath`` for a bath at T_bath in the
  per-component convention). kB = 1: T1 and T2 are energies [energy].

Units: ``a`` [length], ``tau`` [time], ``k`` [energy/length^2], ``zeta`` and ``gamma``
[energy time/length^2], ``sigma`` and ``f`` [energy/length].
"""

from __future__ import annotations

import numpy as np

from openactive import checks
from openactive.crystal import bond_vectors, lattice_laplacian_symbol, mode_phases

__all__ = [
    "NOISES",
    "lattice_kernel",
    "lattice_spectrum",
    "lattice_u2",
    "lattice_u2_variance",
    "lattice_u2_inf",
    "lattice_log_slope",
]

NOISES = ("stress", "force", "fdt")


def lattice_kernel(q: np.ndarray, a: float = 1.0) -> np.ndarray:
    """The lattice Laplacian's symbol ``Q(q)^2 = 2 sum_alpha (1 - cos(q . e_alpha))`` (science §3).

    Args:
        q: ``(..., 2)`` wavevectors [1/length].
        a: lattice spacing [length].

    Returns:
        ``(...)`` numpy.ndarray, dimensionless, in ``[0, 9]``.
    """
    q = np.asarray(q, dtype=np.float64)
    phase = q @ bond_vectors(a).T
    return 2.0 * np.sum(1.0 - np.cos(phase), axis=-1)


def _check_grid(n_x: int, n_y: int) -> None:
    checks.integer("n_x", n_x, 2)
    checks.integer("n_y", n_y, 2, even=True)


def _check_params(noise: str, sigma, f, tau, k, zeta, gamma, T1, T2) -> None:
    checks.choice("noise", noise, NOISES)
    for name, value in (("k", k), ("zeta", zeta), ("tau", tau)):
        checks.real(name, value, 0.0, low_open=True)
    for name, value in (("sigma", sigma), ("f", f), ("gamma", gamma), ("T1", T1), ("T2", T2)):
        checks.real(name, value, 0.0)


def spectrum_from_kernel(
    Q2: np.ndarray,
    a: float,
    noise: str,
    *,
    sigma: float = 0.0,
    f: float = 0.0,
    tau: float = 1.0,
    k: float = 1.0,
    zeta: float = 1.0,
    gamma: float = 0.0,
    T1: float = 0.0,
    T2: float = 0.0,
) -> np.ndarray:
    """:func:`lattice_spectrum` as a function of ``Q^2`` (see there)."""
    _check_params(noise, sigma, f, tau, k, zeta, gamma, T1, T2)
    Q2 = np.asarray(Q2, dtype=np.float64)
    zeta_eff = zeta + gamma * Q2
    positive = Q2 > 0
    safe = np.where(positive, Q2, 1.0)
    if noise == "stress":
        return sigma**2 * tau / (a**2 * k * (zeta_eff + k * tau * Q2))
    if noise == "force":
        value = f**2 * tau / (k * safe * (zeta_eff + k * tau * Q2))
        return np.where(positive, value, np.inf if f > 0 else 0.0)
    # fdt
    particle = T1 * zeta / (zeta_eff * safe * k)
    particle = np.where(positive, particle, np.inf if T1 > 0 else 0.0)
    return particle + T2 * gamma / (zeta_eff * k)


def lattice_spectrum(
    q: np.ndarray,
    a: float = 1.0,
    noise: str = "stress",
    *,
    sigma: float = 0.0,
    f: float = 0.0,
    tau: float = 1.0,
    k: float = 1.0,
    zeta: float = 1.0,
    gamma: float = 0.0,
    T1: float = 0.0,
    T2: float = 0.0,
) -> np.ndarray:
    """Stationary ``<|u_q|^2> / N`` of the harmonic triangular lattice (science §3) [length^2].

    With ``Q^2 = Q(q)^2`` (:func:`lattice_kernel`) and ``zeta_q = zeta + gamma Q^2``:

    * ``"stress"`` (science §3, generalised to pair friction)::

          <|u_q|^2>/N = sigma^2 a^-2 tau / (k (zeta_q + Q^2 k tau)),

      finite at q -> 0 (-> sigma^2 tau / (a^2 k zeta)): hyperuniform, long-range order;
    * ``"force"``: ``f^2 tau / (k Q^2 (zeta_q + Q^2 k tau))``, ~ 1/q^2 at small q;
    * ``"fdt"`` (science §3)::

          <|u_q|^2>/N = kB T1 zeta / (zeta_q Q^2 k) + kB T2 gamma / (zeta_q k),

      finite at q -> 0 only if T1 = 0.

    The value at q = 0 is the q -> 0 limit (``inf`` where it diverges); the q = 0 mode itself,
    the centre of mass, is left out of every variance (:func:`lattice_u2`). The noise
    normalisations are those of the module docstring (totals over x and y).

    Args:
        q: ``(..., 2)`` wavevectors [1/length].
        a: lattice spacing [length], default 1.
        noise: ``"stress"``, ``"force"`` or ``"fdt"``.
        sigma: link-stress amplitude [energy/length] (stress noise).
        f: site-force amplitude [energy/length] (force noise).
        tau: OU correlation time [time], > 0 (stress and force noise), default 1.
        k: spring constant [energy/length^2], default 1.
        zeta: particle friction, > 0, default 1.
        gamma: pair friction, >= 0, default 0.
        T1: particle-noise temperature kB T1 [energy] (fdt noise).
        T2: link-noise temperature kB T2 [energy] (fdt noise; acts only with gamma > 0).

    Returns:
        ``(...)`` numpy.ndarray.
    """
    if not np.isfinite(a) or a <= 0:
        raise ValueError(f"a must be a finite number > 0, got {a!r}")
    return spectrum_from_kernel(
        lattice_kernel(q, a), a, noise,
        sigma=sigma, f=f, tau=tau, k=k, zeta=zeta, gamma=gamma, T1=T1, T2=T2,
    )  # fmt: skip


def _grid_spectrum(n_x: int, n_y: int, a: float, noise: str, params: dict) -> np.ndarray:
    _check_grid(n_x, n_y)
    Q2 = lattice_laplacian_symbol(*mode_phases(n_x, n_y))
    s = spectrum_from_kernel(Q2, a, noise, **params)
    s[0, 0] = 0.0  # the centre of mass is not a displacement
    return s


def lattice_u2(n_x: int, n_y: int, a: float = 1.0, noise: str = "stress", **params) -> float:
    """Exact ``<u^2>(N)`` of the n_x x n_y lattice by the lattice sum (science §3, §4) [length^2].

    ``<u^2> = (1/N) sum_i <|u_i - u_cm|^2> = (1/N^2) sum_{q != 0} <|u_q|^2>``, summed over
    the N modes of :func:`openactive.crystal.lattice_wavevectors`; ``params`` as in
    :func:`lattice_spectrum`.
    Exact for any N (no continuum or large-N approximation); N = 10^6 takes a fraction of a
    second.
    """
    return float(np.mean(_grid_spectrum(n_x, n_y, a, noise, params)))


def lattice_u2_variance(
    n_x: int, n_y: int, a: float = 1.0, noise: str = "stress", **params
) -> float:
    """Variance of the single-snapshot estimate ``(1/N) sum_i |u_i - u_cm|^2`` [length^4].

    In the stationary state the modes are independent Gaussians, so
    ``Var = (1/N^2) sum_{q != 0} (<|u_q|^2>/N)^2`` exactly (each Hermitian pair q, -q
    contributes twice, a self-conjugate mode once, with the same total). Sets the statistical
    tolerance of any measurement of :func:`lattice_u2`.
    """
    s = _grid_spectrum(n_x, n_y, a, noise, params)
    return float(np.sum(s**2) / s.size**2)


def lattice_u2_inf(noise: str = "stress", n_grid: int = 512, **params) -> float:
    """``lim_{N -> inf} <u^2>`` of the lattice [length^2], for stress noise or fdt with T1 = 0.

    ``<u^2>_inf = A_site int_BZ d^2q / (2 pi)^2 <|u_q|^2>/N``, i.e. the mean of the spectrum over
    the reciprocal torus, by the midpoint rule on ``n_grid^2`` points (spectrally accurate: the
    integrand is smooth and periodic). Pass ``a`` in ``params`` (default 1). Raises ValueError
    for force noise and for fdt with T1 > 0, whose <u^2> grows as log N
    (:func:`lattice_log_slope`).
    """
    a = float(params.pop("a", 1.0))
    if noise == "force" or (noise == "fdt" and params.get("T1", 0.0) > 0):
        raise ValueError(
            f"<u^2> diverges as log N for noise={noise!r} with a particle-wise amplitude; "
            "use lattice_log_slope for its coefficient"
        )
    t = (np.arange(n_grid) + 0.5) * 2 * np.pi / n_grid
    theta1, theta2 = np.meshgrid(t, t, indexing="ij")
    Q2 = lattice_laplacian_symbol(theta1, theta2)
    return float(np.mean(spectrum_from_kernel(Q2, a, noise, **params)))


def lattice_log_slope(noise: str = "force", **params) -> float:
    """Coefficient C of the large-N law ``<u^2> = C log(L/a) + const = C log sqrt(N) + const'``.

    From ``<|u_q|^2>/N -> A / Q^2`` and ``Q^2 ~ (3/2) a^2 q^2`` at small q:
    ``C = A_site A / (2 pi (3/2) a^2) = A / (2 sqrt(3) pi)`` [length^2], with
    ``A = f^2 tau / (k zeta)`` (force noise) or ``A = kB T1 / k`` (fdt); C = 0 for stress noise
    and for fdt with T1 = 0 (pair friction does not change C). Independent of ``a``.
    """
    params = dict(params)
    params.pop("a", None)
    sigma, f = params.get("sigma", 0.0), params.get("f", 0.0)
    tau, k, zeta = params.get("tau", 1.0), params.get("k", 1.0), params.get("zeta", 1.0)
    _check_params(
        noise, sigma, f, tau, k, zeta,
        params.get("gamma", 0.0), params.get("T1", 0.0), params.get("T2", 0.0),
    )  # fmt: skip
    if noise == "force":
        amplitude = f**2 * tau / (k * zeta)
    elif noise == "fdt":
        amplitude = params.get("T1", 0.0) / k
    else:
        amplitude = 0.0
    return float(amplitude / (2 * np.sqrt(3.0) * np.pi))
