"""Frame: one immutable snapshot of a run (what ``Simulation.state()`` returns and writers get)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Frame:
    """One snapshot.

    Attributes:
        positions: ``(N, 2) numpy.ndarray`` unwrapped positions [length], float64 (disk
            centres, cell centroids or lattice sites).
        angles: ``(N,) numpy.ndarray`` orientations [rad] (disk models) or None.
        vertices: ``(V, 2) numpy.ndarray`` vertex positions [length] (vertex models) or None.
        cells: ``(N, MAX_SIDES) numpy.ndarray`` of int: the anticlockwise vertex indices of
            each cell, padded with -1 (vertex models; changes with T1s) or None.
        box: ``(Lx, Ly)`` [length].
        time: simulated time [time].
        step_count: steps taken since the start of the run.
    """

    positions: np.ndarray
    angles: np.ndarray | None
    vertices: np.ndarray | None
    box: tuple[float, float]
    time: float
    step_count: int
    cells: np.ndarray | None = None
