"""Initial states of the disk models (SPEC §1): the triangular lattice and a disordered start.

The lattice and its numbering live in :mod:`openactive.crystal` (imported here so that
``particles.initial.triangular_lattice`` keeps working).
"""

from __future__ import annotations

import numpy as np

from openactive.crystal import lattice_spacing, triangular_lattice

__all__ = ["lattice_spacing", "random_positions", "triangular_lattice"]


def random_positions(n: int, box: tuple[float, float], rng: np.random.Generator) -> np.ndarray:
    """``n`` positions uniform in the box, ``(n, 2)``; relax them before use (see System)."""
    return rng.uniform(0.0, 1.0, size=(n, 2)) * np.asarray(box, dtype=np.float64)
