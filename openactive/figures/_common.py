"""Shared plumbing of the figures: Agg figures without pyplot, atomic PNG writes.

Figures are built on :class:`matplotlib.figure.Figure` with an Agg canvas, so making one never
changes the user's pyplot backend and works headless. matplotlib is imported only here, lazily.
Drawing holds :data:`DRAWING`: matplotlib's mathtext parser is not thread-safe (two threads
laying out a mathtext label at once corrupt its state), and the study's parts draw their sweeps'
figures from threads of one process.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass
from pathlib import Path

from openactive.atomic import atomic_path
from openactive.crystal import mean_distance

#: Held while a figure is laid out and drawn (module docstring).
DRAWING = threading.RLock()


@dataclass(frozen=True)
class Labels:
    """What every per-run figure says: a title (model, N, f, t) and the units of length and
    time of its axes (disks: D/2; tissues: sqrt(A0); the harmonic lattice: a)."""

    title: str = ""
    length: str = "length"
    time: str = "time"

    @property
    def unit(self) -> str:
        """The length unit, parenthesised where it is a ratio ("(D/2)")."""
        return f"({self.length})" if "/" in self.length else self.length

    @property
    def area(self) -> str:
        """The unit of a squared length."""
        return rf"{self.unit}$^2$"

    def q(self, symbol: str = "|q|") -> str:
        return rf"${symbol}$ [1/{self.unit}]"

    def r(self) -> str:
        return rf"$r$ [{self.length}]"

    def t(self, symbol: str = "t") -> str:
        return rf"${symbol}$ [{self.time}]"

    def apply(self, fig) -> None:
        """Set the figure's title (when there is one)."""
        if self.title:
            fig.suptitle(self.title, fontsize="medium")


NO_LABELS = Labels()


def plain_log_ticks(ax) -> None:
    """Readable tick labels on log axes: where an axis holds two powers of ten or more, those
    alone; where it holds fewer, also 2 and 5 times the powers of ten, as plain numbers,
    instead of matplotlib's crowded 'n x 10^k' minor labels. Call after plotting."""
    import math

    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if axis.get_scale() != "log":
            continue
        lo, hi = sorted(lim)
        decades = math.floor(math.log10(hi)) - math.ceil(math.log10(lo)) + 1 if lo > 0 else 2
        if decades < 2:
            axis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0)))
            axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
        else:
            axis.set_minor_formatter(NullFormatter())


def new_figure(n_axes: int = 1, figsize: tuple[float, float] | None = None, **subplot_kw):
    """A fresh ``(fig, axes)`` on an Agg canvas; ``axes`` is a list of ``n_axes`` Axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if figsize is None:
        figsize = (4.8 * n_axes, 4.0)
    fig = Figure(figsize=figsize, layout="tight")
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
    """Write ``fig`` to ``path`` atomically (:func:`openactive.atomic.atomic_path`).

    A figure of :func:`new_figure` (tight layout) is laid out once, at ``dpi``, and drawn
    once: ``savefig`` itself would lay it out in an extra draw before the one it writes."""
    from matplotlib.layout_engine import TightLayoutEngine

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    engine = fig.get_layout_engine()
    tight = isinstance(engine, TightLayoutEngine)
    with DRAWING:
        if tight:
            own_dpi = fig.dpi
            fig.dpi = dpi
            try:
                engine.execute(fig)
            finally:
                fig.dpi = own_dpi
            fig.set_layout_engine(None)  # the layout is done: savefig draws once
        try:
            with atomic_path(path) as tmp, open(tmp, "wb") as fh:
                fig.savefig(fh, format=fmt, dpi=dpi)
        finally:
            if tight:
                fig.set_layout_engine(engine)
    return path


def disk_diameter(positions, box) -> float:
    """Default marker diameter [length]: the mean distance sqrt(Lx Ly / N)
    (:func:`openactive.crystal.mean_distance`)."""
    return mean_distance(box, max(1, len(positions)))
