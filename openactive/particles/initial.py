"""Initial states of the disk models (SPEC §1) beyond the triangular lattice (which, with its
numbering, lives in :mod:`openactive.crystal`): the disordered start."""

from __future__ import annotations

import numpy as np

__all__ = ["random_positions"]


def random_positions(n: int, box: tuple[float, float], rng: np.random.Generator) -> np.ndarray:
    """``n`` positions uniform in the box, ``(n, 2)``; relax them before use (see System)."""
    return rng.uniform(0.0, 1.0, size=(n, 2)) * np.asarray(box, dtype=np.float64)
