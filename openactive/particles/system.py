"""Build the OpenMM System and integrator of a disk model (SPEC §1).

Data flow: ``Scene`` -> :func:`build` -> (``openmm.System``, integrator) -> ``Simulation``.
The box is Lx x Ly x Lz with Lz = 4 pi: z carries theta on the fused route (a periodic wrap of
z then shifts theta by a multiple of 2 pi, which changes nothing), and Lz exceeds twice every
cutoff.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import openmm

from integrators._overdamped import ROUTES
from integrators.active_brownian import ActiveBrownianIntegrator
from integrators.pair_active_brownian import PairActiveBrownianIntegrator
from openactive.crystal import lattice_spacing, triangular_lattice
from openactive.errors import SceneError, SimulationError
from openactive.parameters import DISK_MODELS
from openactive.particles import forces
from openactive.scene import Scene

LZ = 4.0 * math.pi
MODELS = DISK_MODELS


@dataclass(frozen=True)
class DiskModel:
    """Physical parameters of a disk model, in reduced units.

    Attributes:
        model: ``"abp"`` or ``"pabp"``.
        n: number of disks.
        box: (Lx, Ly) [length].
        D: diameter [length]. Dprime: range D' of beta [length]. k: stiffness [energy/length^2].
        pair_energy: per-pair energy prefactor c in c k (D - r)^2 (1/2 = SPEC default).
        f: active force amplitude *as applied* (prefactor already multiplied in) [energy/length].
        zeta: friction. D_r: rotational diffusion [1/time].
        dt: step [time]. scheme: ``"euler"`` | ``"heun"``. route: ``"fused"`` | ``"kernel"`` |
            ``"numba"`` (no OpenMM System: ``openactive.particles.numba_engine``).
        eps: z-offset scale of the pABP kernel route [length].
    """

    model: str
    n: int
    box: tuple[float, float]
    D: float
    Dprime: float
    k: float
    pair_energy: float
    f: float
    zeta: float
    D_r: float
    dt: float
    scheme: str = "euler"
    route: str = "fused"
    eps: float = 1e-3


def disk_model(scene: Scene, route: str) -> DiskModel:
    """The :class:`DiskModel` of an ``abp`` / ``pabp`` scene on ``route`` (f as applied: the
    scene's f times its ``force_prefactor``), after checking that the box holds the
    interaction range (and, on the kernel route, that the z box does)."""
    _, box = triangular_lattice(scene.n_x, scene.n_y, lattice_spacing(scene.phi, scene.D))
    Dprime = scene.dprime_ratio * scene.D if "dprime_ratio" in scene.keys() else scene.D
    m = DiskModel(model=scene.model, n=scene.n_x * scene.n_y, box=box, D=scene.D,
                  Dprime=Dprime, k=scene.k, pair_energy=scene.pair_energy,
                  f=scene.force_prefactor * scene.f, zeta=scene.zeta, D_r=scene.D_r_value,
                  dt=scene.dt, scheme=scene.integrator, route=route)
    reach = max(m.D, m.Dprime)
    if route == "kernel" and reach >= LZ / 2:
        raise SceneError(
            f"the interaction range max(D, D') = {reach:g} reaches half the kernel route's "
            f"z box ({LZ / 2:.4g}); lower D or dprime_ratio, or use route = 'fused'")
    if reach * 2 > min(box):
        raise SimulationError(
            f"the box {box[0]:.3f} x {box[1]:.3f} is smaller than twice the interaction "
            f"range {reach:.3f}: use n_x, n_y >= 4")
    return m


def build(
    m: DiskModel,
) -> tuple[openmm.System, openmm.CustomIntegrator, forces.FusedDiskForce | None]:
    """The System (forces in the groups ``integrators/`` expects), its integrator, and on the
    fused route the :class:`~openactive.particles.forces.FusedDiskForce` inside it (else None)."""
    if m.model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {m.model!r}")
    system = openmm.System()
    Lx, Ly = m.box
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(Lx, 0, 0), openmm.Vec3(0, Ly, 0),
                                        openmm.Vec3(0, 0, LZ))
    for _ in range(m.n):
        system.addParticle(1.0)  # mass is unused by the overdamped programs but must be > 0
    if m.route not in ROUTES:
        raise ValueError(f"route must be one of {ROUTES}, got {m.route!r}")
    fused = None
    if m.route == "fused":
        f_self, f_pair = (m.f, 0.0) if m.model == "abp" else (0.0, m.f)
        fused = forces.FusedDiskForce(m.D, m.k, m.pair_energy, f_self, f_pair, m.Dprime, Lx, Ly)
        python_force = openmm.PythonForce(fused)
        python_force.setUsesPeriodicBoundaryConditions(True)
        python_force.setForceGroup(forces.INTERACTION_GROUP)
        system.addForce(python_force)
    else:
        kernel_forces = [forces.harmonic_repulsion(m.D, m.k, m.pair_energy)]
        if m.model == "pabp":
            kernel_forces.append(forces.pair_active_zforce(m.f, m.Dprime, m.eps))
        for force in kernel_forces:
            for _ in range(m.n):
                force.addParticle([])
            system.addForce(force)
    if m.model == "abp":
        integrator = ActiveBrownianIntegrator(m.dt, m.zeta, m.D_r, m.f, m.scheme, m.route)
    else:
        integrator = PairActiveBrownianIntegrator(m.dt, m.zeta, m.D_r, m.scheme, m.route,
                                                  eps=m.eps)
    return system, integrator, fused

