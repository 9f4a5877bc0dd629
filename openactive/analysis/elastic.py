"""The displacement spectrum split by polarisation, and the elastic moduli it implies
(science §3): at small q an isotropic solid's displacement modes are longitudinal
(``q_hat . u_q``, stiffness B + mu) and transverse (``q_hat_perp . u_q``, stiffness mu).

Active noise has no fluctuation-dissipation theorem, so the moduli are not ``kT / <|u_q|^2>``:
each polarisation is an overdamped mode driven by coloured noise,

    zeta du/dt = -lambda u + xi,   <xi(t) xi(0)> = zeta^2 c e^{-nu |t|},
    <|u|^2> / N = c / (G (G + nu)),   G = lambda / zeta,

so with the noise's amplitude c and rate nu known (the model's, from its linear response) the
measured variance gives G, and ``lambda = G zeta`` the stiffness: ``lambda_L = A (B + mu) q^2``,
``lambda_T = A mu q^2`` for a lattice of site area A.
"""

from __future__ import annotations

import numpy as np

from openactive.analysis.spectrum import _spacing, lattice_modes
from openactive.crystal import lattice_wavevectors

__all__ = ["moduli_from_spectrum", "polarized_spectrum"]


def polarized_spectrum(displacements: np.ndarray, n_x: int, n_y: int,
                       box: tuple[float, float] | None = None
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """<|q_hat . u_q|^2> and <|q_hat_perp . u_q|^2> over the lattice's wavevectors.

    Args:
        displacements: ``(N, 2)`` or ``(T, N, 2)`` u_i [length] in the lattice's site order
            (:func:`~openactive.analysis.spectrum.displacements`); frames are averaged.
        n_x, n_y: lattice shape. box: ``(Lx, Ly)`` [length] to express q in (default the
            unit-spacing lattice).

    Returns:
        ``(q, longitudinal, transverse)``: ``(N - 1, 2)`` wavevectors [1/length] in the layout
        of :func:`~openactive.analysis.spectrum.displacement_spectrum` (q = 0 left out) and
        two ``(N - 1,)`` arrays [length^2] that sum to its ``<|u_q|^2>``.
    """
    a = _spacing(n_x, n_y, box)
    uq = lattice_modes(displacements, n_x, n_y)  # [..., n, m, d]
    q = lattice_wavevectors(n_x, n_y, a, reduce=True)  # [n, m, d]
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    q_hat = np.divide(q, norm, out=np.zeros_like(q), where=norm > 0)
    perp = np.stack([-q_hat[..., 1], q_hat[..., 0]], axis=-1)
    parts = []
    for direction in (q_hat, perp):
        amp = np.sum(uq * direction, axis=-1)
        power = amp.real**2 + amp.imag**2
        if power.ndim == 3:
            power = power.mean(axis=0)
        parts.append(np.swapaxes(power, 0, 1).ravel()[1:])
    return np.swapaxes(q, 0, 1).reshape(-1, 2)[1:], parts[0], parts[1]


def moduli_from_spectrum(q: np.ndarray, longitudinal: np.ndarray, transverse: np.ndarray,
                         n: int, noise: np.ndarray, nu: float, zeta: float, site_area: float,
                         q_max: float) -> dict[str, float]:
    """Bulk and shear moduli from the polarised spectrum's modes below ``q_max`` (module doc).

    Args:
        q: ``(K, 2)`` wavevectors [1/length]; longitudinal, transverse: ``(K,)`` their
            <|u_q|^2> [length^2] (:func:`polarized_spectrum`); n: the number of sites N.
        noise: ``(K,)`` the noise amplitude c of each mode [length^2/time^2] per site (the
            model's: e.g. a linear response's noise covariance / zeta^2).
        nu: the noise's decay rate [1/time]; zeta: friction; site_area: A [length^2].
        q_max: the largest |q| used [1/length] (small q: where the solid is a continuum).

    Returns:
        ``{"B", "mu", "B_err", "mu_err", "modes"}`` [energy/length^2]: the means over the
        modes used and their standard errors over the modes (NaN from one mode).
    """
    q = np.asarray(q, dtype=np.float64)
    k = np.linalg.norm(q, axis=-1)
    use = (k > 0) & (k <= q_max)
    if not np.any(use):
        raise ValueError(f"no mode with 0 < |q| <= q_max = {q_max:g}")
    k2 = k[use] ** 2
    c = np.asarray(noise, dtype=np.float64)[use]

    def stiffness(variance: np.ndarray) -> np.ndarray:
        v = np.asarray(variance, dtype=np.float64)[use] / n
        rate = 0.5 * (-nu + np.sqrt(nu**2 + 4.0 * c / v))  # G (G + nu) = c / v
        return rate * zeta / (site_area * k2)

    total, mu = stiffness(longitudinal), stiffness(transverse)
    bulk = total - mu

    def mean_err(x: np.ndarray) -> tuple[float, float]:
        err = float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")
        return float(x.mean()), err

    (B, B_err), (m, m_err) = mean_err(bulk), mean_err(mu)
    return {"B": B, "mu": m, "B_err": B_err, "mu_err": m_err, "modes": int(np.count_nonzero(use))}
