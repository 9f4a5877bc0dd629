"""Topology of a polygonal tiling as the frames store it (vertex models, science §2): the cells'
vertex lists ``(N, MAX_SIDES)``, anticlockwise, padded with -1. Ground floor: the GSD writer,
the closing summary and the analysis pipeline read the same edges from here."""

from __future__ import annotations

import numpy as np


def cell_edges(cells: np.ndarray) -> np.ndarray:
    """The distinct edges ``(E, 2)`` (uint32, ``i < j``, sorted) of polygons ``cells``.

    Args:
        cells: ``(N, MAX_SIDES)`` anticlockwise vertex indices per cell, padded with -1.

    Returns:
        ``(E, 2) numpy.ndarray`` uint32.
    """
    cells = np.asarray(cells, dtype=np.int64)
    valid = cells >= 0
    sides = valid.sum(axis=1)
    nxt_col = (np.arange(cells.shape[1])[None, :] + 1) % np.maximum(sides, 1)[:, None]
    nxt = np.take_along_axis(cells, nxt_col, axis=1)
    a, b = cells[valid], nxt[valid]
    pairs = np.column_stack([np.minimum(a, b), np.maximum(a, b)])
    return np.unique(pairs, axis=0).astype(np.uint32)


def new_edges(previous_cells: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The edges ``(E, 2)`` of ``cells`` that ``previous_cells`` did not have: the T1 sites
    between two frames."""
    before = {tuple(e) for e in cell_edges(previous_cells).tolist()}
    now = cell_edges(cells)
    keep = [k for k, e in enumerate(now.tolist()) if tuple(e) not in before]
    return now[keep].astype(np.int64)


def cell_sides(cells: np.ndarray) -> np.ndarray:
    """``(N,)`` number of sides of each cell = its number of neighbours (3-fold vertices)."""
    return (np.asarray(cells) >= 0).sum(axis=1)
