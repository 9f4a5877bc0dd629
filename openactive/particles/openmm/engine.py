"""The disk models (science §1) on OpenMM: one engine per route, behind the engine protocol that
:class:`~openactive.Simulation` drives (step, state, forces, exact get/set_state).

- :class:`FusedDiskEngine` (``route = "fused"``): theta is the z coordinate of the Context's
  positions and group 0 is the float64 Numba pass behind ``PythonForce``.
- :class:`KernelDiskEngine` (``route = "kernel"``): z = 0 between steps, theta is the z
  component of the integrator's per-DOF variable ``theta``, and every force is one of OpenMM's
  own kernels (pABP's through the z-shift of ``integrators/pair_active_brownian.py``).

Both share :class:`OpenMMDiskEngine` (the Context, its platform and properties, the shared
random generator, checkpoints). Positions are never wrapped, so they are the unwrapped
trajectory.
"""

from __future__ import annotations

import weakref
from typing import ClassVar

import numpy as np
import openmm

from integrators.force_groups import ACTIVE_GROUP, INTERACTION_GROUP
from openactive import threads
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.particles._disk_engine import DiskEngineBase
from openactive.particles.initial import finite_array, initial_configuration
from openactive.particles.model import GPU_PLATFORMS, disk_model
from openactive.particles.openmm.system import fused_system, kernel_system
from openactive.scene import Scene
from openactive.units import strip

#: how to get each GPU platform (README "GPUs"): OpenMM's wheel ships OpenCL's plugin, which
#: needs only an OpenCL driver; CUDA and HIP come as OpenMM's own plugin wheels.
PLATFORM_HINTS = {
    "CUDA": " (pip install 'openactive[cuda]', an NVIDIA driver and CUDA 12)",
    "HIP": " (pip install 'openactive[hip]', an AMD GPU with ROCm 6)",
    "OpenCL": (" (OpenMM's OpenCL plugin needs an OpenCL driver: the GPU vendor's, or on any "
               "CPU apt-get install ocl-icd-libopencl1 pocl-opencl-icd)"),
}

#: properties asked of every OpenMM platform that lists them (``Platform.getPropertyNames()``):
#: fixed-point force accumulation makes the kernel route bit-reproducible run to run (CPU, CUDA
#: and HIP offer it; OpenCL does not, and sums forces in a thread-dependent order there).
WANTED_PROPERTIES = {"DeterministicForces": "true"}


def platform_properties(platform: openmm.Platform, precision: str | None) -> dict[str, str]:
    """The Context properties a disk engine sets on ``platform``: only names the platform
    lists, so the same scene opens on Reference, CPU, CUDA, OpenCL and HIP alike.

    ``Threads`` (CPU) follows :func:`openactive.threads.current`; ``precision`` (``single``,
    ``mixed``, ``double``, or None for the platform's default) is set where the platform has a
    ``Precision`` property (CUDA, OpenCL, HIP); the Scene has already refused a precision that
    CPU (always mixed) or Reference (always double) cannot give.
    """
    names = set(platform.getPropertyNames())
    properties = {key: value for key, value in WANTED_PROPERTIES.items() if key in names}
    if "Threads" in names:
        properties["Threads"] = str(threads.current())
    if precision is not None and "Precision" in names:
        properties["Precision"] = precision
    return properties


def get_platform(name: str) -> openmm.Platform:
    """OpenMM's platform ``name``, or a SimulationError naming the ones present and how to
    install the one asked for."""
    try:
        return openmm.Platform.getPlatformByName(name)
    except openmm.OpenMMException:
        have = [openmm.Platform.getPlatform(i).getName()
                for i in range(openmm.Platform.getNumPlatforms())]
        raise SimulationError(f"OpenMM platform {name!r} is not available here"
                              f"{PLATFORM_HINTS.get(name, '')}; available: {', '.join(have)}"
                              ) from None


class OpenMMDiskEngine(DiskEngineBase):
    """OpenMM Context, System and integrator of an ``abp`` / ``pabp`` scene; a subclass per
    route says where theta lives and how forces are read.

    Args:
        scene: a validated :class:`~openactive.Scene` with ``model`` in (abp, pabp).

    Random numbers: OpenMM's Reference and CPU platforms draw a CustomIntegrator's Gaussians
    from one process-wide generator, reseeded whenever a Context is made. So that each engine's
    trajectory depends on its own seed alone, whichever engine last used that generator owns
    it; before another engine changes its Context, the owner stashes an OpenMM checkpoint
    (which holds the generator's state) and restores it when it next needs to (``_claim``).
    """

    route: ClassVar[str]
    _owner: ClassVar[weakref.ref | None] = None

    @classmethod
    def from_scene(cls, scene: Scene) -> OpenMMDiskEngine:
        return cls(scene)

    def __init__(self, scene: Scene) -> None:
        self._stash: bytes | None = None
        self.scene = scene
        self.model = disk_model(scene, self.route)
        self.box = self.model.box
        self.n_x, self.n_y = scene.n_x, scene.n_y
        self.n = self.model.n
        self.system, self.integrator = self._build()
        self.integrator.setRandomNumberSeed(scene.seed + 1)  # OpenMM treats 0 as "random"
        self._claim(fresh=True)
        platform = get_platform(scene.platform)
        self.context = openmm.Context(self.system, self.integrator, platform,
                                      platform_properties(platform, scene.precision))
        self.context.setPositions(np.zeros((self.n, 3)))
        self.integrator.set_masks(self.n)
        positions, angles = initial_configuration(scene, self.model)
        self._reference = positions.copy()
        self.set_positions(positions)
        self.set_angles(angles)

    def _build(self) -> tuple[openmm.System, openmm.CustomIntegrator]:
        """The route's System and integrator (:mod:`openactive.particles.openmm.system`)."""
        raise NotImplementedError

    def _apply_activity(self) -> None:
        """The integrator's D_r (a global variable of the program)."""
        self._claim()  # a stashed checkpoint would otherwise overwrite it when reloaded
        self.integrator.setGlobalVariableByName("D_r", self.model.D_r)

    def _claim(self, fresh: bool = False) -> None:
        """Make this engine the owner of the shared generator (see the class docstring)."""
        owner = OpenMMDiskEngine._owner() if OpenMMDiskEngine._owner is not None else None
        if owner is self:
            return
        if owner is not None:
            owner._stash = owner.context.createCheckpoint()
        if not fresh and self._stash is not None:
            self.context.loadCheckpoint(self._stash)
            self._stash = None
        OpenMMDiskEngine._owner = weakref.ref(self)

    # ---------------------------------------------------------------------------- protocol
    @property
    def platform_name(self) -> str:
        return self.context.getPlatform().getName()

    def run(self, steps: int) -> None:
        """Advance ``steps`` steps; OpenMM's own NaN checks become SimulationErrors."""
        self._claim()
        try:
            self.integrator.step(steps)
        except openmm.OpenMMException as exc:
            raise SimulationError(
                f"OpenMM stopped the run near step {self.step_count}: {str(exc).split('.')[0]}."
                f" A blow-up: lower dt (now {self.scene.dt}) or f (now {self.scene.f}); the "
                "last good checkpoint is kept") from exc

    def state(self) -> Frame:
        """The current :class:`~openactive.Frame`: unwrapped positions and angles."""
        return Frame(positions=self.positions(), angles=self.angles(), vertices=None,
                     box=(float(self.box[0]), float(self.box[1])), time=self.time,
                     step_count=self.step_count)

    @property
    def step_count(self) -> int:
        return int(self.context.getStepCount())

    def _xyz(self) -> np.ndarray:
        return strip(self.context.getState(getPositions=True).getPositions(asNumpy=True))

    def positions(self) -> np.ndarray:
        """``(N, 2)`` unwrapped positions [length], float64."""
        return self._xyz()[:, :2].copy()

    def angles(self) -> np.ndarray:
        """``(N,)`` orientations theta_mu [rad] (not folded into [0, 2 pi))."""
        raise NotImplementedError

    def set_positions(self, positions: np.ndarray) -> None:
        """Set ``(N, 2)`` positions [length], keeping the route's z (:meth:`_z`)."""
        positions = finite_array("positions", positions, (self.n, 2))
        xyz = np.column_stack([positions, self._z()])
        self._claim()
        self.context.setPositions(xyz)

    def _z(self) -> np.ndarray:
        """``(N,)`` what z holds between steps on this route."""
        raise NotImplementedError

    def set_angles(self, angles: np.ndarray) -> None:
        """Set ``(N,)`` orientations [rad]."""
        raise NotImplementedError

    # ---------------------------------------------------------------------------- state
    def checkpoint(self) -> dict[str, np.ndarray]:
        """Exact state: OpenMM's checkpoint (positions, theta, RNG state, step, time)."""
        self._claim()
        blob = self.context.createCheckpoint()
        return {"openmm_checkpoint": np.frombuffer(blob, dtype=np.uint8).copy(),
                "reference": self._reference.copy(),
                "platform": np.array(self.platform_name)}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`checkpoint` (same platform; OpenMM checkpoints are platform-specific)."""
        if "numba_positions" in state:
            raise SimulationError(f"the checkpoint was written by the numba route of "
                                  f"{self.scene.model}, not by OpenMM's {self.route} route; "
                                  "set route = 'numba'")
        if "openmm_checkpoint" not in state:
            raise SimulationError(f"the checkpoint is not of a disk model (it holds "
                                  f"{', '.join(sorted(state))}); this run is {self.scene.model}")
        reference = np.asarray(state["reference"])
        self._check_checkpoint_n(reference)
        saved = str(state["platform"])
        if saved != self.platform_name:
            raise SimulationError(f"the checkpoint was written on the {saved} platform and cannot "
                                  f"be loaded on {self.platform_name}; set platform = {saved!r}")
        self._claim()
        try:
            self.context.loadCheckpoint(state["openmm_checkpoint"].tobytes())
        except openmm.OpenMMException as exc:
            raise SimulationError(f"the OpenMM checkpoint is corrupt or does not match this "
                                  f"scene: {exc}") from exc
        self._reference = np.asarray(state["reference"], dtype=np.float64).copy()

    def metadata(self) -> dict:
        return {**self._metadata(self.route), "openmm_version": openmm.__version__,
                "platform": self.platform_name, "precision": self._precision()}

    def _precision(self) -> str:
        raise NotImplementedError


class FusedDiskEngine(OpenMMDiskEngine):
    """``route = "fused"``: OpenMM's CustomIntegrator steps the float64 Numba pass of
    :class:`~openactive.particles.openmm.forces.FusedDiskForce`; theta is the z coordinate."""

    route = "fused"

    def _build(self) -> tuple[openmm.System, openmm.CustomIntegrator]:
        system, integrator, self._fused = fused_system(self.model)
        return system, integrator

    def _apply_activity(self) -> None:
        super()._apply_activity()
        m = self.model
        self._fused.f_self, self._fused.f_pair = (m.f, 0.0) if m.model == "abp" else (0.0, m.f)

    def angles(self) -> np.ndarray:
        return self._xyz()[:, 2].copy()

    def _z(self) -> np.ndarray:
        return self._xyz()[:, 2]  # theta

    def set_angles(self, angles: np.ndarray) -> None:
        angles = finite_array("angles", angles, (self.n,))
        self._claim()
        xyz = self._xyz()
        xyz[:, 2] = angles
        self.context.setPositions(xyz)

    def interaction_forces(self) -> np.ndarray:
        """``(N, 2)`` -dU/dr_mu at the current state [energy/length]."""
        return self._fused.evaluate(self.positions(), self.angles(), active=False)[1][:, :2]

    def active_forces(self) -> np.ndarray:
        """``(N, 2)`` lambda_mu at the current state [energy/length]."""
        return self._fused.evaluate(self.positions(), self.angles(), interaction=False)[1][:, :2]

    def energy(self) -> float:
        """Repulsion energy U [energy]."""
        return float(self._fused.evaluate(self.positions(), self.angles(), active=False)[0])

    def _precision(self) -> str:
        if self.platform_name == "Reference":
            return "double"
        return "double (fused float64 force kernel)"


class KernelDiskEngine(OpenMMDiskEngine):
    """``route = "kernel"``: every force is one of OpenMM's own kernels (any platform: CUDA,
    OpenCL and HIP by default, CPU and Reference on request); theta is the z component of the
    integrator's per-DOF variable ``theta`` and z = 0 between steps."""

    route = "kernel"

    def _build(self) -> tuple[openmm.System, openmm.CustomIntegrator]:
        return kernel_system(self.model)

    def _apply_activity(self) -> None:
        super()._apply_activity()
        if self.model.model == "abp":  # the program's drive f_self (cos theta, sin theta)
            self.integrator.setGlobalVariableByName("f_self", self.model.f)
        else:  # the z-route force's global parameter
            self.context.setParameter("f_pair", self.model.f)

    def angles(self) -> np.ndarray:
        return np.array(self.integrator.getPerDofVariableByName("theta"))[:, 2].copy()

    def _z(self) -> np.ndarray:
        return np.zeros(self.n)

    def set_angles(self, angles: np.ndarray) -> None:
        angles = finite_array("angles", angles, (self.n,))
        self._claim()
        theta = np.zeros((self.n, 3))
        theta[:, 2] = angles
        self.integrator.setPerDofVariableByName("theta", [openmm.Vec3(*t) for t in theta])

    def interaction_forces(self) -> np.ndarray:
        """``(N, 2)`` -dU/dr_mu at the current state [energy/length] (group 0 at z = 0)."""
        return self._group_forces(INTERACTION_GROUP, None)[:, :2]

    def active_forces(self) -> np.ndarray:
        """``(N, 2)`` lambda_mu at the current state [energy/length]: ABP's drive as the
        program computes it, pABP's two z-shifted evaluations of group 1."""
        theta = self.angles()
        if self.model.model == "abp":
            # the kernel program's vector expression f_self (cos theta, sin theta)
            return self.model.f * np.column_stack([np.cos(theta), np.sin(theta)])
        eps, c = self.integrator.eps, self.integrator.offset
        fx = self._group_forces(ACTIVE_GROUP, eps * (c + np.cos(theta)))[:, 2]
        fy = self._group_forces(ACTIVE_GROUP, eps * (c + np.sin(theta)))[:, 2]
        return np.column_stack([fx, fy])

    def energy(self) -> float:
        """Repulsion energy U [energy]."""
        state = self.context.getState(getEnergy=True, groups={INTERACTION_GROUP})
        return float(strip(state.getPotentialEnergy()))

    def _group_forces(self, group: int, z: np.ndarray | None) -> np.ndarray:
        """Forces of one group with z set to ``z`` for the evaluation (then restored)."""
        xy = self.positions()
        if z is not None:
            self._claim()
            self.context.setPositions(np.column_stack([xy, z]))
        try:
            state = self.context.getState(getForces=True, groups={group})
            return strip(state.getForces(asNumpy=True))
        finally:
            if z is not None:
                self.set_positions(xy)

    def _precision(self) -> str:
        name = self.platform_name
        if name in GPU_PLATFORMS:
            return self.context.getPlatform().getPropertyValue(self.context, "Precision")
        if name == "Reference":
            return "double"
        return "mixed (float32 nonbonded, float64 integration)"
