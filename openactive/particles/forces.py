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

from openactive.units import strip

#: Force-group numbers shared with ``integrators/``.
INTERACTION_GROUP = 0
ACTIVE_GROUP = 1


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


def pair_active_zforce(f: float, Dp: float, eps: float) -> openmm.CustomNonbondedForce:
    """One Cartesian component of the pABP force through the z-route of SPEC §1.

    With z_mu = eps (c + s_mu), the energy ``(f/eps) Phi(r)`` gives the z-force
    ``f sum_nu beta(r) (s_mu - s_nu)`` up to O(eps^2) (in-plane part discarded).
    """
    expr = "(f_pair/eps_z)*step(Dp_pair-r)*(Dp_pair^2/6 - r^2/2 + r^3/(3*Dp_pair))"
    force = openmm.CustomNonbondedForce(expr)
    force.addGlobalParameter("f_pair", f)
    force.addGlobalParameter("eps_z", eps)
    force.addGlobalParameter("Dp_pair", Dp)
    force.setNonbondedMethod(openmm.CustomNonbondedForce.CutoffPeriodic)
    force.setCutoffDistance(Dp)
    force.setUseLongRangeCorrection(False)
    force.setForceGroup(ACTIVE_GROUP)
    return force


class FusedDiskForce:
    """Repulsion + active force in one Numba pass, for OpenMM's ``PythonForce`` (the fused route).

    Reads theta_mu from z and returns ``-dU/dr_mu + lambda_mu`` in-plane and 0 along z, with
    ``lambda_mu = f_self u(theta_mu) + f_pair sum_nu (u_mu - u_nu) beta(r_mu_nu)`` (ABP: f_pair = 0;
    pABP: f_self = 0). The energy returned is the repulsion energy. All in float64. Picklable
    (a module-level class), so Systems serialise.

    Args:
        D: diameter [length]. k: stiffness [energy/length^2]. pair_energy: prefactor c.
        f_self: ABP drive [energy/length]. f_pair: pABP prefactor [energy/length].
        Dp: range D' of beta [length]. Lx, Ly: box [length].
    """

    def __init__(self, D: float, k: float, pair_energy: float, f_self: float, f_pair: float,
                 Dp: float, Lx: float, Ly: float) -> None:
        self.D, self.k, self.pair_energy = float(D), float(k), float(pair_energy)
        self.f_self, self.f_pair, self.Dp = float(f_self), float(f_pair), float(Dp)
        self.box = (float(Lx), float(Ly))

    def __call__(self, state: openmm.State) -> tuple[float, np.ndarray]:
        return self._forces(strip(state.getPositions(asNumpy=True)), True, True)

    def evaluate(self, positions: np.ndarray, angles: np.ndarray, interaction: bool = True,
                 active: bool = True) -> tuple[float, np.ndarray]:
        """``(energy, (N, 3) forces)`` at ``(N, 2)`` positions and ``(N,)`` angles; either part
        can be switched off (``interaction=False`` gives lambda alone)."""
        pos = np.empty((positions.shape[0], 3))
        pos[:, :2] = positions
        pos[:, 2] = angles
        return self._forces(pos, interaction, active)

    def _forces(self, pos: np.ndarray, interaction: bool, active: bool
                ) -> tuple[float, np.ndarray]:
        k = self.k if interaction else 0.0
        f_self = self.f_self if active else 0.0
        f_pair = self.f_pair if active else 0.0
        rc = max(self.D, self.Dp if f_pair != 0.0 else 0.0)
        out = np.zeros((pos.shape[0], 3))
        kernel = _fused_parallel if pos.shape[0] >= PARALLEL_MIN_N else _fused_serial
        energy = kernel(np.ascontiguousarray(pos), self.box[0], self.box[1], self.D, k,
                        self.pair_energy, f_pair, f_self, self.Dp, rc, out)
        return energy, out


@numba.njit(cache=True)
def _pair(dx, dy, D, k, c, f, Dp, ci, si, cj, sj):  # pragma: no cover - numba
    """Force on i from j (d = r_j - r_i) and the pair energy."""
    r2 = dx * dx + dy * dy
    fx = 0.0
    fy = 0.0
    e = 0.0
    if k != 0.0 and r2 < D * D:
        r = math.sqrt(r2)
        # U = c k (D - r)^2 pushes i away from j: -dU/dr_i = -2 c k (D - r) d / r
        g = 2.0 * c * k * (D - r) / r
        fx -= g * dx
        fy -= g * dy
        e = c * k * (D - r) * (D - r)
    if f != 0.0 and r2 < Dp * Dp:
        b = f * (1.0 - math.sqrt(r2) / Dp)
        fx += b * (ci - cj)
        fy += b * (si - sj)
    return fx, fy, e


def _fused_kernel_body(pos, Lx, Ly, D, k, c, f, f_self, Dp, rc, out):  # pragma: no cover
    """Sum of pair forces on every particle plus f_self u(theta); cell list (cells >= rc,
    >= 3 per side) or, for small boxes, all pairs with the minimum image. Each particle sums
    its own pairs (no write races)."""
    n = pos.shape[0]
    cth = np.cos(pos[:, 2])
    sth = np.sin(pos[:, 2])
    x = pos[:, 0] - Lx * np.floor(pos[:, 0] / Lx)
    y = pos[:, 1] - Ly * np.floor(pos[:, 1] / Ly)
    ncx = int(Lx / rc)
    ncy = int(Ly / rc)
    energy = np.zeros(n)
    if ncx < 3 or ncy < 3:
        for i in numba.prange(n):
            ax = 0.0
            ay = 0.0
            for j in range(n):
                if j == i:
                    continue
                dx = x[j] - x[i]
                dy = y[j] - y[i]
                dx -= Lx * np.rint(dx / Lx)
                dy -= Ly * np.rint(dy / Ly)
                fx, fy, e = _pair(dx, dy, D, k, c, f, Dp, cth[i], sth[i], cth[j], sth[j])
                ax += fx
                ay += fy
                energy[i] += 0.5 * e
            out[i, 0] = ax + f_self * cth[i]
            out[i, 1] = ay + f_self * sth[i]
        return energy.sum()
    # counting sort of the particles by cell
    cell_of = np.empty(n, dtype=np.int64)
    count = np.zeros(ncx * ncy + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int(x[i] * (ncx / Lx)), ncx - 1)
        cy = min(int(y[i] * (ncy / Ly)), ncy - 1)
        cell_of[i] = cy * ncx + cx
        count[cell_of[i] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell_of[i]]] = i
        fill[cell_of[i]] += 1
    xs = x[order]
    ys = y[order]
    cs = cth[order]
    ss = sth[order]
    for a in numba.prange(n):
        i = order[a]
        cx = cell_of[i] % ncx
        cy = cell_of[i] // ncx
        ax = 0.0
        ay = 0.0
        ei = 0.0
        for oy in range(-1, 2):
            ny = cy + oy
            shy = 0.0
            if ny < 0:
                ny += ncy
                shy = -Ly
            elif ny >= ncy:
                ny -= ncy
                shy = Ly
            for ox in range(-1, 2):
                nx = cx + ox
                shx = 0.0
                if nx < 0:
                    nx += ncx
                    shx = -Lx
                elif nx >= ncx:
                    nx -= ncx
                    shx = Lx
                other = ny * ncx + nx
                for b in range(start[other], start[other + 1]):
                    if b == a:
                        continue
                    dx = xs[b] + shx - x[i]
                    dy = ys[b] + shy - y[i]
                    fx, fy, e = _pair(dx, dy, D, k, c, f, Dp, cth[i], sth[i], cs[b], ss[b])
                    ax += fx
                    ay += fy
                    ei += e
        out[i, 0] = ax + f_self * cth[i]
        out[i, 1] = ay + f_self * sth[i]
        energy[i] = 0.5 * ei
    return energy.sum()


#: Below this many particles one thread is faster than two (thread start-up dominates, and
#: OpenMP threads spin badly when the machine is oversubscribed).
PARALLEL_MIN_N = 8192
_fused_serial = numba.njit(cache=True)(_fused_kernel_body)
_fused_parallel = numba.njit(parallel=True)(_fused_kernel_body)
