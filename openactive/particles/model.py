"""The disk models' parameters (science §1) and their routes, independent of any engine.

Data flow: ``Scene`` -> :func:`disk_model` -> :class:`DiskModel` -> the engine of its route
(:func:`~openactive.particles.family.choose_route`): ``numba``
(:mod:`openactive.particles.numba_engine`, no OpenMM), or
``fused`` / ``kernel`` (:mod:`openactive.particles.openmm`).
"""

from __future__ import annotations

from dataclasses import dataclass

from openactive.crystal import lattice_spacing, triangular_lattice
from openactive.errors import SimulationError
from openactive.particles.family import GPU_PLATFORMS, choose_route  # noqa: F401
from openactive.scene import Scene


@dataclass(frozen=True)
class DiskModel:
    """Physical parameters of a disk model, in reduced units.

    Attributes:
        model: ``"abp"`` or ``"pabp"``.
        n: number of disks.
        box: (Lx, Ly) [length].
        D: diameter [length]. Dprime: range D' of beta [length]. k: stiffness [energy/length^2].
        pair_energy: per-pair energy prefactor c in c k (D - r)^2 (1/2 = the default, science §1).
        f: active force amplitude *as applied* (prefactor already multiplied in) [energy/length].
        zeta: friction. D_r: rotational diffusion [1/time].
        dt: step [time]. scheme: ``"euler"`` | ``"heun"``. route: ``"numba"``, ``"fused"`` or
            ``"kernel"`` (:func:`choose_route`).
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
    interaction range."""
    _, box = triangular_lattice(scene.n_x, scene.n_y, lattice_spacing(scene.phi, scene.D))
    Dprime = scene.dprime_ratio * scene.D if "dprime_ratio" in scene.keys() else scene.D
    m = DiskModel(model=scene.model, n=scene.n_x * scene.n_y, box=box, D=scene.D,
                  Dprime=Dprime, k=scene.k, pair_energy=scene.pair_energy,
                  f=scene.force_prefactor * scene.f, zeta=scene.zeta, D_r=scene.D_r_value,
                  dt=scene.dt, scheme=scene.integrator, route=route)
    reach = max(m.D, m.Dprime)
    if reach * 2 > min(box):
        raise SimulationError(
            f"the box {box[0]:.3f} x {box[1]:.3f} is smaller than twice the interaction "
            f"range {reach:.3f}: use n_x, n_y >= 4")
    return m
