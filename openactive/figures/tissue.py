"""Tissues drawn as tissues: each cell of a vertex model as its polygon, on a periodic box.

A cell that crosses a box edge is drawn whole at its first vertex's image and again, shifted
by the box vectors, wherever it pokes out, so the picture tiles the box without gaps. The
colours (arg psi_6, arg psi_q0, the number of neighbours) and the edges to highlight (T1 sites)
come from the caller: figures never compute physics.
"""

from __future__ import annotations

import numpy as np

from openactive.crystal import minimum_image


def cell_polygons(vertices, cells, box) -> tuple[list[np.ndarray], np.ndarray]:
    """The polygons to draw: every cell, plus its images that reach into the box.

    Each cell is unwrapped from its first vertex (every edge a minimum-image vector), as
    ``Mesh.polygon`` does; images are added for each shift ``(i Lx, j Ly)``, ``i, j in
    {-1, 0, 1}``, whose copy overlaps ``[0, Lx) x [0, Ly)``.

    Args:
        vertices: ``(V, 2)`` vertex positions [length] (wrapped or not).
        cells: ``(N, MAX_SIDES)`` anticlockwise vertex indices, padded with -1.
        box: ``(Lx, Ly)`` [length].

    Returns:
        ``(polygons, owner)``: a list of ``(n, 2)`` arrays and ``(P,)`` the cell each one draws.
    """
    L = np.asarray(box, dtype=np.float64)
    verts = np.mod(np.asarray(vertices, dtype=np.float64), L)
    cells = np.asarray(cells)
    polygons, owner = [], []
    for i, row in enumerate(cells):
        ring = row[row >= 0]
        d = minimum_image(verts[np.roll(ring, -1)] - verts[ring], L)
        poly = verts[ring[0]] + np.concatenate([[[0.0, 0.0]], np.cumsum(d, axis=0)[:-1]])
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        for sx in (-1, 0, 1):
            for sy in (-1, 0, 1):
                shift = np.array([sx, sy]) * L
                if np.all(lo + shift < L) and np.all(hi + shift > 0):
                    polygons.append(poly + shift)
                    owner.append(i)
    return polygons, np.asarray(owner, dtype=np.int64)


def edge_segments(vertices, edges, box) -> np.ndarray:
    """Line segments ``(S, 2, 2)`` of the edges ``(E, 2)`` (vertex index pairs), each drawn by
    minimum image from its first (folded) vertex, and again shifted back by a box vector where
    its other end leaves the box."""
    L = np.asarray(box, dtype=np.float64)
    verts = np.mod(np.asarray(vertices, dtype=np.float64), L)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    a = verts[edges[:, 0]]
    d = minimum_image(verts[edges[:, 1]] - a, L)
    b = a + d
    shift = -L * np.floor(b / L)  # non-zero where the edge leaves the box: draw it again there
    out = np.any(shift != 0, axis=1)
    return np.concatenate([np.stack([a, b], axis=1),
                           np.stack([a[out] + shift[out], b[out] + shift[out]], axis=1)])


def draw_cells(ax, vertices, cells, box, values, t1_edges=None, **kw):
    """Draw the cells as filled polygons coloured by ``values`` (one per cell).

    Args:
        ax: a matplotlib Axes.
        vertices, cells, box: the tissue (see :func:`cell_polygons`).
        values: ``(N,)`` numbers mapped through ``cmap`` / ``norm`` in ``kw``.
        t1_edges: optional ``(E, 2)`` vertex pairs drawn as thick red lines (T1 sites: edges
            that are new since the previous frame, or shorter than the T1 threshold).
        **kw: passed to :class:`matplotlib.collections.PolyCollection` (``cmap``, ``norm``).

    Returns:
        The PolyCollection (for the colour bar).
    """
    from matplotlib.collections import LineCollection, PolyCollection

    polygons, owner = cell_polygons(vertices, cells, box)
    coll = PolyCollection(polygons, edgecolors="0.15", linewidths=0.3, **kw)
    coll.set_array(np.asarray(values)[owner])
    ax.add_collection(coll)
    if t1_edges is not None and len(t1_edges):
        ax.add_collection(LineCollection(edge_segments(vertices, t1_edges, box),
                                         colors="red", linewidths=1.6, zorder=3,
                                         label="T1 sites"))
    ax.set_xlim(0, box[0])
    ax.set_ylim(0, box[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return coll
