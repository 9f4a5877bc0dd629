"""One way in for every analysis input (the idea of freud's ``locality.NeighborQuery.from_system``).

:func:`from_system` turns any of these into ``(box, positions)``:

- an :class:`openactive.Frame` (``Simulation.state()``) or an :class:`openactive.Trajectory`
  (anything with ``.box`` and ``.positions``): positions ``(N, 2)`` or ``(T, N, 2)``;
- a ``(box, positions)`` pair, box ``(Lx, Ly)``;
- a GSD frame (``gsd.hoomd.Frame``: ``configuration.box`` and ``particles.position``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: The particle type of a tissue frame's cell centroids (its vertices are type "V").
CENTROID_TYPE = "C"


def _gsd_points(particles: Any) -> np.ndarray:
    """The analysed points of a GSD frame: every particle where it has one type (disks,
    lattice sites), the cell centroids (type ``"C"``) of a tissue frame, whose vertices are
    type ``"V"``; several types without centroids are refused (a mix is no one system)."""
    positions = np.asarray(particles.position, dtype=np.float64)[:, :2]
    types = [str(t) for t in (getattr(particles, "types", None) or [])]
    if len(types) <= 1:
        return positions
    typeid = np.asarray(particles.typeid)
    if CENTROID_TYPE in types:
        return positions[typeid == types.index(CENTROID_TYPE)]
    counts = {t: int(np.sum(typeid == i)) for i, t in enumerate(types)}
    raise ValueError(f"this GSD frame mixes particle types {counts}: pass the positions of one "
                     "type as a (box, positions) pair")


def from_system(system: Any) -> tuple[tuple[float, float], np.ndarray]:
    """``(box, positions)`` of a frame, a trajectory, a ``(box, positions)`` pair or a GSD frame
    (of a tissue: its cell centroids, type ``"C"``, as a Trajectory gives them).

    Returns:
        ``((Lx, Ly), positions)``: the box [length] and float64 ``(N, 2)`` or ``(T, N, 2)``
        positions [length].

    Raises:
        TypeError: ``system`` is none of the above (the message lists what is accepted).
        ValueError: a bad box or positions of the wrong shape or with NaN.
    """
    if hasattr(system, "configuration") and hasattr(system, "particles"):  # GSD frame
        box = np.asarray(system.configuration.box, dtype=np.float64)[:2]
        positions = _gsd_points(system.particles)
    elif hasattr(system, "box") and hasattr(system, "positions"):  # Frame, Trajectory
        box, positions = system.box, system.positions
    elif isinstance(system, (tuple, list)) and len(system) == 2:
        box, positions = system
    else:
        raise TypeError(
            "an analysis input must be a Frame, a Trajectory, a (box, positions) pair or a GSD "
            f"frame, got {type(system).__name__}"
        )
    values = np.asarray(box, dtype=np.float64).ravel()
    if values.size < 2 or not np.all(np.isfinite(values[:2])) or np.any(values[:2] <= 0):
        raise ValueError(f"box must be (Lx, Ly) with finite Lx, Ly > 0 [length], got {box!r}")
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim not in (2, 3) or pos.shape[-1] != 2 or pos.shape[-2] == 0:
        raise ValueError(f"positions must have shape (N, 2) or (T, N, 2), got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions contain NaN or inf")
    return (float(values[0]), float(values[1])), pos
