"""The engine contract: what :class:`~openactive.Simulation` needs of a model, and the registry
from model name to engine class.

An engine owns one model's state and dynamics on one route: the disks (:mod:`openactive.particles`:
Numba, or OpenMM under ``particles/openmm/``), the Numba vertex tissue (:mod:`openactive.vertex`)
or the exact harmonic lattice (:mod:`openactive.lattice`). ``Simulation`` drives every engine
through :class:`Engine` alone and never asks which model it runs (the idea of OpenMM's
``Platform``: one contract, many implementations, chosen by name). Which class runs a
``(model, route)`` is declared by the model's family (:mod:`openactive.registry`) and resolved
once, by :func:`engine_class`. Adding an engine means writing one class that satisfies
:class:`Engine` and naming it in its family's ``engines``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from openactive.registry import families, family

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
        """``(N, 2)`` reference sites r_i^0 [length] (science §4)."""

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

    def activity(self) -> dict[str, float]:
        """``{"f": f, "tau": tau}`` in force now (f in the scene's convention, before
        ``force_prefactor``)."""

    def set_activity(self, *, f: float | None = None, tau: float | None = None) -> None:
        """Apply a new f and/or tau from the next step on (a ramp, :mod:`openactive.ramp`);
        an engine that cannot raises :class:`~openactive.SimulationError` saying so."""

    def metadata(self) -> dict[str, Any]:
        """What the engine ran under (route, platform, precision, applied f, conventions):
        merged into ``metadata.json``."""


def engine_key(scene: Scene) -> tuple[str, str | None]:
    """``(model, route)`` of a validated scene: the route its family picks (None where the
    family has one engine)."""
    return scene.model, family(scene.model).route(scene)


def engine_class(model: str, route: str | None = None) -> type:
    """The engine class that the family of ``model`` declares for ``route``, imported now (so
    OpenMM is imported only by the OpenMM routes); a ValueError lists what is declared."""
    try:
        target = family(model).engines[route]
    except (KeyError, ValueError):
        known = ", ".join(f"{m}/{r}" if r else m for m, r in _declared())
        raise ValueError(f"model {model!r} on route {route!r} has no engine; known: "
                         f"{known}") from None
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def _declared() -> list[tuple[str, str | None]]:
    return [(m, r) for fam in families() for m in fam.models for r in fam.engines]


def models() -> tuple[str, ...]:
    """Every model with an engine."""
    return tuple(dict.fromkeys(m for m, _ in _declared()))
