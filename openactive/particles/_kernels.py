"""Numba kernels of the disk models' float64 force pass (science §1), private: the repulsion
``U = sum_{mu<nu} c k (D - r)^2 Theta(D - r)`` and the active forces
``lambda_mu = f_self u(theta_mu) + f_pair sum_nu (u_mu - u_nu) beta(r_mu_nu)``, summed over
Verlet rows (:mod:`openactive.particles._neighbours`). Behind
:class:`openactive.particles.pair_forces.DiskForces` and the numba route's engine; no OpenMM.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from openactive.jit import serial_and_threaded
from openactive.particles import _neighbours


def verlet_list(n: int, box: tuple[float, float], cutoff: float, parallel: bool,
                skin: float | None = None, cell_ordered: bool = True) -> _neighbours.VerletList:
    """The Verlet list of ``n`` disks for a pass of range ``cutoff`` [length]: skin
    :data:`SKIN` (or ``skin``), less where the list radius would not fit the box
    (``cell_ordered``: with the slots of :func:`_pass_body`'s cell order)."""
    skin = SKIN if skin is None else skin
    skin = min(skin, 0.5 * min(box) - cutoff - 1e-9)
    return _neighbours.VerletList(n, box, cutoff, skin, parallel=parallel,
                                  cell_ordered=cell_ordered)


class _Buffers:
    """Per-disk work arrays of one :class:`~openactive.particles.pair_forces.DiskForces`
    (wrapped positions, cos, sin, cells, energies) and the (N, 3) force array it returns."""

    def __init__(self, n: int) -> None:
        self.x, self.y, self.cos, self.sin = (np.empty(n) for _ in range(4))
        self.cx = np.empty(n, dtype=np.int64)
        self.cy = np.empty(n, dtype=np.int64)
        self.energy = np.empty(n)
        self.out = np.zeros((n, 3))


@numba.njit(cache=True)
def _pair(dx, dy, D, k, c, f, Dprime, ci, si, cj, sj):  # pragma: no cover - numba
    """Force on i from j (d = r_j - r_i) and the pair energy."""
    r2 = dx * dx + dy * dy
    fx = 0.0
    fy = 0.0
    e = 0.0
    repel = k != 0.0 and r2 < D * D
    drive = f != 0.0 and r2 < Dprime * Dprime
    if not (repel or drive):
        return fx, fy, e
    r = math.sqrt(r2)  # once for both terms
    if repel:
        # U = c k (D - r)^2 pushes i away from j: -dU/dr_i = -2 c k (D - r) d / r
        g = 2.0 * c * k * (D - r) / r
        fx -= g * dx
        fy -= g * dy
        e = c * k * (D - r) * (D - r)
    if drive:
        b = f * (1.0 - r / Dprime)
        fx += b * (ci - cj)
        fy += b * (si - sj)
    return fx, fy, e


def _prepare_body(pos, Lx, Ly, ncx, ncy, x, y, cth, sth, cx, cy, cell, changed):  # pragma: no cover
    """Wrap the positions into [0, L), cos and sin of theta (= z), each disk's cell of the
    summation-order grid (ncx x ncy cells, unused if fewer than 3 per side), and whether that
    cell differs from ``cell`` (which is then updated)."""
    sx = ncx / Lx
    sy = ncy / Ly
    for i in numba.prange(pos.shape[0]):
        xi = pos[i, 0] - Lx * np.floor(pos[i, 0] / Lx)
        yi = pos[i, 1] - Ly * np.floor(pos[i, 1] / Ly)
        x[i] = xi
        y[i] = yi
        cth[i] = math.cos(pos[i, 2])
        sth[i] = math.sin(pos[i, 2])
        a = min(int(xi * sx), ncx - 1)
        b = min(int(yi * sy), ncy - 1)
        cx[i] = a
        cy[i] = b
        c = b * ncx + a
        changed[i] = c != cell[i]
        cell[i] = c


def _pass_body(x, y, cth, sth, ccx, ccy, ncx, ncy, small, start, nbrs, dirty, olen, oidx,
               okey, oshift, Lx, Ly, D, k, c, f, f_self, Dprime, rc, out,
               energy):  # pragma: no cover
    """Sum of pair forces on every disk over its Verlet row, plus f_self u(theta).

    Each disk sums its contributing pairs (r < rc) in cell-list order: by the offset
    (oy, ox) in {-1, 0, 1}^2 of the other disk's cell (cells >= rc), then by index; the other
    disk's image is the one in that cell, so dx = (x_j + shift) - x_i. That order (with the
    shifts, coded 3 (sy + 1) + sx + 1 for shift (sx Lx, sy Ly)) is kept per row in ``o*`` and
    redone only for the ``dirty`` rows (where a disk changed cell; all after a build).
    In boxes with fewer than 3 such cells per side: all pairs in index order,
    dx = x_j - x_i - L rint((x_j - x_i)/L). Each disk writes only its own row (no races)."""
    n = x.shape[0]
    rc2 = rc * rc
    for i in numba.prange(n):
        ax = 0.0
        ay = 0.0
        ci = cth[i]
        si = sth[i]
        xi = x[i]
        yi = y[i]
        if small:
            ei = 0.0
            for p in range(start[i], start[i + 1]):
                j = nbrs[p]
                dx = x[j] - xi
                dy = y[j] - yi
                dx -= Lx * np.rint(dx / Lx)
                dy -= Ly * np.rint(dy / Ly)
                fx, fy, e = _pair(dx, dy, D, k, c, f, Dprime, ci, si, cth[j], sth[j])
                ax += fx
                ay += fy
                ei += 0.5 * e
            energy[i] = ei
        else:
            a = start[i]
            if dirty[i] != 0:
                m = a
                cxi = ccx[i]
                cyi = ccy[i]
                for p in range(a, start[i + 1]):
                    j = nbrs[p]
                    ox = ccx[j] - cxi
                    sx = 0
                    if ox > 1:
                        ox -= ncx
                        sx = -1
                    elif ox < -1:
                        ox += ncx
                        sx = 1
                    if ox > 1 or ox < -1:
                        continue  # not a neighbour cell: cannot be within rc
                    oy = ccy[j] - cyi
                    sy = 0
                    if oy > 1:
                        oy -= ncy
                        sy = -1
                    elif oy < -1:
                        oy += ncy
                        sy = 1
                    if oy > 1 or oy < -1:
                        continue
                    key = 3 * (oy + 1) + ox + 1
                    # stable insertion by key (rows are sorted by index: ties keep index order)
                    q = m
                    while q > a and okey[q - 1] > key:
                        okey[q] = okey[q - 1]
                        oidx[q] = oidx[q - 1]
                        oshift[q] = oshift[q - 1]
                        q -= 1
                    okey[q] = key
                    oidx[q] = j
                    oshift[q] = 3 * (sy + 1) + sx + 1
                    m += 1
                olen[i] = m - a
            ei = 0.0
            for q in range(a, a + olen[i]):
                j = oidx[q]
                code = oshift[q]
                # (code % 3 - 1) Lx is exactly -Lx, 0.0 or Lx: the same sums as a cell list
                dx = x[j] + (code % 3 - 1) * Lx - xi
                dy = y[j] + (code // 3 - 1) * Ly - yi
                if dx * dx + dy * dy < rc2:  # the others contribute exactly 0
                    fx, fy, e = _pair(dx, dy, D, k, c, f, Dprime, ci, si, cth[j], sth[j])
                    ax += fx
                    ay += fy
                    ei += e
            energy[i] = 0.5 * ei
        out[i, 0] = ax + f_self * ci
        out[i, 1] = ay + f_self * si
        out[i, 2] = 0.0
    return energy.sum()


def _row_pass_body(x, y, cth, sth, start, nbrs, Lx, Ly, D, k, c, f, f_self, Dprime, gx,
                   gy):  # pragma: no cover
    """G_i = -dU/dr_i + lambda_i of every disk from its Verlet row (the ``numba`` route): the
    formula of :func:`_pair`, without its energy and without branches on r.

    Wrapped positions ``x, y`` in [0, L], ``cth, sth`` = u(theta). Every list entry is summed,
    with the weights 2 c k max(D - r, 0) / r and f max(1 - r/D', 0), which are exactly 0 beyond
    D and D': the same sums as skipping those pairs, but with no unpredictable branch (pABP's
    rows mix pairs inside and outside D, D' and rc; measured 2x faster). Rows are sorted by
    index and dx is the minimum image, so each disk sums the same pairs in the same (index)
    order whenever the list was built: the result depends on the positions alone, with any
    number of threads. Writes ``gx, gy``."""
    iDp = 1.0 / Dprime
    kk = 2.0 * c * k
    iLx = 1.0 / Lx
    iLy = 1.0 / Ly
    for i in numba.prange(x.shape[0]):
        ax = 0.0
        ay = 0.0
        ci = cth[i]
        si = sth[i]
        xi = x[i]
        yi = y[i]
        for p in range(start[i], start[i + 1]):
            j = nbrs[p]
            dx = x[j] - xi
            dy = y[j] - yi
            dx -= Lx * np.rint(dx * iLx)
            dy -= Ly * np.rint(dy * iLy)
            r = math.sqrt(dx * dx + dy * dy)
            g = kk * max(D - r, 0.0) / r  # -dU/dr_i = -2 c k (D - r) d / r
            ax -= g * dx
            ay -= g * dy
            if f != 0.0:  # loop-invariant: compiled out of ABP's loop
                b = f * max(1.0 - r * iDp, 0.0)  # f beta(r) (u_i - u_j)
                ax += b * (ci - cth[j])
                ay += b * (si - sth[j])
        gx[i] = ax + f_self * ci
        gy[i] = ay + f_self * si

#: Verlet-list skin [length]: in the crystal (a = 1.905) the list then holds the first shell
#: for r_c = D (6 entries) and two shells for D' (12), and at f = 0.1 it is rebuilt every
#: ~50 (pABP) to ~500 (ABP) steps (``benchmarks/profile_particles.py`` prints builds/step).
SKIN = 0.4
#: Below this many particles one thread is faster than two (thread start-up dominates, and
#: OpenMP threads spin badly when the machine is oversubscribed).
PARALLEL_MIN_N = 8192
_prepare = serial_and_threaded(_prepare_body)
_pass = serial_and_threaded(_pass_body)
row_pass = serial_and_threaded(_row_pass_body)
