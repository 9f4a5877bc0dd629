"""Correlation functions C_6(r), C_q0(r) (science §4) on log-log axes, averaged onto log-spaced
bins so that a power law reads as a line and the far bins do not crowd it."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import NO_LABELS, Labels, axes_or_new, plain_log_ticks

#: Log-spaced bins per decade of r on log axes.
BINS_PER_DECADE = 12


def log_binned(r: np.ndarray, C: np.ndarray, per_decade: int = BINS_PER_DECADE
               ) -> tuple[np.ndarray, np.ndarray]:
    """``(r, C)`` averaged within log-spaced bins of r (finite, positive r only); the mean r
    and mean C of the points in each non-empty bin."""
    r, C = np.asarray(r, dtype=np.float64), np.asarray(C, dtype=np.float64)
    ok = np.isfinite(C) & (r > 0)
    r, C = r[ok], C[ok]
    if r.size < 2:
        return r, C
    edges = np.logspace(np.log10(r.min()), np.log10(r.max() * (1 + 1e-12)),
                        max(2, int(np.ceil(np.log10(r.max() / r.min()) * per_decade)) + 1))
    which = np.clip(np.digitize(r, edges) - 1, 0, edges.size - 2)
    keep = np.unique(which)
    return (np.array([r[which == k].mean() for k in keep]),
            np.array([C[which == k].mean() for k in keep]))


def plot_correlations(r, curves, ax=None, loglog=True, labels: Labels = NO_LABELS):
    """Plot several C(r) against r.

    Args:
        r: ``(K,)`` bin centres [length].
        curves: mapping label -> ``(K,)`` C(r) (e.g. ``{"$C_6$": C6, "$C_{q_0}$": Cq0}``);
            NaN bins are skipped, and on log axes only C > 0 is shown, averaged onto
            :data:`BINS_PER_DECADE` log-spaced bins per decade.
        ax: Axes (default: new figure).
        loglog: logarithmic axes (power law vs constant), default True.
        labels: the title and units.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    r = np.asarray(r, dtype=np.float64)
    for label, C in curves.items():
        C = np.asarray(C, dtype=np.float64)
        if loglog:
            x, y = log_binned(r, np.where(C > 0, C, np.nan))
            ax.plot(x, y, "o-", ms=3, lw=1, label=label)
        else:
            ok = np.isfinite(C)
            ax.plot(r[ok], C[ok], lw=1, label=label)
    if loglog:
        ax.set_xscale("log")
        ax.set_yscale("log")
        plain_log_ticks(ax)
    ax.set_xlabel(labels.r())
    ax.set_ylabel(r"$C(r)$")
    ax.legend(frameon=False, fontsize="small")
    labels.apply(fig)
    return ax
