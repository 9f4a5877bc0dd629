"""Numba core of the periodic Voronoi neighbours (private; wrapped by order.py).

Each particle's Voronoi cell is built on its own by half-plane clipping (as voro++ does in 3D):
start from a square that holds the cell, clip it by the perpendicular bisector of the periodic
images of the other particles, ring of cells by ring of cells outwards from a cell list, and
stop once every image not yet seen is farther than twice the farthest cell vertex (no such
image can cut the cell); images already farther than that are skipped. A cell edge of length
at most ``min_edge`` (times the mean distance) is not a neighbour bond: this removes the
zero-length edges of co-circular (degenerate) configurations such as a perfect square lattice,
exactly as the dual-edge rule of a Delaunay triangulation does. Particles are independent, so
the loop is parallel and its results do not depend on the number of threads.

Status codes: 0 ok, 1 a cell needed more than ``MAX_VERTICES`` vertices, ``MAX_BONDS`` bonds or
``MAX_LABELS`` cutting images, 2 the cell was not closed by the periodic images, 3 two
particles (or a particle and an image) coincide.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

MAX_VERTICES = 64
MAX_BONDS = 64
MAX_LABELS = 1024  # images that cut one cell (a few tens in any physical configuration)


@njit(cache=True, boundscheck=False)
def _cell_list(x, y, Lx, Ly, ncx, ncy):
    n = x.shape[0]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = min(int(x[i] / Lx * ncx), ncx - 1)
        cy = min(int(y[i] / Ly * ncy), ncy - 1)
        cell[i] = cy * ncx + cx
    order = np.argsort(cell, kind="mergesort")
    start = np.zeros(ncx * ncy + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    return order, start


@njit(cache=True, boundscheck=False, inline="always")
def _farthest2(px, py, nv):
    far2 = 0.0
    for v in range(nv):
        d2 = px[v] * px[v] + py[v] * py[v]
        if d2 > far2:
            far2 = d2
    return far2


@njit(cache=True, boundscheck=False)
def _one_cell(i, x, y, Lx, Ly, ncx, ncy, order, start, tol, out_j, out_dx, out_dy,
              px, py, pl, qx, qy, ql, lab_j, lab_dx, lab_dy):
    """Voronoi bonds of particle i into out_*; returns (count, status).

    Clips a square of half-size 2 max(Lx, Ly) (which holds the cell) by the images in the cell
    rings at Chebyshev distance 0, 1, 2, ... of particle i's cell; after ring k every image not
    yet seen is at least ``k w`` away (w the smaller cell side), so the cell is final once twice
    its farthest vertex is within that.
    """
    wx = Lx / ncx
    wy = Ly / ncy
    w = min(wx, wy)
    xi = x[i]
    yi = y[i]
    cxi = min(int(xi / Lx * ncx), ncx - 1)
    cyi = min(int(yi / Ly * ncy), ncy - 1)
    big = 2.0 * max(Lx, Ly)
    nv = 4
    px[0], py[0] = -big, -big
    px[1], py[1] = big, -big
    px[2], py[2] = big, big
    px[3], py[3] = -big, big
    for v in range(4):
        pl[v] = -1
    n_lab = 0
    far2 = _farthest2(px, py, nv)
    k_max = int(np.ceil(4.0 * big / w)) + 2
    for k in range(k_max + 1):
        kx = int(np.ceil(k * w / wx))
        ky = int(np.ceil(k * w / wy))
        for oy in range(-ky, ky + 1):
            gy = cyi + oy
            sy = (gy - (gy % ncy)) // ncy
            for ox in range(-kx, kx + 1):
                # the ring: cells of the (kx, ky) block not in the previous block
                if k > 0:
                    pkx = int(np.ceil((k - 1) * w / wx))
                    pky = int(np.ceil((k - 1) * w / wy))
                    if abs(ox) <= pkx and abs(oy) <= pky:
                        continue
                gx = cxi + ox
                sx = (gx - (gx % ncx)) // ncx
                c = (gy % ncy) * ncx + gx % ncx
                for s in range(start[c], start[c + 1]):
                    j = order[s]
                    if j == i and sx == 0 and sy == 0:
                        continue
                    nx = x[j] + sx * Lx - xi
                    ny = y[j] + sy * Ly - yi
                    r2 = nx * nx + ny * ny
                    if r2 == 0.0:  # coincident points: no Voronoi cell
                        return 0, 3
                    if r2 >= 4.0 * far2:  # its bisector misses the cell
                        continue
                    if n_lab >= lab_j.shape[0]:
                        return 0, 1
                    lab = n_lab
                    lab_j[lab] = j
                    lab_dx[lab] = nx
                    lab_dy[lab] = ny
                    n_lab += 1
                    # clip by the half plane n . p <= r2 / 2
                    h = 0.5 * r2
                    nq = 0
                    for v in range(nv):
                        u = v + 1 if v + 1 < nv else 0
                        fv = nx * px[v] + ny * py[v] - h
                        fu = nx * px[u] + ny * py[u] - h
                        if fv <= 0.0:
                            if nq >= MAX_VERTICES:
                                return 0, 1
                            qx[nq] = px[v]
                            qy[nq] = py[v]
                            ql[nq] = pl[v]
                            nq += 1
                            if fu > 0.0:  # leaving: the new vertex starts the bisector edge
                                a = fv / (fv - fu)
                                if nq >= MAX_VERTICES:
                                    return 0, 1
                                qx[nq] = px[v] + a * (px[u] - px[v])
                                qy[nq] = py[v] + a * (py[u] - py[v])
                                ql[nq] = lab
                                nq += 1
                        elif fu <= 0.0:  # entering: the new vertex continues the old edge
                            a = fv / (fv - fu)
                            if nq >= MAX_VERTICES:
                                return 0, 1
                            qx[nq] = px[v] + a * (px[u] - px[v])
                            qy[nq] = py[v] + a * (py[u] - py[v])
                            ql[nq] = pl[v]
                            nq += 1
                    nv = nq
                    for v in range(nv):
                        px[v] = qx[v]
                        py[v] = qy[v]
                        pl[v] = ql[v]
                    far2 = _farthest2(px, py, nv)
        reach = k * w
        if 4.0 * far2 <= reach * reach:
            nb = 0
            for v in range(nv):
                u = v + 1 if v + 1 < nv else 0
                ex = px[u] - px[v]
                ey = py[u] - py[v]
                if ex * ex + ey * ey > tol * tol:
                    lab = pl[v]
                    if lab < 0:
                        return 0, 2
                    if nb >= MAX_BONDS:
                        return 0, 1
                    out_j[nb] = lab_j[lab]
                    out_dx[nb] = lab_dx[lab]
                    out_dy[nb] = lab_dy[lab]
                    nb += 1
            return nb, 0
    return 0, 2


@njit(parallel=True, cache=True, boundscheck=False)
def voronoi_bonds(x, y, Lx, Ly, tol, k, keep_bonds):
    """Per-particle Voronoi bonds and bond order: ``(count, psi, j, dx, dy, status)``.

    ``x, y`` wrapped into ``[0, L)``; ``tol`` [length] the smallest edge kept; ``psi[i] =
    (1/z_i) sum_b exp(i k theta_b)`` (0 where z_i = 0). If ``keep_bonds``, bond ``b`` of
    particle i goes to particle ``j[i, b]`` at image vector ``(dx, dy)[i, b] = r_j' - r_i``
    (arrays ``(N, MAX_BONDS)``); otherwise those arrays are empty and memory stays O(N).
    """
    n = x.shape[0]
    md = np.sqrt(Lx * Ly / n)
    ncx = max(1, int(Lx / md))
    ncy = max(1, int(Ly / md))
    order, start = _cell_list(x, y, Lx, Ly, ncx, ncy)
    count = np.zeros(n, dtype=np.int64)
    psi = np.zeros(n, dtype=np.complex128)
    rows = n if keep_bonds else 0
    out_j = np.empty((rows, MAX_BONDS), dtype=np.int64)
    out_dx = np.empty((rows, MAX_BONDS))
    out_dy = np.empty((rows, MAX_BONDS))
    status = np.zeros(n, dtype=np.int64)
    n_chunks = 64
    for chunk in prange(n_chunks):
        # per-chunk scratch: polygon, its copy, the images that cut it, one bond row
        px = np.empty(MAX_VERTICES)
        py = np.empty(MAX_VERTICES)
        pl = np.empty(MAX_VERTICES, dtype=np.int64)
        qx = np.empty(MAX_VERTICES)
        qy = np.empty(MAX_VERTICES)
        ql = np.empty(MAX_VERTICES, dtype=np.int64)
        lab_j = np.empty(MAX_LABELS, dtype=np.int64)
        lab_dx = np.empty(MAX_LABELS)
        lab_dy = np.empty(MAX_LABELS)
        row_j = np.empty(MAX_BONDS, dtype=np.int64)
        row_dx = np.empty(MAX_BONDS)
        row_dy = np.empty(MAX_BONDS)
        for i in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            nb, st = _one_cell(i, x, y, Lx, Ly, ncx, ncy, order, start, tol,
                               row_j, row_dx, row_dy,
                               px, py, pl, qx, qy, ql, lab_j, lab_dx, lab_dy)
            count[i] = nb
            status[i] = st
            acc = 0j
            for b in range(nb):
                w = complex(row_dx[b], row_dy[b]) / np.hypot(row_dx[b], row_dy[b])
                acc += w**k
                if keep_bonds:
                    out_j[i, b] = row_j[b]
                    out_dx[i, b] = row_dx[b]
                    out_dy[i, b] = row_dy[b]
            if nb > 0:
                psi[i] = acc / nb
    return count, psi, out_j, out_dx, out_dy, status
