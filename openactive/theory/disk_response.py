"""Fit-free linear response of the ABP / pABP disk crystal (science §1) about its triangular
lattice.

The disk model linearised and solved mode by mode with the machinery of
:mod:`openactive.theory.linear_response` (science §3, last paragraph: no fitted constant)::

    zeta du_q/dt = -D(q) u_q + lambda_q,     <lambda_q(t) lambda_q(t')^+> = N C(q) e^{-D_r |t-t'|}.

Energy ``U = sum_pairs (k/2)(D - r)^2 Theta(D - r)``, ``D = 2``; at phi = 1 the first
neighbours overlap (a = 1.905 < D), so every bond carries a compressive force
``U'(a) = -k (D - a)``, the pre-stress term of the dynamical matrix D(q)
(:func:`disk_dynamical_matrix`). Noise, with orientations ``n_mu = u(theta_mu)``,
``<n_mu(t) . n_mu(0)> = exp(-D_r t)`` (D_r = 1/(2 tau) by default): ABP ``lambda_q = c f n_q``;
pABP ``lambda_q = c f B(q) n_q`` with ``B(q) = sum_{|e| < D'} beta(|e|) (1 - exp(i q . e))``
(real on the lattice, :func:`pabp_kernel`), c the force prefactor (1 by default, 1/2 in the
study's pABP engine).

Checked against a NumPy simulation of the full nonlinear disk model (N = 256, tau = 25,
tests/theory, validate tier): ``<u^2>_sim / <u^2>_lin`` = 1.000 +- 0.003 (pABP, f = 0.01),
1.001 +- 0.002 (pABP, f = 0.04), 0.988 +- 0.011 (ABP, f = 0.01), 1.05 +- 0.02 (ABP, f = 0.04).

A consequence worth knowing (pABP): the linearised pair noise ``f B(q) n_q`` is ~ q^2 (the
pair force is a discrete Laplacian of the orientation field, not the divergence of a white
stress), so at O(f^2) ``<|u_q|^2> ~ q^2 -> 0`` and ``S(q) ~ q^4`` for ``q xi << 1``
(``xi ~ sqrt(A K / (zeta D_r))``, about 8-14 lattice spacings at tau = 25), crossing over to
``S ~ q^2`` for ``1/xi << q << 1/a``. By power counting, the white-stress law ``S ~ q^2`` of
science §3 at the very smallest q then comes from O(f^4) link stresses such as
``f beta'(r) (n_mu - n_nu) (e . du)`` (the dependence of beta on the displacements; short-range
correlated, hence white), which the linear response leaves out. The O(f^2) ``<u^2>`` is
dominated by q ~ 1/a and is not affected.
"""

from __future__ import annotations

import numpy as np

from openactive import units
from openactive.crystal import lattice_spacing
from openactive.theory.linear_response import (
    _acoustic_eigenvalues,
    _check_arguments,
    _LinearResponse,
    modal_noise,
    neighbour_vectors,
    stationary_covariance,
    transient_weights,
)

__all__ = ["DISK_MODELS", "disk_dynamical_matrix", "pabp_kernel", "DiskLinearResponse", "disk_u2"]


#: The disk models: pair-wise (``pabp``, the default) and particle-wise (``abp``) activity.
DISK_MODELS = ("pabp", "abp")


def disk_dynamical_matrix(q: np.ndarray, a: float, *, D: float = units.DISK_DIAMETER,
                          k: float = 1.0) -> np.ndarray:
    """Dynamical matrix of the disk crystal at its triangular lattice (science §1 pair energy).

    ``D(q) = sum_e K(e) (1 - cos(q . e))`` over neighbour vectors ``|e| < D``, with the bond
    Hessian ``K(e) = U''(r) e_hat e_hat^T + (U'(r)/r) (1 - e_hat e_hat^T)``,
    ``U(r) = (k/2)(D - r)^2``: ``U'' = k`` and the pre-stress ``U'(r) = -k (D - r) < 0``
    (compressed bonds soften the transverse response). Per-pair energy convention (k/2).

    Args:
        q: ``(..., 2)`` wavevectors [1/length].
        a: lattice spacing [length].
        D: disk diameter [length], default 2.
        k: pair stiffness [energy/length^2], default 1.

    Returns:
        ``(..., 2, 2)`` real symmetric numpy.ndarray [energy/length^2].
    """
    q = np.asarray(q, dtype=np.float64)
    e = neighbour_vectors(a, D)
    r = np.hypot(e[:, 0], e[:, 1])
    n = e / r[:, None]
    nn = n[:, :, None] * n[:, None, :]
    K = k * nn + (-k * (D - r) / r)[:, None, None] * (np.eye(2) - nn)  # (M, 2, 2)
    weight = 1.0 - np.cos(q @ e.T)  # (..., M)
    return np.tensordot(weight, K, axes=([-1], [0]))


def pabp_kernel(q: np.ndarray, a: float, D_prime: float) -> np.ndarray:
    """``B(q) = sum_{|e| < D'} beta(|e|) (1 - exp(i q . e))``, ``beta(r) = 1 - r/D'`` (science §1).

    The linearised pABP force is ``lambda_q = f B(q) n_q``; B is real on a lattice (the sine
    terms of +e and -e cancel) and ``B ~ q^2`` at small q: the noise is a stress.

    Returns:
        ``(...)`` real numpy.ndarray.
    """
    q = np.asarray(q, dtype=np.float64)
    e = neighbour_vectors(a, D_prime)
    beta = 1.0 - np.hypot(e[:, 0], e[:, 1]) / D_prime
    return (1.0 - np.cos(q @ e.T)) @ beta


class DiskLinearResponse(_LinearResponse):
    """Linear response of the ABP / pABP disk crystal of science §1 at small f, with no fit.

    ``zeta du_q/dt = -D(q) u_q + lambda_q`` with :func:`disk_dynamical_matrix` and
    ``lambda_q = c f n_q`` (ABP) or ``c f B(q) n_q`` (pABP, :func:`pabp_kernel`), c = prefactor;
    ``<n_q(t) n_q(0)^+> = (N/2) exp(-D_r |t|) I``. Exact to O(f^2) (module docstring).

    Args:
        n_x, n_y: lattice shape (n_y even), N = n_x n_y particles.
        f: active force [force], >= 0 (formula convention of science §1).
        tau: orientation time [time], > 0: ``dtheta = sqrt(1/tau) eta``.
        model: ``"pabp"`` or ``"abp"``.
        phi: packing fraction of the lattice (a = lattice_spacing(phi, D)), default 1.
        prefactor: c, multiplies f in the active force (as ``Scene.force_prefactor``): 1 by
            default, 0.5 for the study's pABP engine.
        D_r: rotational diffusion rate [1/time]; default 1/(2 tau) (science §1 convention,
            ``<u(t).u(0)> = exp(-t/(2 tau))``).
        k: pair stiffness [energy/length^2], default 1.
        zeta: friction, default 1.
        D: disk diameter [length], default 2.
        D_prime: pABP range D' [length], default 1.5 D.
    """

    def __init__(self, n_x: int, n_y: int, f: float, tau: float, model: str = "pabp",
                 phi: float = 1.0, prefactor: float = 1.0, D_r: float | None = None, *,
                 k: float = 1.0, zeta: float = 1.0, D: float = 2.0,
                 D_prime: float | None = None) -> None:
        _check_arguments(model, DISK_MODELS, f, D_r,
                         tau=tau, phi=phi, k=k, zeta=zeta, D=D)
        D_prime = units.DPRIME_RATIO * D if D_prime is None else float(D_prime)
        if not D_prime > 0:
            raise ValueError(f"D_prime must be > 0, got {D_prime!r}")
        a = lattice_spacing(phi, D)
        super().__init__(n_x, n_y, a)
        cutoff = max(D, D_prime) if model == "pabp" else D
        if cutoff >= 0.5 * min(self.box):
            raise ValueError(
                f"the interaction range {cutoff} reaches half the box {self.box}: a particle "
                "would see its own image; use a larger n_x, n_y"
            )
        self.f, self.tau, self.model, self.phi = float(f), float(tau), model, float(phi)
        self.prefactor = float(prefactor)
        self.D_r = units.default_D_r(tau) if D_r is None else float(D_r)
        self.k, self.zeta, self.D, self.D_prime = float(k), float(zeta), float(D), D_prime
        self._modal_cache: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def dynamical_matrix(self, q: np.ndarray) -> np.ndarray:
        """:func:`disk_dynamical_matrix` of this crystal at ``(..., 2)`` q."""
        return disk_dynamical_matrix(q, self.a, D=self.D, k=self.k)

    def _noise(self, q: np.ndarray) -> np.ndarray:
        """``(..., 2, 2)`` C(q): ``<lambda_q(t) lambda_q(0)^+> = N C(q) e^{-D_r |t|}``."""
        if self.model == "abp":
            amp = np.full(q.shape[:-1], (self.prefactor * self.f) ** 2 / 2.0)
        else:
            amp = (self.prefactor * self.f * pabp_kernel(q, self.a, self.D_prime)) ** 2 / 2.0
        return amp[..., None, None] * np.eye(2)

    @property
    def noise_rate(self) -> float:
        """Decay rate of the active force's correlation, D_r [1/time]."""
        return self.D_r

    def polarised_noise(self, q: np.ndarray) -> np.ndarray:
        """``(...,)`` the noise amplitude c = C(q) / zeta^2 of each polarisation at ``(..., 2)``
        q [length^2/time^2] (the noise is isotropic: the same for both); with
        :attr:`noise_rate` what :func:`openactive.analysis.elastic.moduli_from_spectrum`
        needs."""
        return np.real(self._noise(np.asarray(q, dtype=np.float64))[..., 0, 0]) / self.zeta**2

    @property
    def site_area(self) -> float:
        """The area per disk A = a^2 sqrt(3) / 2 [length^2]."""
        return self._area

    def mode_terms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, None]:
        """``(D(q), C(q), nu, None)``: stiffness, noise covariance and rate of the displacement
        modes at ``(..., 2)`` q, and no observable map (the modes are the displacements)."""
        return self.dynamical_matrix(q), self._noise(q), self.D_r, None

    def _mode_covariance(self, q: np.ndarray) -> np.ndarray:
        return stationary_covariance(self.dynamical_matrix(q), self._noise(q), self.D_r,
                                     self.zeta)

    def u2_at(self, t: float | np.ndarray) -> np.ndarray:
        """``<u^2>(t)`` [length^2] of a crystal started on its lattice sites (u = 0) with its
        orientations already random (science §1's initial state), at times ``t`` [time] >= 0:
        ``(1/N) sum_{q != 0} tr Sigma_q(t)`` with :func:`transient_covariance`. It tends to
        :attr:`u2` as t -> infinity; its slowest modes (rate ~ mu q_min^2 / zeta, q_min =
        2 pi / L) set how long a run of N particles must be before <u^2> is steady."""
        times = _times(t)
        # tr Sigma(t) = sum_k (V^+ C V)_kk W_kk(t) / zeta^2: one eigen-decomposition for all t
        rate, _, Ct = self._modal()
        ct = np.real(np.diagonal(Ct, axis1=-2, axis2=-1))
        out = np.array([float((ct * transient_weights(rate, rate, self.D_r, x)).sum()) / self.N
                        for x in times])
        return out if np.ndim(t) else np.float64(out[0])

    def covariance_at(self, t: float | np.ndarray) -> np.ndarray:
        """``(n_y, n_x, 2, 2)`` ``<u_q u_q^+> / N`` [length^2] after the lattice start, like
        :attr:`covariance` (zero at q = 0); for several times, their mean (the steady window
        of a run, to pass to :meth:`c_q0` as ``covariance``)."""
        times = _times(t)
        rate, V, Ct = self._modal()
        Vh = np.conj(np.swapaxes(V, -1, -2))
        acc = np.zeros_like(Ct)
        for x in times:
            acc += V @ (Ct * transient_weights(rate[:, :, None], rate[:, None, :], self.D_r,
                                               x)) @ Vh
        cov = np.zeros((self.N, 2, 2), dtype=np.complex128)
        cov[1:] = acc / times.size
        return cov.reshape(self._n_y, self._n_x, 2, 2)

    def _modal(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:func:`modal_noise` of the modes q != 0 (index 0 of the grid is q = 0), cached."""
        if self._modal_cache is None:
            q = self._q.reshape(-1, 2)[1:]
            self._modal_cache = modal_noise(self.dynamical_matrix(q), self._noise(q),
                                            self.D_r, self.zeta)
        return self._modal_cache

    def elastic_moduli(self, q: float = 1e-4) -> tuple[float, float]:
        """``(B, mu)`` [energy/length^2] from the acoustic eigenvalues at small |q| along x:
        ``lambda_L = A (B + mu) q^2``, ``lambda_T = A mu q^2``, A = site area."""
        lam_L, lam_T = _acoustic_eigenvalues(self.dynamical_matrix(np.array([q, 0.0])))
        scale = 1.0 / (self._area * q**2)
        mu = lam_T * scale
        return float(lam_L * scale - mu), float(mu)

    @property
    def _area(self) -> float:
        return self.a**2 * np.sqrt(3.0) / 2.0

    def log_slope(self) -> float:
        """ABP only: C of ``<u^2> = C log(L/a) + const`` at large N [length^2],
        ``C = f^2 / (4 pi zeta D_r) (1/(B + mu) + 1/mu)`` (the science §3 C^f with the disk's own
        moduli and noise correlation time 1/D_r). 0 for pABP."""
        if self.model == "pabp":
            return 0.0
        B, mu = self.elastic_moduli()
        f = self.prefactor * self.f
        return float(f**2 / (4 * np.pi * self.zeta * self.D_r) * (1 / (B + mu) + 1 / mu))

    def __repr__(self) -> str:
        return (
            f"DiskLinearResponse(n_x={self.n_x}, n_y={self.n_y}, f={self.f!r}, tau={self.tau!r}, "
            f"model={self.model!r}, phi={self.phi!r}, prefactor={self.prefactor!r}, "
            f"D_r={self.D_r!r}, k={self.k!r}, zeta={self.zeta!r}, D={self.D!r}, "
            f"D_prime={self.D_prime!r})"
        )


def _times(t: float | np.ndarray) -> np.ndarray:
    """``t`` as a 1-D float array, every entry >= 0 (times since the lattice start)."""
    times = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if times.ndim != 1 or times.size == 0 or not np.all(times >= 0):
        raise ValueError(f"t = {t!r}: need t >= 0 (times since the lattice start), a number "
                         "or a 1-D array")
    return times


def disk_u2(n_x: int, n_y: int, f: float, tau: float, model: str = "pabp", phi: float = 1.0,
            prefactor: float = 1.0, D_r: float | None = None, **kwargs: float) -> float:
    """Linear-response ``<u^2>(N)`` of the disk crystal [length^2] (no fitted constant).

    Shorthand for ``DiskLinearResponse(n_x, n_y, f, tau, model, phi, prefactor, D_r,
    **kwargs).u2``; ``kwargs``: k, zeta, D, D_prime. Scales as f^2.
    """
    return DiskLinearResponse(n_x, n_y, f, tau, model, phi, prefactor, D_r, **kwargs).u2

