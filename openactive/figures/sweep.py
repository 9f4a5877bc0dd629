"""A sweep's figures: order parameters vs f and <u^2> vs N (science §5), from the seed means
that :func:`openactive.sweep.results.series` prepares (nothing is computed here)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from openactive.figures._common import new_figure, save


def _errorbar(ax, x, y, err, **kw) -> None:
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray([np.nan if v is None else v for v in y], dtype=np.float64)
    e = np.asarray([0.0 if v is None else v for v in err], dtype=np.float64)
    ok = np.isfinite(y)
    ax.errorbar(x[ok], y[ok], yerr=e[ok], marker="o", ms=4, capsize=2, lw=1, **kw)


def plot_order_vs_f(curves: list[dict], path: str | os.PathLike, title: str = "") -> Path:
    """Psi_6 and Psi_q0 (means over seeds, standard-error bars) against f.

    Args:
        curves: ``[{"label", "x": f values, "Psi_6", "Psi_6_err", "Psi_q0", "Psi_q0_err"}]``.
        path: the PNG to write.
        title: the sweep's model, N and what the error bars are.

    Returns:
        ``path``.
    """
    fig, (a6, aq) = new_figure(2)
    for c in curves:
        _errorbar(a6, c["x"], c["Psi_6"], c["Psi_6_err"], label=c["label"] or None)
        _errorbar(aq, c["x"], c["Psi_q0"], c["Psi_q0_err"], label=c["label"] or None)
    for ax, name in ((a6, r"$\Psi_6$"), (aq, r"$\Psi_{q_0}$")):
        ax.set_xlabel(r"$f$")
        ax.set_ylabel(name)
        ax.set_ylim(-0.02, 1.02)
        if any(c["label"] for c in curves):
            ax.legend(frameon=False, fontsize="small")
    if title:
        fig.suptitle(title, fontsize="medium")
    return save(fig, path)


def plot_u2_vs_n(curves: list[dict], path: str | os.PathLike, title: str = "",
                 length: str = "length") -> Path:
    """<u^2> (mean over seeds, standard-error bars) against N on a logarithmic N axis: a
    constant for pair-wise activity, C^f log sqrt(N) for particle-wise (science §3).

    Args:
        curves: ``[{"label", "x": N values, "u2", "u2_err"}]``.
        path: the PNG to write.
        title: the sweep's model and what the error bars are. length: the unit of length.

    Returns:
        ``path``.
    """
    fig, (ax,) = new_figure(1)
    for c in curves:
        _errorbar(ax, c["x"], c["u2"], c["u2_err"], label=c["label"] or None)
    ax.set_xscale("log")
    ax.set_xlabel(r"$N$")
    unit = f"({length})" if "/" in length else length
    ax.set_ylabel(rf"$\langle u^2 \rangle$ [{unit}$^2$]")
    if any(c["label"] for c in curves):
        ax.legend(frameon=False, fontsize="small")
    if title:
        fig.suptitle(title, fontsize="medium")
    return save(fig, path)
