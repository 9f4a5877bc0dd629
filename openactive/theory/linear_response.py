"""Fit-free linear response of the disk crystal (SPEC §1) and the hexagonal vertex tiling (§2).

Going beyond the study, which fitted its constants (SPEC §3, last paragraph): linearise each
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
spacing squared and the crystal is far from melting (f well below the melting point of SPEC §5).
Checked against a NumPy simulation of the full nonlinear disk model (N = 256, tau = 25,
tests/theory, validate tier): ``<u^2>_sim / <u^2>_lin`` = 1.000 +- 0.003 (pABP, f = 0.01),
1.001 +- 0.002 (pABP, f = 0.04), 0.988 +- 0.011 (ABP, f = 0.01), 1.05 +- 0.02 (ABP, f = 0.04).

A consequence worth knowing (pABP): the linearised pair noise ``f B(q) n_q`` is ~ q^2 (the
pair force is a discrete Laplacian of the orientation field, not the divergence of a white
stress), so at O(f^2) ``<|u_q|^2> ~ q^2 -> 0`` and ``S(q) ~ q^4`` for ``q xi << 1``
(``xi ~ sqrt(A K / (zeta D_r))``, about 8-14 lattice spacings at tau = 25), crossing over to
``S ~ q^2`` for ``1/xi << q << 1/a``. By power counting, the white-stress law ``S ~ q^2`` of
SPEC §3 at the very smallest q then comes from O(f^4) link stresses such as
``f beta'(r) (n_mu - n_nu) (e . du)`` (the dependence of beta on the displacements; short-range
correlated, hence white), which the linear response leaves out. The O(f^2) ``<u^2>`` is
dominated by q ~ 1/a and is not affected.

Disk crystal (SPEC §1): ``U = sum_pairs (k/2)(D - r)^2 Theta(D - r)``, ``D = 2``; at phi = 1 the
first neighbours overlap (a = 1.905 < D), so every bond carries a compressive force
``U'(a) = -k (D - a)``, the pre-stress term of D(q). Noise, with orientations
``n_mu = u(theta_mu)``, ``<n_mu(t) . n_mu(0)> = exp(-D_r t)`` (D_r = 1/(2 tau) by default):
ABP ``lambda_q = c f n_q``; pABP ``lambda_q = c f B(q) n_q`` with
``B(q) = sum_{|e| < D'} beta(|e|) (1 - exp(i q . e))`` (real on the lattice), c the force
prefactor (1 by default, 1/2 in the study's pABP engine).

Vertex tiling (SPEC §2): regular hexagons of area A0 (edge ``l = sqrt(2 A0 / (3 sqrt 3))``,
perimeter 3.7224 sqrt(A0)), ``U = sum_i [k/(2 A0)(A_i - A0)^2 + k/2 (P_i - P0)^2]``. The
hexagon's perimeter exceeds P0 = 3.72, so every edge carries the tension k (P - P0) = 0.0024 k
sqrt(A0): the tiling is rigid but barely (see :class:`VertexLinearResponse`). jtVM: edge
tensions, OU of variance f^2 and rate 1/tau, ``lambda_mu = sum_edges T l_hat``; SPVM:
``lambda_mu = f n_mu`` with ``D_r`` (1/(2 tau) by default; the study's vertex engine uses
1/tau). The observable is the cell centroid (SPEC §4), linearised exactly.
"""

from __future__ import annotations

import numpy as np

from openactive.crystal import (
    brillouin_zone_reduce,
    lattice_box,
    lattice_spacing,
    lattice_wavevectors,
    mode_phases,
)

__all__ = [
    "stationary_covariance",
    "neighbour_vectors",
    "disk_dynamical_matrix",
    "pabp_kernel",
    "DiskLinearResponse",
    "disk_u2",
    "hexagon_vertices",
    "hexagon_energy_hessian",
    "hexagon_centroid_jacobian",
    "VertexLinearResponse",
    "vertex_u2",
]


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
    if not nu > 0 or not zeta > 0:
        raise ValueError(f"need nu > 0 and zeta > 0, got nu={nu!r}, zeta={zeta!r}")
    evals, V = np.linalg.eigh(D)
    if np.any(evals <= 0):
        bad = float(evals.min())
        raise ValueError(
            f"the dynamical matrix has a non-positive eigenvalue {bad:.3e}: the lattice is not "
            "stable (or q = 0 was included); linear response needs a rigid lattice"
        )
    rate = evals / zeta
    Ct = np.conj(np.swapaxes(V, -1, -2)) @ C @ V / zeta**2
    gk, gl = rate[..., :, None], rate[..., None, :]
    W = (1.0 / (gk + gl)) * (1.0 / (gk + nu) + 1.0 / (gl + nu))
    return V @ (Ct * W) @ np.conj(np.swapaxes(V, -1, -2))


def neighbour_vectors(a: float, r_max: float) -> np.ndarray:
    """All triangular-lattice vectors ``e`` with ``0 < |e| < r_max``, ``(M, 2)`` [length]."""
    n = int(np.ceil(r_max / (a * np.sqrt(3.0) / 2.0))) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    vec = i.ravel()[:, None] * np.array([a, 0.0]) + j.ravel()[:, None] * np.array(
        [a / 2.0, a * np.sqrt(3.0) / 2.0]
    )
    r = np.hypot(vec[:, 0], vec[:, 1])
    return vec[(r > 0) & (r < r_max)]


def disk_dynamical_matrix(q: np.ndarray, a: float, *, D: float = 2.0, k: float = 1.0) -> np.ndarray:
    """Dynamical matrix of the disk crystal at its triangular lattice (SPEC §1 pair energy).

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
    """``B(q) = sum_{|e| < D'} beta(|e|) (1 - exp(i q . e))``, ``beta(r) = 1 - r/D'`` (SPEC §1).

    The linearised pABP force is ``lambda_q = f B(q) n_q``; B is real on a lattice (the sine
    terms of +e and -e cancel) and ``B ~ q^2`` at small q: the noise is a stress.

    Returns:
        ``(...)`` real numpy.ndarray.
    """
    q = np.asarray(q, dtype=np.float64)
    e = neighbour_vectors(a, D_prime)
    beta = 1.0 - np.hypot(e[:, 0], e[:, 1]) / D_prime
    return (1.0 - np.cos(q @ e.T)) @ beta


def _check_arguments(model: str, models: tuple[str, ...], f: float, D_r: float | None,
                     **positive: float) -> None:
    """The argument checks shared by the linear-response classes (ValueError naming the
    argument, its value and the allowed range)."""
    if model not in models:
        raise ValueError(f"model must be {' or '.join(repr(m) for m in models)}, got {model!r}")
    for name, value in positive.items():
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if not np.isfinite(f) or f < 0:
        raise ValueError(f"f must be a finite number >= 0, got {f!r}")
    if D_r is not None and not (np.isfinite(D_r) and D_r > 0):
        raise ValueError(f"D_r must be a finite number > 0 or None, got {D_r!r}")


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

    def c_q0(self, q0: np.ndarray | None = None, r_max: float | None = None):
        """Translational correlation ``C_q0(r)`` (SPEC §4) in the Gaussian approximation.

        ``C_q0(r_ij) = exp(-<(q0 . (u_i - u_j))^2>/2)``,
        ``<(q0 . (u_i - u_j))^2> = (2/N) sum_q q0 . Sigma(q) q0 (1 - cos(q . r_ij))``, averaged
        over the lattice separations of each distance shell (as the pair average of SPEC §4).

        Args:
            q0: ``(2,)`` Bragg vector [1/length]; default :attr:`bragg_vector` (any of the six
                first ones gives the same shell averages).
            r_max: largest distance [length]; default half the smaller box side.

        Returns:
            ``(r, C)``: two 1-D numpy.ndarrays, distances [length] and C_q0.
        """
        q0 = self.bragg_vector if q0 is None else np.asarray(q0, dtype=np.float64)
        Lx, Ly = self.box
        r_max = 0.5 * min(Lx, Ly) if r_max is None else float(r_max)
        w = np.real(np.einsum("i,...ij,j->...", q0, self.covariance, q0))  # (n_y, n_x)
        theta1, theta2 = mode_phases(self._n_x, self._n_y)
        # lattice separations r = i e_1 + j e_2 within r_max, grouped into shells
        vecs = neighbour_vectors(self._a, r_max + 1e-9)
        ij = np.rint(
            vecs
            @ np.linalg.inv(np.array([[self._a, 0.0], [self._a / 2, self._a * np.sqrt(3) / 2]]))
        )
        dist = np.round(np.hypot(vecs[:, 0], vecs[:, 1]), 9)
        shells = np.unique(dist)
        C = np.empty(shells.size)
        for s, r in enumerate(shells):
            members = ij[dist == r]
            vals = []
            for i, j in members:
                var = 2.0 * np.mean(w * (1.0 - np.cos(i * theta1 + j * theta2)))
                vals.append(np.exp(-var / 2.0))
            C[s] = np.mean(vals)
        return shells, C


class DiskLinearResponse(_LinearResponse):
    """Linear response of the ABP / pABP disk crystal of SPEC §1 at small f, with no fit.

    ``zeta du_q/dt = -D(q) u_q + lambda_q`` with :func:`disk_dynamical_matrix` and
    ``lambda_q = c f n_q`` (ABP) or ``c f B(q) n_q`` (pABP, :func:`pabp_kernel`), c = prefactor;
    ``<n_q(t) n_q(0)^+> = (N/2) exp(-D_r |t|) I``. Exact to O(f^2) (module docstring).

    Args:
        n_x, n_y: lattice shape (n_y even), N = n_x n_y particles.
        f: active force [force], >= 0 (formula convention of SPEC §1).
        tau: orientation time [time], > 0: ``dtheta = sqrt(1/tau) eta``.
        model: ``"pabp"`` or ``"abp"``.
        phi: packing fraction of the lattice (a = lattice_spacing(phi, D)), default 1.
        prefactor: c, multiplies f in the active force (as ``Scene.force_prefactor``): 1 by
            default, 0.5 for the study's pABP engine.
        D_r: rotational diffusion rate [1/time]; default 1/(2 tau) (SPEC §1 convention,
            ``<u(t).u(0)> = exp(-t/(2 tau))``).
        k: pair stiffness [energy/length^2], default 1.
        zeta: friction, default 1.
        D: disk diameter [length], default 2.
        D_prime: pABP range D' [length], default 1.5 D.
    """

    def __init__(
        self,
        n_x: int,
        n_y: int,
        f: float,
        tau: float,
        model: str = "pabp",
        phi: float = 1.0,
        prefactor: float = 1.0,
        D_r: float | None = None,
        *,
        k: float = 1.0,
        zeta: float = 1.0,
        D: float = 2.0,
        D_prime: float | None = None,
    ) -> None:
        _check_arguments(model, ("pabp", "abp"), f, D_r,
                         tau=tau, phi=phi, k=k, zeta=zeta, D=D)
        D_prime = 1.5 * D if D_prime is None else float(D_prime)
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
        self.D_r = 1.0 / (2.0 * tau) if D_r is None else float(D_r)
        self.k, self.zeta, self.D, self.D_prime = float(k), float(zeta), float(D), D_prime
        self.a = a

    def dynamical_matrix(self, q: np.ndarray) -> np.ndarray:
        """:func:`disk_dynamical_matrix` of this crystal at ``(..., 2)`` q."""
        return disk_dynamical_matrix(q, self.a, D=self.D, k=self.k)

    def _mode_covariance(self, q: np.ndarray) -> np.ndarray:
        if self.model == "abp":
            amp = np.full(q.shape[:-1], (self.prefactor * self.f) ** 2 / 2.0)
        else:
            amp = (self.prefactor * self.f * pabp_kernel(q, self.a, self.D_prime)) ** 2 / 2.0
        C = amp[..., None, None] * np.eye(2)
        return stationary_covariance(self.dynamical_matrix(q), C, self.D_r, self.zeta)

    def elastic_moduli(self, q: float = 1e-4) -> tuple[float, float]:
        """``(B, mu)`` [energy/length^2] from the acoustic eigenvalues at small |q| along x:
        ``lambda_L = A (B + mu) q^2``, ``lambda_T = A mu q^2``, A = site area."""
        return _moduli_from(self.dynamical_matrix(np.array([q, 0.0])), q, 1, self._area)

    @property
    def _area(self) -> float:
        return self.a**2 * np.sqrt(3.0) / 2.0

    def log_slope(self) -> float:
        """ABP only: C of ``<u^2> = C log(L/a) + const`` at large N [length^2],
        ``C = f^2 / (4 pi zeta D_r) (1/(B + mu) + 1/mu)`` (the SPEC §3 C^f with the disk's own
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


def _moduli_from(Dq: np.ndarray, q: float, n_sub: int, area: float) -> tuple[float, float]:
    """Acoustic branch (two smallest eigenvalues at small q along x) -> (B, mu)."""
    evals, vecs = np.linalg.eigh(Dq)
    lam = evals[:2]
    # identify the longitudinal one: its eigenvector has the larger x-weight on the acoustic pair
    xw = [np.sum(np.abs(vecs[0::2, i]) ** 2) for i in range(2)]
    lam_L, lam_T = (lam[0], lam[1]) if xw[0] > xw[1] else (lam[1], lam[0])
    scale = n_sub / (area * q**2)
    mu = lam_T * scale
    return float(lam_L * scale - mu), float(mu)


def disk_u2(
    n_x: int,
    n_y: int,
    f: float,
    tau: float,
    model: str = "pabp",
    phi: float = 1.0,
    prefactor: float = 1.0,
    D_r: float | None = None,
    **kwargs,
) -> float:
    """Linear-response ``<u^2>(N)`` of the disk crystal [length^2] (no fitted constant).

    Shorthand for ``DiskLinearResponse(n_x, n_y, f, tau, model, phi, prefactor, D_r,
    **kwargs).u2``; ``kwargs``: k, zeta, D, D_prime. Scales as f^2.
    """
    return DiskLinearResponse(n_x, n_y, f, tau, model, phi, prefactor, D_r, **kwargs).u2


# ----------------------------------------------------------------------------- vertex model


def hexagon_vertices(A0: float = 1.0) -> np.ndarray:
    """The six vertices of the regular hexagon of area A0 centred at 0, anticlockwise from
    30 degrees (pointy-top: the cell centres form a triangular lattice with rows along x),
    ``(6, 2)`` [length]; edge ``l = sqrt(2 A0 / (3 sqrt 3))``."""
    ell = np.sqrt(2.0 * A0 / (3.0 * np.sqrt(3.0)))
    angles = np.deg2rad(30.0 + 60.0 * np.arange(6))
    return ell * np.column_stack([np.cos(angles), np.sin(angles)])


def _polygon_gradients(r: np.ndarray):
    """Area, perimeter, their gradients (2n,) and Hessians (2n, 2n) for polygon r (n, 2)."""
    n = r.shape[0]
    nxt, prv = np.roll(r, -1, axis=0), np.roll(r, 1, axis=0)
    area = 0.5 * np.sum(r[:, 0] * nxt[:, 1] - nxt[:, 0] * r[:, 1])
    gA = 0.5 * np.column_stack([nxt[:, 1] - prv[:, 1], prv[:, 0] - nxt[:, 0]]).ravel()
    hA = np.zeros((2 * n, 2 * n))
    for v in range(n):
        w = (v + 1) % n
        hA[2 * v, 2 * w + 1] += 0.5
        hA[2 * w + 1, 2 * v] += 0.5
        hA[2 * w, 2 * v + 1] -= 0.5
        hA[2 * v + 1, 2 * w] -= 0.5
    d = nxt - r
    ell = np.hypot(d[:, 0], d[:, 1])
    t = d / ell[:, None]
    perim = float(np.sum(ell))
    gP = np.zeros((n, 2))
    hP = np.zeros((2 * n, 2 * n))
    for v in range(n):
        w = (v + 1) % n
        gP[w] += t[v]
        gP[v] -= t[v]
        M = (np.eye(2) - np.outer(t[v], t[v])) / ell[v]
        for x, y, sign in ((v, v, 1), (w, w, 1), (v, w, -1), (w, v, -1)):
            hP[2 * x : 2 * x + 2, 2 * y : 2 * y + 2] += sign * M
    return float(area), perim, gA, gP.ravel(), hA, hP


def hexagon_energy_hessian(
    s0: float = 3.72, *, k: float = 1.0, A0: float = 1.0, vertices: np.ndarray | None = None
) -> np.ndarray:
    """Hessian of one cell's energy ``k/(2 A0)(A - A0)^2 + k/2 (P - P0)^2`` (SPEC §2), analytic.

    ``H = (k/A0)(grad A grad A^T + (A - A0) hess A) + k (grad P grad P^T + (P - P0) hess P)``,
    ``P0 = s0 sqrt(A0)``; the (P - P0) hess P term is the edge-tension pre-stress.

    Args:
        s0: target shape index, default 3.72.
        vertices: ``(6, 2)`` polygon (default :func:`hexagon_vertices`).

    Returns:
        ``(12, 12)`` numpy.ndarray, coordinates ordered (x0, y0, x1, y1, ...).
    """
    r = hexagon_vertices(A0) if vertices is None else np.asarray(vertices, dtype=np.float64)
    area, perim, gA, gP, hA, hP = _polygon_gradients(r)
    P0 = s0 * np.sqrt(A0)
    return (k / A0) * (np.outer(gA, gA) + (area - A0) * hA) + k * (
        np.outer(gP, gP) + (perim - P0) * hP
    )


def hexagon_centroid_jacobian(vertices: np.ndarray | None = None, A0: float = 1.0) -> np.ndarray:
    """Jacobian of the area centroid (SPEC §2) with respect to the vertices, analytic.

    ``r_c = S / (6 A)``, ``S = sum_v (r_v + r_{v+1}) c_v``, ``c_v = x_v y_{v+1} - x_{v+1} y_v``:
    ``d r_c = (dS - 6 r_c dA) / (6 A)``.

    Returns:
        ``(2, 12)`` numpy.ndarray: ``d r_c / d(x0, y0, x1, ...)``.
    """
    r = hexagon_vertices(A0) if vertices is None else np.asarray(vertices, dtype=np.float64)
    n = r.shape[0]
    nxt = np.roll(r, -1, axis=0)
    cv = r[:, 0] * nxt[:, 1] - nxt[:, 0] * r[:, 1]
    area = 0.5 * np.sum(cv)
    S = np.sum((r + nxt) * cv[:, None], axis=0)
    rc = S / (6 * area)
    dS = np.zeros((2, 2 * n))
    for v in range(n):
        w = (v + 1) % n
        s = r[v] + r[w]
        # c_v depends on r_v through (y_w, -x_w) and on r_w through (-y_v, x_v)
        dcv_v = np.array([r[w, 1], -r[w, 0]])
        dcv_w = np.array([-r[v, 1], r[v, 0]])
        dS[:, 2 * v : 2 * v + 2] += cv[v] * np.eye(2) + np.outer(s, dcv_v)
        dS[:, 2 * w : 2 * w + 2] += cv[v] * np.eye(2) + np.outer(s, dcv_w)
    gA = 0.5 * np.column_stack(
        [np.roll(r, -1, 0)[:, 1] - np.roll(r, 1, 0)[:, 1],
         np.roll(r, 1, 0)[:, 0] - np.roll(r, -1, 0)[:, 0]]
    ).ravel()  # fmt: skip
    return (dS - 6 * np.outer(rc, gA)) / (6 * area)


# vertex v (at 30 + 60 v degrees) of the cell at R is the vertex of sublattice _SUB[v] of the
# cell at R + _CELL[v] (in units of the primitive vectors a_1, a_2); A = the 90-degree vertex,
# B = the 30-degree vertex of a cell.
_SUB = (1, 0, 1, 0, 1, 0)
_CELL = ((0, 0), (0, 0), (-1, 0), (0, -1), (0, -1), (1, -1))


class VertexLinearResponse(_LinearResponse):
    """Linear response of the hexagonal vertex tiling (SPEC §2), jtVM or SPVM, with no fit.

    Two vertices (A, B) per cell; ``D(q) = T(q)^+ H_cell T(q)`` (4x4) with the analytic cell
    Hessian (:func:`hexagon_energy_hessian`) and ``T`` the Bloch map from the cell's six
    vertices to the two sublattice amplitudes. Noise: jtVM, three OU edge tensions per cell,
    ``C = f^2 sum_j b_j b_j^+``, ``b_j = (e_j, -exp(-i q . d_j) e_j)``, rate 1/tau; SPVM,
    ``C = (f^2/2) I_4``, rate D_r. The observable is the cell centroid,
    ``u_cell(q) = G(q) u_vertex(q)`` (:func:`hexagon_centroid_jacobian`).

    Where it stops holding: at s0 = 3.72 the hexagon's perimeter (3.7224) is barely above P0,
    the edge tension is 0.0024 and the shear modulus is mu = 2.25e-3 (B = 4.46,
    :meth:`elastic_moduli`). The soft (shear) modes are held only by that tension, so the
    response is linear only while the active forces are small against it: for jtVM at
    tau = 5, N = 16 cells, a fixed-topology NumPy simulation gives
    ``<u^2>_sim / <u^2>_lin = 0.79, 0.91, 0.98, 0.99`` at f = 4e-4, 2e-4, 1e-4, 5e-5, i.e. a
    relative correction of about ``-(f / 8e-4)^2`` (tests/theory, validate tier). The SPEC's
    f = 0.02 is deep in the nonlinear regime (T1 transitions occur). The slowest mode (a
    shear wave at q = 2 pi / Lx, n_x = n_y) relaxes over
    ``1/Gamma_min = 4 zeta N / (sqrt(3) (2 pi)^2 mu) ~ N / (17 mu)`` time units (420 at
    N = 16, 940 at N = 36), so a run must be many times longer than that to be compared.
    As s0 -> 3.7224 the shear modulus vanishes and the prediction diverges; above it the
    tiling is floppy and :func:`stationary_covariance` raises.

    Args:
        n_x, n_y: cell lattice shape (n_y even), N = n_x n_y cells.
        f: noise amplitude (jtVM tension rms, SPVM propulsion) [force], >= 0.
        tau: correlation time [time], > 0.
        model: ``"jtvm"`` or ``"spvm"``.
        s0: target shape index P0 / sqrt(A0), default 3.72.
        D_r: SPVM rotational diffusion [1/time]; default 1/(2 tau) (SPEC §1 convention); the
            study's vertex engine uses 1/tau.
        k: stiffness, default 1; A0: target area, default 1; zeta: vertex friction, default 1.
    """

    def __init__(
        self,
        n_x: int,
        n_y: int,
        f: float,
        tau: float,
        model: str = "jtvm",
        s0: float = 3.72,
        D_r: float | None = None,
        *,
        k: float = 1.0,
        A0: float = 1.0,
        zeta: float = 1.0,
    ) -> None:
        _check_arguments(model, ("jtvm", "spvm"), f, D_r,
                         tau=tau, s0=s0, k=k, A0=A0, zeta=zeta)
        self.ell = float(np.sqrt(2.0 * A0 / (3.0 * np.sqrt(3.0))))
        super().__init__(n_x, n_y, np.sqrt(3.0) * self.ell)
        self.f, self.tau, self.model, self.s0 = float(f), float(tau), model, float(s0)
        self.D_r = 1.0 / (2.0 * tau) if D_r is None else float(D_r)
        self.k, self.A0, self.zeta = float(k), float(A0), float(zeta)
        self._verts = hexagon_vertices(A0)
        self._H = hexagon_energy_hessian(s0, k=k, A0=A0)
        self._J = hexagon_centroid_jacobian(self._verts)
        a1 = np.array([self._a, 0.0])
        a2 = np.array([self._a / 2.0, self._a * np.sqrt(3.0) / 2.0])
        self._a1, self._a2 = a1, a2
        # edges from A (vertex 1 of a cell) to its three B neighbours
        rA = self._verts[1]
        self._d = np.array([self._verts[0] - rA, self._verts[2] - rA, [0.0, self.ell]])

    def _bloch(self, q: np.ndarray) -> np.ndarray:
        """``(..., 12, 4)`` T(q): the cell's vertex v displacement = exp(i q . delta_v) U_s."""
        T = np.zeros(q.shape[:-1] + (12, 4), dtype=np.complex128)
        ph = np.exp(1j * (q @ self._verts.T))  # (..., 6)
        for v in range(6):
            s = _SUB[v]
            T[..., 2 * v, 2 * s] = ph[..., v]
            T[..., 2 * v + 1, 2 * s + 1] = ph[..., v]
        return T

    def dynamical_matrix(self, q: np.ndarray) -> np.ndarray:
        """``(..., 4, 4)`` Hermitian D(q) on (A_x, A_y, B_x, B_y) [energy/length^2]."""
        q = np.asarray(q, dtype=np.float64)
        T = self._bloch(q)
        D = np.conj(np.swapaxes(T, -1, -2)) @ self._H @ T
        return 0.5 * (D + np.conj(np.swapaxes(D, -1, -2)))

    def noise_covariance(self, q: np.ndarray) -> np.ndarray:
        """``(..., 4, 4)`` C(q) of the linearised active force (class docstring) [force^2]."""
        q = np.asarray(q, dtype=np.float64)
        if self.model == "spvm":
            return np.broadcast_to(self.f**2 / 2.0 * np.eye(4), q.shape[:-1] + (4, 4)).copy()
        C = np.zeros(q.shape[:-1] + (4, 4), dtype=np.complex128)
        for d in self._d:
            e = d / np.hypot(*d)
            b = np.zeros(q.shape[:-1] + (4,), dtype=np.complex128)
            b[..., 0:2] = e
            b[..., 2:4] = -np.exp(-1j * (q @ d))[..., None] * e
            C += b[..., :, None] * np.conj(b[..., None, :])
        return self.f**2 * C

    def centroid_map(self, q: np.ndarray) -> np.ndarray:
        """``(..., 2, 4)`` G(q): cell-centroid mode from the vertex modes."""
        return self._J @ self._bloch(np.asarray(q, dtype=np.float64))

    def vertex_covariance(self, q: np.ndarray) -> np.ndarray:
        """``(..., 4, 4)`` stationary ``<U_q U_q^+>/N`` of the vertex modes [length^2]."""
        nu = 1.0 / self.tau if self.model == "jtvm" else self.D_r
        return stationary_covariance(self.dynamical_matrix(q), self.noise_covariance(q), nu,
                                     self.zeta)  # fmt: skip

    def _mode_covariance(self, q: np.ndarray) -> np.ndarray:
        G = self.centroid_map(q)
        return G @ self.vertex_covariance(q) @ np.conj(np.swapaxes(G, -1, -2))

    def elastic_moduli(self, q: float = 1e-4) -> tuple[float, float]:
        """``(B, mu)`` [energy/area] from the acoustic eigenvalues at small |q| along x
        (``lambda = A0 K q^2 / 2`` for the two vertices per cell)."""
        evals, vecs = np.linalg.eigh(self.dynamical_matrix(np.array([q, 0.0])))
        # acoustic = the two smallest; longitudinal has its weight on the x components
        xw = [np.sum(np.abs(vecs[0::2, i]) ** 2) for i in range(2)]
        lam_L, lam_T = (evals[0], evals[1]) if xw[0] > xw[1] else (evals[1], evals[0])
        scale = 2.0 / (self.A0 * q**2)
        return float((lam_L - lam_T) * scale), float(lam_T * scale)

    def __repr__(self) -> str:
        return (
            f"VertexLinearResponse(n_x={self.n_x}, n_y={self.n_y}, f={self.f!r}, "
            f"tau={self.tau!r}, model={self.model!r}, s0={self.s0!r}, D_r={self.D_r!r}, "
            f"k={self.k!r}, A0={self.A0!r}, zeta={self.zeta!r})"
        )


def vertex_u2(
    n_x: int,
    n_y: int,
    f: float,
    tau: float,
    model: str = "jtvm",
    s0: float = 3.72,
    D_r: float | None = None,
    **kwargs,
) -> float:
    """Linear-response ``<u^2>(N)`` of the cell centroids of the hexagonal tiling [length^2].

    Shorthand for ``VertexLinearResponse(n_x, n_y, f, tau, model, s0, D_r, **kwargs).u2``;
    ``kwargs``: k, A0, zeta. Valid only for f of order 1e-4 at s0 = 3.72
    (:class:`VertexLinearResponse`).
    """
    return VertexLinearResponse(n_x, n_y, f, tau, model, s0, D_r, **kwargs).u2
