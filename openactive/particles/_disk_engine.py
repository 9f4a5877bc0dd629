"""What the disk engines share (private): :class:`DiskEngineBase`, the engine-contract
methods that do not depend on where the state lives (an OpenMM Context, or the numba route's
arrays)."""

from __future__ import annotations

import dataclasses

import numpy as np

from openactive.crystal import lattice_spacing
from openactive.errors import SimulationError
from openactive.particles.model import DiskModel
from openactive.scene import Scene
from openactive.units import default_D_r


class DiskEngineBase:
    """Base of every disk engine (numba, fused, kernel); subclasses provide
    ``set_positions``, ``set_angles``, ``interaction_forces``, ``active_forces`` and
    ``step_count``, and set ``scene``, ``model`` and ``_reference``."""

    scene: Scene
    model: DiskModel
    _reference: np.ndarray

    @property
    def time(self) -> float:
        return float(self.step_count * self.scene.dt)

    def set_state(self, *, positions: np.ndarray | None = None,
                  angles: np.ndarray | None = None,
                  vertices: np.ndarray | None = None) -> None:
        """Set positions [length] and/or angles [rad]; disks have no vertices."""
        if vertices is not None:
            raise SimulationError(f"model {self.scene.model!r} has no vertices; set positions "
                                  "or angles")
        if positions is not None:
            self.set_positions(positions)
        if angles is not None:
            self.set_angles(angles)

    def activity(self) -> dict[str, float]:
        """``{"f": f, "tau": tau}`` applied now (f in the scene's convention, before
        ``force_prefactor``): the scene's values, or a ramp's (:mod:`openactive.ramp`)."""
        return dict(getattr(self, "_activity", None) or {"f": self.scene.f,
                                                         "tau": self.scene.tau})

    def set_activity(self, *, f: float | None = None, tau: float | None = None) -> None:
        """Apply f (the scene's convention) and/or tau from the next step on; tau moves
        D_r = 1/(2 tau) with it (the Scene refuses a tau ramp with an explicit D_r)."""
        activity = self.activity()
        changes: dict[str, float] = {}
        if f is not None:
            activity["f"] = float(f)
            changes["f"] = self.scene.force_prefactor * float(f)
        if tau is not None:
            activity["tau"] = float(tau)
            changes["D_r"] = default_D_r(float(tau))
        self._activity = activity
        self.model = dataclasses.replace(self.model, **changes)
        self._apply_activity()

    def _apply_activity(self) -> None:
        """Hand ``self.model``'s f and D_r to the route's forces and integrator."""
        raise NotImplementedError

    def reference(self) -> np.ndarray:
        """``(N, 2)`` initial positions r_i^0 (the lattice sites, or the relaxed disordered
        start)."""
        return self._reference.copy()

    def forces(self) -> dict[str, np.ndarray]:
        """``{"interaction": (N, 2) -dU/dr, "active": (N, 2) lambda}`` [energy/length]."""
        return {"interaction": self.interaction_forces(), "active": self.active_forces()}

    def check(self) -> None:
        """Disks have no state beyond positions, which ``Simulation`` checks."""

    def _check_checkpoint_n(self, positions: np.ndarray) -> None:
        """Refuse a checkpoint whose ``(N, 2)`` array is of another N."""
        if positions.shape != (self.model.n, 2):
            raise SimulationError(f"the checkpoint holds N = {positions.shape[0]} particles; "
                                  f"this scene has N = {self.model.n}")

    def _metadata(self, route: str) -> dict:
        """The metadata both routes report."""
        return {"route": route, "applied_f": self.model.f, "Dprime": self.model.Dprime,
                "lattice_spacing": lattice_spacing(self.scene.phi, self.scene.D)}
