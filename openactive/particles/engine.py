"""ParticleEngine: an OpenMM Context running a disk model (SPEC §1) behind the engine protocol
that :class:`~openactive.Simulation` drives (step, state, forces, exact get/set_state).

Where theta lives depends on the route (``integrators/_overdamped.py``): on the fused route it
is the z coordinate of the Context's positions; on the kernel route z = 0 and theta is the z
component of the integrator's per-DOF variable ``theta``. Positions are never wrapped, so they
are the unwrapped trajectory.
"""

from __future__ import annotations

import weakref
from typing import ClassVar

import numpy as np
import openmm

from openactive import threads
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.particles import forces
from openactive.particles._disk_engine import DiskEngineBase
from openactive.particles.initial import finite_array, initial_configuration
from openactive.particles.numba_engine import NumbaDiskEngine
from openactive.particles.system import build, disk_model
from openactive.scene import Scene
from openactive.units import strip

KERNEL_PLATFORMS = ("CUDA", "OpenCL", "HIP")


def choose_route(scene: Scene) -> str:
    """``route = "auto"``: the numba route on the CPU (the fastest there: no OpenMM floor,
    ``benchmarks/RESULTS.md``), the fused float64 route on Reference, OpenMM's kernels on
    GPUs."""
    if scene.route != "auto":
        return scene.route
    if scene.platform in KERNEL_PLATFORMS:
        return "kernel"
    return "numba" if scene.platform == "CPU" and scene.precision is None else "fused"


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


class ParticleEngine(DiskEngineBase):
    """OpenMM Context, System and integrator of an ``abp`` / ``pabp`` scene.

    Args:
        scene: a validated :class:`~openactive.Scene` with ``model`` in (abp, pabp).

    Random numbers: OpenMM's Reference and CPU platforms draw a CustomIntegrator's Gaussians
    from one process-wide generator, reseeded whenever a Context is made. So that each engine's
    trajectory depends on its own seed alone, whichever engine last used that generator owns
    it; before another engine changes its Context, the owner stashes an OpenMM checkpoint
    (which holds the generator's state) and restores it when it next needs to (``_claim``).
    """

    _owner: ClassVar[weakref.ref | None] = None

    @classmethod
    def from_scene(cls, scene: Scene) -> ParticleEngine | NumbaDiskEngine:
        """The engine of an ``abp`` / ``pabp`` scene (the engine contract): this class on the
        OpenMM routes, :class:`~openactive.particles.numba_engine.NumbaDiskEngine` on
        ``route = "numba"``."""
        if choose_route(scene) == "numba":
            return NumbaDiskEngine(scene)
        return cls(scene)

    def __init__(self, scene: Scene) -> None:
        self._stash: bytes | None = None
        self.scene = scene
        self.route = choose_route(scene)
        self.model = disk_model(scene, self.route)
        self.box = self.model.box
        self.n_x, self.n_y = scene.n_x, scene.n_y
        self.n = self.model.n
        self.system, self.integrator, self._fused = build(self.model)
        self.integrator.setRandomNumberSeed(scene.seed + 1)  # OpenMM treats 0 as "random"
        self._claim(fresh=True)
        self.context = self._make_context()
        self.context.setPositions(np.zeros((self.n, 3)))
        self.integrator.set_masks(self.n)
        positions, angles = initial_configuration(scene, self.model)
        self._reference = positions.copy()
        self.set_positions(positions)
        self.set_angles(angles)

    # ---------------------------------------------------------------------------- set-up
    def _claim(self, fresh: bool = False) -> None:
        """Make this engine the owner of the shared generator (see the class docstring)."""
        owner = ParticleEngine._owner() if ParticleEngine._owner is not None else None
        if owner is self:
            return
        if owner is not None:
            owner._stash = owner.context.createCheckpoint()
        if not fresh and self._stash is not None:
            self.context.loadCheckpoint(self._stash)
            self._stash = None
        ParticleEngine._owner = weakref.ref(self)

    def _make_context(self) -> openmm.Context:
        name = self.scene.platform
        try:
            platform = openmm.Platform.getPlatformByName(name)
        except openmm.OpenMMException:
            have = [openmm.Platform.getPlatform(i).getName()
                    for i in range(openmm.Platform.getNumPlatforms())]
            hint = PLATFORM_HINTS.get(name, "")
            raise SimulationError(f"OpenMM platform {name!r} is not available here{hint}; "
                                  f"available: {', '.join(have)}") from None
        properties = platform_properties(platform, self.scene.precision)
        return openmm.Context(self.system, self.integrator, platform, properties)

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

    step = run  # the name benchmarks and older scripts use

    def state(self) -> Frame:
        """The current :class:`~openactive.Frame`: unwrapped positions and angles."""
        xyz = self._xyz()
        angles = xyz[:, 2].copy() if self.route == "fused" else self.angles()
        return Frame(positions=xyz[:, :2].copy(), angles=angles, vertices=None,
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
        if self.route == "fused":
            return self._xyz()[:, 2].copy()
        return np.array(self.integrator.getPerDofVariableByName("theta"))[:, 2].copy()

    def set_positions(self, positions: np.ndarray) -> None:
        """Set ``(N, 2)`` positions [length] (z = 0)."""
        positions = finite_array("positions", positions, (self.n, 2))
        xyz = np.zeros((self.n, 3))
        xyz[:, :2] = positions
        if self.route == "fused":
            xyz[:, 2] = self._xyz()[:, 2]
        self._claim()
        self.context.setPositions(xyz)

    def set_angles(self, angles: np.ndarray) -> None:
        """Set ``(N,)`` orientations [rad]."""
        angles = finite_array("angles", angles, (self.n,))
        self._claim()
        if self.route == "fused":
            xyz = self._xyz()
            xyz[:, 2] = angles
            self.context.setPositions(xyz)
            return
        theta = np.zeros((self.n, 3))
        theta[:, 2] = angles
        self.integrator.setPerDofVariableByName("theta", [openmm.Vec3(*t) for t in theta])

    # ---------------------------------------------------------------------------- forces
    def interaction_forces(self) -> np.ndarray:
        """``(N, 2)`` -dU/dr_mu at the current state [energy/length]."""
        if self._fused is not None:
            return self._fused.evaluate(self.positions(), self.angles(), active=False)[1][:, :2]
        return self._group_forces(forces.INTERACTION_GROUP, None)[:, :2]

    def active_forces(self) -> np.ndarray:
        """``(N, 2)`` lambda_mu at the current state [energy/length]."""
        theta = self.angles()
        if self._fused is not None:
            return self._fused.evaluate(self.positions(), theta, interaction=False)[1][:, :2]
        if self.model.model == "abp":
            # the kernel program's vector expression f_self (cos theta, sin theta)
            return self.model.f * np.column_stack([np.cos(theta), np.sin(theta)])
        eps, c = self.integrator.eps, self.integrator.offset
        fx = self._group_forces(forces.ACTIVE_GROUP, eps * (c + np.cos(theta)))[:, 2]
        fy = self._group_forces(forces.ACTIVE_GROUP, eps * (c + np.sin(theta)))[:, 2]
        return np.column_stack([fx, fy])

    def energy(self) -> float:
        """Repulsion energy U [energy]."""
        if self._fused is not None:
            return float(self._fused.evaluate(self.positions(), self.angles(), active=False)[0])
        state = self.context.getState(getEnergy=True, groups={forces.INTERACTION_GROUP})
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
        name = self.platform_name
        if name in KERNEL_PLATFORMS:
            return self.context.getPlatform().getPropertyValue(self.context, "Precision")
        if name == "Reference":
            return "double"
        return "mixed (float32 nonbonded, float64 integration)" if self.route == "kernel" \
            else "double (fused float64 force kernel)"

