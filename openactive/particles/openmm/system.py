"""Build the OpenMM System and integrator of a disk model (science §1) on an OpenMM route.

Data flow: :class:`~openactive.particles.model.DiskModel` -> :func:`fused_system` or
:func:`kernel_system` -> (``openmm.System``, integrator) -> the route's engine
(:mod:`openactive.particles.openmm.engine`). The box is Lx x Ly x Lz with Lz = 4 pi: z
carries theta on the fused route (a periodic wrap of z then shifts theta by a multiple of
2 pi, which changes nothing), and Lz exceeds twice every cutoff.
"""

from __future__ import annotations

import math

import openmm

from integrators.active_brownian import ActiveBrownianIntegrator
from integrators.pair_active_brownian import PairActiveBrownianIntegrator
from openactive.errors import SceneError
from openactive.particles.family import DISKS
from openactive.particles.model import DiskModel
from openactive.particles.openmm import forces

LZ = 4.0 * math.pi
MODELS = DISKS.models


def _empty_system(m: DiskModel) -> openmm.System:
    """N particles in the Lx x Ly x LZ box, no forces yet."""
    if m.model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {m.model!r}")
    system = openmm.System()
    Lx, Ly = m.box
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(Lx, 0, 0), openmm.Vec3(0, Ly, 0),
                                        openmm.Vec3(0, 0, LZ))
    for _ in range(m.n):
        system.addParticle(1.0)  # mass is unused by the overdamped programs but must be > 0
    return system


def _integrator(m: DiskModel, route: str) -> openmm.CustomIntegrator:
    """The model's CustomIntegrator (``integrators/``) for ``route``."""
    if m.model == "abp":
        return ActiveBrownianIntegrator(m.dt, m.zeta, m.D_r, m.f, m.scheme, route)
    return PairActiveBrownianIntegrator(m.dt, m.zeta, m.D_r, m.scheme, route, eps=m.eps)


def fused_system(m: DiskModel
                 ) -> tuple[openmm.System, openmm.CustomIntegrator, forces.FusedDiskForce]:
    """The fused route: group 0 is a ``PythonForce`` around the float64 Numba pass
    (:class:`~openactive.particles.openmm.forces.FusedDiskForce`, returned too), which reads
    theta from z; the integrator keeps theta in z."""
    system = _empty_system(m)
    f_self, f_pair = (m.f, 0.0) if m.model == "abp" else (0.0, m.f)
    fused = forces.FusedDiskForce(m.D, m.k, m.pair_energy, f_self, f_pair, m.Dprime, *m.box)
    python_force = openmm.PythonForce(fused)
    python_force.setUsesPeriodicBoundaryConditions(True)
    python_force.setForceGroup(forces.INTERACTION_GROUP)
    system.addForce(python_force)
    return system, _integrator(m, "fused"), fused


def kernel_system(m: DiskModel) -> tuple[openmm.System, openmm.CustomIntegrator]:
    """The kernel route: group 0 the repulsion (a CustomNonbondedForce), group 1 pABP's
    z-route force (:func:`~openactive.particles.openmm.forces.pair_active_zforce`); the
    integrator keeps theta in a per-DOF variable and z = 0 between steps."""
    reach = max(m.D, m.Dprime)
    if reach >= LZ / 2:
        raise SceneError(
            f"the interaction range max(D, D') = {reach:g} reaches half the kernel route's "
            f"z box ({LZ / 2:.4g}); lower D or dprime_ratio, or use route = 'fused'")
    system = _empty_system(m)
    kernel_forces = [forces.harmonic_repulsion(m.D, m.k, m.pair_energy)]
    if m.model == "pabp":
        kernel_forces.append(forces.pair_active_zforce(m.f, m.Dprime, m.eps))
    for force in kernel_forces:
        for _ in range(m.n):
            force.addParticle([])
        system.addForce(force)
    return system, _integrator(m, "kernel")
