"""A movie of a run coloured by arg psi_6 (as in the study's supplementary videos): disks, or
for tissues each cell's polygon with the T1 sites of each frame highlighted.

GIF through Pillow (always available with matplotlib); MP4 through ffmpeg when it is on PATH.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from openactive.atomic import atomic_path
from openactive.figures._common import DRAWING, disk_diameter, new_figure
from openactive.figures.snapshots import PHASE_CMAP, _disks
from openactive.figures.tissue import draw_cells


def write_movie(path, positions, box, psi6, times=None, fps: int = 10, D=None, dpi: int = 80,
                vertices=None, cells=None, t1_edges=None):
    """Write an animation of frames coloured by arg psi_6,i.

    Args:
        path: output file, ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg on PATH).
        positions: ``(F, N, 2)`` positions [length] of the frames to show.
        box: ``(Lx, Ly)`` [length].
        psi6: ``(F, N)`` complex psi_6,i of the same frames.
        times: optional ``(F,)`` times [time] for the titles.
        fps: frames per second, default 10.
        D: disk diameter [length] (default: the mean distance sqrt(Lx Ly / N)).
        dpi: resolution, default 80.
        vertices: ``(F, V, 2)`` vertex positions [length] of a tissue; with ``cells`` the
            frames show each cell's polygon instead of disks.
        cells: ``(F, N, MAX_SIDES)`` vertex lists of the cells (they change with T1s).
        t1_edges: optional list of ``F`` arrays ``(E_k, 2)``: the vertex pairs to highlight in
            frame k (T1 sites, e.g. the edges new since the previous frame).

    Returns:
        The written ``Path``.
    """
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    path = Path(path)
    positions = np.asarray(positions, dtype=np.float64)
    psi6 = np.asarray(psi6)
    if positions.ndim != 3 or psi6.shape != positions.shape[:2]:
        raise ValueError(
            f"need positions (F, N, 2) and psi6 (F, N), got {positions.shape} and {psi6.shape}"
        )
    suffix = path.suffix.lower()
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise RuntimeError("writing .mp4 needs ffmpeg on PATH; write a .gif instead")
        writer = FFMpegWriter(fps=fps)
    elif suffix == ".gif":
        writer = PillowWriter(fps=fps)
    else:
        raise ValueError(f"movie format must be .gif or .mp4, got {path.name!r}")
    tissue = vertices is not None and cells is not None
    if tissue and (len(vertices) != positions.shape[0] or len(cells) != positions.shape[0]):
        raise ValueError(f"need vertices and cells for each of the {positions.shape[0]} frames, "
                         f"got {len(vertices)} and {len(cells)}")
    fig, (ax,) = new_figure(1, figsize=(5.0 * box[0] / box[1] + 1.0, 5.0))
    L = np.asarray(box, dtype=np.float64)
    if tissue:
        def draw(k):
            for c in list(ax.collections):
                c.remove()
            edges = None if t1_edges is None else t1_edges[k]
            coll = draw_cells(ax, vertices[k], cells[k], box, np.angle(psi6[k]),
                              t1_edges=edges, cmap=PHASE_CMAP)
            coll.set_clim(-np.pi, np.pi)
            return coll
        coll = draw(0)
    else:
        D = disk_diameter(positions[0], box) if D is None else D
        coll = _disks(ax, positions[0], box, np.angle(psi6[0]), D, cmap=PHASE_CMAP)
        coll.set_clim(-np.pi, np.pi)
    fig.colorbar(coll, ax=ax, shrink=0.8, label=r"arg $\psi_{6,i}$")

    def update(k):
        if tissue:
            artists = (draw(k),)
        else:
            coll.set_offsets(np.mod(positions[k], L))
            coll.set_array(np.angle(psi6[k]))
            artists = (coll,)
        if times is not None:
            ax.set_title(f"t = {float(times[k]):.6g}")
        return artists

    anim = FuncAnimation(fig, update, frames=positions.shape[0], blit=False)
    with atomic_path(path) as tmp:
        named = tmp.with_suffix(path.suffix)  # the writers pick the format from the suffix
        try:
            with DRAWING:  # matplotlib's text layout is not thread-safe
                anim.save(str(named), writer=writer, dpi=dpi)
            named.replace(tmp)
        finally:
            named.unlink(missing_ok=True)
    return path
