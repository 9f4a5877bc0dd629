"""Two-dimensional periodic rectangular box: wrapping and minimum image.

Lengths are in reduced units [length] (SPEC §1: D/2 = 1 for disks, sqrt(A0) = 1 for tissues).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Box:
    """A periodic rectangle ``[0, Lx) x [0, Ly)``.

    Args:
        Lx: box length along x [length], > 0.
        Ly: box length along y [length], > 0.
    """

    Lx: float
    Ly: float

    def __post_init__(self) -> None:
        for name in ("Lx", "Ly"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"Box.{name} must be a finite number > 0, got {value!r}")

    @property
    def lengths(self) -> np.ndarray:
        """``(2,) numpy.ndarray``: ``(Lx, Ly)``."""
        return np.array([self.Lx, self.Ly], dtype=np.float64)

    @property
    def area(self) -> float:
        """Box area ``Lx * Ly`` [length^2]."""
        return float(self.Lx * self.Ly)

    def wrap(self, positions: np.ndarray) -> np.ndarray:
        """Positions folded into ``[0, L)``; ``(N, 2)`` in, ``(N, 2)`` out."""
        return np.mod(positions, self.lengths)

    def minimum_image(self, vectors: np.ndarray) -> np.ndarray:
        """Separation vectors mapped to their nearest periodic image, ``(..., 2)``."""
        L = self.lengths
        return vectors - L * np.round(vectors / L)

    @classmethod
    def from_any(cls, box: object) -> Box:
        """Accept a :class:`Box`, a ``(Lx, Ly)`` pair or an object with ``.box``."""
        if isinstance(box, Box):
            return box
        if hasattr(box, "box"):
            return cls.from_any(box.box)
        Lx, Ly = (float(v) for v in np.asarray(box, dtype=float).ravel()[:2])
        return cls(Lx, Ly)
