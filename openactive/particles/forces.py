"""Forces of the disk models (SPEC §1) as OpenMM Force objects, and their exact NumPy twins.

All quantities in reduced units: D/2 = 1, k (D/2)^2 = 1, zeta/k = 1; OpenMM's nm, ps and kJ/mol
stand for [length], [time] and [energy] (see ``openactive/units.py``).

Force groups used by the integrators (``integrators/``):

* group 0: the in-plane interaction force, evaluated with every z = 0 — the harmonic repulsion
  ``U = sum_{mu<nu} c k (D - r)^2 Theta(D - r)`` (c = 1/2 by default, ``pair_energy``), or, on
  the fused route, the repulsion *and* the active force in one Numba pass
  (:class:`FusedDiskForce`, which reads theta from z);
* group 1: the pABP z-route force of the kernel route (:func:`pair_active_zforce`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import openmm

from integrators.force_groups import ACTIVE_GROUP, INTERACTION_GROUP
from openactive.jit import serial_and_threaded
from openactive.particles import _neighbours
from openactive.units import strip


def harmonic_repulsion(D: float, k: float, pair_energy: float = 0.5) -> openmm.CustomNonbondedForce:
    """OpenMM force of the pair energy ``pair_energy * k * (D - r)^2 Theta(D - r)`` (SPEC §1).

    Args:
        D: disk diameter [length].
        k: spring constant [energy / length^2].
        pair_energy: the prefactor c of the per-pair energy (1/2 by default).
    """
    force = openmm.CustomNonbondedForce("c_pair*k_rep*(D_rep-r)^2*step(D_rep-r)")
    force.addGlobalParameter("c_pair", pair_energy)
    force.addGlobalParameter("k_rep", k)
    force.addGlobalParameter("D_rep", D)
    force.setNonbondedMethod(openmm.CustomNonbondedForce.CutoffPeriodic)
    force.setCutoffDistance(D)
    force.setUseLongRangeCorrection(False)
    force.setForceGroup(INTERACTION_GROUP)
    return force


def pair_active_zforce(f: float, Dprime: float, eps: float) -> openmm.CustomNonbondedForce:
    """One Cartesian component of the pABP force through the z-route of SPEC §1.

    With z_mu = eps (c + s_mu), the energy ``(f/eps) Phi(r)`` gives the z-force
    ``f sum_nu beta(r) (s_mu - s_nu)`` up to O(eps^2) (in-plane part discarded).
    """
    expr = "(f_pair/eps_z)*step(Dp_pair-r)*(Dp_pair^2/6 - r^2/2 + r^3/(3*Dp_pair))"
    force = openmm.CustomNonbondedForce(expr)
    force.addGlobalParameter("f_pair", f)
    force.addGlobalParameter("eps_z", eps)
    force.addGlobalParameter("Dp_pair", Dprime)
    force.setNonbondedMethod(openmm.CustomNonbondedForce.CutoffPeriodic)
    force.setCutoffDistance(Dprime)
    force.setUseLongRangeCorrection(False)
    force.setForceGroup(ACTIVE_GROUP)
    return force


class FusedDiskForce:
    """Repulsion + active force in one Numba pass, for OpenMM's ``PythonForce`` (the fused route).

    Reads theta_mu from z and returns ``-dU/dr_mu + lambda_mu`` in-plane and 0 along z, with
    ``lambda_mu = f_self u(theta_mu) + f_pair sum_nu (u_mu - u_nu) beta(r_mu_nu)`` (ABP: f_pair = 0;
    pABP: f_self = 0). The energy returned is the repulsion energy. All in float64. Picklable
    (a module-level class; the neighbour lists and buffers are not pickled), so Systems
    serialise.

    Pairs come from a Verlet list (``_neighbours.VerletList``) of radius r_c + ``skin``, rebuilt
    only when a disk has moved more than skin/2 since the last build; each disk sums its pairs
    in the order of a cell list of cells >= r_c (so the result does not depend on when the list
    was built). The call from OpenMM reuses its buffers: no per-step allocation.

    Args:
        D: diameter [length]. k: stiffness [energy/length^2]. pair_energy: prefactor c.
        f_self: ABP drive [energy/length]. f_pair: pABP prefactor [energy/length].
        Dprime: range D' of beta [length]. Lx, Ly: box [length].
        skin: Verlet-list margin [length] (None: :data:`SKIN`, less where the box is small).
    """

    def __init__(self, D: float, k: float, pair_energy: float, f_self: float, f_pair: float,
                 Dprime: float, Lx: float, Ly: float, skin: float | None = None) -> None:
        self.D, self.k, self.pair_energy = float(D), float(k), float(pair_energy)
        self.f_self, self.f_pair, self.Dprime = float(f_self), float(f_pair), float(Dprime)
        self.box = (float(Lx), float(Ly))
        self.skin = None if skin is None else float(skin)
        self._cache: dict = {}

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def __setstate__(self, state: dict) -> None:
        state.setdefault("skin", None)
        state["_cache"] = {}
        self.__dict__.update(state)

    def __call__(self, state: openmm.State) -> tuple[float, np.ndarray]:
        pos = strip(state.getPositions(asNumpy=True))
        return self._forces(pos, True, True, self._buffers(pos.shape[0]).out)

    def evaluate(self, positions: np.ndarray, angles: np.ndarray, interaction: bool = True,
                 active: bool = True) -> tuple[float, np.ndarray]:
        """``(energy, (N, 3) forces)`` at ``(N, 2)`` positions and ``(N,)`` angles; either part
        can be switched off (``interaction=False`` gives lambda alone)."""
        pos = np.empty((positions.shape[0], 3))
        pos[:, :2] = positions
        pos[:, 2] = angles
        return self._forces(pos, interaction, active, np.zeros((pos.shape[0], 3)))

    def cutoff(self, active: bool = True) -> float:
        """The range r_c of the pass [length]: D, or max(D, D') for pABP's active part."""
        return max(self.D, self.Dprime if (self.f_pair != 0.0 and active) else 0.0)

    def neighbour_list(self, n: int, active: bool = True) -> _neighbours.VerletList:
        """The Verlet list the pass uses for ``n`` disks (one per cutoff; made on first use)."""
        rc = self.cutoff(active)
        key = ("list", n, rc)
        if key not in self._cache:
            self._cache[key] = verlet_list(n, self.box, rc, n >= PARALLEL_MIN_N, self.skin)
        return self._cache[key]

    def _buffers(self, n: int) -> _Buffers:
        key = ("buffers", n)
        if key not in self._cache:
            self._cache[key] = _Buffers(n)
        return self._cache[key]

    def _forces(self, pos: np.ndarray, interaction: bool, active: bool, out: np.ndarray
                ) -> tuple[float, np.ndarray]:
        k = self.k if interaction else 0.0
        f_self = self.f_self if active else 0.0
        f_pair = self.f_pair if active else 0.0
        n = pos.shape[0]
        rc = self.cutoff(active)
        Lx, Ly = self.box
        b = self._buffers(n)
        parallel = n >= PARALLEL_MIN_N
        ncx, ncy = int(Lx / rc), int(Ly / rc)  # the cells that fix each disk's summation order
        nl = self.neighbour_list(n, active)
        _prepare[parallel](pos, Lx, Ly, ncx, ncy, b.x, b.y, b.cos, b.sin, b.cx, b.cy, nl.cell,
                           nl.changed)
        nl.update(b.x, b.y)
        if nl.ordered:
            _neighbours.mark_dirty(nl.changed, nl.start, nl.neighbours, nl.dirty)
        else:
            nl.dirty[:] = 1
        energy = _pass[parallel](b.x, b.y, b.cos, b.sin, b.cx, b.cy, ncx, ncy,
                                 ncx < 3 or ncy < 3, nl.start, nl.neighbours, nl.dirty,
                                 nl.order_length, nl.order_index, nl.order_key,
                                 nl.order_shift, Lx, Ly, self.D, k, self.pair_energy, f_pair,
                                 f_self, self.Dprime, rc, out, b.energy)
        nl.ordered = True
        return energy, out


def verlet_list(n: int, box: tuple[float, float], cutoff: float, parallel: bool,
                skin: float | None = None) -> _neighbours.VerletList:
    """The Verlet list of ``n`` disks for a pass of range ``cutoff`` [length]: skin
    :data:`SKIN` (or ``skin``), less where the list radius would not fit the box."""
    skin = SKIN if skin is None else skin
    skin = min(skin, 0.5 * min(box) - cutoff - 1e-9)
    return _neighbours.VerletList(n, box, cutoff, skin, parallel=parallel)


class _Buffers:
    """Per-disk work arrays of one :class:`FusedDiskForce` (wrapped positions, cos, sin, cells,
    energies) and the (N, 3) force array returned to OpenMM, which copies it."""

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
