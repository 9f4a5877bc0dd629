"""The engine contract: what :class:`~openactive.Simulation` needs of a model, and the registry
from model name to engine class.

An engine owns one model's state and dynamics: OpenMM disks (:mod:`openactive.particles`), the
Numba vertex tissue (:mod:`openactive.vertex`) or the exact harmonic lattice
(:mod:`openactive.lattice`). ``Simulation`` drives every engine through :class:`Engine` alone and
never asks which model it runs (the idea of OpenMM's ``Platform``: one contract, many
implementations, chosen by name). Adding a model means writing one class that satisfies
:class:`Engine`, declaring its scene keys in :mod:`openactive.parameters`, and one
:func:`register` line below.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from openactive.parameters import DISK_MODELS, LATTICE_MODELS, VERTEX_MODELS

if TYPE_CHECKING:  # pragma: no cover
    from openactive.frame import Frame
    from openactive.scene import Scene


@runtime_checkable
class Engine(Protocol):
    """What every engine provides (units: reduced, see ``docs/notation.md``).

    Attributes:
        box: ``(Lx, Ly)`` [length].
        step_count: steps taken since the start of the run.
        time: simulated time [time].
    """

    box: tuple[float, float]

    @classmethod
    def from_scene(cls, scene: Scene) -> Engine:
        """Build the engine of a validated scene (the only place a Scene is translated)."""

    @property
    def step_count(self) -> int: ...

    @property
    def time(self) -> float: ...

    def run(self, steps: int) -> None:
        """Advance ``steps`` steps; raise :class:`~openactive.SimulationError` on a blow-up
        the engine detects itself (e.g. an inverted cell), leaving its state as before."""

    def state(self) -> Frame:
        """The current :class:`~openactive.Frame` (positions unwrapped, float64)."""

    def set_state(self, *, positions: np.ndarray | None = None,
                  angles: np.ndarray | None = None,
                  vertices: np.ndarray | None = None) -> None:
        """Set part of the configuration; a field the model does not have is a
        :class:`~openactive.SimulationError` naming the model."""

    def reference(self) -> np.ndarray:
        """``(N, 2)`` reference sites r_i^0 [length] (SPEC §4)."""

    def forces(self) -> dict[str, np.ndarray]:
        """``{"interaction": -dU/dr, "active": lambda}`` at the current state
        [energy/length], each ``(N, 2)`` (disks, lattice sites) or ``(V, 2)`` (vertices)."""

    def energy(self) -> float:
        """Potential energy U [energy]."""

    def check(self) -> None:
        """Raise :class:`~openactive.SimulationError` if the state is invalid (NaN, an
        inverted mesh); called by ``Simulation`` after each chunk of steps."""

    def checkpoint(self) -> dict[str, np.ndarray]:
        """Exact state as plain arrays (configuration, step, time and every RNG state):
        :meth:`restore` of it continues bit for bit."""

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Load :meth:`checkpoint`; a state of another model, N or platform is a
        :class:`~openactive.SimulationError` that says which."""

    def metadata(self) -> dict[str, Any]:
        """What the engine ran under (route, platform, precision, applied f, conventions):
        merged into ``metadata.json``."""


@dataclass(frozen=True)
class EngineEntry:
    """One registry row: the engine class of some models on one route (None for models with
    a single engine), by where it lives: imported only when a scene of that model and route is
    built, so OpenMM is imported only by the OpenMM routes."""

    models: tuple[str, ...]
    target: str  # "package.module:ClassName"
    route: str | None = None

    def load(self) -> type:
        return _load(self.target)


def _load(target: str):
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


_REGISTRY: dict[tuple[str, str | None], EngineEntry] = {}
#: model -> "module:function" that gives a scene's route (models with several engines)
_ROUTERS: dict[str, str] = {}


def register(models: tuple[str, ...], target: str, route: str | None = None) -> None:
    """Make ``target`` ("module:Class") the engine of each model in ``models`` on ``route``."""
    entry = EngineEntry(tuple(models), target, route)
    for name in models:
        _REGISTRY[(name, route)] = entry


def register_router(models: tuple[str, ...], target: str) -> None:
    """Make ``target`` ("module:function", Scene -> route name) pick the route of each model
    in ``models`` (as OpenMM picks a Platform: once, when the engine is built)."""
    for name in models:
        _ROUTERS[name] = target


def engine_key(scene: Scene) -> tuple[str, str | None]:
    """``(model, route)`` of a validated scene: the route its model's router picks, or None."""
    router = _ROUTERS.get(scene.model)
    return scene.model, (_load(router)(scene) if router is not None else None)


def engine_class(model: str, route: str | None = None) -> type:
    """The engine class registered for ``model`` on ``route`` (a ValueError lists what is)."""
    try:
        return _REGISTRY[(model, route)].load()
    except KeyError:
        known = ", ".join(f"{m}/{r}" if r else m for m, r in _REGISTRY)
        raise ValueError(f"model {model!r} on route {route!r} has no engine; known: "
                         f"{known}") from None


def models() -> tuple[str, ...]:
    """Every registered model name."""
    return tuple(dict.fromkeys(model for model, _ in _REGISTRY))


register(DISK_MODELS, "openactive.particles.numba_engine:NumbaDiskEngine", "numba")
register(DISK_MODELS, "openactive.particles.openmm.engine:FusedDiskEngine", "fused")
register(DISK_MODELS, "openactive.particles.openmm.engine:KernelDiskEngine", "kernel")
register_router(DISK_MODELS, "openactive.particles.model:choose_route")
register(VERTEX_MODELS, "openactive.vertex.engine:VertexEngine")
register(LATTICE_MODELS, "openactive.lattice.engine:LatticeEngine")
