"""Numba validity checks of the vertex mesh and the kernels' status codes (private).

:func:`check_mesh` is the full consistency check behind :meth:`openactive.vertex.mesh.Mesh.check`
(its ``CHECK_*`` codes are worded by :func:`openactive.vertex.mesh.describe_check`);
:func:`polygon_status` (is a cell a closed, simple, anticlockwise polygon?) is shared with the
T1 surgery. ``OK`` / ``ERR_*`` are the status codes of the time-step driver.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from openactive.vertex._geometry import MAX_SIDES, mi, slot

# status codes (status[0]); status[1] = step within the call, status[2] = offending index
OK = 0
ERR_AREA = 1  # a cell area is <= 0 or not finite (inverted cell, NaN)
ERR_T1_CAPACITY = 2  # a T1 would give a cell more than MAX_SIDES sides

# codes of check_mesh
CHECK_OK = 0
CHECK_NONFINITE = 1
CHECK_VERTEX_NEIGHBOUR = 2
CHECK_NOT_RECIPROCAL = 3
CHECK_VERTEX_EDGE = 4
CHECK_SIDES = 5
CHECK_CELL_VERTEX = 6
CHECK_VERTEX_CELL = 7
CHECK_NOT_CLOSED = 8
CHECK_AREA = 9
CHECK_SELF_INTERSECTING = 10
CHECK_TOTAL_AREA = 11
CHECK_EDGE_TOO_LONG = 12
CHECK_COUNTS = 13


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _on_segment(ax, ay, bx, by, cx, cy):
    """True if c (collinear with a, b) lies on the closed segment ab."""
    return min(ax, bx) <= cx <= max(ax, bx) and min(ay, by) <= cy <= max(ay, by)


@njit(cache=True)
def _segments_intersect(p1x, p1y, p2x, p2y, q1x, q1y, q2x, q2y):
    """True if closed segments p1p2 and q1q2 share a point."""
    d1 = _orient(q1x, q1y, q2x, q2y, p1x, p1y)
    d2 = _orient(q1x, q1y, q2x, q2y, p2x, p2y)
    d3 = _orient(p1x, p1y, p2x, p2y, q1x, q1y)
    d4 = _orient(p1x, p1y, p2x, p2y, q2x, q2y)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and (
        (d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)
    ):
        return True
    if d1 == 0.0 and _on_segment(q1x, q1y, q2x, q2y, p1x, p1y):
        return True
    if d2 == 0.0 and _on_segment(q1x, q1y, q2x, q2y, p2x, p2y):
        return True
    if d3 == 0.0 and _on_segment(p1x, p1y, p2x, p2y, q1x, q1y):
        return True
    if d4 == 0.0 and _on_segment(p1x, p1y, p2x, p2y, q2x, q2y):
        return True
    return False


@njit(cache=True)
def polygon_status(c, pos, cell_verts, cell_nv, Lx, Ly, px, py):
    """Is cell ``c`` a closed, simple, anticlockwise polygon? ``(CHECK_OK, area)`` or
    ``(CHECK_NOT_CLOSED | CHECK_AREA | CHECK_SELF_INTERSECTING, value)``.

    ``px, py`` are scratch arrays of length >= MAX_SIDES + 1 (local unwrapped coordinates).
    """
    nc = cell_nv[c]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    px[0] = 0.0
    py[0] = 0.0
    for m in range(nc):
        v = cell_verts[c, m]
        w = cell_verts[c, (m + 1) % nc]
        px[m + 1] = px[m] + mi(pos[w, 0] - pos[v, 0], Lx, iLx)
        py[m + 1] = py[m] + mi(pos[w, 1] - pos[v, 1], Ly, iLy)
    gap = np.sqrt(px[nc] ** 2 + py[nc] ** 2)
    if gap > 1e-9 * np.sqrt(Lx * Ly):
        return CHECK_NOT_CLOSED, gap
    a2 = 0.0
    for m in range(nc):
        a2 += px[m] * py[m + 1] - px[m + 1] * py[m]
    if not (a2 > 0.0):
        return CHECK_AREA, 0.5 * a2
    for m in range(nc):
        for m2 in range(m + 2, nc):
            if m == 0 and m2 == nc - 1:
                continue  # adjacent through the closing edge
            if _segments_intersect(px[m], py[m], px[m + 1], py[m + 1], px[m2], py[m2],
                                   px[m2 + 1], py[m2 + 1]):
                return CHECK_SELF_INTERSECTING, float(m)
    return CHECK_OK, 0.5 * a2


@njit(cache=True)
def check_mesh(pos, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts, Lx, Ly):
    """Full consistency and validity check. Returns ``(code, index, value)`` (CHECK_* codes).

    Checks: finite positions; each vertex has three distinct neighbours that list it back, with
    matching edges; each cell has 3..MAX_SIDES distinct vertices, each of which lists the cell
    with the right previous/next neighbours; each polygon closes, is simple and anticlockwise
    (area > 0); no edge is longer than 0.45 of the shorter box side; the areas add up to Lx Ly.
    Together these exclude overlapping cells too: every edge is walked once in each direction
    by the two simple anticlockwise cells beside it, so the number of cells covering a point is
    the same on both sides of every edge, hence 1 everywhere.
    """
    V = pos.shape[0]
    N = cell_nv.shape[0]
    E = edge_verts.shape[0]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    if 2 * E != 3 * V:
        return CHECK_COUNTS, -1, float(E)
    for v in range(V):
        if not (np.isfinite(pos[v, 0]) and np.isfinite(pos[v, 1])):
            return CHECK_NONFINITE, v, 0.0
    lmax = 0.45 * min(Lx, Ly)
    for v in range(V):
        for j in range(3):
            n = vnbr[v, j]
            if n < 0 or n >= V or n == v or n == vnbr[v, (j + 1) % 3]:
                return CHECK_VERTEX_NEIGHBOUR, v, float(n)
            if slot(vnbr[n], v) < 0:
                return CHECK_NOT_RECIPROCAL, v, float(n)
            e = vedge[v, j]
            if e < 0 or e >= E:
                return CHECK_VERTEX_EDGE, v, float(e)
            ea = edge_verts[e, 0]
            eb = edge_verts[e, 1]
            if not ((ea == v and eb == n) or (ea == n and eb == v)):
                return CHECK_VERTEX_EDGE, v, float(e)
            dx = mi(pos[n, 0] - pos[v, 0], Lx, iLx)
            dy = mi(pos[n, 1] - pos[v, 1], Ly, iLy)
            if np.sqrt(dx * dx + dy * dy) > lmax:
                return CHECK_EDGE_TOO_LONG, v, np.sqrt(dx * dx + dy * dy)
            c = vcell[v, j]
            if c < 0 or c >= N:
                return CHECK_VERTEX_CELL, v, float(c)
            nc = cell_nv[c]
            k = -1
            for m in range(nc):
                if cell_verts[c, m] == v:
                    k = m
            if k < 0:
                return CHECK_VERTEX_CELL, v, float(c)
            if cell_verts[c, (k + 1) % nc] != n or cell_verts[c, (k + nc - 1) % nc] != vnbr[
                v, (j + 1) % 3
            ]:
                return CHECK_VERTEX_CELL, v, float(c)
    total_sides = 0
    px = np.empty(MAX_SIDES + 1)
    py = np.empty(MAX_SIDES + 1)
    total_area = 0.0
    for c in range(N):
        nc = cell_nv[c]
        if nc < 3 or nc > MAX_SIDES:
            return CHECK_SIDES, c, float(nc)
        total_sides += nc
        for m in range(nc):
            v = cell_verts[c, m]
            if v < 0 or v >= V:
                return CHECK_CELL_VERTEX, c, float(v)
            for m2 in range(m):
                if cell_verts[c, m2] == v:
                    return CHECK_CELL_VERTEX, c, float(v)
            if slot(vcell[v], c) < 0:
                return CHECK_CELL_VERTEX, c, float(v)
        for m in range(nc, MAX_SIDES):
            if cell_verts[c, m] != -1:
                return CHECK_CELL_VERTEX, c, float(cell_verts[c, m])
        code, value = polygon_status(c, pos, cell_verts, cell_nv, Lx, Ly, px, py)
        if code != CHECK_OK:
            return code, c, value
        total_area += value
    if total_sides != 3 * V:
        return CHECK_COUNTS, -1, float(total_sides)
    if abs(total_area - Lx * Ly) > 1e-8 * Lx * Ly:
        return CHECK_TOTAL_AREA, -1, total_area
    return CHECK_OK, -1, 0.0
