"""A tissue run as VTK polygon meshes for ParaView: one ``.vtu`` per frame and a ``.pvd`` time
series, each cell a polygon with its area, perimeter, shape index, |psi_6|, arg psi_6 and
number of sides (meshio writes them).

Each cell is drawn once, unwrapped from its first vertex's folded position (every edge the
minimum-image vector, as :meth:`openactive.vertex.mesh.Mesh.polygon` does), so a cell on a box
edge pokes out of the box instead of being cut. psi_6 is the cells' local hexatic order over
their centroids' Voronoi neighbours (science §4), z the number of sides. Time is the run's
simulated time [time]; lengths are in sqrt(A0).
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from openactive.analysis import hexatic
from openactive.atomic import atomic_path, atomic_write_text
from openactive.crystal import minimum_image
from openactive.errors import SimulationError
from openactive.trajectory.reader import Trajectory

#: The cell data of every exported frame.
CELL_DATA = ("area", "perimeter", "shape_index", "psi6_abs", "psi6_arg", "sides")
SERIES = "tissue.pvd"


def cell_rings(vertices: np.ndarray, cells: np.ndarray, box: tuple[float, float]
               ) -> list[np.ndarray]:
    """Each cell's anticlockwise polygon ``(n, 2)``, unwrapped from its first vertex."""
    L = np.asarray(box, dtype=np.float64)
    verts = np.mod(np.asarray(vertices, dtype=np.float64), L)
    rings = []
    for row in np.asarray(cells):
        ring = row[row >= 0]
        d = minimum_image(verts[np.roll(ring, -1)] - verts[ring], L)
        rings.append(verts[ring[0]] + np.concatenate([[[0.0, 0.0]], np.cumsum(d, 0)[:-1]]))
    return rings


def polygon_area_perimeter(ring: np.ndarray) -> tuple[float, float]:
    """Shoelace area [length^2] and perimeter [length] of a closed ring ``(n, 2)``."""
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return area, float(np.sum(np.hypot(*(np.roll(ring, -1, 0) - ring).T)))


def export_vtk(directory: str | Path, out: str | Path | None = None,
               frames: list[int] | None = None) -> Path:
    """Write ``out/NNNNNN.vtu`` for the frames of a tissue run and ``out/tissue.pvd``
    (default ``out``: ``DIR/vtk``); returns the ``.pvd`` path. ``frames``: indices (default
    every frame). A run of another model is refused."""
    import meshio

    traj = Trajectory.open(directory)
    if traj.vertices is None or traj.cells is None:
        raise SimulationError(f"{str(directory)!r} is a {traj.model or 'non-tissue'} run: VTK "
                              "polygon export is for tissues (jtvm, spvm), whose frames hold "
                              "vertices and cells")
    target = Path(out) if out is not None else Path(directory) / "vtk"
    target.mkdir(parents=True, exist_ok=True)
    picks = range(len(traj)) if frames is None else [int(k) % len(traj) for k in frames]
    entries = []
    for k in picks:
        name = f"{int(traj.steps[k]):012d}.vtu"
        with atomic_path(target / name) as tmp:
            meshio.write(str(tmp), frame_mesh(traj, k, meshio), file_format="vtu")
        entries.append((float(traj.times[k]), name))
    datasets = "\n".join(f'    <DataSet timestep="{t!r}" part="0" file={quoteattr(n)}/>'
                         for t, n in entries)
    atomic_write_text(target / SERIES, '<?xml version="1.0"?>\n<VTKFile type="Collection" '
                      'version="0.1">\n  <Collection>\n' + datasets + "\n  </Collection>\n"
                      "</VTKFile>\n")
    return target / SERIES


def frame_mesh(traj: Trajectory, k: int, meshio) -> object:  # noqa: ANN001 - the module
    """The ``meshio.Mesh`` of frame ``k``: one polygon block per number of sides, the cell
    data in the blocks' order, and ``cell`` (the cell's index) to map them back."""
    rings = cell_rings(traj.vertices[k], traj.cells[k], traj.box)
    psi6, _ = hexatic(traj.positions[k], traj.box)
    sides = np.array([len(r) for r in rings])
    points, blocks, data = [], [], {name: [] for name in (*CELL_DATA, "cell")}
    start = 0
    for n in np.unique(sides):
        members = np.flatnonzero(sides == n)
        conn = []
        for i in members:
            points.append(rings[i])
            conn.append(np.arange(start, start + n))
            start += n
            area, perim = polygon_area_perimeter(rings[i])
            values = (area, perim, perim / np.sqrt(area), abs(psi6[i]), np.angle(psi6[i]), n,
                      i)
            for name, v in zip((*CELL_DATA, "cell"), values, strict=True):
                data[name].append(v)
        blocks.append(("polygon", np.array(conn, dtype=np.int64)))
    xyz = np.zeros((start, 3))
    xyz[:, :2] = np.concatenate(points)
    split = np.cumsum([len(b[1]) for b in blocks])[:-1]
    cell_data = {name: np.split(np.asarray(v, dtype=np.float64 if name not in ("sides", "cell")
                                           else np.int64), split) for name, v in data.items()}
    return meshio.Mesh(xyz, blocks, cell_data=cell_data)
