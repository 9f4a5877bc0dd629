"""The disk models' exact float64 force pass (science §1): repulsion and active force of every
disk in one Numba pass over a Verlet list. No OpenMM: the numba route and the relaxation of the
disordered start use it directly, and the fused route wraps it in OpenMM's ``PythonForce``
(:mod:`openactive.particles.openmm.forces`).
"""

from __future__ import annotations

import numpy as np

from openactive.particles import _neighbours
from openactive.particles._kernels import (
    PARALLEL_MIN_N,
    _Buffers,
    _pass,
    _prepare,
    verlet_list,
)


class DiskForces:
    """Repulsion + active force of every disk in one float64 Numba pass.

    At ``(N, 2)`` positions and ``(N,)`` angles gives ``-dU/dr_mu + lambda_mu``, with
    ``lambda_mu = f_self u(theta_mu) + f_pair sum_nu (u_mu - u_nu) beta(r_mu_nu)`` (ABP: f_pair = 0;
    pABP: f_self = 0). The energy returned is the repulsion energy. All in float64. Picklable
    (a module-level class; the neighbour lists and buffers are not pickled).

    Pairs come from a Verlet list (``_neighbours.VerletList``) of radius r_c + ``skin``, rebuilt
    only when a disk has moved more than skin/2 since the last build; each disk sums its pairs
    in the order of a cell list of cells >= r_c (so the result does not depend on when the list
    was built). :meth:`pass_into` reuses its buffers: no per-step allocation.

    Args:
        D: diameter [length]. k: stiffness [energy/length^2]. pair_energy: prefactor c.
        f_self: ABP drive [energy/length]. f_pair: pABP prefactor [energy/length].
        Dprime: range D' of beta [length]. Lx, Ly: box [length].
        skin: Verlet-list margin [length] (None: ``_kernels.SKIN``, less where the box is
            small).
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

    def pass_into(self, xyz: np.ndarray) -> tuple[float, np.ndarray]:
        """``(energy, (N, 3) forces)`` at ``(N, 3)`` positions whose z is theta, into the
        pass's own buffer (overwritten by the next call): the fused route's per-step call."""
        return self._forces(xyz, True, True, self._buffers(xyz.shape[0]).out)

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
