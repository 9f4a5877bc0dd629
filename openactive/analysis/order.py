"""Bond-orientational and translational order (science §4).

    psi_6,i  = (1/z_i) sum_{j in N_i} exp(6 i theta_ij),   N_i = Voronoi neighbours (periodic),
    psi_q0,i = exp(i q0 . (r_i - r_0)),
    Psi_x    = < |(1/N) sum_i psi_x,i| >.

Neighbours are the periodic Voronoi neighbours, each particle's cell built exactly by clipping
with the bisectors of its nearest periodic images (a parallel Numba kernel,
:mod:`openactive.analysis._voronoi`). A bond counts only if its Voronoi edge is longer than
``min_edge`` times the mean distance sqrt(Lx Ly / N): this drops the zero-length edges of
co-circular (degenerate) configurations such as a perfect square lattice, so neighbours and
z_i are unique. For points in general position these are the Delaunay neighbours (the tests
compare with scipy's Qhull triangulation of a padded periodic copy).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from openactive.analysis._voronoi import MAX_BONDS, MAX_VERTICES, voronoi_bonds
from openactive.analysis.structure import _box, _positions
from openactive.crystal import mean_distance


def voronoi_neighbours(
    positions: np.ndarray, box: tuple[float, float], *, min_edge: float = 1e-9
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Periodic Voronoi neighbour pairs of one frame.

    Args:
        positions: ``(N, 2) numpy.ndarray`` [length], wrapped or not; N >= 3.
        box: ``(Lx, Ly)`` [length].
        min_edge: smallest Voronoi edge, relative to the mean distance sqrt(Lx Ly / N)
            (:func:`openactive.crystal.mean_distance`), for a bond to count (default 1e-9:
            only exact degeneracies are dropped).

    Returns:
        ``(i, j, d)``: directed bonds sorted by ``(i, j)``, each unordered pair listed once in
        each direction: ``(B,)`` integer arrays of particle indices and ``(B, 2)`` bond vectors
        ``r_j - r_i`` taken to the neighbouring image [length].
    """
    count, _, j, dx, dy = _bonds(positions, box, min_edge, 6, keep_bonds=True)
    n = count.size
    rows = np.repeat(np.arange(n), count)
    cols = np.arange(rows.size) - np.repeat(np.cumsum(count) - count, count)
    jj = j[rows, cols]
    d = np.column_stack([dx[rows, cols], dy[rows, cols]])
    order = np.lexsort((d[:, 1], d[:, 0], jj, rows))
    return rows[order], jj[order], d[order]


def _bonds(positions, box, min_edge: float, k: int, keep_bonds: bool):
    """The kernel's ``(count, psi_k, j, dx, dy)`` (see :mod:`openactive.analysis._voronoi`)."""
    pos = _positions(positions)
    if pos.ndim != 2:
        raise ValueError(f"voronoi_neighbours takes one frame (N, 2), got {pos.shape}")
    Lx, Ly = _box(box)
    n = pos.shape[0]
    if n < 3:
        raise ValueError(f"a Voronoi tessellation needs at least 3 particles, got {n}")
    if not (np.isfinite(min_edge) and min_edge >= 0):
        raise ValueError(f"min_edge must be a finite number >= 0, got {min_edge!r}")
    L = np.array([Lx, Ly])
    wrapped = np.mod(pos, L)
    x = np.ascontiguousarray(wrapped[:, 0])
    y = np.ascontiguousarray(wrapped[:, 1])
    tol = float(min_edge) * mean_distance((Lx, Ly), n)
    count, psi, j, dx, dy, status = voronoi_bonds(x, y, Lx, Ly, tol, int(k), keep_bonds)
    bad = np.flatnonzero(status)
    if bad.size:
        code = int(status[bad[0]])
        why = {1: f"needs more than {MAX_VERTICES} vertices or {MAX_BONDS} bonds",
               2: "is not closed by the periodic images",
               3: "is undefined: the particle coincides with another (or an image)"}[code]
        raise RuntimeError(
            f"the Voronoi cell of particle {int(bad[0])} {why} ({bad.size} such cells); check "
            "the positions for overlaps, NaNs or a box that does not hold them"
        )
    return count, psi, j, dx, dy


def hexatic(
    positions: np.ndarray, box: tuple[float, float], *, k: int = 6, min_edge: float = 1e-9
) -> tuple[np.ndarray, np.ndarray]:
    """Local bond-orientational order psi_k,i and coordination z_i (science §4).

    Args:
        positions: ``(N, 2) numpy.ndarray`` [length].
        box: ``(Lx, Ly)`` [length].
        k: symmetry, default 6.
        min_edge: see :func:`voronoi_neighbours`.

    Returns:
        ``(psi, z)``: ``(N,)`` complex ``psi_k,i = (1/z_i) sum_j exp(i k theta_ij)`` and
        ``(N,)`` integer z_i (z_i != 6 marks disclinations).

    Example:
        >>> from openactive.crystal import triangular_lattice
        >>> r, box = triangular_lattice(8, 8, 1.0)
        >>> psi, z = hexatic(r, box)
        >>> bool(np.allclose(psi, 1.0)), set(z.tolist())
        (True, {6})
    """
    if isinstance(k, bool) or int(k) != k or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    count, psi, *_ = _bonds(positions, box, min_edge, int(k), keep_bonds=False)
    return psi, count


def translational(
    positions: np.ndarray, q0: np.ndarray, r0: int | np.ndarray | None = None
) -> np.ndarray:
    """Local translational order ``psi_q0,i = exp(i q0 . (r_i - r_0))`` (science §4).

    Args:
        positions: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` [length]; wrapping does not
            matter when q0 is on the box grid (as from :func:`~openactive.analysis.first_peak`).
        q0: ``(2,)`` wavevector [1/length].
        r0: the origin: a particle index (default 0, in each frame) or a ``(2,)`` point
            [length].

    Returns:
        ``(N,)`` or ``(T, N)`` complex ``numpy.ndarray``.
    """
    pos = _positions(positions)
    q0 = np.asarray(q0, dtype=np.float64).ravel()
    if q0.shape != (2,):
        raise ValueError(f"q0 must be a 2-vector, got shape {q0.shape}")
    if r0 is None or np.ndim(r0) == 0:
        origin = pos[..., int(r0 or 0), :][..., None, :]
    else:
        origin = np.asarray(r0, dtype=np.float64).reshape(2)
    phase = (pos - origin) @ q0
    return np.exp(1j * phase)


def global_order(psi: np.ndarray) -> float:
    """``Psi = < |(1/N) sum_i psi_i| >`` (science §4); frames of a ``(T, N)`` input are averaged."""
    psi = np.asarray(psi)
    if psi.ndim not in (1, 2) or psi.shape[-1] == 0:
        raise ValueError(f"psi must have shape (N,) or (T, N), got {psi.shape}")
    return float(np.mean(np.abs(psi.mean(axis=-1))))


def order_timeseries(
    trajectory: np.ndarray | Iterable[np.ndarray], box: tuple[float, float]
) -> np.ndarray:
    """``|(1/N) sum_i psi_6,i|`` of every frame, to judge the steady state (science §4).

    Args:
        trajectory: ``(T, N, 2)`` positions [length] (or any iterable of ``(N, 2)`` frames).
        box: ``(Lx, Ly)`` [length].

    Returns:
        ``(T,) numpy.ndarray``.
    """
    return np.array([global_order(hexatic(frame, box)[0]) for frame in trajectory])
