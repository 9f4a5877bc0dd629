"""Snapshots of one frame coloured by arg psi_6, arg psi_q0 (cyclic colour map), by the
coordination z_i (science §4) or by how far a particle's nearest lattice site is from its own:
disks for particle models, each cell's polygon for tissues (give ``tissue=(vertices,
cells)``, and T1 sites as ``t1_edges``). Figures take arrays and never compute physics."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import (
    NO_LABELS,
    Labels,
    axes_or_new,
    disk_diameter,
    new_figure,
    save,
)
from openactive.figures.tissue import draw_cells

PHASE_CMAP = "twilight"  # perceptually uniform and cyclic: arg = -pi and +pi look the same


def _disks(ax, positions, box, colours, D, **kw):
    from matplotlib.collections import EllipseCollection

    wrapped = np.mod(np.asarray(positions, dtype=np.float64), np.asarray(box, dtype=np.float64))
    D = disk_diameter(wrapped, box) if D is None else float(D)
    coll = EllipseCollection(
        widths=D,
        heights=D,
        angles=0.0,
        units="xy",
        offsets=wrapped,
        offset_transform=ax.transData,
        linewidths=0,
        **kw,
    )
    coll.set_array(np.asarray(colours))
    ax.add_collection(coll)
    ax.set_xlim(0, box[0])
    ax.set_ylim(0, box[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return coll


def _draw(ax, positions, box, colours, D, tissue=None, t1_edges=None, **kw):
    """Disks at ``positions``, or the cells of ``tissue = (vertices, cells)``."""
    if tissue is None:
        return _disks(ax, positions, box, colours, D, **kw)
    vertices, cells = tissue
    return draw_cells(ax, vertices, cells, box, colours, t1_edges=t1_edges, **kw)


def plot_phase(positions, box, psi, ax=None, title=None, D=None, cmap=PHASE_CMAP,
               tissue=None, t1_edges=None):
    """Disks coloured by ``arg psi`` in [-pi, pi] on a cyclic colour map.

    Args:
        positions: ``(N, 2)`` [length] (wrapped for display).
        box: ``(Lx, Ly)`` [length].
        psi: ``(N,)`` complex local order parameter (psi_6,i or psi_q0,i).
        ax: Axes to draw on (default: a new figure).
        title: Axes title.
        D: disk diameter [length] (default: the mean distance sqrt(Lx Ly / N)).
        cmap: a cyclic colour map, default ``"twilight"`` (``"hsv"`` is the other common one).
        tissue: ``(vertices (V, 2), cells (N, MAX_SIDES))`` to draw each cell as its polygon
            (vertex models) instead of disks at ``positions``.
        t1_edges: ``(E, 2)`` vertex pairs to highlight (T1 sites), with ``tissue``.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    coll = _draw(ax, positions, box, np.angle(np.asarray(psi)), D, tissue, t1_edges, cmap=cmap)
    coll.set_clim(-np.pi, np.pi)
    bar = fig.colorbar(coll, ax=ax, shrink=0.8, ticks=[-np.pi, 0, np.pi])
    bar.ax.set_yticklabels([r"$-\pi$", "0", r"$\pi$"])
    if title:
        ax.set_title(title)
    return ax


def plot_coordination(positions, box, z, ax=None, title=r"coordination $z_i$", D=None,
                      tissue=None, t1_edges=None):
    """Disks (or cells, see :func:`plot_phase`) coloured by the coordination number z_i
    (<= 4, 5, 6, 7, >= 8; for a cell, its number of neighbours).

    Returns:
        The Axes.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    fig, ax = axes_or_new(ax)
    cmap = ListedColormap(["#4b0082", "#d62728", "#e8e8e8", "#1f77b4", "#2ca02c"])
    norm = BoundaryNorm([-0.5, 4.5, 5.5, 6.5, 7.5, 100.5], cmap.N)
    coll = _draw(ax, positions, box, np.asarray(z), D, tissue, t1_edges, cmap=cmap, norm=norm)
    bar = fig.colorbar(coll, ax=ax, shrink=0.8, ticks=[2.0, 5.0, 6.0, 7.0, 54.0])
    bar.ax.set_yticklabels([r"$\leq 4$", "5", "6", "7", r"$\geq 8$"])
    if title:
        ax.set_title(title)
    return ax


#: Bin edges of :func:`plot_site_changes`, in lattice spacings, and their labels.
SITE_CHANGE_BINS = (0.0, 0.5, 1.5, 3.0, np.inf)
SITE_CHANGE_LABELS = ("own site", "next site", "2-3 a", "> 3 a")


def plot_site_changes(positions, box, distance, ax=None, title="site changed", D=None,
                      tissue=None, t1_edges=None):
    """Disks (or cells, see :func:`plot_phase`) coloured by how far their nearest lattice
    site is from their own, in lattice spacings ``distance = |R_i| / a`` (0: own site; see
    :func:`openactive.analysis.nearest_site_displacements`), binned by
    :data:`SITE_CHANGE_BINS`.

    Returns:
        The Axes.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    fig, ax = axes_or_new(ax)
    cmap = ListedColormap(["#e8e8e8", "#ff7f0e", "#d62728", "#4b0082"])
    edges = np.asarray(SITE_CHANGE_BINS, dtype=np.float64)
    finite = np.append(edges[:-1], 1e9)  # BoundaryNorm needs finite edges
    norm = BoundaryNorm(finite, cmap.N)
    coll = _draw(ax, positions, box, np.asarray(distance, dtype=np.float64), D, tissue,
                 t1_edges, cmap=cmap, norm=norm)
    centres = [0.25, 1.0, 2.25, 5.0]
    bar = fig.colorbar(coll, ax=ax, shrink=0.8, ticks=centres)
    bar.ax.set_yticklabels(list(SITE_CHANGE_LABELS))
    if title:
        ax.set_title(title)
    return ax


def plot_snapshots(positions, box, psi6, psi_q0, z, path=None, D=None, tissue=None,
                   t1_edges=None, labels: Labels = NO_LABELS):
    """Three panels: arg psi_6, arg psi_q0 and z_i of one frame; saved to ``path`` if given.

    Args:
        positions: ``(N, 2)`` [length]; box: ``(Lx, Ly)`` [length].
        psi6, psi_q0: ``(N,)`` complex local order; z: ``(N,)`` coordination numbers.
        path: PNG to write (atomically), default none.
        D: disk diameter [length] (default: the mean distance sqrt(Lx Ly / N)).
        tissue: ``(vertices, cells)`` to draw the cells as polygons (vertex models).
        t1_edges: ``(E, 2)`` vertex pairs to highlight as T1 sites (with ``tissue``).

    Returns:
        The Figure.
    """
    width = 4.6 * box[0] / box[1] + 1.0
    fig, axes = new_figure(3, figsize=(3 * width, 4.4))
    extra = {"tissue": tissue, "t1_edges": t1_edges}
    plot_phase(positions, box, psi6, ax=axes[0], title=r"arg $\psi_{6,i}$", D=D, **extra)
    plot_phase(positions, box, psi_q0, ax=axes[1], title=r"arg $\psi_{q_0,i}$", D=D, **extra)
    plot_coordination(positions, box, z, ax=axes[2], D=D, **extra)
    labels.apply(fig)
    if path is not None:
        save(fig, path)
    return fig
