"""The Numba time-step driver of the vertex model (private): :func:`run_steps`.

One loop body, :func:`_run_steps_body`, compiled twice (serial and threaded, as
:mod:`openactive.particles._kernels` does). Its parallel loops run over fixed-size chunks whose
partial sums are added in chunk order, so every result is bit-for-bit independent of the
number of threads and of which of the two is used.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from openactive.jit import serial_and_threaded
from openactive.vertex._checks import ERR_AREA, OK
from openactive.vertex._forces import vertex_elastic
from openactive.vertex._geometry import cell_geometry, track_centroid, wrap
from openactive.vertex._kernel_vectors import (
    F_ANGLE_KICK,
    F_DTZ,
    F_F,
    F_LX,
    F_LY,
    F_OU_DECAY,
    F_OU_KICK,
    F_T1_THR,
    HEUN,
    I_INTEGRATOR,
    I_MODEL,
    I_REMOVE_MEAN,
    MODEL_JTVM,
)
from openactive.vertex._t1 import t1_pass

CHUNK = 256
"""Items (cells, vertices, edges) per parallel chunk."""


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
            track_centroid(i, cx, cy, cent, cent_img, Lx, Ly)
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
            fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = vertex_elastic(v, pos, vnbr, vcell, area,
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
            fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = vertex_elastic(v, pos, vnbr, vcell, area,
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
        dst[v, 0] = wrap(src[v, 0] + dtz * (force[v, 0] - mx), Lx, iLx)
        dst[v, 1] = wrap(src[v, 1] + dtz * (force[v, 1] - my), Ly, iLy)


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
        pos[v, 0] = wrap(pos[v, 0] + h * ((force[v, 0] - mx) + (force2[v, 0] - mx2)), Lx, iLx)
        pos[v, 1] = wrap(pos[v, 1] + h * ((force[v, 1] - my) + (force2[v, 1] - my2)), Ly, iLy)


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


def _run_steps_body(pos, pos_tmp, vnbr, vcell, vedge, cell_verts, cell_nv, edge_verts,
                    tension, theta, noise, n_steps, step0, fpar, ipar, key, area, perim, cent,
                    cent_img, force, force2, counters, status):  # pragma: no cover - numba
    """Advance the tissue ``n_steps`` steps in place (science §2).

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
    # _cells_chunk's ``track`` is passed as np.bool_: a literal True/False would compile a
    # specialisation for each (a second of a cold start)
    for s in range(n_steps + 1):
        # geometry at the current positions, centroid tracking, validity, short edges
        for t in prange(nc):
            _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent, cent_img,
                         np.bool_(True), cbad, cfirst, cshort)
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
                for t in prange(nc):
                    _cells_chunk(t, N, pos, cell_verts, cell_nv, fpar, area, perim, cent,
                                 cent_img, np.bool_(True), cbad, cfirst, cshort)
                if _any(cbad):
                    status[0] = ERR_AREA
                    status[1] = s
                    status[2] = _first_bad(cbad, cfirst)
                    return
        counters[2] = step0 + s  # T1s of this step are done (a resumed call must not redo them)
        if s == n_steps:
            break  # the state handed back has no edge left below the threshold
        # forces at (r_n, T_n)
        for t in prange(nv):
            _forces_chunk(t, V, pos, vnbr, vcell, vedge, area, perim, fpar, model, tension,
                          theta, force, fsum)
        mx = 0.0
        my = 0.0
        if remove_mean:
            sx, sy = _sum_rows(fsum)
            mx = sx / V
            my = sy / V
        if not heun:
            for t in prange(nmn):
                _move_noise_chunk(t, V, pos, pos, force, mx, my, dtz, fpar, n_noise, model,
                                  tension, theta, noise, s)
        else:
            # predictor r* = r_n + dt F(r_n, T_n); the active term is then advanced to T_n+1
            for t in prange(nmn):
                _move_noise_chunk(t, V, pos, pos_tmp, force, mx, my, dtz, fpar, n_noise, model,
                                  tension, theta, noise, s)
            for t in prange(nc):
                _cells_chunk(t, N, pos_tmp, cell_verts, cell_nv, fpar, area, perim, cent,
                             cent_img, np.bool_(False), cbad, cfirst, cshort)
            if _any(cbad):
                status[0] = ERR_AREA
                status[1] = s
                status[2] = _first_bad(cbad, cfirst)
                return
            # corrector r_n+1 = r_n + dt/2 [F(r_n, T_n) + F(r*, T_n+1)]
            for t in prange(nv):
                _forces_chunk(t, V, pos_tmp, vnbr, vcell, vedge, area, perim, fpar, model,
                              tension, theta, force2, fsum)
            mx2 = 0.0
            my2 = 0.0
            if remove_mean:
                sx, sy = _sum_rows(fsum)
                mx2 = sx / V
                my2 = sy / V
            for t in prange(nv):
                _heun_chunk(t, V, pos, force, force2, mx, my, mx2, my2, dtz, fpar)
        status[1] = s + 1


# both release the GIL, so the engine can draw the next block's normals meanwhile
_drivers = serial_and_threaded(_run_steps_body, nogil=True)
run_steps_serial, run_steps_threaded = _drivers[False], _drivers[True]
"""The driver on one thread and on Numba's thread pool; same arguments, bit-identical results."""


def run_steps(parallel: bool, *args) -> None:
    """Call the threaded (``parallel``) or the serial driver with the arguments of
    :func:`_run_steps_body`."""
    (run_steps_threaded if parallel else run_steps_serial)(*args)
