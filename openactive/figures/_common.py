"""Shared plumbing of the figures: Agg figures without pyplot, atomic PNG writes.

Figures are built on :class:`matplotlib.figure.Figure` with an Agg canvas, so making one never
changes the user's pyplot backend and works headless. matplotlib is imported only here, lazily.
"""

from __future__ import annotations

import os
from pathlib import Path

from openactive.atomic import atomic_path
from openactive.crystal import mean_distance


def new_figure(n_axes: int = 1, figsize: tuple[float, float] | None = None, **subplot_kw):
    """A fresh ``(fig, axes)`` on an Agg canvas; ``axes`` is a list of ``n_axes`` Axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if figsize is None:
        figsize = (4.8 * n_axes, 4.0)
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, n_axes, k + 1, **subplot_kw) for k in range(n_axes)]
    return fig, axes


def axes_or_new(ax=None, figsize: tuple[float, float] | None = None):
    """``(fig, ax)``: the given Axes and its figure, or a new single-Axes figure."""
    if ax is not None:
        return ax.figure, ax
    fig, axes = new_figure(1, figsize)
    return fig, axes[0]


def save(fig, path: str | os.PathLike, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` atomically (:func:`openactive.atomic.atomic_path`)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi)
    return path


def disk_diameter(positions, box) -> float:
    """Default marker diameter [length]: the mean distance sqrt(Lx Ly / N)
    (:func:`openactive.crystal.mean_distance`)."""
    return mean_distance(box, max(1, len(positions)))
