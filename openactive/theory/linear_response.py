"""Fit-free linear response of a crystal of cells: its exact stationary covariance and observables.

Going beyond the study, which fitted its constants (science §3, last paragraph): linearise each
model about its perfect lattice and solve the resulting linear SDE exactly, mode by mode.
For a Bravais lattice of cells (one disk, or one hexagon with two vertices) and
``u_q^(s) = sum_{mu in s} exp(-i q . r_mu^0) u_mu`` per sublattice s::

    zeta du_q/dt = -D(q) u_q + lambda_q,     <lambda_q(t) lambda_q(t')^+> = N C(q) e^{-nu |t-t'|},

with ``D(q)`` the dynamical matrix (Hessian of the energy at the lattice, pre-stress included)
and ``C(q)`` the linearised active noise. The stationary covariance
``Sigma(q) = <u_q u_q^+> / N`` solves a Lyapunov problem per q; in the eigenbasis
``D = V diag(zeta Gamma) V^+`` it is (:func:`stationary_covariance`)::

    Sigma = V [ (V^+ C V / zeta^2) o W ] V^+,
    W_kl = 1/(Gamma_k + Gamma_l) [1/(Gamma_k + nu) + 1/(Gamma_l + nu)].

From Sigma: ``<|u_q|^2>/N = tr Sigma``, ``<u^2>(N) = (1/N) sum_{q != 0} tr Sigma`` (exact for
that N), ``S(q) = q . Sigma q`` at small q (the linearised ``(1/N)<|sum_j e^{-i q.r_j}|^2>``), and
``C_q0(r) = exp(-<(q0 . (u_i - u_j))^2>/2)`` (second-order cumulant), all with no fitted constant.
The linearisation is exact to O(f^2): it holds while ``<u^2>`` is small against the lattice
spacing squared and the crystal is far from melting (f well below the melting point of science §5).

Here: :func:`stationary_covariance` (the Lyapunov solution above), :func:`neighbour_vectors`
(the lattice vectors within a range) and the base class of the two models, which turns a
model's per-mode covariance into these observables. The models are
:class:`~openactive.theory.disk_response.DiskLinearResponse` (disks, science §1) and
:class:`~openactive.theory.vertex_response.VertexLinearResponse` (the hexagonal tiling, §2).
"""

from __future__ import annotations

import numpy as np

from openactive import checks
from openactive.crystal import (
    brillouin_zone_reduce,
    lattice_box,
    lattice_wavevectors,
)

__all__ = ["stationary_covariance", "transient_covariance", "transient_weights",
           "modal_noise", "neighbour_vectors"]


def stationary_covariance(D: np.ndarray, C: np.ndarray, nu: float, zeta: float = 1.0) -> np.ndarray:
    """Exact stationary covariance of ``zeta du/dt = -D u + lambda`` with coloured noise.

    ``<lambda(t) lambda(t')^+> = C exp(-nu |t - t'|)``. Solves the Lyapunov equation of the
    augmented linear system (u, lambda) in closed form (module docstring).

    Args:
        D: ``(..., n, n)`` Hermitian positive-definite stiffness [energy/length^2].
        C: ``(..., n, n)`` Hermitian noise covariance [force^2].
        nu: noise decay rate [1/time], > 0.
        zeta: friction, > 0.

    Returns:
        ``(..., n, n)`` complex numpy.ndarray ``<u u^+>`` [length^2].

    Raises:
        ValueError: if a mode of D is not strictly stable.
    """
    rate, V, Ct = modal_noise(D, C, nu, zeta)
    gk, gl = rate[..., :, None], rate[..., None, :]
    W = (1.0 / (gk + gl)) * (1.0 / (gk + nu) + 1.0 / (gl + nu))
    return V @ (Ct * W) @ np.conj(np.swapaxes(V, -1, -2))


def modal_noise(D: np.ndarray, C: np.ndarray, nu: float, zeta: float = 1.0
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Gamma, V, V^+ C V / zeta^2)``: the mode rates [1/time] and eigenvectors of
    ``D = V diag(zeta Gamma) V^+`` and the noise in that basis, after checking the arguments
    (what :func:`stationary_covariance` and :func:`transient_covariance` start from).

    Raises:
        ValueError: nu or zeta not > 0, or a mode of D not strictly stable.
    """
    if not nu > 0 or not zeta > 0:
        raise ValueError(f"need nu > 0 and zeta > 0, got nu={nu!r}, zeta={zeta!r}")
    evals, V = np.linalg.eigh(D)
    if np.any(evals <= 0):
        bad = float(evals.min())
        raise ValueError(
            f"the dynamical matrix has a non-positive eigenvalue {bad:.3e}: the lattice is not "
            "stable (or q = 0 was included); linear response needs a rigid lattice"
        )
    return evals / zeta, V, np.conj(np.swapaxes(V, -1, -2)) @ C @ V / zeta**2


def _decay_integral(a: np.ndarray, t: float) -> np.ndarray:
    """``int_0^t e^{-a x} dx = (1 - e^{-a t}) / a`` (``t`` at a = 0), for a >= 0."""
    a = np.asarray(a, dtype=np.float64)
    small = np.abs(a * t) < 1e-8
    safe = np.where(small, 1.0, a)
    return np.where(small, t * (1.0 - 0.5 * a * t), -np.expm1(-safe * t) / safe)


def _one_sided(A: np.ndarray, B: np.ndarray, t: float) -> np.ndarray:
    """``int_0^t dx e^{-A x} (1 - e^{-(B - A) x}) / (B - A) = (E(A) - E(B)) / (B - A)``,
    E = :func:`_decay_integral`, for A, B > 0, with its limit where B -> A."""
    d = B - A
    near = np.abs(d) <= 1e-6 * np.maximum(A, B)
    safe = np.where(near, 1.0, d)
    # the limit -dE/dA = (E(A) - t e^{-A t}) / A
    limit = (_decay_integral(A, t) - t * np.exp(-A * t)) / A
    return np.where(near, limit, (_decay_integral(A, t) - _decay_integral(B, t)) / safe)


def transient_covariance(D: np.ndarray, C: np.ndarray, nu: float, t: float,
                         zeta: float = 1.0) -> np.ndarray:
    """Covariance ``<u(t) u(t)^+>`` of ``zeta du/dt = -D u + lambda`` started at u(0) = 0 with
    the noise already stationary, ``<lambda(s) lambda(s')^+> = C exp(-nu |s - s'|)`` (a
    crystal started on its lattice sites with random orientations, science §1).

    In the eigenbasis of :func:`stationary_covariance`, ``Sigma(t) = V [(V^+ C V / zeta^2) o
    W(t)] V^+`` with ``W_kl(t) = int_0^t int_0^t e^{-Gamma_k x - Gamma_l y - nu |x - y|} dx dy``
    (in closed form; W(t) -> the stationary W as t -> infinity, and ~ t^2 for small t).

    Args:
        D, C, nu, zeta: as for :func:`stationary_covariance`.
        t: time since the start [time], >= 0.

    Returns:
        ``(..., n, n)`` complex numpy.ndarray ``<u(t) u(t)^+>`` [length^2].
    """
    if not t >= 0:
        raise ValueError(f"t = {t!r}: need t >= 0 (time since the lattice start)")
    rate, V, Ct = modal_noise(D, C, nu, zeta)
    W = transient_weights(rate[..., :, None], rate[..., None, :], nu, t)
    return V @ (Ct * W) @ np.conj(np.swapaxes(V, -1, -2))


def transient_weights(gk: np.ndarray, gl: np.ndarray, nu: float, t: float) -> np.ndarray:
    """``W_kl(t) = int_0^t int_0^t e^{-gk x - gl y - nu |x - y|} dx dy`` for rates gk, gl > 0
    [1/time] (broadcast), the weights of :func:`transient_covariance`: the halves y < x and
    y > x of the double integral, each a difference of one-sided decay integrals."""
    return _one_sided(gk + nu, gk + gl, t) + _one_sided(gl + nu, gk + gl, t)


def neighbour_vectors(a: float, r_max: float) -> np.ndarray:
    """All triangular-lattice vectors ``e`` with ``0 < |e| < r_max``, ``(M, 2)`` [length]."""
    n = int(np.ceil(r_max / (a * np.sqrt(3.0) / 2.0))) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    vec = i.ravel()[:, None] * np.array([a, 0.0]) + j.ravel()[:, None] * np.array(
        [a / 2.0, a * np.sqrt(3.0) / 2.0]
    )
    r = np.hypot(vec[:, 0], vec[:, 1])
    return vec[(r > 0) & (r < r_max)]


def _check_arguments(model: str, models: tuple[str, ...], f: float, D_r: float | None,
                     **positive: float) -> None:
    """The argument checks shared by the linear-response classes (ValueError naming the
    argument, its value and the allowed range)."""
    checks.choice("model", model, models)
    for name, value in positive.items():
        checks.real(name, value, 0.0, low_open=True)
    checks.real("f", f, 0.0)
    if D_r is not None:
        checks.real("D_r", D_r, 0.0, low_open=True)


class _LinearResponse:
    """Shared by the disk and vertex predictions: a Bravais lattice of N = n_x n_y cells of
    spacing ``a_cell`` and, per mode, the 2x2 covariance of the observed displacement."""

    def __init__(self, n_x: int, n_y: int, a_cell: float) -> None:
        for name, value, even in (("n_x", n_x, False), ("n_y", n_y, True)):
            if isinstance(value, bool) or int(value) != value or value < 2 or (even and value % 2):
                raise ValueError(
                    f"{name} must be an integer >= 2{' and even' if even else ''}, got {value!r}"
                )
        self._n_x, self._n_y, self._a = int(n_x), int(n_y), float(a_cell)
        self._q = lattice_wavevectors(self._n_x, self._n_y, self._a)
        self._cov: np.ndarray | None = None

    def _mode_covariance(self, q: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """``(rate, noise, weight, nu)`` of every eigenmode of D(q) at the grid's q != 0
        (subclasses provide ``mode_terms`` and ``zeta``): its relaxation rate lambda / zeta
        [1/time], the OU noise on its amplitude ``v^+ C v / zeta^2``, its weight in the
        observed displacement (``|G v|^2``, 1 where the modes are the displacements), and
        the noise's rate nu. Cross-correlations between eigenmodes are left out."""
        q = self._q.reshape(-1, 2)[1:]
        D, C, nu, G = self.mode_terms(q)
        lam, V = np.linalg.eigh(D)
        noise = np.real(np.einsum("...ik,...ij,...jk->...k", V.conj(), C, V)) / self.zeta**2
        weight = (np.ones_like(lam) if G is None
                  else np.sum(np.abs(G @ V) ** 2, axis=-2))
        return lam / self.zeta, noise, weight, float(nu)

    def _driven_modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """:meth:`_modes` with the relaxing ones only (rate > 0), flattened, and a rate equal
        to nu moved off it by 1e-6 (the closed forms' removable G = nu)."""
        G, c, w, nu = self._modes()
        keep = G > 0
        G, c, w = G[keep], c[keep], w[keep]
        return np.where(np.abs(G - nu) < 1e-9 * nu, G * (1 + 1e-6), G), c, w, nu

    def slowest_relaxation_time(self) -> float:
        """``zeta / min_{q != 0} eigenvalue of D(q)`` [time]: the relaxation time of the
        slowest mode (a shear wave at q_min = 2 pi / L; it grows as L^2)."""
        return float(1.0 / self._modes()[0].min())

    def relaxed_fraction(self, t_start: float, t_end: float, points: int = 201) -> float:
        """The mean over ``[t_start, t_end]`` [time] of <u^2>(t) / <u^2>(infinity) after an
        ordered start (every mode at 0, the noise already stationary, as a run starts): how
        far a window of a run from the lattice or tiling has come towards the steady <u^2>.

        Each eigenmode's variance grows as
        ``V(t) = 2c/(G + nu) [(1 - e^{-2Gt})/(2G) - (e^{-(G+nu)t} - e^{-2Gt})/(G - nu)]``
        to ``c / (G (G + nu))``; the modes are summed with their weights (cross-correlations
        between eigenmodes left out) and the ratio averaged over ``points`` times.
        """
        if not 0.0 <= t_start <= t_end:
            raise ValueError(f"need 0 <= t_start <= t_end, got {t_start!r}, {t_end!r}")
        G, c, w, nu = self._driven_modes()
        t = np.linspace(t_start, t_end, points)[:, None]
        grown = 2 * c / (G + nu) * (-np.expm1(-2 * G * t) / (2 * G)
                                    - (np.exp(-(G + nu) * t) - np.exp(-2 * G * t)) / (G - nu))
        final = c / (G * (G + nu))
        return float(np.mean((grown * w).sum(axis=1)) / np.sum(final * w))

    def u2_correlation_time(self) -> float:
        """Integrated autocorrelation time of the series <u^2>(t) in the steady state [time].

        Each eigenmode is an OU-driven linear mode, ``dx/dt = -G x + xi``,
        ``<xi(t) xi(0)> = c e^{-nu |t|}``, with stationary correlation
        ``C(t) = c (G e^{-nu t} - nu e^{-G t}) / (G (G^2 - nu^2))``; <u^2> sums the modes'
        ``|x|^2`` with their weights w, so (Isserlis) its autocovariance is
        ``sum w^2 C(t)^2`` and ``tau = sum w^2 int_0^inf C^2 dt / sum w^2 C(0)^2``, with
        ``int C^2 = c^2 [G^2/(2 nu) + nu^2/(2 G) - 2 G nu/(G + nu)] / (G^2 (G^2 - nu^2)^2)``.
        The slow modes weigh in where the noise reaches them (ABP's force noise: tau grows
        with the slowest relaxation time; pABP's, which vanishes as q -> 0: it does not)."""
        G, c, w, nu = self._driven_modes()
        c0 = c / (G * (G + nu))
        integral = c**2 * (G**2 / (2 * nu) + nu**2 / (2 * G) - 2 * G * nu / (G + nu)) / (
            G**2 * (G**2 - nu**2) ** 2)
        return float(np.sum(w**2 * integral) / np.sum(w**2 * c0**2))

    @property
    def n_x(self) -> int:
        return self._n_x

    @property
    def n_y(self) -> int:
        return self._n_y

    @property
    def N(self) -> int:
        """Number of cells (particles for the disk model)."""
        return self._n_x * self._n_y

    @property
    def box(self) -> tuple[float, float]:
        """``(Lx, Ly)`` [length]."""
        return lattice_box(self._n_x, self._n_y, self._a)

    @property
    def a(self) -> float:
        """Lattice spacing of the cells [length] (:mod:`openactive.crystal`'s ``a``)."""
        return self._a

    @property
    def wavevectors(self) -> np.ndarray:
        """``(n_y, n_x, 2)`` the mode grid of :func:`~openactive.crystal.lattice_wavevectors`
        (index ``[n, m]``, not reduced; :attr:`q` is it reduced) [1/length], read-only."""
        q = self._q.view()
        q.flags.writeable = False
        return q

    @property
    def q(self) -> np.ndarray:
        """``(n_y, n_x, 2)`` mode wavevectors, reduced to the first Brillouin zone [1/length]."""
        return brillouin_zone_reduce(self._q, self._a)

    @property
    def covariance(self) -> np.ndarray:
        """``(n_y, n_x, 2, 2)`` complex ``<u_q u_q^+> / N`` [length^2]; zero at q = 0."""
        if self._cov is None:
            q = self._q.reshape(-1, 2)
            cov = np.zeros((q.shape[0], 2, 2), dtype=np.complex128)
            cov[1:] = self._mode_covariance(q[1:])  # index 0 is q = 0 (n = m = 0)
            self._cov = cov.reshape(self._n_y, self._n_x, 2, 2)
        return self._cov

    @property
    def u_q2(self) -> np.ndarray:
        """``(n_y, n_x)`` ``<|u_q|^2> / N`` [length^2] (0 at q = 0)."""
        return np.real(np.trace(self.covariance, axis1=-2, axis2=-1))

    @property
    def u2(self) -> float:
        """``<u^2>(N) = (1/N^2) sum_{q != 0} <|u_q|^2>`` [length^2], exact for this N."""
        return float(np.mean(self.u_q2))

    @property
    def structure_factor(self) -> np.ndarray:
        """``(n_y, n_x)`` linearised ``S(q) = <|q . u_q|^2> / N`` at :attr:`q` (valid at small q,
        ``|q| << 2 pi / a``; the O(f^2) term, see the module docstring for pABP)."""
        q = self.q.astype(np.complex128)
        return np.real(np.einsum("...i,...ij,...j->...", q, self.covariance, q))

    @property
    def bragg_vector(self) -> np.ndarray:
        """``(2,)`` the default q0 = (0, 4 pi / (sqrt(3) a)), a first Bragg peak [1/length]."""
        return np.array([0.0, 4.0 * np.pi / (np.sqrt(3.0) * self._a)])

    def c_q0(self, q0: np.ndarray | None = None, r_max: float | None = None, *,
             covariance: np.ndarray | None = None, counts: bool = False):
        """Translational correlation ``C_q0(r)`` (science §4) in the Gaussian approximation.

        ``C_q0(r_ij) = exp(-<(q0 . (u_i - u_j))^2>/2)``,
        ``<(q0 . (u_i - u_j))^2> = (2/N) sum_q q0 . Sigma(q) q0 (1 - cos(q . r_ij))``, averaged
        over the lattice separations of each distance shell (as the pair average of science §4).

        Args:
            q0: ``(2,)`` Bragg vector [1/length]; default :attr:`bragg_vector` (any of the six
                first ones gives the same shell averages).
            r_max: largest distance [length]; default half the smaller box side.
            covariance: ``(n_y, n_x, 2, 2)`` mode covariance to use instead of the stationary
                :attr:`covariance` (for example a run's steady window after the lattice
                start, ``DiskLinearResponse.covariance_at``).
            counts: also return the number of lattice separations in each shell (the weights
                of a pair average over several shells).

        Returns:
            ``(r, C)``: two 1-D numpy.ndarrays, distances [length] and C_q0; ``(r, C, n)``
            with ``counts``.
        """
        q0 = self.bragg_vector if q0 is None else np.asarray(q0, dtype=np.float64)
        Lx, Ly = self.box
        r_max = 0.5 * min(Lx, Ly) if r_max is None else float(r_max)
        cov = self.covariance if covariance is None else np.asarray(covariance)
        if cov.shape != (self._n_y, self._n_x, 2, 2):
            raise ValueError(f"covariance has shape {cov.shape}, need "
                             f"{(self._n_y, self._n_x, 2, 2)} (n_y, n_x, 2, 2)")
        w = np.real(np.einsum("i,...ij,j->...", q0, cov, q0))  # (n_y, n_x)
        # lattice separations r = i e_1 + j e_2 within r_max, grouped into shells
        vecs = neighbour_vectors(self._a, r_max + 1e-9)
        ij = np.rint(
            vecs
            @ np.linalg.inv(np.array([[self._a, 0.0], [self._a / 2, self._a * np.sqrt(3) / 2]]))
        ).astype(np.int64)
        dist = np.round(np.hypot(vecs[:, 0], vecs[:, 1]), 9)
        shells, shell = np.unique(dist, return_inverse=True)
        var = 2.0 * (w.mean() - self._mode_mean_cos(w, ij[:, 0], ij[:, 1]))
        n = np.bincount(shell)
        C = np.bincount(shell, weights=np.exp(-var / 2.0)) / n
        return (shells, C, n) if counts else (shells, C)

    def _mode_mean_cos(self, w: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """``(1/N) sum_q w(q) cos(q . (i e_1 + j e_2))`` for integer separations (i, j), all at
        once by two inverse FFTs of the mode grid. With
        :func:`~openactive.crystal.mode_phases`, ``q_nm . r =
        2 pi m (i + j/2) / n_x + 2 pi n j / n_y``: a DFT at (j mod n_y, (i + floor(j/2)) mod
        n_x), times ``e^{i pi m / n_x}`` on the grid when j is odd (the half-column shift of
        odd rows)."""
        m = np.arange(self._n_x)
        odd = j % 2
        out = np.empty(i.shape, dtype=np.float64)
        for parity in (0, 1):
            grid = w * np.exp(1j * np.pi * parity * m / self._n_x)[None, :]
            mean = np.real(np.fft.ifft2(grid))  # (1/N) sum_{n,m} grid e^{+2 pi i (...)}
            sel = odd == parity
            out[sel] = mean[j[sel] % self._n_y, (i[sel] + j[sel] // 2) % self._n_x]
        return out


def _acoustic_eigenvalues(Dq: np.ndarray) -> tuple[float, float]:
    """``(lambda_L, lambda_T)``: the acoustic pair (two smallest eigenvalues) of ``D(q)`` at a
    small q along x; the longitudinal one's eigenvector has the larger weight on the x
    components."""
    evals, vecs = np.linalg.eigh(Dq)
    xw = [np.sum(np.abs(vecs[0::2, i]) ** 2) for i in range(2)]
    return (evals[0], evals[1]) if xw[0] > xw[1] else (evals[1], evals[0])
