"""Correlation functions C_6(r), C_q0(r) (SPEC §4) on log-log axes."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import axes_or_new


def plot_correlations(r, curves, ax=None, loglog=True):
    """Plot several C(r) against r.

    Args:
        r: ``(K,)`` bin centres [length].
        curves: mapping label -> ``(K,)`` C(r) (e.g. ``{"$C_6$": C6, "$C_{q_0}$": Cq0}``);
            NaN bins are skipped, and on log axes only C > 0 is shown.
        ax: Axes (default: new figure).
        loglog: logarithmic axes (power law vs constant), default True.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    r = np.asarray(r, dtype=np.float64)
    for label, C in curves.items():
        C = np.asarray(C, dtype=np.float64)
        ok = np.isfinite(C) & ((C > 0) if loglog else True)
        ax.plot(r[ok], C[ok], lw=1, label=label)
    if loglog:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel(r"$r$")
    ax.set_ylabel(r"$C(r)$")
    ax.legend(frameon=False, fontsize="small")
    return ax
