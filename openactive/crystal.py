"""Crystal geometry of every model: the triangular lattice, its numbering and its spacings.

One module that every layer uses (particles, vertex, lattice, theory, analysis, figures).
Site numbering: site ``i = row * n_x + col`` sits at
``((col + (row % 2) / 2 + 1/4) a, (row + 1/2) a sqrt(3)/2)`` with ``0 <= col < n_x`` and
``0 <= row < n_y`` (n_y even so the staggered rows are periodic); the box is
``Lx = n_x a``, ``Ly = n_y a sqrt(3)/2``.

Two lengths, never confused:

- ``a``, the *lattice spacing* (nearest-neighbour distance of the triangular lattice), and
- the *mean distance* ``sqrt(Lx Ly / N)`` (square root of the area per site), which exists
  for any configuration; on the lattice it equals ``a (sqrt(3)/2)^(1/2)``.
"""

from __future__ import annotations

import numpy as np


def lattice_spacing(phi: float, D: float) -> float:
    """Triangular-lattice spacing a [length] at packing fraction ``phi`` of disks of diameter D.

    From phi = pi (D/2)^2 / (a^2 sqrt(3)/2) (SPEC §1).
    """
    return float(np.sqrt(np.pi * (D / 2.0) ** 2 / phi * 2.0 / np.sqrt(3.0)))


def triangular_lattice(n_x: int, n_y: int, a: float) -> tuple[np.ndarray, tuple[float, float]]:
    """Perfect triangular lattice of ``n_x`` columns and ``n_y`` rows (n_y even), spacing a.

    Returns:
        ``((N, 2) numpy.ndarray, (Lx, Ly))`` with Lx = n_x a and Ly = n_y a sqrt(3)/2.
    """
    if n_x < 1 or n_y < 2 or n_y % 2:
        raise ValueError(f"need n_x >= 1 and an even n_y >= 2, got n_x={n_x}, n_y={n_y}")
    col, row = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="xy")
    x = (col + 0.5 * (row % 2) + 0.25) * a
    y = (row + 0.5) * a * np.sqrt(3.0) / 2.0
    positions = np.column_stack([x.ravel(), y.ravel()]).astype(np.float64)
    return positions, (n_x * a, n_y * a * np.sqrt(3.0) / 2.0)
