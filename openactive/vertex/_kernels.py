"""Numba cores of the vertex model (private; use :mod:`openactive.vertex`).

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

Kernels never raise: they return or write integer status codes, turned into
:class:`openactive.errors.SimulationError` by the Python wrappers. Parallel loops run over
fixed-size chunks whose partial sums are added in chunk order, so every result is bit-for-bit
independent of the number of threads and of whether the parallel branch is taken.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

MAX_SIDES = 16
"""Largest number of sides a cell may reach (T1 transitions that would exceed it are errors)."""

CHUNK = 256
"""Items (cells, vertices, edges) per parallel chunk."""

MODEL_JTVM = 0
MODEL_SPVM = 1
EULER = 0
HEUN = 1

# indices into the float parameter vector ``fpar``
F_LX, F_LY, F_KA, F_A0, F_KP, F_P0, F_DTZ, F_F, F_OU_DECAY, F_OU_KICK, F_ANGLE_KICK = range(11)
F_T1_THR, F_T1_LEN = 11, 12
N_FPAR = 13
# indices into the integer parameter vector ``ipar``
I_MODEL, I_INTEGRATOR, I_PARALLEL, I_REMOVE_MEAN = range(4)
N_IPAR = 4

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
def _mi(d, L, iL):
    """Minimum image of a separation ``d`` in a period ``L`` (``iL = 1 / L``)."""
    return d - L * np.floor(d * iL + 0.5)


@njit(cache=True)
def _mi2(d, L):
    """Branch-free minimum image for folded positions (``|d| < L``)."""
    return d - L * (np.float64(d > 0.5 * L) - np.float64(d < -0.5 * L))


@njit(cache=True)
def _wrap(x, L, iL):
    """Fold ``x`` into ``[0, L)``."""
    y = x - L * np.floor(x * iL)
    if y >= L:  # x = -tiny rounds to L
        y -= L
    return y


# --------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def cell_geometry(i, pos, cell_verts, cell_nv, Lx, Ly):
    """Area (shoelace), perimeter, raw area centroid and shortest edge of cell ``i``.

    Returns ``(A, P, cx, cy, lmin)``; the centroid is the SPEC §2 formula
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
        dx = _mi2(xn - xp, Lx)
        dy = _mi2(yn - yp, Ly)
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
def _track(i, cx, cy, cent, cent_img, Lx, Ly):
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
        _track(i, raw[i, 0], raw[i, 1], cent, cent_img, Lx, Ly)


@njit(cache=True)
def energy(area, perim, kA, A0, kP, P0):
    """``U = sum_i [kA/2 (A_i - A0)^2 + kP/2 (P_i - P0)^2]`` (kA = k/A0, kP = k) [energy]."""
    U = 0.0
    for i in range(area.shape[0]):
        U += 0.5 * kA * (area[i] - A0) ** 2 + 0.5 * kP * (perim[i] - P0) ** 2
    return U


# --------------------------------------------------------------------------------------------
# forces
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _vertex_elastic(v, pos, vnbr, vcell, area, perim, fpar):
    """Interaction force ``-dU/dr_v`` on vertex ``v`` and its three edge unit vectors:
    ``(fx, fy, e0x, e0y, e1x, e1y, e2x, e2y)``.

    With next = vnbr[v, j], prev = vnbr[v, j+1] in cell c = vcell[v, j] (d = minimum-image
    separations from v, e = d/|d|): dA_c/dr_v = (d_j.y - d_j+1.y, d_j+1.x - d_j.x)/2 and
    dP_c/dr_v = -(e_j + e_j+1).
    """
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    kA = fpar[F_KA]
    A0 = fpar[F_A0]
    kP = fpar[F_KP]
    P0 = fpar[F_P0]
    x = pos[v, 0]
    y = pos[v, 1]
    d0x = _mi2(pos[vnbr[v, 0], 0] - x, Lx)
    d0y = _mi2(pos[vnbr[v, 0], 1] - y, Ly)
    d1x = _mi2(pos[vnbr[v, 1], 0] - x, Lx)
    d1y = _mi2(pos[vnbr[v, 1], 1] - y, Ly)
    d2x = _mi2(pos[vnbr[v, 2], 0] - x, Lx)
    d2y = _mi2(pos[vnbr[v, 2], 1] - y, Ly)
    il0 = 1.0 / np.sqrt(d0x * d0x + d0y * d0y)
    il1 = 1.0 / np.sqrt(d1x * d1x + d1y * d1y)
    il2 = 1.0 / np.sqrt(d2x * d2x + d2y * d2y)
    e0x = d0x * il0
    e0y = d0y * il0
    e1x = d1x * il1
    e1y = d1y * il1
    e2x = d2x * il2
    e2y = d2y * il2
    # cell between 0 and 1
    c = vcell[v, 0]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx = -gA * 0.5 * (d0y - d1y) + gP * (e0x + e1x)
    fy = -gA * 0.5 * (d1x - d0x) + gP * (e0y + e1y)
    # cell between 1 and 2
    c = vcell[v, 1]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx += -gA * 0.5 * (d1y - d2y) + gP * (e1x + e2x)
    fy += -gA * 0.5 * (d2x - d1x) + gP * (e1y + e2y)
    # cell between 2 and 0
    c = vcell[v, 2]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx += -gA * 0.5 * (d2y - d0y) + gP * (e2x + e0x)
    fy += -gA * 0.5 * (d0x - d2x) + gP * (e2y + e0y)
    return fx, fy, e0x, e0y, e1x, e1y, e2x, e2y


@njit(cache=True)
def _vertex_force(v, pos, vnbr, vcell, vedge, area, perim, fpar, model, tension, theta):
    """Interaction and active force on vertex ``v``: ``(fx, fy, ax, ay)``.

    jtVM: ``a = sum_j T_j e_j`` over the three edges; SPVM: ``a = f u(theta_v)``. (Hot loops
    call the model-specific branches separately: a per-vertex ``if`` lets LLVM speculate the
    SPVM cos/sin for jtVM too.)
    """
    fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = _vertex_elastic(v, pos, vnbr, vcell, area, perim,
                                                           fpar)
    if model == MODEL_JTVM:
        t0 = tension[vedge[v, 0]]
        t1 = tension[vedge[v, 1]]
        t2 = tension[vedge[v, 2]]
        ax = t0 * e0x + t1 * e1x + t2 * e2x
        ay = t0 * e0y + t1 * e1y + t2 * e2y
    else:
        f = fpar[F_F]
        ax = f * np.cos(theta[v])
        ay = f * np.sin(theta[v])
    return fx, fy, ax, ay


@njit(cache=True)
def forces(pos, vnbr, vcell, vedge, area, perim, fpar, model, tension, theta):
    """Interaction forces ``-dU/dr`` ``(V, 2)`` and active forces ``(V, 2)`` (no mean removed)."""
    V = pos.shape[0]
    f_int = np.empty((V, 2))
    f_act = np.empty((V, 2))
    for v in range(V):
        fx, fy, ax, ay = _vertex_force(v, pos, vnbr, vcell, vedge, area, perim, fpar, model,
                                       tension, theta)
        f_int[v, 0] = fx
        f_int[v, 1] = fy
        f_act[v, 0] = ax
        f_act[v, 1] = ay
    return f_int, f_act


# --------------------------------------------------------------------------------------------
# random numbers for T1 tensions: counter-based, so independent of how a run is split
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _splitmix64(x):
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


@njit(cache=True)
def hash_normal(key, step, index):
    """A standard normal number that is a fixed function of ``(key, step, index)``.

    SplitMix64 hashing of the counters gives two 53-bit uniforms, Box-Muller a normal. Used for
    the tension of an edge created by a T1 at ``step`` so that draws do not depend on how the
    run was cut into calls.
    """
    h = _splitmix64(key ^ np.uint64(step))
    h = _splitmix64(h ^ np.uint64(index))
    h2 = _splitmix64(h)
    u1 = (np.float64(h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)
    u2 = np.float64(h2 >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


@njit(cache=True)
def hash_normals(key, step, n):
    """``hash_normal(key, step, i)`` for ``i < n`` (for tests)."""
    out = np.empty(n)
    for i in range(n):
        out[i] = hash_normal(key, step, i)
    return out


# --------------------------------------------------------------------------------------------
# T1 transitions
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _slot(row, value):
    for j in range(3):
        if row[j] == value:
            return j
    return -1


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
    ja = _slot(vnbr[a], b)
    jb = _slot(vnbr[b], a)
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
    # copies for the undo
    old_pos = pos[np.array([a, b])].copy()
    old_rows = np.empty((4, 3, 3), np.int64)  # (a, b, a2, b2) x (vnbr, vcell, vedge)
    for k, v in enumerate((a, b, a2, b2)):
        for j in range(3):
            old_rows[k, 0, j] = vnbr[v, j]
            old_rows[k, 1, j] = vcell[v, j]
            old_rows[k, 2, j] = vedge[v, j]
    old_edges = np.empty((2, 2), np.int64)
    old_edges[0] = edge_verts[e_aa2]
    old_edges[1] = edge_verts[e_bb2]
    cells = np.array([P, R, Qa, Qb])
    old_cells = cell_verts[cells].copy()
    old_nv = cell_nv[cells].copy()

    # geometry, relative to a
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    xa = pos[a, 0]
    ya = pos[a, 1]
    dx = _mi(pos[b, 0] - xa, Lx, iLx)
    dy = _mi(pos[b, 1] - ya, Ly, iLy)
    wx = (_mi(pos[a1, 0] - xa, Lx, iLx) + dx + _mi(pos[b2, 0] - pos[b, 0], Lx, iLx)
          - _mi(pos[a2, 0] - xa, Lx, iLx) - dx - _mi(pos[b1, 0] - pos[b, 0], Lx, iLx))
    wy = (_mi(pos[a1, 1] - ya, Ly, iLy) + dy + _mi(pos[b2, 1] - pos[b, 1], Ly, iLy)
          - _mi(pos[a2, 1] - ya, Ly, iLy) - dy - _mi(pos[b1, 1] - pos[b, 1], Ly, iLy))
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
    pos[a, 0] = _wrap(mx + half * nx, Lx, iLx)
    pos[a, 1] = _wrap(my + half * ny, Ly, iLy)
    pos[b, 0] = _wrap(mx - half * nx, Lx, iLx)
    pos[b, 1] = _wrap(my - half * ny, Ly, iLy)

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
    vnbr[a2, _slot(vnbr[a2], a)] = b
    vnbr[b2, _slot(vnbr[b2], b)] = a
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
        code, _ = _polygon_status(cells[k], pos, cell_verts, cell_nv, Lx, Ly, px, py)
        if code != CHECK_OK:
            ok = False
            break
    if not ok:
        pos[a] = old_pos[0]
        pos[b] = old_pos[1]
        for k, v in enumerate((a, b, a2, b2)):
            for j in range(3):
                vnbr[v, j] = old_rows[k, 0, j]
                vcell[v, j] = old_rows[k, 1, j]
                vedge[v, j] = old_rows[k, 2, j]
        edge_verts[e_aa2] = old_edges[0]
        edge_verts[e_bb2] = old_edges[1]
        for k in range(4):
            cell_verts[cells[k]] = old_cells[k]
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
        dx = _mi(pos[b, 0] - pos[a, 0], Lx, iLx)
        dy = _mi(pos[b, 1] - pos[a, 1], Ly, iLy)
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


# --------------------------------------------------------------------------------------------
# the time-step driver
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent, cent_img, track,
                 cbad, cfirst, cshort):
    lo = t * CHUNK
    hi = min(N, lo + CHUNK)
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    thr = fpar[F_T1_THR]
    nbad = 0
    first = -1
    nshort = 0
    for i in range(lo, hi):
        A, P, cx, cy, lm = cell_geometry(i, pos, cell_verts, cell_nv, Lx, Ly)
        area[i] = A
        perim[i] = P
        if not (A > 0.0 and np.isfinite(P) and np.isfinite(cx) and np.isfinite(cy)):
            if nbad == 0:
                first = i
            nbad += 1
        elif track:
            _track(i, cx, cy, cent, cent_img, Lx, Ly)
        if lm < thr:
            nshort += 1
    cbad[t] = nbad
    cfirst[t] = first
    cshort[t] = nshort


@njit(cache=True)
def _forces_chunk(t, V, pos, vnbr, vcell, vedge, area, perim, fpar, model, tension, theta,
                  force, fsum):
    """Total force (interaction + active) on one chunk of vertices, and its partial sum."""
    lo = t * CHUNK
    hi = min(V, lo + CHUNK)
    sx = 0.0
    sy = 0.0
    if model == MODEL_JTVM:
        for v in range(lo, hi):
            fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = _vertex_elastic(v, pos, vnbr, vcell, area,
                                                                   perim, fpar)
            t0 = tension[vedge[v, 0]]
            t1 = tension[vedge[v, 1]]
            t2 = tension[vedge[v, 2]]
            fx += t0 * e0x + t1 * e1x + t2 * e2x
            fy += t0 * e0y + t1 * e1y + t2 * e2y
            force[v, 0] = fx
            force[v, 1] = fy
            sx += fx
            sy += fy
    else:
        f = fpar[F_F]
        for v in range(lo, hi):
            fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = _vertex_elastic(v, pos, vnbr, vcell, area,
                                                                   perim, fpar)
            fx += f * np.cos(theta[v])
            fy += f * np.sin(theta[v])
            force[v, 0] = fx
            force[v, 1] = fy
            sx += fx
            sy += fy
    fsum[t, 0] = sx
    fsum[t, 1] = sy


@njit(cache=True)
def _move_chunk(t, V, src, dst, force, mx, my, dtz, fpar):
    """``dst = wrap(src + dtz (force - mean))`` on one chunk."""
    lo = t * CHUNK
    hi = min(V, lo + CHUNK)
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    for v in range(lo, hi):
        dst[v, 0] = _wrap(src[v, 0] + dtz * (force[v, 0] - mx), Lx, iLx)
        dst[v, 1] = _wrap(src[v, 1] + dtz * (force[v, 1] - my), Ly, iLy)


@njit(cache=True)
def _heun_chunk(t, V, pos, force, force2, mx, my, mx2, my2, dtz, fpar):
    """``pos = wrap(pos + dtz/2 (F1 - m1 + F2 - m2))`` on one chunk."""
    lo = t * CHUNK
    hi = min(V, lo + CHUNK)
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    h = 0.5 * dtz
    for v in range(lo, hi):
        pos[v, 0] = _wrap(pos[v, 0] + h * ((force[v, 0] - mx) + (force2[v, 0] - mx2)), Lx, iLx)
        pos[v, 1] = _wrap(pos[v, 1] + h * ((force[v, 1] - my) + (force2[v, 1] - my2)), Ly, iLy)


@njit(cache=True)
def _noise_chunk(t, n, model, tension, theta, noise, s, fpar):
    """Exact OU update of tensions, or angle diffusion, on one chunk (row ``s`` of noise)."""
    lo = t * CHUNK
    hi = min(n, lo + CHUNK)
    if model == MODEL_JTVM:
        decay = fpar[F_OU_DECAY]
        kick = fpar[F_OU_KICK]
        if noise.shape[1] == 0:  # f = 0: tensions stay 0 exactly
            for e in range(lo, hi):
                tension[e] = tension[e] * decay
        else:
            for e in range(lo, hi):
                tension[e] = tension[e] * decay + kick * noise[s, e]
    else:
        kick = fpar[F_ANGLE_KICK]
        for v in range(lo, hi):
            theta[v] = theta[v] + kick * noise[s, v]


@njit(cache=True)
def _move_noise_chunk(t, V, src, dst, force, mx, my, dtz, fpar, n_noise, model, tension, theta,
                      noise, s):
    """Chunk ``t`` of the position update and chunk ``t`` of the noise update (one parallel
    region for both)."""
    if t * CHUNK < V:
        _move_chunk(t, V, src, dst, force, mx, my, dtz, fpar)
    if t * CHUNK < n_noise:
        _noise_chunk(t, n_noise, model, tension, theta, noise, s, fpar)


@njit(cache=True)
def _sum_rows(a):
    sx = 0.0
    sy = 0.0
    for t in range(a.shape[0]):
        sx += a[t, 0]
        sy += a[t, 1]
    return sx, sy


@njit(cache=True)
def _any(a):
    """True if an entry of the integer array ``a`` is non-zero (a plain loop: in a parallel
    function ``a.sum()`` would become a threaded reduction)."""
    for t in range(a.shape[0]):
        if a[t] != 0:
            return True
    return False


@njit(cache=True)
def _first_bad(cbad, cfirst):
    for t in range(cbad.shape[0]):
        if cbad[t] > 0:
            return cfirst[t]
    return -1


@njit(parallel=True, cache=True)
def run_steps(pos, pos_tmp, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts, tension,
              theta, noise, n_steps, step0, fpar, ipar, key, area, perim, cent, cent_img,
              force, force2, counters, status):
    """Advance the tissue ``n_steps`` steps in place (SPEC §2).

    Each step: geometry of all cells (areas, perimeters, unwrapped centroids, short edges) ->
    T1 transitions if an edge is shorter than the threshold -> forces -> Euler-Maruyama or Heun
    position update with the mean vertex force optionally removed -> exact OU update of the
    tensions (jtVM) or angle diffusion (SPVM) with row ``s`` of ``noise``. After the last step the
    geometry, centroids and T1s are brought up to date with the final positions (T1s made
    there carry the index of the next step, so a run split into calls makes the same draws).

    ``counters`` = ``(T1s done, T1s refused, last step index whose T1 pass has run)``; the
    third entry makes the T1 pass run exactly once per step index however the run is split.
    ``status`` receives ``(code, step within call, index)``; on an error the arrays hold the
    state at the failing step and the caller must restore its copy.
    """
    V = pos.shape[0]
    N = cell_nv.shape[0]
    E = edge_verts.shape[0]
    model = ipar[I_MODEL]
    heun = ipar[I_INTEGRATOR] == HEUN
    par = ipar[I_PARALLEL] != 0
    remove_mean = ipar[I_REMOVE_MEAN] != 0
    dtz = fpar[F_DTZ]
    nc = (N + CHUNK - 1) // CHUNK
    nv = (V + CHUNK - 1) // CHUNK
    n_noise = E if model == MODEL_JTVM else V
    nmn = max(nv, (n_noise + CHUNK - 1) // CHUNK)
    cbad = np.zeros(nc, np.int64)
    cfirst = np.zeros(nc, np.int64)
    cshort = np.zeros(nc, np.int64)
    fsum = np.zeros((nv, 2))
    status[0] = OK
    status[1] = 0
    status[2] = -1
    for s in range(n_steps + 1):
        # geometry at the current positions, centroid tracking, validity, short edges
        if par:
            for t in prange(nc):
                _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent,
                             cent_img, True, cbad, cfirst, cshort)
        else:
            for t in range(nc):
                _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent,
                             cent_img, True, cbad, cfirst, cshort)
        if _any(cbad):
            status[0] = ERR_AREA
            status[1] = s
            status[2] = _first_bad(cbad, cfirst)
            return
        if counters[2] != step0 + s and _any(cshort):
            done = counters[0]
            code, idx = t1_pass(pos, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts,
                                tension, fpar, model, key, step0 + s, counters)
            if code != OK:
                status[0] = code
                status[1] = s
                status[2] = idx
                return
            if counters[0] > done:
                for t in range(nc):
                    _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent,
                                 cent_img, True, cbad, cfirst, cshort)
                if _any(cbad):
                    status[0] = ERR_AREA
                    status[1] = s
                    status[2] = _first_bad(cbad, cfirst)
                    return
        counters[2] = step0 + s  # T1s of this step are done (a resumed call must not redo them)
        if s == n_steps:
            break  # the state handed back has no edge left below the threshold
        # forces at (r_n, T_n)
        if par:
            for t in prange(nv):
                _forces_chunk(t, V, pos, vnbr, vcell, vedge, area, perim, fpar, model,
                              tension, theta, force, fsum)
        else:
            for t in range(nv):
                _forces_chunk(t, V, pos, vnbr, vcell, vedge, area, perim, fpar, model,
                              tension, theta, force, fsum)
        mx = 0.0
        my = 0.0
        if remove_mean:
            sx, sy = _sum_rows(fsum)
            mx = sx / V
            my = sy / V
        if not heun:
            if par:
                for t in prange(nmn):
                    _move_noise_chunk(t, V, pos, pos, force, mx, my, dtz, fpar, n_noise, model,
                                      tension, theta, noise, s)
            else:
                for t in range(nmn):
                    _move_noise_chunk(t, V, pos, pos, force, mx, my, dtz, fpar, n_noise, model,
                                      tension, theta, noise, s)
        else:
            # predictor r* = r_n + dt F(r_n, T_n); the active term is then advanced to T_n+1
            if par:
                for t in prange(nmn):
                    _move_noise_chunk(t, V, pos, pos_tmp, force, mx, my, dtz, fpar, n_noise,
                                      model, tension, theta, noise, s)
                for t in prange(nc):
                    _cells_chunk(t, N, pos_tmp, cell_verts, cell_nv, fpar, area, perim,
                                 cent, cent_img, False, cbad, cfirst, cshort)
            else:
                for t in range(nmn):
                    _move_noise_chunk(t, V, pos, pos_tmp, force, mx, my, dtz, fpar, n_noise,
                                      model, tension, theta, noise, s)
                for t in range(nc):
                    _cells_chunk(t, N, pos_tmp, cell_verts, cell_nv, fpar, area, perim,
                                 cent, cent_img, False, cbad, cfirst, cshort)
            if _any(cbad):
                status[0] = ERR_AREA
                status[1] = s
                status[2] = _first_bad(cbad, cfirst)
                return
            # corrector r_n+1 = r_n + dt/2 [F(r_n, T_n) + F(r*, T_n+1)]
            if par:
                for t in prange(nv):
                    _forces_chunk(t, V, pos_tmp, vnbr, vcell, vedge, area, perim, fpar, model,
                                  tension, theta, force2, fsum)
            else:
                for t in range(nv):
                    _forces_chunk(t, V, pos_tmp, vnbr, vcell, vedge, area, perim, fpar, model,
                                  tension, theta, force2, fsum)
            mx2 = 0.0
            my2 = 0.0
            if remove_mean:
                sx, sy = _sum_rows(fsum)
                mx2 = sx / V
                my2 = sy / V
            if par:
                for t in prange(nv):
                    _heun_chunk(t, V, pos, force, force2, mx, my, mx2, my2, dtz, fpar)
            else:
                for t in range(nv):
                    _heun_chunk(t, V, pos, force, force2, mx, my, mx2, my2, dtz, fpar)
        status[1] = s + 1


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------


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
def _polygon_status(c, pos, cell_verts, cell_nv, Lx, Ly, px, py):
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
        px[m + 1] = px[m] + _mi(pos[w, 0] - pos[v, 0], Lx, iLx)
        py[m + 1] = py[m] + _mi(pos[w, 1] - pos[v, 1], Ly, iLy)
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
            if _slot(vnbr[n], v) < 0:
                return CHECK_NOT_RECIPROCAL, v, float(n)
            e = vedge[v, j]
            if e < 0 or e >= E:
                return CHECK_VERTEX_EDGE, v, float(e)
            ea = edge_verts[e, 0]
            eb = edge_verts[e, 1]
            if not ((ea == v and eb == n) or (ea == n and eb == v)):
                return CHECK_VERTEX_EDGE, v, float(e)
            dx = _mi(pos[n, 0] - pos[v, 0], Lx, iLx)
            dy = _mi(pos[n, 1] - pos[v, 1], Ly, iLy)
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
            if _slot(vcell[v], c) < 0:
                return CHECK_CELL_VERTEX, c, float(v)
        for m in range(nc, MAX_SIDES):
            if cell_verts[c, m] != -1:
                return CHECK_CELL_VERTEX, c, float(cell_verts[c, m])
        code, value = _polygon_status(c, pos, cell_verts, cell_nv, Lx, Ly, px, py)
        if code != CHECK_OK:
            return code, c, value
        total_area += value
    if total_sides != 3 * V:
        return CHECK_COUNTS, -1, float(total_sides)
    if abs(total_area - Lx * Ly) > 1e-8 * Lx * Ly:
        return CHECK_TOTAL_AREA, -1, total_area
    return CHECK_OK, -1, 0.0
