"""Numba cores of the analysis layer (private; wrapped by correlation.py and dynamics.py).

Every kernel is exact (no binning or gridding approximations): the pair kernel enumerates every
pair closer than r_max once, through a cell list; the time kernels sum over every time origin.
Parallel loops split work into ``n_chunks`` static chunks with private accumulators, so results
do not depend on thread scheduling beyond floating-point summation order.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

# Only reassociation (to vectorise reductions) and contraction (FMA): no unsafe math.
_FAST = {"reassoc", "contract"}


@njit(cache=True, fastmath=_FAST, boundscheck=False)
def _cell_pairs(
    x,
    y,
    wr,
    wi,
    start,
    ncx,
    ncy,
    cs_x,
    cs_y,
    Lx,
    Ly,
    r_max,
    dr,
    n_bins,
    ci,
    hist,
    kbuf,
    vbuf,
):
    """Pairs between cell ``ci`` and the cells of the upper half plane of offsets."""
    n_ch = wr.shape[0]
    inv_dr = 1.0 / dr
    cx = ci % ncx
    cy = ci // ncx
    kx = int(np.ceil(r_max / cs_x))
    ky = int(np.ceil(r_max / cs_y))
    r_max2 = r_max * r_max
    a0 = start[ci]
    a1 = start[ci + 1]
    for dy in range(0, ky + 1):
        for dx in range(-kx, kx + 1):
            if dy == 0 and dx < 0:
                continue
            gx = max(abs(dx) - 1, 0) * cs_x
            gy = max(abs(dy) - 1, 0) * cs_y
            if gx * gx + gy * gy >= r_max2:
                continue
            hx = (abs(dx) + 1) * cs_x
            hy = (abs(dy) + 1) * cs_y
            inside = hx * hx + hy * hy < r_max2
            nx = cx + dx
            ny = cy + dy
            sx = 0.0
            sy = 0.0
            while nx >= ncx:
                nx -= ncx
                sx += Lx
            while nx < 0:
                nx += ncx
                sx -= Lx
            while ny >= ncy:
                ny -= ncy
                sy += Ly
            cj = ny * ncx + nx
            b0 = start[cj]
            b1 = start[cj + 1]
            same = dx == 0 and dy == 0
            for i in range(a0, a1):
                xi = x[i] - sx
                yi = y[i] - sy
                jlo = i + 1 if same else b0
                m = b1 - jlo
                for t in range(m):
                    ddx = x[jlo + t] - xi
                    ddy = y[jlo + t] - yi
                    kbuf[t] = np.int32(np.sqrt(ddx * ddx + ddy * ddy) * inv_dr)
                if not inside:
                    for t in range(m):
                        if kbuf[t] >= n_bins:
                            kbuf[t] = n_bins  # overflow bin, dropped by the caller
                if n_ch == 1:
                    # interleaved (count, sum) per bin: one cache line per scatter
                    ar = wr[0, i]
                    ai = wi[0, i]
                    for t in range(m):
                        vbuf[t] = ar * wr[0, jlo + t] + ai * wi[0, jlo + t]
                    for t in range(m):
                        k = 2 * kbuf[t]
                        hist[k] += 1.0
                        hist[k + 1] += vbuf[t]
                elif n_ch == 2:
                    ar = wr[0, i]
                    ai = wi[0, i]
                    br = wr[1, i]
                    bi = wi[1, i]
                    for t in range(m):
                        k = 3 * kbuf[t]
                        j = jlo + t
                        hist[k] += 1.0
                        hist[k + 1] += ar * wr[0, j] + ai * wi[0, j]
                        hist[k + 2] += br * wr[1, j] + bi * wi[1, j]
                else:
                    stride = n_ch + 1
                    for t in range(m):
                        hist[stride * kbuf[t]] += 1.0
                    for c in range(n_ch):
                        ar = wr[c, i]
                        ai = wi[c, i]
                        for t in range(m):
                            vbuf[t] = ar * wr[c, jlo + t] + ai * wi[c, jlo + t]
                        for t in range(m):
                            hist[stride * kbuf[t] + 1 + c] += vbuf[t]


@njit(cache=True, parallel=True, boundscheck=False)
def pair_histogram(x, y, wr, wi, start, ncx, ncy, Lx, Ly, r_max, dr, n_bins, n_chunks):
    """Unordered-pair counts and sums of Re(w_i w_j*) per distance bin ``[k dr, (k+1) dr)``.

    Particles are sorted by cell (``start`` is the CSR offset array of the ``ncx x ncy`` cell
    grid); ``wr, wi`` are ``(K, N)`` real and imaginary parts of K value channels. Needs
    ``r_max <= min(Lx, Ly) / 2`` so that at most one image of each pair is within r_max.

    Returns:
        ``(counts (n_bins,), sums (K, n_bins))``.
    """
    n_ch = wr.shape[0]
    n_cells = ncx * ncy
    cs_x = Lx / ncx
    cs_y = Ly / ncy
    max_cell = 0
    for c in range(n_cells):
        max_cell = max(max_cell, start[c + 1] - start[c])
    stride = n_ch + 1
    hist = np.zeros((n_chunks, (n_bins + 1) * stride))
    for chunk in prange(n_chunks):
        kbuf = np.empty(max_cell, np.int32)
        vbuf = np.empty(max_cell)
        for ci in range(chunk, n_cells, n_chunks):
            _cell_pairs(
                x,
                y,
                wr,
                wi,
                start,
                ncx,
                ncy,
                cs_x,
                cs_y,
                Lx,
                Ly,
                r_max,
                dr,
                n_bins,
                ci,
                hist[chunk],
                kbuf,
                vbuf,
            )
    counts = np.zeros(n_bins)
    total = np.zeros((n_ch, n_bins))
    for chunk in range(n_chunks):
        for b in range(n_bins):
            counts[b] += hist[chunk, b * stride]
            for c in range(n_ch):
                total[c, b] += hist[chunk, b * stride + 1 + c]
    return counts, total


@njit(cache=True, parallel=True, boundscheck=False)
def centre_of_mass(traj):
    """``(T, 2)`` mean position of every frame of a ``(T, N, 2)`` trajectory."""
    T = traj.shape[0]
    N = traj.shape[1]
    com = np.zeros((T, 2))
    for t in prange(T):
        sx = 0.0
        sy = 0.0
        for i in range(N):
            sx += traj[t, i, 0]
            sy += traj[t, i, 1]
        com[t, 0] = sx / N
        com[t, 1] = sy / N
    return com


@njit(cache=True, parallel=True, fastmath=_FAST, boundscheck=False)
def msd_lags(traj, com, lags, block, n_chunks):
    """``(1/N) sum_i < |[r_i(t+m) - R(t+m)] - [r_i(t) - R(t)]|^2 >_t`` for each lag m.

    All ``T - m`` time origins are used. Particles are processed in blocks of ``block`` so the
    block's whole history stays in cache.
    """
    T = traj.shape[0]
    N = traj.shape[1]
    L = lags.shape[0]
    n_blocks = (N + block - 1) // block
    acc = np.zeros((n_chunks, L))
    for chunk in prange(n_chunks):
        buf = np.empty((T, 2 * block))
        for blk in range(chunk, n_blocks, n_chunks):
            s = blk * block
            n = min(N, s + block) - s
            w = 2 * n
            for t in range(T):
                for b in range(n):
                    buf[t, 2 * b] = traj[t, s + b, 0] - com[t, 0]
                    buf[t, 2 * b + 1] = traj[t, s + b, 1] - com[t, 1]
            for li in range(L):
                m = lags[li]
                tot = 0.0
                for t in range(T - m):
                    for c in range(w):
                        d = buf[t + m, c] - buf[t, c]
                        tot += d * d
                acc[chunk, li] += tot
    out = np.zeros(L)
    for li in range(L):
        tot = 0.0
        for chunk in range(n_chunks):
            tot += acc[chunk, li]
        out[li] = tot / (N * (T - lags[li]))
    return out


@njit(cache=True, parallel=True, fastmath=_FAST, boundscheck=False)
def fs_lags(traj, com, lags, kx, ky, block, n_chunks):
    """``< |(1/N) sum_i exp(i k . ([r_i(t+m) - R(t+m)] - [r_i(t) - R(t)]))| >_t`` per lag m.

    The particle sum is complete before the modulus is taken, so complex partial sums per
    (lag, origin) are accumulated over particle blocks and reduced at the end.
    """
    T = traj.shape[0]
    N = traj.shape[1]
    L = lags.shape[0]
    n_blocks = (N + block - 1) // block
    pr = np.zeros((n_chunks, L, T))
    pi = np.zeros((n_chunks, L, T))
    for chunk in prange(n_chunks):
        er = np.empty((T, block))
        ei = np.empty((T, block))
        for blk in range(chunk, n_blocks, n_chunks):
            s = blk * block
            n = min(N, s + block) - s
            for t in range(T):
                for b in range(n):
                    ph = kx * (traj[t, s + b, 0] - com[t, 0]) + ky * (traj[t, s + b, 1] - com[t, 1])
                    er[t, b] = np.cos(ph)
                    ei[t, b] = np.sin(ph)
            for li in range(L):
                m = lags[li]
                for t in range(T - m):
                    sr = 0.0
                    si = 0.0
                    for b in range(n):
                        ar = er[t + m, b]
                        ai = ei[t + m, b]
                        br = er[t, b]
                        bi = ei[t, b]
                        sr += ar * br + ai * bi
                        si += ai * br - ar * bi
                    pr[chunk, li, t] += sr
                    pi[chunk, li, t] += si
    out = np.zeros(L)
    for li in range(L):
        m = lags[li]
        tot = 0.0
        for t in range(T - m):
            sr = 0.0
            si = 0.0
            for chunk in range(n_chunks):
                sr += pr[chunk, li, t]
                si += pi[chunk, li, t]
            tot += np.sqrt(sr * sr + si * si) / N
        out[li] = tot / (T - m)
    return out


def default_chunks() -> int:
    """Static work chunks for the parallel kernels: a few per Numba thread."""
    return max(1, numba.get_num_threads())
