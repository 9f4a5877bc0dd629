"""Periodic polygonal tiling of the vertex model (science §2): arrays, builder, geometry, checks.

A :class:`Mesh` stores vertices, edges and cells in flat integer arrays that the Numba kernels
of the vertex model use directly (layout in :mod:`openactive.vertex._geometry`). Every
vertex is 3-fold; cells are anticlockwise polygons of 3 to :data:`MAX_SIDES` vertices.

Cell numbering of the hexagonal tiling (the same as
:func:`openactive.crystal.triangular_lattice`): cell ``i = row * n_x + col`` is the
regular hexagon of area A0 centred at ``((col + (row % 2)/2 + 1/4) a, (row + 1/2) a sqrt(3)/2)``,
``a = sqrt(2/sqrt(3)) sqrt(A0)``, in the box ``Lx = n_x a``, ``Ly = n_y a sqrt(3)/2``
(``Lx Ly = N A0``). The vertices of cell ``i`` are ``2 i`` (at 30 degrees from its centre) and
``2 i + 1`` (at 90 degrees); each edge has one even and one odd end.
"""

from __future__ import annotations

import numpy as np

from openactive.crystal import minimum_image
from openactive.errors import SimulationError
from openactive.vertex import _checks as C
from openactive.vertex import _geometry as G

MAX_SIDES = G.MAX_SIDES


def lattice_spacing(A0: float = 1.0) -> float:
    """Spacing a [length] of the triangular lattice of hexagon centres: a^2 sqrt(3)/2 = A0."""
    return float(np.sqrt(2.0 / np.sqrt(3.0) * A0))


def hexagonal_box(n_x: int, n_y: int, A0: float = 1.0) -> tuple[float, float]:
    """The box ``(Lx, Ly) = (n_x a, n_y a sqrt(3)/2)`` [length] of the hexagonal tiling of
    ``n_x`` x ``n_y`` cells of area ``A0`` (``Lx Ly = N A0``)."""
    a = lattice_spacing(A0)
    return float(n_x * a), float(n_y * a * np.sqrt(3.0) / 2.0)


def _build_edges(vnbr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edge list ``(E, 2)`` and ``vedge (V, 3)`` from the neighbour table (edge v-n, v < n)."""
    V = vnbr.shape[0]
    edge_of: dict[tuple[int, int], int] = {}
    edges = []
    vedge = np.empty((V, 3), dtype=np.int64)
    for v in range(V):
        for j in range(3):
            n = int(vnbr[v, j])
            key = (min(v, n), max(v, n))
            if key not in edge_of:
                edge_of[key] = len(edges)
                edges.append(key)
            vedge[v, j] = edge_of[key]
    return np.array(edges, dtype=np.int64).reshape(-1, 2), vedge


class Mesh:
    """A periodic tiling: vertex positions and topology arrays.

    Args:
        positions: ``(V, 2) numpy.ndarray`` vertex positions [length]; folded into the box
            (a copy).
        vertex_neighbours: ``(V, 3)`` neighbours of each vertex, anticlockwise.
        vertex_cells: ``(V, 3)``; entry j is the cell between neighbours j and j + 1.
        vertex_edges: ``(V, 3)``; entry j is the edge to neighbour j.
        cell_vertices: ``(N, MAX_SIDES)`` anticlockwise vertices of each cell, padded with -1.
        cell_sides: ``(N,)`` number of vertices of each cell.
        edge_vertices: ``(E, 2)`` the ends of each edge.
        box: ``(Lx, Ly)`` [length].

    The topology arrays are used as given (not copied if already int64 and C-ordered) and are
    modified in place by dynamics and T1 transitions.
    """

    def __init__(
        self,
        positions: np.ndarray,
        vertex_neighbours: np.ndarray,
        vertex_cells: np.ndarray,
        vertex_edges: np.ndarray,
        cell_vertices: np.ndarray,
        cell_sides: np.ndarray,
        edge_vertices: np.ndarray,
        box: tuple[float, float],
    ) -> None:
        L = np.array([float(box[0]), float(box[1])])
        if not np.all(np.isfinite(L) & (L > 0)):
            raise ValueError(f"Mesh: box must be two finite lengths > 0, got {box!r}")
        positions = np.asarray(positions, dtype=np.float64)
        if positions.ndim != 2 or positions.shape[1] != 2:
            raise ValueError(f"Mesh: positions must have shape (V, 2), got {positions.shape}")
        folded = np.mod(positions, L)
        self.positions = np.ascontiguousarray(np.where(folded >= L, folded - L, folded))
        self.vertex_neighbours = np.ascontiguousarray(vertex_neighbours, dtype=np.int64)
        self.vertex_cells = np.ascontiguousarray(vertex_cells, dtype=np.int64)
        self.vertex_edges = np.ascontiguousarray(vertex_edges, dtype=np.int64)
        self.cell_vertices = np.ascontiguousarray(cell_vertices, dtype=np.int64)
        self.cell_sides = np.ascontiguousarray(cell_sides, dtype=np.int64)
        self.edge_vertices = np.ascontiguousarray(edge_vertices, dtype=np.int64)
        self.box = (float(box[0]), float(box[1]))
        V, N, E = len(self.positions), len(self.cell_sides), len(self.edge_vertices)
        shapes = {
            "positions": (self.positions.shape, (V, 2)),
            "vertex_neighbours": (self.vertex_neighbours.shape, (V, 3)),
            "vertex_cells": (self.vertex_cells.shape, (V, 3)),
            "vertex_edges": (self.vertex_edges.shape, (V, 3)),
            "cell_vertices": (self.cell_vertices.shape, (N, MAX_SIDES)),
            "edge_vertices": (self.edge_vertices.shape, (E, 2)),
        }
        for name, (got, want) in shapes.items():
            if got != want:
                raise ValueError(f"Mesh: {name} must have shape {want}, got {got}")

    # ------------------------------------------------------------------ construction
    @classmethod
    def hexagonal(cls, n_x: int, n_y: int, A0: float = 1.0) -> Mesh:
        """Regular hexagonal tiling of ``n_x`` x ``n_y`` cells of area ``A0`` (n_y even).

        Args:
            n_x: cells per row, >= 3.
            n_y: rows, even and >= 4 (so that no two cells share more than one edge).
            A0: cell area [length^2], > 0.

        Returns:
            The tiling; cell centroids equal ``triangular_lattice(n_x, n_y, a)``.
        """
        if isinstance(n_x, bool) or not isinstance(n_x, (int, np.integer)) or n_x < 3:
            raise ValueError(f"Mesh.hexagonal: n_x must be an integer >= 3, got {n_x!r}")
        if (isinstance(n_y, bool) or not isinstance(n_y, (int, np.integer)) or n_y < 4
                or n_y % 2):
            raise ValueError(f"Mesh.hexagonal: n_y must be an even integer >= 4, got {n_y!r}")
        if not (np.isfinite(A0) and A0 > 0):
            raise ValueError(f"Mesh.hexagonal: A0 must be a finite number > 0, got {A0!r}")
        n_x, n_y = int(n_x), int(n_y)
        a = lattice_spacing(A0)
        Lx, Ly = hexagonal_box(n_x, n_y, A0)
        N = n_x * n_y

        def cell(row: int, col: int, drow: int, dhalf: int) -> int:
            r2 = (row + drow) % n_y
            h2 = 2 * col + row % 2 + dhalf  # x in units of a/2
            return r2 * n_x + ((h2 - r2 % 2) // 2) % n_x

        # neighbour cells: e1 = (0, +2), e2 = (+1, +1), e3 = e2 - e1 = (+1, -1) in (row, half)
        rows, cols = np.divmod(np.arange(N), n_x)
        centres = np.column_stack([
            (cols + 0.5 * (rows % 2) + 0.25) * a,
            (rows + 0.5) * a * np.sqrt(3.0) / 2.0,
        ])
        V = 2 * N
        pos = np.empty((V, 2))
        pos[0::2] = centres + np.array([a / 2.0, a / (2.0 * np.sqrt(3.0))])  # U(c), 30 deg
        pos[1::2] = centres + np.array([0.0, a / np.sqrt(3.0)])  # D(c), 90 deg
        pos = np.mod(pos, [Lx, Ly])
        vnbr = np.empty((V, 3), dtype=np.int64)
        vcell = np.empty((V, 3), dtype=np.int64)
        cverts = np.full((N, MAX_SIDES), -1, dtype=np.int64)
        for c in range(N):
            r, q = int(rows[c]), int(cols[c])
            c_e1 = cell(r, q, 0, 2)
            c_e2 = cell(r, q, 1, 1)
            c_e3 = cell(r, q, 1, -1)
            c_me1 = cell(r, q, 0, -2)
            c_me2 = cell(r, q, -1, -1)
            c_e1me2 = cell(r, q, -1, 1)
            U, D = 2 * c, 2 * c + 1
            # U(c): neighbours at 30, 150, 270 degrees; cells between them
            vnbr[U] = (2 * c_e1 + 1, D, 2 * c_e1me2 + 1)
            vcell[U] = (c_e2, c, c_e1)
            # D(c): neighbours at 90, 210, 330 degrees
            vnbr[D] = (2 * c_e3, 2 * c_me1, U)
            vcell[D] = (c_e3, c, c_e2)
            cverts[c, :6] = (U, D, 2 * c_me1, 2 * c_me2 + 1, 2 * c_me2, 2 * c_e1me2 + 1)
        edges, vedge = _build_edges(vnbr)
        return cls(pos, vnbr, vcell, vedge, cverts, np.full(N, 6, dtype=np.int64), edges,
                   (Lx, Ly))

    @classmethod
    def from_cells(cls, positions: np.ndarray, cells: np.ndarray,
                   box: tuple[float, float]) -> Mesh:
        """The tiling whose cells are ``cells``: the topology tables rebuilt from the cells'
        vertex lists, as the frames store them (a start from a frame written before).

        At vertex ``v`` of cell ``c`` (anticlockwise ``... p, v, n ...``), ``c`` lies between
        the neighbours ``n`` and ``p`` going anticlockwise; chaining the three cells of ``v``
        gives its neighbours and cells in order. Edges are numbered by sorted ends.

        Args:
            positions: ``(V, 2)`` vertex positions [length].
            cells: ``(N, W)`` anticlockwise vertex indices per cell, padded with -1 at the end
                (``W`` <= :data:`MAX_SIDES`, or more columns that are all padding).
            box: ``(Lx, Ly)`` [length].

        Raises:
            ValueError: the cells are not the cells of a 3-fold tiling of these vertices
                (naming the first bad cell or vertex). The geometry is not checked here: call
                :meth:`check`.
        """
        pos = np.asarray(positions, dtype=np.float64)
        cells = np.asarray(cells)
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise ValueError(f"Mesh.from_cells: positions must have shape (V, 2), got "
                             f"{pos.shape}")
        if cells.ndim != 2 or cells.shape[0] == 0 or not np.issubdtype(cells.dtype, np.integer):
            raise ValueError(f"Mesh.from_cells: cells must be an (N, W) integer array, got "
                             f"{cells.dtype} of shape {cells.shape}")
        cells = cells.astype(np.int64)
        V, (N, W) = pos.shape[0], cells.shape
        valid = cells >= 0
        sides = valid.sum(axis=1)
        bad = np.flatnonzero((sides < 3) | (sides > MAX_SIDES)
                             | np.any(valid[:, 1:] & ~valid[:, :-1], axis=1)
                             | np.any(cells >= V, axis=1) | np.any(cells < -1, axis=1))
        if bad.size:
            c = int(bad[0])
            raise ValueError(f"Mesh.from_cells: cell {c} lists {cells[c, :sides[c]].tolist()} "
                             f"(3..{MAX_SIDES} vertices of 0..{V - 1}, then -1 padding)")
        col = np.arange(W)[None, :]
        nxt = np.take_along_axis(cells, (col + 1) % sides[:, None], axis=1)[valid]
        prv = np.take_along_axis(cells, (col - 1) % sides[:, None], axis=1)[valid]
        vert, cell = cells[valid], np.nonzero(valid)[0]
        count = np.bincount(vert, minlength=V)
        if np.any(count != 3):
            v = int(np.flatnonzero(count != 3)[0])
            raise ValueError(f"Mesh.from_cells: vertex {v} is a corner of {int(count[v])} "
                             "cells (every vertex of a tiling is 3-fold)")
        rows = np.argsort(vert, kind="stable").reshape(V, 3)
        n3, c3, p3 = nxt[rows], cell[rows], prv[rows]
        second = np.where(n3[:, 1] == p3[:, 0], 1, 2)
        order = np.column_stack([np.zeros(V, dtype=np.int64), second, 3 - second])
        n3, c3, p3 = (np.take_along_axis(a, order, axis=1) for a in (n3, c3, p3))
        broken = np.flatnonzero(np.any(n3 != np.roll(p3, 1, axis=1), axis=1))
        if broken.size:
            v = int(broken[0])
            raise ValueError(f"Mesh.from_cells: the cells {c3[v].tolist()} of vertex {v} do "
                             "not close around it (their vertex lists disagree)")
        ends = np.sort(np.column_stack([np.repeat(np.arange(V), 3), n3.ravel()]), axis=1)
        edges, vedge = np.unique(ends, axis=0, return_inverse=True)
        cverts = np.full((N, MAX_SIDES), -1, dtype=np.int64)
        cverts[:, :min(W, MAX_SIDES)] = cells[:, :MAX_SIDES]
        return cls(pos, n3, c3, vedge.reshape(V, 3), cverts, sides, edges, box)

    def copy(self) -> Mesh:
        """A deep copy."""
        return Mesh(self.positions.copy(), self.vertex_neighbours.copy(),
                    self.vertex_cells.copy(), self.vertex_edges.copy(),
                    self.cell_vertices.copy(), self.cell_sides.copy(),
                    self.edge_vertices.copy(), self.box)

    # ------------------------------------------------------------------ sizes
    @property
    def n_cells(self) -> int:
        """Number of cells N."""
        return int(self.cell_sides.shape[0])

    @property
    def n_vertices(self) -> int:
        """Number of vertices V (= 2N)."""
        return int(self.positions.shape[0])

    @property
    def n_edges(self) -> int:
        """Number of edges E (= 3N)."""
        return int(self.edge_vertices.shape[0])

    # ------------------------------------------------------------------ geometry
    def geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Areas ``(N,)`` [length^2], perimeters ``(N,)`` [length], raw centroids ``(N, 2)``.

        The area is the shoelace formula, the centroid the area centroid of science §2,
        ``r_i = (1/(6 A_i)) sum_mu (r_mu + r_mu+1)(x_mu y_mu+1 - x_mu+1 y_mu)``, in the
        periodic image of the cell's first vertex (not unwrapped over time; see
        :meth:`openactive.vertex.engine.VertexEngine.centroids`).
        """
        A, P, C, _ = G.geometry(self.positions, self.cell_vertices, self.cell_sides, *self.box)
        return A, P, C

    def areas(self) -> np.ndarray:
        """Cell areas ``(N,)`` [length^2] (shoelace)."""
        return self.geometry()[0]

    def perimeters(self) -> np.ndarray:
        """Cell perimeters ``(N,)`` [length]."""
        return self.geometry()[1]

    def edge_lengths(self) -> np.ndarray:
        """Edge lengths ``(E,)`` [length] (minimum image)."""
        d = minimum_image(self.positions[self.edge_vertices[:, 1]]
                          - self.positions[self.edge_vertices[:, 0]], self.box)
        return np.hypot(d[:, 0], d[:, 1])

    def polygon(self, i: int) -> np.ndarray:
        """Unwrapped anticlockwise polygon of cell ``i``, ``(n, 2)``, starting at its first
        vertex's folded position."""
        n = int(self.cell_sides[i])
        verts = self.cell_vertices[i, :n]
        d = minimum_image(self.positions[np.roll(verts, -1)] - self.positions[verts], self.box)
        return self.positions[verts[0]] + np.concatenate([[[0.0, 0.0]], np.cumsum(d, 0)[:-1]])

    # ------------------------------------------------------------------ validation
    def check(self, context: str = "") -> None:
        """Raise :class:`SimulationError` unless the tiling is valid.

        Valid means: finite positions; every vertex 3-fold with reciprocal neighbours, edges and
        cells; every cell a simple anticlockwise polygon of 3..MAX_SIDES distinct vertices with
        positive area; no edge longer than 0.45 min(Lx, Ly) (minimum-image ambiguity); total
        area equal to Lx Ly (relative 1e-8).

        Args:
            context: text put in front of the message (e.g. the step number).
        """
        code, index, value = C.check_mesh(self.positions, self.vertex_neighbours,
                                          self.vertex_cells, self.vertex_edges,
                                          self.cell_vertices, self.cell_sides,
                                          self.edge_vertices, *self.box)
        if code != C.CHECK_OK:
            raise SimulationError((context + ": " if context else "")
                                  + describe_check(code, index, value, self.box))


def describe_check(code: int, index: int, value: float, box: tuple[float, float]) -> str:
    """Human-readable text for a :func:`openactive.vertex._checks.check_mesh` result."""
    Lx, Ly = box
    texts = {
        C.CHECK_NONFINITE: f"vertex {index} has a non-finite position (NaN/inf: the run blew up)",
        C.CHECK_VERTEX_NEIGHBOUR: f"vertex {index} has an invalid or repeated neighbour "
        f"{int(value)} (it must be 3-fold with three distinct neighbours)",
        C.CHECK_NOT_RECIPROCAL: f"vertex {index} lists neighbour {int(value)}, which does not "
        "list it back",
        C.CHECK_VERTEX_EDGE: f"vertex {index} lists edge {int(value)}, whose ends do not match",
        C.CHECK_SIDES: f"cell {index} has {int(value)} sides (allowed 3..{MAX_SIDES})",
        C.CHECK_CELL_VERTEX: f"cell {index} lists an invalid or repeated vertex {int(value)}, "
        "or one that does not list the cell",
        C.CHECK_VERTEX_CELL: f"vertex {index} and cell {int(value)} disagree on the cell's "
        "vertex order",
        C.CHECK_NOT_CLOSED: f"the polygon of cell {index} does not close (gap {value:.3g}): an "
        "edge is longer than half the box",
        C.CHECK_AREA: f"cell {index} has non-positive area {value:.6g} (inverted or clockwise)",
        C.CHECK_SELF_INTERSECTING: f"cell {index} is self-intersecting (edge {int(value)} "
        "crosses another edge)",
        C.CHECK_TOTAL_AREA: f"the cell areas add up to {value:.12g}, not the box area "
        f"{Lx * Ly:.12g}",
        C.CHECK_EDGE_TOO_LONG: f"an edge of vertex {index} has length {value:.4g} > "
        f"0.45 min(Lx, Ly) = {0.45 * min(Lx, Ly):.4g} (box too small for the minimum image)",
        C.CHECK_COUNTS: f"the counts of vertices, edges and cell sides are inconsistent "
        f"({value:g})",
    }
    return "invalid vertex mesh: " + texts.get(int(code), f"unknown check code {code}")
