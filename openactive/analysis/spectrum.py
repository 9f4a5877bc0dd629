"""Displacements from the lattice and their Fourier spectrum <|u_q|^2> (SPEC §3, §4).

    u_i = r_i - r_i^0 - (centre-of-mass drift),     u_q = sum_i exp(-i q . r_i^0) u_i.

The reference sites are the triangular lattice of
:func:`openactive.particles.initial.triangular_lattice` (cell centroids of the hexagonal tiling
for vertex models, same numbering): site ``i = row * n_x + col`` at
``((col + (row % 2) / 2) a, row a sqrt(3)/2)`` plus a constant offset. On the box grid
``q = 2 pi (m / Lx, n / Ly)`` the phase is ``q . r_i^0 = 2 pi m col / n_x + pi m (row % 2) / n_x
+ 2 pi n row / n_y`` (+ a constant), so u_q is an FFT over columns, a twiddle on odd rows and an
FFT over rows: O(N log N) and exact.
"""

from __future__ import annotations

import numpy as np

from openactive.analysis._fft import fft


def displacements(
    positions: np.ndarray, reference: np.ndarray, box: tuple[float, float] | None = None
) -> np.ndarray:
    """Displacements from the reference sites with the centre-of-mass drift removed (SPEC §4).

    Args:
        positions: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` unwrapped positions [length].
        reference: ``(N, 2) numpy.ndarray`` reference sites r_i^0 [length].
        box: optional ``(Lx, Ly)`` [length]: if given, ``r_i - r_i^0`` is first mapped to its
            minimum image (for wrapped input; only valid while every |u_i| < L/2).

    Returns:
        ``u``, same shape as ``positions`` [length], with ``sum_i u_i = 0`` in every frame.
    """
    pos = np.asarray(positions, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if pos.shape[-2:] != ref.shape or ref.ndim != 2 or ref.shape[1] != 2:
        raise ValueError(
            f"positions {pos.shape} and reference {ref.shape} do not match: need (..., N, 2) "
            "and (N, 2)"
        )
    u = pos - ref
    if box is not None:
        L = np.asarray(box, dtype=np.float64).ravel()[:2]
        u = u - L * np.round(u / L)
    return u - u.mean(axis=-2, keepdims=True)


def mean_u2(displacements: np.ndarray) -> float:
    """<u^2> = mean over sites (and frames) of |u_i|^2 [length^2] (SPEC §3)."""
    u = np.asarray(displacements, dtype=np.float64)
    return float(np.mean(np.sum(u * u, axis=-1)))


def lattice_wavevectors(
    n_x: int, n_y: int, box: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The N wavevectors of the ``n_x x n_y`` lattice, folded into the first Brillouin zone.

    Args:
        n_x, n_y: lattice shape (n_y even).
        box: ``(Lx, Ly)`` [length]; default the unit-spacing lattice ``(n_x, n_y sqrt(3)/2)``.

    Returns:
        ``(q, index)``: ``(N, 2)`` wavevectors [1/length] and ``(N, 2)`` integer ``(m, n)``
        (``0 <= m < n_x``, ``0 <= n < n_y``, row-major in ``(m, n)``) of the FFT mode each
        one represents. ``q`` is the smallest ``2 pi (m', n') / (Lx, Ly)`` equivalent to
        ``(m, n)`` modulo the reciprocal lattice ``(n_x, -n_y/2)``, ``(0, n_y)``.
    """
    n_x, n_y = _shape(n_x, n_y)
    if box is None:
        Lx, Ly = float(n_x), n_y * np.sqrt(3.0) / 2.0
    else:
        Lx, Ly = (float(v) for v in np.asarray(box, dtype=np.float64).ravel()[:2])
    m, n = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="ij")
    m = m.ravel()
    n = n.ravel()
    k1, k2 = np.meshgrid(np.arange(-2, 3), np.arange(-2, 3), indexing="ij")
    mm = m[:, None] + k1.ravel()[None, :] * n_x
    nn = n[:, None] - k1.ravel()[None, :] * (n_y // 2) + k2.ravel()[None, :] * n_y
    qx = 2.0 * np.pi * mm / Lx
    qy = 2.0 * np.pi * nn / Ly
    q2 = qx * qx + qy * qy
    # ties on the zone boundary: round so that argmin picks the first candidate consistently
    scale = (2.0 * np.pi) ** 2 / min(Lx, Ly) ** 2
    pick = np.argmin(np.round(q2 / scale, 6), axis=1)
    rows = np.arange(m.size)
    q = np.column_stack([qx[rows, pick], qy[rows, pick]])
    return q, np.column_stack([m, n])


def lattice_modes(displacements: np.ndarray, n_x: int, n_y: int) -> np.ndarray:
    """u_q for every lattice mode, ``(..., n_x, n_y, 2)`` complex, indexed by ``(m, n)``.

    ``u_q = sum_i exp(-i q_mn . r_i^0) u_i`` with the constant site offset dropped (it is a
    global phase). See the module docstring for the factorisation.
    """
    n_x, n_y = _shape(n_x, n_y)
    u = np.asarray(displacements, dtype=np.float64)
    if u.shape[-2:] != (n_x * n_y, 2):
        raise ValueError(
            f"displacements of shape {u.shape} do not match an n_x x n_y = {n_x} x {n_y} "
            f"lattice: need (..., {n_x * n_y}, 2)"
        )
    grid = u.reshape(u.shape[:-2] + (n_y, n_x, 2))  # [..., row, col, d]
    a = fft(grid, axis=-2)  # over col -> m
    m = np.arange(n_x)
    odd = (np.arange(n_y) % 2).astype(np.float64)
    twiddle = np.exp(-1j * np.pi * odd[:, None] * m[None, :] / n_x)  # [row, m]
    a = a * twiddle[..., None]
    a = fft(a, axis=-3)  # over row -> n
    return np.swapaxes(a, -3, -2)  # [..., m, n, d]


def displacement_spectrum(
    displacements: np.ndarray,
    n_x: int,
    n_y: int,
    box: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """<|u_q|^2> over the lattice's wavevectors (SPEC §3, §4).

    Args:
        displacements: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` u_i [length] in the site order
            of the lattice builder (e.g. from :func:`displacements`); frames are averaged.
        n_x, n_y: lattice shape, ``N = n_x n_y``.
        box: ``(Lx, Ly)`` [length] to express q in; default the unit-spacing lattice
            ``(n_x, n_y sqrt(3)/2)``. The values of ``u2q`` do not depend on it.

    Returns:
        ``(q, u2q)``: ``(N - 1, 2)`` wavevectors [1/length] folded into the first Brillouin
        zone (q = 0 left out; see :func:`lattice_wavevectors` for the order) and ``(N - 1,)``
        ``<|u_qx|^2 + |u_qy|^2>`` [length^2].
    """
    uq = lattice_modes(displacements, n_x, n_y)
    power = np.sum(uq.real**2 + uq.imag**2, axis=-1)
    if power.ndim == 3:
        power = power.mean(axis=0)
    q, index = lattice_wavevectors(n_x, n_y, box)
    keep = (index[:, 0] != 0) | (index[:, 1] != 0)
    return q[keep], power.ravel()[keep]


def _shape(n_x: int, n_y: int) -> tuple[int, int]:
    n_x, n_y = int(n_x), int(n_y)
    if n_x < 1 or n_y < 2 or n_y % 2:
        raise ValueError(f"need n_x >= 1 and an even n_y >= 2, got n_x={n_x}, n_y={n_y}")
    return n_x, n_y
