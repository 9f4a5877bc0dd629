"""Fit-free linear response of the hexagonal vertex tiling (science §2), jtVM and SPVM.

The tiling linearised about its regular hexagons and solved mode by mode with the machinery of
:mod:`openactive.theory.linear_response`. Here: the cell's geometry (:func:`hexagon_vertices`),
its analytic energy Hessian (:func:`hexagon_energy_hessian`) and centroid Jacobian
(:func:`hexagon_centroid_jacobian`), and :class:`VertexLinearResponse`, which assembles them
into the 4x4 dynamical matrix of the two vertices per cell.

Regular hexagons of area A0 (edge ``l = sqrt(2 A0 / (3 sqrt 3))``, perimeter
3.7224 sqrt(A0)), ``U = sum_i [k/(2 A0)(A_i - A0)^2 + k/2 (P_i - P0)^2]``. The hexagon's
perimeter exceeds P0 = 3.72, so every edge carries the tension k (P - P0) = 0.0024 k
sqrt(A0): the tiling is rigid but barely (see :class:`VertexLinearResponse`). jtVM: edge
tensions, OU of variance f^2 and rate 1/tau, ``lambda_mu = sum_edges T l_hat``; SPVM:
``lambda_mu = f n_mu`` with ``D_r`` (1/(2 tau) by default; the study's vertex engine uses
1/tau). The observable is the cell centroid (science §4), linearised exactly.
"""

from __future__ import annotations

import numpy as np

from openactive import units
from openactive.theory.linear_response import (
    _acoustic_eigenvalues,
    _check_arguments,
    _LinearResponse,
    stationary_covariance,
)

__all__ = [
    "VERTEX_MODELS",
    "hexagon_vertices",
    "hexagon_energy_hessian",
    "hexagon_centroid_jacobian",
    "VertexLinearResponse",
    "vertex_u2",
]


#: The vertex models: junction tensions (``jtvm``, pair-wise, the default) and self-propelled
#: vertices (``spvm``, particle-wise).
VERTEX_MODELS = ("jtvm", "spvm")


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
    s0: float = units.SHAPE_INDEX, *, k: float = 1.0, A0: float = 1.0,
    vertices: np.ndarray | None = None
) -> np.ndarray:
    """Hessian of one cell's energy ``k/(2 A0)(A - A0)^2 + k/2 (P - P0)^2`` (science §2), analytic.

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
    """Jacobian of the area centroid (science §2) with respect to the vertices, analytic.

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
    """Linear response of the hexagonal vertex tiling (science §2), jtVM or SPVM, with no fit.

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
    relative correction of about ``-(f / 8e-4)^2`` (tests/theory, validate tier). Science §2's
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
        D_r: SPVM rotational diffusion [1/time]; default 1/(2 tau) (science §1 convention); the
            study's vertex engine uses 1/tau.
        k: stiffness, default 1; A0: target area, default 1; zeta: vertex friction, default 1.
    """

    def __init__(self, n_x: int, n_y: int, f: float, tau: float, model: str = "jtvm",
                 s0: float = units.SHAPE_INDEX, D_r: float | None = None, *, k: float = 1.0,
                 A0: float = 1.0, zeta: float = 1.0) -> None:
        _check_arguments(model, VERTEX_MODELS, f, D_r,
                         tau=tau, s0=s0, k=k, A0=A0, zeta=zeta)
        self.ell = float(np.sqrt(2.0 * A0 / (3.0 * np.sqrt(3.0))))
        super().__init__(n_x, n_y, np.sqrt(3.0) * self.ell)
        self.f, self.tau, self.model, self.s0 = float(f), float(tau), model, float(s0)
        self.D_r = units.default_D_r(tau) if D_r is None else float(D_r)
        self.k, self.A0, self.zeta = float(k), float(A0), float(zeta)
        self._verts = hexagon_vertices(A0)
        self._H = hexagon_energy_hessian(s0, k=k, A0=A0)
        self._J = hexagon_centroid_jacobian(self._verts)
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

    @property
    def noise_rate(self) -> float:
        """Decay rate of the active force's correlation [1/time]: 1/tau of the OU tensions
        (jtVM), D_r of the angles (SPVM)."""
        return 1.0 / self.tau if self.model == "jtvm" else self.D_r

    def mode_terms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """``(D(q), C(q), nu, G(q))``: stiffness, noise covariance and rate of the vertex
        modes at ``(..., 2)`` q, and the map G to the cell-centroid observable."""
        return (self.dynamical_matrix(q), self.noise_covariance(q), self.noise_rate,
                self.centroid_map(q))

    def vertex_covariance(self, q: np.ndarray) -> np.ndarray:
        """``(..., 4, 4)`` stationary ``<U_q U_q^+>/N`` of the vertex modes [length^2]."""
        return stationary_covariance(self.dynamical_matrix(q), self.noise_covariance(q),
                                     self.noise_rate, self.zeta)

    def _mode_covariance(self, q: np.ndarray) -> np.ndarray:
        G = self.centroid_map(q)
        return G @ self.vertex_covariance(q) @ np.conj(np.swapaxes(G, -1, -2))

    def elastic_moduli(self, q: float = 1e-4) -> tuple[float, float]:
        """``(B, mu)`` [energy/area] from the acoustic eigenvalues at small |q| along x
        (``lambda = A0 K q^2 / 2`` for the two vertices per cell)."""
        lam_L, lam_T = _acoustic_eigenvalues(self.dynamical_matrix(np.array([q, 0.0])))
        scale = 2.0 / (self.A0 * q**2)
        return float((lam_L - lam_T) * scale), float(lam_T * scale)

    def __repr__(self) -> str:
        return (
            f"VertexLinearResponse(n_x={self.n_x}, n_y={self.n_y}, f={self.f!r}, "
            f"tau={self.tau!r}, model={self.model!r}, s0={self.s0!r}, D_r={self.D_r!r}, "
            f"k={self.k!r}, A0={self.A0!r}, zeta={self.zeta!r})"
        )


def vertex_u2(n_x: int, n_y: int, f: float, tau: float, model: str = "jtvm",
              s0: float = units.SHAPE_INDEX,
              D_r: float | None = None, **kwargs: float) -> float:
    """Linear-response ``<u^2>(N)`` of the cell centroids of the hexagonal tiling [length^2].

    Shorthand for ``VertexLinearResponse(n_x, n_y, f, tau, model, s0, D_r, **kwargs).u2``;
    ``kwargs``: k, A0, zeta. Valid only for f of order 1e-4 at s0 = 3.72
    (:class:`VertexLinearResponse`).
    """
    return VertexLinearResponse(n_x, n_y, f, tau, model, s0, D_r, **kwargs).u2
