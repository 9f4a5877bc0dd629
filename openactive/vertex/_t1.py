"""Numba T1 surgery of the vertex mesh (private): neighbour exchange on short edges.

See :mod:`openactive.vertex.transitions` for the rules; layout of the arrays:
:mod:`openactive.vertex._geometry`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from openactive.vertex._checks import CHECK_OK, ERR_T1_CAPACITY, OK, polygon_status
from openactive.vertex._geometry import MAX_SIDES, mi, slot, wrap
from openactive.vertex._kernel_vectors import F_F, F_LX, F_LY, F_T1_LEN, F_T1_THR, MODEL_JTVM
from openactive.vertex._rng import hash_normal


@njit(cache=True)
def _cell_remove(c, v, cell_verts, cell_nv):
    n = cell_nv[c]
    k = 0
    while cell_verts[c, k] != v:
        k += 1
    for m in range(k, n - 1):
        cell_verts[c, m] = cell_verts[c, m + 1]
    cell_verts[c, n - 1] = -1
    cell_nv[c] = n - 1


@njit(cache=True)
def _cell_insert_before(c, v_new, v_at, cell_verts, cell_nv):
    n = cell_nv[c]
    k = 0
    while cell_verts[c, k] != v_at:
        k += 1
    for m in range(n, k, -1):
        cell_verts[c, m] = cell_verts[c, m - 1]
    cell_verts[c, k] = v_new
    cell_nv[c] = n + 1


@njit(cache=True)
def t1(e, pos, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts, tension, fpar, model,
       key, step):
    """Replace edge ``e = (a, b)`` by the perpendicular edge of length ``fpar[F_T1_LEN]``.

    Around a (anticlockwise): b, a1, a2 with cells P (b|a1), Qa (a1|a2), R (a2|b); around b:
    a, b1, b2 with cells R, Qb, P. Afterwards P and R (which shared the edge) have lost a side,
    Qa and Qb (now sharing it) have gained one; a2 is joined to b and b2 to a. The new edge has
    its midpoint at the old one and points from R's side to P's side; under jtVM its tension is
    a fresh draw from the stationary OU distribution, ``f * hash_normal(key, step, e)``.

    Returns 1 if done, 0 if refused (P or R is a triangle, the four cells are not distinct, or
    one of them would not be a simple anticlockwise polygon afterwards: then nothing changes),
    -1 if Qa or Qb would exceed ``MAX_SIDES``.
    """
    a = edge_verts[e, 0]
    b = edge_verts[e, 1]
    ja = slot(vnbr[a], b)
    jb = slot(vnbr[b], a)
    a1 = vnbr[a, (ja + 1) % 3]
    a2 = vnbr[a, (ja + 2) % 3]
    b1 = vnbr[b, (jb + 1) % 3]
    b2 = vnbr[b, (jb + 2) % 3]
    P = vcell[a, ja]
    Qa = vcell[a, (ja + 1) % 3]
    R = vcell[a, (ja + 2) % 3]
    Qb = vcell[b, (jb + 1) % 3]
    if cell_nv[P] <= 3 or cell_nv[R] <= 3:
        return 0
    if P == R or P == Qa or P == Qb or R == Qa or R == Qb or Qa == Qb:
        return 0
    if cell_nv[Qa] >= MAX_SIDES or cell_nv[Qb] >= MAX_SIDES:
        return -1
    e_aa1 = vedge[a, (ja + 1) % 3]
    e_aa2 = vedge[a, (ja + 2) % 3]
    e_bb1 = vedge[b, (jb + 1) % 3]
    e_bb2 = vedge[b, (jb + 2) % 3]
    # copies for the undo (element by element: whole-row copies and fancy indexing compile
    # Numba's shape-mismatch error paths, seconds of a cold start)
    old_ax = pos[a, 0]
    old_ay = pos[a, 1]
    old_bx = pos[b, 0]
    old_by = pos[b, 1]
    old_rows = np.empty((4, 3, 3), np.int64)  # (a, b, a2, b2) x (vnbr, vcell, vedge)
    for k, v in enumerate((a, b, a2, b2)):
        for j in range(3):
            old_rows[k, 0, j] = vnbr[v, j]
            old_rows[k, 1, j] = vcell[v, j]
            old_rows[k, 2, j] = vedge[v, j]
    old_edges = np.empty((2, 2), np.int64)
    for j in range(2):
        old_edges[0, j] = edge_verts[e_aa2, j]
        old_edges[1, j] = edge_verts[e_bb2, j]
    cells = np.empty(4, np.int64)
    cells[0] = P
    cells[1] = R
    cells[2] = Qa
    cells[3] = Qb
    width = cell_verts.shape[1]
    old_cells = np.empty((4, width), np.int64)
    old_nv = np.empty(4, np.int64)
    for k in range(4):
        for m in range(width):
            old_cells[k, m] = cell_verts[cells[k], m]
        old_nv[k] = cell_nv[cells[k]]

    # geometry, relative to a
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    xa = pos[a, 0]
    ya = pos[a, 1]
    dx = mi(pos[b, 0] - xa, Lx, iLx)
    dy = mi(pos[b, 1] - ya, Ly, iLy)
    wx = (mi(pos[a1, 0] - xa, Lx, iLx) + dx + mi(pos[b2, 0] - pos[b, 0], Lx, iLx)
          - mi(pos[a2, 0] - xa, Lx, iLx) - dx - mi(pos[b1, 0] - pos[b, 0], Lx, iLx))
    wy = (mi(pos[a1, 1] - ya, Ly, iLy) + dy + mi(pos[b2, 1] - pos[b, 1], Ly, iLy)
          - mi(pos[a2, 1] - ya, Ly, iLy) - dy - mi(pos[b1, 1] - pos[b, 1], Ly, iLy))
    length = np.sqrt(dx * dx + dy * dy)
    if length > 1e-12:
        nx = -dy / length
        ny = dx / length
        if nx * wx + ny * wy < 0.0:
            nx = -nx
            ny = -ny
    else:
        wl = np.sqrt(wx * wx + wy * wy)
        nx = wx / wl
        ny = wy / wl
    half = 0.5 * fpar[F_T1_LEN]
    mx = xa + 0.5 * dx
    my = ya + 0.5 * dy
    pos[a, 0] = wrap(mx + half * nx, Lx, iLx)
    pos[a, 1] = wrap(my + half * ny, Ly, iLy)
    pos[b, 0] = wrap(mx - half * nx, Lx, iLx)
    pos[b, 1] = wrap(my - half * ny, Ly, iLy)

    # topology
    vnbr[a, 0] = b
    vnbr[a, 1] = b2
    vnbr[a, 2] = a1
    vcell[a, 0] = Qb
    vcell[a, 1] = P
    vcell[a, 2] = Qa
    vedge[a, 0] = e
    vedge[a, 1] = e_bb2
    vedge[a, 2] = e_aa1
    vnbr[b, 0] = a
    vnbr[b, 1] = a2
    vnbr[b, 2] = b1
    vcell[b, 0] = Qa
    vcell[b, 1] = R
    vcell[b, 2] = Qb
    vedge[b, 0] = e
    vedge[b, 1] = e_aa2
    vedge[b, 2] = e_bb1
    vnbr[a2, slot(vnbr[a2], a)] = b
    vnbr[b2, slot(vnbr[b2], b)] = a
    if edge_verts[e_aa2, 0] == a:
        edge_verts[e_aa2, 0] = b
    else:
        edge_verts[e_aa2, 1] = b
    if edge_verts[e_bb2, 0] == b:
        edge_verts[e_bb2, 0] = a
    else:
        edge_verts[e_bb2, 1] = a
    _cell_remove(P, b, cell_verts, cell_nv)
    _cell_remove(R, a, cell_verts, cell_nv)
    _cell_insert_before(Qa, b, a, cell_verts, cell_nv)
    _cell_insert_before(Qb, a, b, cell_verts, cell_nv)

    # the four cells around the new edge must be simple anticlockwise polygons; in a very
    # thin wedge the perpendicular edge may stick out: undo and refuse
    px = np.empty(MAX_SIDES + 1)
    py = np.empty(MAX_SIDES + 1)
    ok = True
    for k in range(4):
        code, _ = polygon_status(cells[k], pos, cell_verts, cell_nv, Lx, Ly, px, py)
        if code != CHECK_OK:
            ok = False
            break
    if not ok:
        pos[a, 0] = old_ax
        pos[a, 1] = old_ay
        pos[b, 0] = old_bx
        pos[b, 1] = old_by
        for k, v in enumerate((a, b, a2, b2)):
            for j in range(3):
                vnbr[v, j] = old_rows[k, 0, j]
                vcell[v, j] = old_rows[k, 1, j]
                vedge[v, j] = old_rows[k, 2, j]
        for j in range(2):
            edge_verts[e_aa2, j] = old_edges[0, j]
            edge_verts[e_bb2, j] = old_edges[1, j]
        for k in range(4):
            for m in range(width):
                cell_verts[cells[k], m] = old_cells[k, m]
            cell_nv[cells[k]] = old_nv[k]
        return 0
    if model == MODEL_JTVM:
        tension[e] = fpar[F_F] * hash_normal(key, step, e)
    return 1


@njit(cache=True)
def t1_pass(pos, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts, tension, fpar, model,
            key, step, counters):
    """T1 on every edge shorter than ``fpar[F_T1_THR]``, in edge order.

    ``counters[0]`` += transitions done, ``counters[1]`` += refused. Returns ``(status, edge)``.
    """
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    thr2 = fpar[F_T1_THR] ** 2
    for e in range(edge_verts.shape[0]):
        a = edge_verts[e, 0]
        b = edge_verts[e, 1]
        dx = mi(pos[b, 0] - pos[a, 0], Lx, iLx)
        dy = mi(pos[b, 1] - pos[a, 1], Ly, iLy)
        if dx * dx + dy * dy < thr2:
            r = t1(e, pos, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts, tension, fpar,
                   model, key, step)
            if r == 1:
                counters[0] += 1
            elif r == 0:
                counters[1] += 1
            else:
                return ERR_T1_CAPACITY, e
    return OK, -1
