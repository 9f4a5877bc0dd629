"""Crystal geometry of every model: the triangular lattice, its numbering, spacings and modes.

The one module that every layer uses for the reference crystal (particles, vertex, lattice,
theory, analysis, figures); it imports nothing from the package.

Sites and numbering: site ``i = row * n_x + col`` sits at
``r_i^0 = ((col + (row % 2)/2 + 1/4) a, (row + 1/2) a sqrt(3)/2)``, ``0 <= col < n_x``,
``0 <= row < n_y`` (n_y even, so the staggered rows are periodic), in the box
``Lx = n_x a``, ``Ly = n_y a sqrt(3)/2``. Bond vectors
``e_alpha = a (cos((alpha-1) pi/3), sin((alpha-1) pi/3))`` (science §3).

Two lengths, under distinct names:

- the **lattice spacing** ``a``: the nearest-neighbour distance of the triangular lattice
  (:func:`lattice_spacing` from phi and D, :func:`spacing_from_area` from the area per site,
  :func:`spacing_from_density` from a box and N); "spacing" means ``a`` everywhere;
- the **mean distance** ``sqrt(Lx Ly / N)``, the square root of the area per site
  (:func:`mean_distance`), defined for any configuration; on the lattice it is
  ``a (sqrt(3)/2)^(1/2) = 0.9306 a``.

Modes: the N wavevectors ``q_nm = (2 pi m / Lx, 2 pi n / Ly)``, ``0 <= n < n_y``,
``0 <= m < n_x`` label the lattice's Fourier modes once each (modulo the reciprocal lattice);
every array over them is indexed ``[n, m]`` like the site grid ``[row, col]``, so that
``u_q = sum_i exp(-i q . (r_i^0 - r_0^0)) u_i`` is an FFT over columns, the staggered-row phase
``exp(-i pi m (row % 2) / n_x)`` and an FFT over rows (:func:`lattice_fft`), exact and
O(N log N).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

__all__ = [
    "bond_vectors",
    "bragg_peak",
    "brillouin_zone_reduce",
    "lattice_box",
    "lattice_fft",
    "lattice_ifft",
    "lattice_laplacian_symbol",
    "lattice_spacing",
    "lattice_wavevectors",
    "mean_distance",
    "minimum_image",
    "mode_phases",
    "reciprocal_vectors",
    "spacing_from_area",
    "spacing_from_density",
    "staggered_phase",
    "triangular_lattice",
]



# ----------------------------------------------------------------------------- lengths


def lattice_spacing(phi: float, D: float) -> float:
    """Lattice spacing a [length] of disks of diameter D [length] at packing fraction ``phi``.

    From phi = pi (D/2)^2 / (a^2 sqrt(3)/2) (science §1).
    """
    return float(np.sqrt(np.pi * (D / 2.0) ** 2 / phi * 2.0 / np.sqrt(3.0)))


def spacing_from_area(area: float) -> float:
    """Lattice spacing a [length] of the triangular lattice whose area per site is ``area``
    [length^2]: ``a^2 sqrt(3)/2 = area`` (e.g. hexagonal cells of area A0, science §2)."""
    return float(np.sqrt(2.0 / np.sqrt(3.0) * area))


def spacing_from_density(box: tuple[float, float], n: int) -> float:
    """Lattice spacing a [length] of a triangular lattice of ``n`` sites filling ``box``
    ``(Lx, Ly)`` [length] (the spacing a crystal at this density has)."""
    Lx, Ly = _box(box)
    return spacing_from_area(Lx * Ly / _count(n))


def mean_distance(box: tuple[float, float], n: int) -> float:
    """Mean distance ``sqrt(Lx Ly / n)`` [length]: the square root of the area per site.

    Not the lattice spacing (see the module docstring): on the lattice it is
    ``a (sqrt(3)/2)^(1/2)``.
    """
    Lx, Ly = _box(box)
    return float(np.sqrt(Lx * Ly / _count(n)))


def lattice_box(n_x: int, n_y: int, a: float) -> tuple[float, float]:
    """``(Lx, Ly) = (n_x a, n_y a sqrt(3)/2)`` [length] of the n_x x n_y lattice of spacing a."""
    n_x, n_y = _shape(n_x, n_y)
    return (float(n_x * a), float(n_y * a * np.sqrt(3.0) / 2.0))


def bragg_peak(a: float) -> float:
    """``|q0| = 4 pi / (sqrt(3) a)`` [1/length]: modulus of the six first Bragg peaks of the
    triangular lattice of spacing ``a`` (7.255 at a = 1)."""
    return float(4.0 * np.pi / (np.sqrt(3.0) * a))


# ----------------------------------------------------------------------------- sites


def triangular_lattice(n_x: int, n_y: int, a: float) -> tuple[np.ndarray, tuple[float, float]]:
    """Perfect triangular lattice of ``n_x`` columns and ``n_y`` rows (n_y even), spacing a.

    Returns:
        ``((N, 2) numpy.ndarray, (Lx, Ly))``: sites in the numbering of the module docstring
        [length], and the box, Lx = n_x a and Ly = n_y a sqrt(3)/2 [length].
    """
    n_x, n_y = _shape(n_x, n_y)
    col, row = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="xy")
    x = (col + 0.5 * (row % 2) + 0.25) * a
    y = (row + 0.5) * a * np.sqrt(3.0) / 2.0
    positions = np.column_stack([x.ravel(), y.ravel()]).astype(np.float64)
    return positions, (n_x * a, n_y * a * np.sqrt(3.0) / 2.0)


def minimum_image(d: np.ndarray, box: tuple[float, float]) -> np.ndarray:
    """Separations ``d`` [length], ``(..., 2)``, mapped to their periodic minimum image,
    ``d - L round(d / L)`` componentwise (each component in ``[-L/2, L/2]``)."""
    L = np.asarray(_box(box), dtype=np.float64)
    d = np.asarray(d, dtype=np.float64)
    return d - L * np.round(d / L)


def bond_vectors(a: float = 1.0) -> np.ndarray:
    """The three bond vectors ``e_alpha = a (cos((alpha-1) pi/3), sin((alpha-1) pi/3))``.

    Returns:
        ``(3, 2) numpy.ndarray`` [length].
    """
    angles = np.arange(3) * np.pi / 3.0
    return a * np.column_stack([np.cos(angles), np.sin(angles)])


def reciprocal_vectors(a: float = 1.0) -> np.ndarray:
    """Primitive reciprocal vectors ``b_1, b_2`` (``b_i . e_j = 2 pi delta_ij``, j = 1, 2),
    ``(2, 2)`` [1/length]; ``|b| = 4 pi / (sqrt(3) a)`` (:func:`bragg_peak`)."""
    A = bond_vectors(a)[:2]
    return 2 * np.pi * np.linalg.inv(A).T


def nearest_lattice_vector(d: np.ndarray, a: float) -> np.ndarray:
    """The triangular-lattice vector ``n_1 e_1 + n_2 e_2`` (integers n, spacing ``a``)
    nearest to each of ``d`` [length], ``(..., 2)``: the site a displaced particle is closest
    to, relative to its own. The nearest one is a corner of the cell of the (e_1, e_2)
    parallelogram grid that holds ``d`` (the grid's triangles are acute).

    Returns:
        ``(..., 2) numpy.ndarray`` [length], the same shape as ``d``.
    """
    d = np.asarray(d, dtype=np.float64)
    A = bond_vectors(a)[:2]  # rows e_1, e_2
    base = np.floor(d @ np.linalg.inv(A))  # d = c @ A: c = d @ A^-1, its cell's corner
    best = np.zeros_like(d)
    best_r2 = np.full(d.shape[:-1], np.inf)
    for corner in ((0, 0), (1, 0), (0, 1), (1, 1)):
        R = (base + np.asarray(corner, dtype=np.float64)) @ A
        r2 = np.sum((d - R) ** 2, axis=-1)
        closer = r2 < best_r2
        best[closer], best_r2[closer] = R[closer], r2[closer]
    return best


# ----------------------------------------------------------------------------- modes


def lattice_wavevectors(
    n_x: int, n_y: int, a: float = 1.0, *, half: bool = False, reduce: bool = False
) -> np.ndarray:
    """Wavevectors ``q_nm = (2 pi m / Lx, 2 pi n / Ly)`` of the lattice's N modes.

    Args:
        n_x, n_y: lattice shape (n_y even).
        a: lattice spacing [length], default 1.
        half: only ``0 <= m <= n_x // 2`` (the layout of a real FFT along the rows).
        reduce: replace each q by its equivalent in the first Brillouin zone
            (:func:`brillouin_zone_reduce`).

    Returns:
        ``(n_y, M, 2) numpy.ndarray`` [1/length] indexed ``[n, m]``, ``M = n_x`` (or
        ``n_x // 2 + 1`` if ``half``). The N vectors are distinct modulo the reciprocal
        lattice, so they label every mode exactly once.
    """
    n_x, n_y = _shape(n_x, n_y)
    Lx, Ly = n_x * a, n_y * a * np.sqrt(3.0) / 2.0
    m = np.arange(n_x // 2 + 1 if half else n_x)
    n = np.arange(n_y)
    qx = np.broadcast_to(2 * np.pi * m[None, :] / Lx, (n_y, m.size))
    qy = np.broadcast_to(2 * np.pi * n[:, None] / Ly, (n_y, m.size))
    q = np.stack([qx, qy], axis=-1)
    return brillouin_zone_reduce(q, a) if reduce else q


def brillouin_zone_reduce(q: np.ndarray, a: float = 1.0) -> np.ndarray:
    """Map wavevectors into the first Brillouin zone: the equivalent q of smallest modulus.

    Ties (q on the zone boundary) go to the representative with the smallest ``q_x``, then the
    smallest ``q_y``, so the choice does not depend on the input representative.

    Args:
        q: ``(..., 2)`` wavevectors [1/length].
        a: lattice spacing [length], default 1.

    Returns:
        ``(..., 2)`` numpy.ndarray [1/length]; everything periodic on the reciprocal lattice
        (phases on the sites, the lattice Laplacian) is unchanged.
    """
    q = np.asarray(q, dtype=np.float64)
    b = reciprocal_vectors(a)
    coeff = q @ bond_vectors(a)[:2].T / (2 * np.pi)  # q = coeff @ b
    base = q - np.round(coeff) @ b
    shifts = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)], dtype=np.float64) @ b
    cand = base[..., None, :] + shifts  # (..., 9, 2)
    norm = np.sum(cand**2, axis=-1)
    tol = 1e-9 * (4 * np.pi / (np.sqrt(3.0) * a)) ** 2
    tied = norm <= norm.min(axis=-1, keepdims=True) + tol
    qx = np.where(tied, cand[..., 0], np.inf)
    tied &= qx <= qx.min(axis=-1, keepdims=True) + 1e-9 / a
    qy = np.where(tied, cand[..., 1], np.inf)
    pick = np.argmin(qy, axis=-1)
    return np.take_along_axis(cand, pick[..., None, None], axis=-2)[..., 0, :]


def mode_phases(n_x: int, n_y: int, half: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``(q . e_1, q . e_2)`` on the mode grid of :func:`lattice_wavevectors`, each ``(n_y, M)``.

    ``q_nm . e_1 = 2 pi m / n_x`` and ``q_nm . e_2 = pi m / n_x + 2 pi n / n_y``, dimensionless
    (independent of a); ``q . e_3 = q . e_2 - q . e_1``.
    """
    n_x, n_y = _shape(n_x, n_y)
    m = np.arange(n_x // 2 + 1 if half else n_x, dtype=np.float64)
    n = np.arange(n_y, dtype=np.float64)
    theta1 = np.broadcast_to(2.0 * np.pi * m / n_x, (n_y, m.size))
    theta2 = np.pi * m[None, :] / n_x + 2.0 * np.pi * n[:, None] / n_y
    return theta1, theta2


def lattice_laplacian_symbol(theta1: np.ndarray, theta2: np.ndarray) -> np.ndarray:
    """``Q^2 = 2 sum_alpha (1 - cos(q . e_alpha))`` (science §3) from the bond phases
    ``theta1 = q . e_1``, ``theta2 = q . e_2`` (:func:`mode_phases`); dimensionless, in [0, 9].
    """
    return 2.0 * ((1.0 - np.cos(theta1)) + (1.0 - np.cos(theta2)) + (1.0 - np.cos(theta2 - theta1)))


def staggered_phase(n_x: int, n_y: int, half: bool = False) -> np.ndarray:
    """``exp(-i pi m (row % 2) / n_x)``, ``(n_y, M)`` complex, indexed ``[row, m]``: the part of
    ``exp(-i q_nm . (r_i^0 - r_0^0))`` that the half-column shift of odd rows adds to the
    two grid FFTs (module docstring)."""
    return _staggered_phase(*_shape(n_x, n_y), bool(half))


@lru_cache(maxsize=16)
def _staggered_phase(n_x: int, n_y: int, half: bool) -> np.ndarray:
    parity = np.arange(n_y) % 2
    m = np.arange(n_x // 2 + 1 if half else n_x)
    phase = np.exp(-1j * np.pi * np.outer(parity, m) / n_x)
    phase.flags.writeable = False
    return phase


def lattice_fft(
    w: np.ndarray, n_x: int, n_y: int, *, half: bool = False, fft: Callable = np.fft.fft
) -> np.ndarray:
    """Lattice Fourier transform ``w_q = sum_i exp(-i q . (r_i^0 - r_0^0)) w_i``.

    Args:
        w: ``(..., n_y, n_x)`` fields on the site grid ``[row, col]`` (site ``row * n_x + col``).
        n_x, n_y: lattice shape.
        half: ``w`` is real; return only ``0 <= m <= n_x // 2`` (the rest follow by symmetry).
        fft: the complex FFT ``fft(a, axis=...)`` to use (numpy's by default; e.g. pyfftw's).

    Returns:
        ``(..., n_y, M)`` complex numpy.ndarray indexed ``[n, m]`` (:func:`lattice_wavevectors`).
    """
    n_x, n_y = _shape(n_x, n_y)
    w = np.asarray(w)
    if w.shape[-2:] != (n_y, n_x):
        raise ValueError(f"fields of shape {w.shape} do not end in the site grid ({n_y}, {n_x})")
    phase = staggered_phase(n_x, n_y, half)
    if half:
        return fft(np.fft.rfft(w, axis=-1) * phase, axis=-2)
    return fft(fft(w, axis=-1) * phase, axis=-2)


def lattice_ifft(W: np.ndarray, n_x: int, n_y: int, *, half: bool = False) -> np.ndarray:
    """Inverse of :func:`lattice_fft`: modes ``(..., n_y, M)`` to fields ``(..., n_y, n_x)``
    (real if ``half``, complex otherwise)."""
    n_x, n_y = _shape(n_x, n_y)
    W = np.asarray(W)
    M = n_x // 2 + 1 if half else n_x
    if W.shape[-2:] != (n_y, M):
        raise ValueError(f"modes of shape {W.shape} do not end in the mode grid ({n_y}, {M})")
    back = np.fft.ifft(W, axis=-2) * np.conj(staggered_phase(n_x, n_y, half))
    if half:
        return np.fft.irfft(back, n=n_x, axis=-1)
    return np.fft.ifft(back, axis=-1)


# ----------------------------------------------------------------------------- checks


def _shape(n_x: int, n_y: int) -> tuple[int, int]:
    if isinstance(n_x, bool) or isinstance(n_y, bool) or int(n_x) != n_x or int(n_y) != n_y:
        raise ValueError(f"n_x and n_y must be integers, got n_x={n_x!r}, n_y={n_y!r}")
    n_x, n_y = int(n_x), int(n_y)
    if n_x < 1 or n_y < 2 or n_y % 2:
        raise ValueError(f"need n_x >= 1 and an even n_y >= 2, got n_x={n_x}, n_y={n_y}")
    return n_x, n_y


def _box(box) -> tuple[float, float]:
    values = np.asarray(box, dtype=np.float64).ravel()
    if values.size < 2 or not np.all(np.isfinite(values[:2])) or np.any(values[:2] <= 0):
        raise ValueError(f"box must be (Lx, Ly) with finite Lx, Ly > 0 [length], got {box!r}")
    return float(values[0]), float(values[1])


def _count(n) -> int:
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"the number of sites must be an integer >= 1, got {n!r}")
    return int(n)
