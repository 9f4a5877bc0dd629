"""The closing figure of a run: S(q) on log-log axes with its q^2 guide and the fitted small-q
power law (the fit itself comes from :func:`openactive.summary.small_q_slope`)."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import NO_LABELS, Labels, save
from openactive.figures.spectra import plot_structure_factor


def plot_structure_factor_fit(q, S, fit: dict, path=None, label=None,
                              labels: Labels = NO_LABELS):
    """S(q) (radially averaged) with ``~q^2`` / ``~q^0`` guides and the fitted ``A q^slope``
    over the fit range, annotated with the slope and its error.

    Args:
        q: ``(K,)`` shell centres [1/length]; S: ``(K,)`` S(q).
        fit: the dict of :func:`openactive.summary.small_q_slope` (``slope``,
            ``slope_error``, ``amplitude``, ``q_range``).
        path: PNG to write (atomically), default none.
        label: legend label of the data.

    Returns:
        The Axes.
    """
    ax = plot_structure_factor(q, S, label=label, labels=labels)
    lo, hi = fit["q_range"]
    span = np.geomspace(lo, hi, 20)
    ax.plot(span, fit["amplitude"] * span ** fit["slope"], color="C3", lw=2.0, alpha=0.8,
            label=rf"fit $\propto q^{{{fit['slope']:.2f} \pm {fit['slope_error']:.2f}}}$"
            f" over q in [{lo:.3g}, {hi:.3g}] ({fit['n_shells']} shells)")
    ax.axvspan(lo, hi, color="C3", alpha=0.08, lw=0)
    ax.legend(frameon=False, fontsize="small")
    if path is not None:
        save(ax.figure, path)
    return ax
