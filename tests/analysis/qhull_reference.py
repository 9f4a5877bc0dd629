"""Reference for the Voronoi kernel: scipy's Qhull Delaunay triangulation of a padded periodic
copy (the implementation openactive used before its Numba kernel), kept for the tests only.

The padding of periodic images is checked to be wide enough (every triangle touching a particle
in the box has its circumcircle inside it); a Delaunay edge is a Voronoi bond only if its dual
Voronoi edge is longer than ``min_edge`` times sqrt(Lx Ly / N).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay


def _positions(positions):
    return np.asarray(positions, dtype=np.float64)


def _box(box):
    return float(box[0]), float(box[1])


def voronoi_neighbours(
    positions: np.ndarray, box: tuple[float, float], *, min_edge: float = 1e-9
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Periodic Voronoi (Delaunay) neighbour pairs of one frame.

    Args:
        positions: ``(N, 2) numpy.ndarray`` [length], wrapped or not; N >= 3.
        box: ``(Lx, Ly)`` [length].
        min_edge: smallest dual Voronoi edge, relative to the mean spacing sqrt(Lx Ly / N),
            for a Delaunay edge to count (default 1e-9: only exact degeneracies are dropped).

    Returns:
        ``(i, j, d)``: directed bonds, each unordered pair listed once in each direction:
        ``(B,)`` integer arrays of particle indices and ``(B, 2)`` bond vectors
        ``r_j - r_i`` taken to the neighbouring image [length].
    """
    pos = _positions(positions)
    Lx, Ly = _box(box)
    n = pos.shape[0]
    if n < 3:
        raise ValueError(f"a triangulation needs at least 3 particles, got {n}")
    L = np.array([Lx, Ly])
    wrapped = np.mod(pos, L)
    spacing = float(np.sqrt(Lx * Ly / n))
    pad = 3.0 * spacing
    for _ in range(12):
        points, origin = _padded(wrapped, L, pad)
        tri = Delaunay(points)
        simplices = tri.simplices
        touches = (simplices < n).any(axis=1)
        centre, radius = _circumcircles(points[simplices])
        worst = float(np.nanmax(radius[touches], initial=0.0))
        open_hull = bool(np.any((tri.neighbors == -1)[touches]))
        if 2.0 * worst < pad and np.isfinite(worst) and not open_hull:
            break
        pad = max(2.0 * pad, 2.2 * worst) if np.isfinite(worst) else 2.0 * pad
    else:  # pragma: no cover - would need a pathological configuration
        raise RuntimeError(
            f"periodic Delaunay triangulation did not converge (padding {pad:.3g} for box "
            f"{Lx:.3g} x {Ly:.3g}); check the positions for overlaps or NaNs"
        )

    # each Delaunay edge once: the edge opposite vertex k of triangle t, shared with
    # neighbours[t, k]; keep it from the lower-numbered triangle (or a hull triangle)
    nb = tri.neighbors
    t_idx = np.repeat(np.arange(simplices.shape[0]), 3)
    k_idx = np.tile(np.arange(3), simplices.shape[0])
    other = nb[t_idx, k_idx]
    once = (other == -1) | (t_idx < other)
    t_idx, k_idx, other = t_idx[once], k_idx[once], other[once]
    p = simplices[t_idx, (k_idx + 1) % 3]
    q = simplices[t_idx, (k_idx + 2) % 3]
    with np.errstate(invalid="ignore"):
        length = np.where(
            other >= 0,
            np.hypot(*(centre[t_idx] - centre[np.maximum(other, 0)]).T),
            np.inf,
        )
    keep = ((p < n) | (q < n)) & ~(length <= min_edge * spacing)
    p, q = p[keep], q[keep]
    # direct each kept edge away from its in-box end(s)
    fwd = p < n
    bwd = q < n
    i = np.concatenate([p[fwd], q[bwd]])
    far = np.concatenate([q[fwd], p[bwd]])
    d = points[far] - points[i]
    j = origin[far]
    order = np.lexsort((j, i))
    return i[order], j[order], d[order]


def hexatic(positions, box, k=6, min_edge=1e-9):
    """psi_k,i and z_i from the Qhull bonds."""
    pos = _positions(positions)
    n = pos.shape[0]
    i, _, d = voronoi_neighbours(pos, box, min_edge=min_edge)
    w = ((d[:, 0] + 1j * d[:, 1]) / np.hypot(d[:, 0], d[:, 1])) ** k
    z = np.bincount(i, minlength=n)
    sums = np.bincount(i, weights=w.real, minlength=n) + 1j * np.bincount(
        i, weights=w.imag, minlength=n)
    return np.where(z > 0, sums / np.maximum(z, 1), 0.0), z


def _padded(wrapped: np.ndarray, L: np.ndarray, pad: float) -> tuple[np.ndarray, np.ndarray]:
    """The particles plus every periodic image within ``pad`` of the box, and their origins."""
    n = wrapped.shape[0]
    kx = int(np.ceil(pad / L[0]))
    ky = int(np.ceil(pad / L[1]))
    points = [wrapped]
    origin = [np.arange(n)]
    for sx in range(-kx, kx + 1):
        for sy in range(-ky, ky + 1):
            if sx == 0 and sy == 0:
                continue
            image = wrapped + L * np.array([sx, sy])
            inside = np.all((image >= -pad) & (image < L + pad), axis=1)
            points.append(image[inside])
            origin.append(np.flatnonzero(inside))
    return np.concatenate(points), np.concatenate(origin)


def _circumcircles(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres ``(M, 2)`` and radii ``(M,)`` of triangles ``(M, 3, 2)`` (NaN if flat)."""
    a = tri[:, 0]
    b = tri[:, 1] - a
    c = tri[:, 2] - a
    b2 = np.sum(b * b, axis=1)
    c2 = np.sum(c * c, axis=1)
    det = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (c[:, 1] * b2 - b[:, 1] * c2) / det
        uy = (b[:, 0] * c2 - c[:, 0] * b2) / det
    ux = np.where(det != 0, ux, np.nan)
    uy = np.where(det != 0, uy, np.nan)
    return a + np.column_stack([ux, uy]), np.hypot(ux, uy)
