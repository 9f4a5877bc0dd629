"""Numba geometry of the vertex tiling (private): data layout, minimum image, areas,
perimeters, centroids.

Data layout (all ``int64`` / ``float64``, C-ordered, see :class:`openactive.vertex.mesh.Mesh`):

* ``pos (V, 2)``: vertex positions, folded into the box ``[0, Lx) x [0, Ly)``.
* ``vnbr (V, 3)``: the three neighbours of each vertex, anticlockwise around it.
* ``vcell (V, 3)``: ``vcell[v, j]`` is the cell between ``vnbr[v, j]`` and ``vnbr[v, j + 1]``;
  walking that cell anticlockwise, ``next(v) = vnbr[v, j]`` and ``prev(v) = vnbr[v, j + 1]``.
* ``vedge (V, 3)``: ``vedge[v, j]`` is the edge ``v -- vnbr[v, j]``.
* ``cell_verts (N, MAX_SIDES)``: vertices of each cell anticlockwise, padded with -1;
  ``cell_nv (N,)`` their number.
* ``edge_verts (E, 2)``: the two vertices of each edge.

Every separation is taken as the minimum image, so no edge may be longer than half the box.
Cell polygons are unwrapped by accumulating minimum-image edge vectors from the cell's first
vertex; geometry is computed in those local coordinates (no loss of precision far from 0).

The other Numba modules of the vertex model, one idea each: :mod:`._kernel_vectors` (the parameter
vectors), :mod:`._forces` (elastic and active forces, energy), :mod:`._rng` (counter-based
normals), :mod:`._t1` (T1 surgery), :mod:`._checks` (mesh validity, status codes) and
:mod:`._step` (the time-step driver). Kernels never raise: they return or write integer status
codes, turned into :class:`openactive.errors.SimulationError` by the Python wrappers.
"""


from __future__ import annotations

import numpy as np
from numba import njit

MAX_SIDES = 16
"""Largest number of sides a cell may reach (T1 transitions that would exceed it are errors)."""


@njit(cache=True)
def mi(d, L, iL):
    """Minimum image of a separation ``d`` in a period ``L`` (``iL = 1 / L``)."""
    return d - L * np.floor(d * iL + 0.5)


@njit(cache=True)
def mi_folded(d, L):
    """Branch-free minimum image for folded positions (``|d| < L``)."""
    return d - L * (np.float64(d > 0.5 * L) - np.float64(d < -0.5 * L))


@njit(cache=True)
def wrap(x, L, iL):
    """Fold ``x`` into ``[0, L)``."""
    y = x - L * np.floor(x * iL)
    if y >= L:  # x = -tiny rounds to L
        y -= L
    return y


@njit(cache=True)
def cell_geometry(i, pos, cell_verts, cell_nv, Lx, Ly):
    """Area (shoelace), perimeter, raw area centroid and shortest edge of cell ``i``.

    Returns ``(A, P, cx, cy, lmin)``; the centroid is the science §2 formula
    ``(1/(6A)) sum (r_mu + r_mu+1)(x_mu y_mu+1 - x_mu+1 y_mu)`` in the periodic image of the
    cell's first vertex.
    """
    n = cell_nv[i]
    v0 = cell_verts[i, 0]
    x0 = pos[v0, 0]
    y0 = pos[v0, 1]
    px = 0.0
    py = 0.0
    a2 = 0.0
    per = 0.0
    cx = 0.0
    cy = 0.0
    lmin = np.inf
    xp = x0
    yp = y0
    for k in range(n):
        vn = cell_verts[i, k + 1] if k + 1 < n else v0
        xn = pos[vn, 0]
        yn = pos[vn, 1]
        dx = mi_folded(xn - xp, Lx)
        dy = mi_folded(yn - yp, Ly)
        qx = px + dx
        qy = py + dy
        cr = px * qy - qx * py
        a2 += cr
        cx += (px + qx) * cr
        cy += (py + qy) * cr
        length = np.sqrt(dx * dx + dy * dy)
        per += length
        if length < lmin:
            lmin = length
        px = qx
        py = qy
        xp = xn
        yp = yn
    inv = 1.0 / (3.0 * a2)
    return 0.5 * a2, per, x0 + cx * inv, y0 + cy * inv, lmin


@njit(cache=True)
def geometry(pos, cell_verts, cell_nv, Lx, Ly):
    """Areas ``(N,)``, perimeters ``(N,)``, raw centroids ``(N, 2)``, shortest edges ``(N,)``."""
    N = cell_nv.shape[0]
    area = np.empty(N)
    perim = np.empty(N)
    cent = np.empty((N, 2))
    lmin = np.empty(N)
    for i in range(N):
        A, P, cx, cy, lm = cell_geometry(i, pos, cell_verts, cell_nv, Lx, Ly)
        area[i] = A
        perim[i] = P
        cent[i, 0] = cx
        cent[i, 1] = cy
        lmin[i] = lm
    return area, perim, cent, lmin


@njit(cache=True)
def track_centroid(i, cx, cy, cent, cent_img, Lx, Ly):
    """Move the unwrapped centroid of cell ``i`` to the image of ``(cx, cy)`` nearest to it."""
    ux = cx + cent_img[i, 0] * Lx
    uy = cy + cent_img[i, 1] * Ly
    # centroids move by << L/2 between calls, so this is almost always a no-op
    sx = cent[i, 0] - ux
    sy = cent[i, 1] - uy
    if sx > 0.5 * Lx or sx < -0.5 * Lx:
        cent_img[i, 0] += np.int64(np.floor(sx / Lx + 0.5))
    if sy > 0.5 * Ly or sy < -0.5 * Ly:
        cent_img[i, 1] += np.int64(np.floor(sy / Ly + 0.5))
    cent[i, 0] = cx + cent_img[i, 0] * Lx
    cent[i, 1] = cy + cent_img[i, 1] * Ly


@njit(cache=True)
def track_centroids(raw, cent, cent_img, Lx, Ly):
    """Update unwrapped centroids ``cent`` and their images from raw centroids (in place)."""
    for i in range(raw.shape[0]):
        track_centroid(i, raw[i, 0], raw[i, 1], cent, cent_img, Lx, Ly)


@njit(cache=True)
def slot(row, value):
    for j in range(3):
        if row[j] == value:
            return j
    return -1
