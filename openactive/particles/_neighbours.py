"""Verlet neighbour list with a skin, for the fused disk kernel (``forces.FusedDiskForce``).

The list holds, for every disk, the disks within ``r_list = r_c + skin`` (minimum image) when it
was built, in CSR form (``start``, ``neighbours``, each row sorted by index). It stays valid
while no disk has moved more than ``skin / 2`` since the build: two disks then approach by at
most ``skin``, so every pair closer than ``r_c`` is in the list. :meth:`VerletList.update`
checks that on every call and rebuilds when it fails. Displacements are measured with the
minimum image, so positions may be wrapped differently from call to call.

Building uses cells of side >= ``r_list`` (at least 3 per side), or all pairs in small boxes:
one scan of each disk's 9 cells (positions copied into cell order, so the candidates are
contiguous) into fixed-width rows, sorted, then compacted into the CSR list.
"""

from __future__ import annotations

import numba
import numpy as np

from openactive.jit import serial_and_threaded


def _scan_body(x, y, xs, ys, Lx, Ly, rl2, ncx, ncy, cell_start, members, small, rank, ranked,
               rows, count):  # pragma: no cover
    """One scan of the candidates of every disk: its neighbours within sqrt(rl2) (minimum
    image) into ``rows[i, :count[i]]``, sorted by index (``ranked``: by ``rank[j]``, the
    disks' indices before a re-ordering); ``count[i]`` is the true number even where it
    exceeds the width of ``rows`` (the caller then widens and scans again).

    The candidates are read from ``xs, ys`` = the positions in cell order (``members``), so the
    9 cells around a disk are 9 contiguous runs; the minimum image is one compare per axis
    (|dx| <= L for wrapped positions)."""
    n = x.shape[0]
    width = rows.shape[1]
    hx = 0.5 * Lx
    hy = 0.5 * Ly
    sx = ncx / Lx
    sy = ncy / Ly
    for i in numba.prange(n):
        m = 0
        xi = x[i]
        yi = y[i]
        if small:
            for j in range(n):
                if j != i and _dist2(x[j] - xi, y[j] - yi, Lx, Ly) < rl2:
                    if m < width:
                        rows[i, m] = j
                    m += 1
        else:
            cx = min(int(xi * sx), ncx - 1)
            cy = min(int(yi * sy), ncy - 1)
            for oy in range(-1, 2):
                ny = (cy + oy) % ncy
                for ox in range(-1, 2):
                    other = ny * ncx + (cx + ox) % ncx
                    for b in range(cell_start[other], cell_start[other + 1]):
                        dx = xs[b] - xi
                        dy = ys[b] - yi
                        if dx > hx:
                            dx -= Lx
                        elif dx < -hx:
                            dx += Lx
                        if dy > hy:
                            dy -= Ly
                        elif dy < -hy:
                            dy += Ly
                        if dx * dx + dy * dy < rl2:
                            j = members[b]
                            if j != i:
                                if m < width:
                                    rows[i, m] = j
                                m += 1
        count[i] = m
        if m <= width and ranked:  # insertion sort of the (short) row by rank
            for a in range(1, m):
                v = rows[i, a]
                kv = rank[v]
                q = a - 1
                while q >= 0 and rank[rows[i, q]] > kv:
                    rows[i, q + 1] = rows[i, q]
                    q -= 1
                rows[i, q + 1] = v
        elif m <= width:  # insertion sort of the (short) row
            for a in range(1, m):
                v = rows[i, a]
                q = a - 1
                while q >= 0 and rows[i, q] > v:
                    rows[i, q + 1] = rows[i, q]
                    q -= 1
                rows[i, q + 1] = v


def _compact_body(rows, start, neighbours):  # pragma: no cover - numba
    """Copy the sorted rows into the CSR list (``start`` = their cumulative lengths)."""
    for i in numba.prange(rows.shape[0]):
        a = start[i]
        for m in range(start[i + 1] - a):
            neighbours[a + m] = rows[i, m]


def _moved_body(x, y, x0, y0, Lx, Ly, limit2):  # pragma: no cover
    """How many disks moved more than sqrt(limit2) from (x0, y0) (minimum image)."""
    moved = 0
    for i in numba.prange(x.shape[0]):
        if _dist2(x[i] - x0[i], y[i] - y0[i], Lx, Ly) > limit2:
            moved += 1
    return moved


@numba.njit(cache=True)
def mark_dirty(changed, start, neighbours, dirty):  # pragma: no cover - numba
    """dirty[i] = 1 where disk i or one of its list neighbours changed cell (the list is
    symmetric, so each changed disk marks its own row and its neighbours' rows)."""
    dirty[:] = 0
    for j in range(changed.shape[0]):
        if changed[j] != 0:
            dirty[j] = 1
            for p in range(start[j], start[j + 1]):
                dirty[neighbours[p]] = 1


@numba.njit(cache=True, inline="always")
def _dist2(dx, dy, Lx, Ly):  # pragma: no cover - numba
    """Squared minimum-image distance of a separation of two wrapped positions (|dx| <= Lx,
    |dy| <= Ly): the same image as ``rint`` for every pair closer than half the box."""
    if dx > 0.5 * Lx:
        dx -= Lx
    elif dx < -0.5 * Lx:
        dx += Lx
    if dy > 0.5 * Ly:
        dy -= Ly
    elif dy < -0.5 * Ly:
        dy += Ly
    return dx * dx + dy * dy


@numba.njit(cache=True)
def _cell_members(x, y, Lx, Ly, ncx, ncy):  # pragma: no cover - numba
    """Counting sort of the disks by cell: (cell_start, members), members in index order."""
    n = x.shape[0]
    cell_of = np.empty(n, dtype=np.int64)
    cell_start = np.zeros(ncx * ncy + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int(x[i] * (ncx / Lx)), ncx - 1)
        cy = min(int(y[i] * (ncy / Ly)), ncy - 1)
        cell_of[i] = cy * ncx + cx
        cell_start[cell_of[i] + 1] += 1
    for c in range(ncx * ncy):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    members = np.empty(n, dtype=np.int64)
    for i in range(n):
        members[fill[cell_of[i]]] = i
        fill[cell_of[i]] += 1
    return cell_start, members


_NO_RANK = np.zeros(1, dtype=np.int64)  # the scan's rank argument when rows go by index
_kernels = {}
for _name, _body in (("scan", _scan_body), ("compact", _compact_body), ("moved", _moved_body)):
    for _parallel, _kernel in serial_and_threaded(_body).items():
        _kernels[_name, _parallel] = _kernel


class VerletList:
    """Neighbour list of ``n`` disks in an ``Lx x Ly`` periodic box, radius ``r_c + skin``.

    Args:
        n: number of disks. box: (Lx, Ly) [length].
        cutoff: the interaction range r_c [length]. skin: the list's margin [length], > 0.
        parallel: use the multi-threaded compilations.

    Attributes:
        start, neighbours: the CSR list (row i is ``neighbours[start[i]:start[i + 1]]``).
        order_*: one slot per list entry, for the force pass to keep each row in its
            summation order (``order_index``, ``order_key`` the cell offset, ``order_shift``
            the periodic image as a code 0..8; the first ``order_length[i]`` slots of row i),
            rewritten by the pass only for rows where a disk changed cell (threads never share
            a row).
        cell: (N,) each disk's cell of the summation-order grid at the last pass (-1: none).
        changed: (N,) uint8, whether that cell changed at the last pass; ``dirty``: (N,) uint8,
            the rows to reorder (:func:`mark_dirty`).
        ordered: False after a build, until a pass has ordered every row.
        builds: how many times the list was built (for tests and benchmarks).
        rank: None (rows sorted by index), or (N,) int64: the rows of the next builds are
            sorted by ``rank[j]`` instead (the numba route's disks re-ordered in space, each
            ranked by its index before the re-ordering, so every row keeps the order of the
            disks' own indices).

    Args (beyond the attributes'): cell_ordered: allocate the ``order_*`` slots and the
        per-disk ``order_length``, ``cell``, ``changed``, ``dirty`` (the pass of
        :func:`openactive.particles._kernels._pass_body` needs them; the numba route's row
        pass does not: False saves 6 bytes per list entry and 18 per disk).
    """

    def __init__(self, n: int, box: tuple[float, float], cutoff: float, skin: float,
                 parallel: bool = False, cell_ordered: bool = True) -> None:
        if not skin > 0:
            raise ValueError(f"skin must be > 0, got {skin!r}")
        self.n, self.box = int(n), (float(box[0]), float(box[1]))
        self.cutoff, self.skin = float(cutoff), float(skin)
        self.r_list = self.cutoff + self.skin
        if 2 * self.r_list > min(self.box):
            raise ValueError(f"the box {self.box} is smaller than twice the list radius "
                             f"{self.r_list} (cutoff + skin): use a smaller skin")
        self.parallel = bool(parallel)
        self.cell_ordered = bool(cell_ordered)
        self.rank: np.ndarray | None = None
        self.ncx = int(self.box[0] / self.r_list)
        self.ncy = int(self.box[1] / self.r_list)
        self.small = self.ncx < 3 or self.ncy < 3
        self.x0 = np.empty(self.n)
        self.y0 = np.empty(self.n)
        self.start = np.zeros(self.n + 1, dtype=np.int64)
        self.neighbours = np.empty(0, dtype=np.int64)
        # fixed-width rows of one scan: twice the mean count of a uniform fluid at phi <= 1
        # (D = 2) plus a margin; widened when a build finds a fuller row
        expected = np.pi * self.r_list ** 2 * self.n / (self.box[0] * self.box[1])
        self._rows = np.empty((self.n, min(self.n, int(2 * expected) + 8)), dtype=np.int32)
        self._grow(0)
        per_disk = self.n if self.cell_ordered else 0
        self.order_length = np.zeros(per_disk, dtype=np.int64)
        self.cell = np.full(per_disk, -1, dtype=np.int64)
        self.changed = np.ones(per_disk, dtype=np.uint8)
        self.dirty = np.ones(per_disk, dtype=np.uint8)
        self.ordered = False
        self.builds = 0
        self._valid = False

    def _grow(self, size: int) -> None:
        """(Re)allocate the list and its per-entry ordering slots (see the class docstring)."""
        self.neighbours = np.empty(size, dtype=np.int32)
        slots = size if self.cell_ordered else 0
        self.order_index = np.empty(slots, dtype=np.int32)
        self.order_key = np.empty(slots, dtype=np.int8)
        self.order_shift = np.empty(slots, dtype=np.int8)

    def update(self, x: np.ndarray, y: np.ndarray) -> bool:
        """Rebuild the list if some disk at wrapped ``(x, y)`` moved more than skin/2 since the
        last build (or there was none). Returns whether it rebuilt."""
        if not self.stale(x, y):
            return False
        self.build(x, y)
        return True

    def stale(self, x: np.ndarray, y: np.ndarray) -> bool:
        """Whether the list must be rebuilt for wrapped ``(x, y)`` (:meth:`update`'s test)."""
        Lx, Ly = self.box
        return not (self._valid and _kernels["moved", self.parallel](
            x, y, self.x0, self.y0, Lx, Ly, 0.25 * self.skin * self.skin) == 0)

    def cell_order(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(N,) int64: the disks at wrapped ``(x, y)`` in the order of the list's cells (row
        by row; by index within a cell), the identity in boxes too small for cells."""
        if self.small:
            return np.arange(self.n, dtype=np.int64)
        return _cell_members(x, y, *self.box, self.ncx, self.ncy)[1]

    def build(self, x: np.ndarray, y: np.ndarray) -> None:
        """Build the list at wrapped positions ``(x, y)`` (each in [0, L])."""
        Lx, Ly = self.box
        rl2 = self.r_list * self.r_list
        ncx, ncy = (1, 1) if self.small else (self.ncx, self.ncy)
        cell_start, members = _cell_members(x, y, Lx, Ly, ncx, ncy)
        xs, ys = x[members], y[members]
        count = np.empty(self.n, dtype=np.int64)
        ranked = self.rank is not None
        rank = self.rank if ranked else _NO_RANK
        while True:
            _kernels["scan", self.parallel](x, y, xs, ys, Lx, Ly, rl2, ncx, ncy, cell_start,
                                            members, self.small, rank, ranked, self._rows,
                                            count)
            widest = int(count.max()) if self.n else 0
            if widest <= self._rows.shape[1]:
                break
            self._rows = np.empty((self.n, widest + 8), dtype=np.int32)  # rare: scan again
        self.start[0] = 0
        np.cumsum(count, out=self.start[1:])
        total = int(self.start[-1])
        if self.neighbours.shape[0] < total:  # grow with room, so rebuilds rarely allocate
            self._grow(int(total * 1.25) + 16)
        _kernels["compact", self.parallel](self._rows, self.start, self.neighbours)
        self.x0[:] = x
        self.y0[:] = y
        self.builds += 1
        self._valid = True
        self.ordered = False
