"""Forces of the disk models (science §1) as OpenMM Force objects.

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

import numpy as np
import openmm

from integrators.force_groups import ACTIVE_GROUP, INTERACTION_GROUP
from openactive.particles.pair_forces import DiskForces
from openactive.units import strip


def _periodic_pair_force(expr: str, parameters: dict[str, float], cutoff: float,
                         group: int) -> openmm.CustomNonbondedForce:
    """A ``CustomNonbondedForce`` of ``expr`` with these global parameters, cut off (no long-range
    correction) at ``cutoff`` under periodic boundaries, in force group ``group``."""
    force = openmm.CustomNonbondedForce(expr)
    for name, value in parameters.items():
        force.addGlobalParameter(name, value)
    force.setNonbondedMethod(openmm.CustomNonbondedForce.CutoffPeriodic)
    force.setCutoffDistance(cutoff)
    force.setUseLongRangeCorrection(False)
    force.setForceGroup(group)
    return force


def harmonic_repulsion(D: float, k: float, pair_energy: float = 0.5) -> openmm.CustomNonbondedForce:
    """OpenMM force of the pair energy ``pair_energy * k * (D - r)^2 Theta(D - r)`` (science §1).

    Args:
        D: disk diameter [length].
        k: spring constant [energy / length^2].
        pair_energy: the prefactor c of the per-pair energy (1/2 by default).
    """
    return _periodic_pair_force("c_pair*k_rep*(D_rep-r)^2*step(D_rep-r)",
                                {"c_pair": pair_energy, "k_rep": k, "D_rep": D}, D,
                                INTERACTION_GROUP)


def pair_active_zforce(f: float, Dprime: float, eps: float) -> openmm.CustomNonbondedForce:
    """One Cartesian component of the pABP force through the z-route of science §1.

    With z_mu = eps (c + s_mu), the energy ``(f/eps) Phi(r)`` gives the z-force
    ``f sum_nu beta(r) (s_mu - s_nu)`` up to O(eps^2) (in-plane part discarded).
    """
    expr = "(f_pair/eps_z)*step(Dp_pair-r)*(Dp_pair^2/6 - r^2/2 + r^3/(3*Dp_pair))"
    return _periodic_pair_force(expr, {"f_pair": f, "eps_z": eps, "Dp_pair": Dprime}, Dprime,
                                ACTIVE_GROUP)


class FusedDiskForce(DiskForces):
    """:class:`~openactive.particles.pair_forces.DiskForces` as the callable of OpenMM's
    ``PythonForce`` (the fused route): reads theta_mu from z and returns ``-dU/dr_mu +
    lambda_mu`` in-plane and 0 along z, and the repulsion energy. Picklable, so Systems
    serialise."""

    def __call__(self, state: openmm.State) -> tuple[float, np.ndarray]:
        return self.pass_into(strip(state.getPositions(asNumpy=True)))
