"""MSD(t), F_s(k, t) and the psi_6(t) time series (SPEC §4)."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import axes_or_new, new_figure, save


def plot_msd(t, msd, ax=None, label=None):
    """MSD against lag time on log-log axes, with a ~t (diffusive) guide.

    Args:
        t: ``(L,)`` lag times [time], > 0.
        msd: ``(L,)`` MSD [length^2].

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    t = np.asarray(t, dtype=np.float64)
    msd = np.asarray(msd, dtype=np.float64)
    ok = (t > 0) & (msd > 0)
    ax.loglog(t[ok], msd[ok], "o-", ms=3, lw=1, label=label)
    if np.count_nonzero(ok) > 1:
        tt = t[ok]
        ax.loglog(tt, msd[ok][-1] * tt / tt[-1], "k:", lw=1, label=r"$\propto t$")
    ax.set_xlabel(r"$t$")
    ax.set_ylabel("MSD")
    if label or np.count_nonzero(ok) > 1:
        ax.legend(frameon=False, fontsize="small")
    return ax


def plot_fs(t, fs, ax=None, label=None):
    """F_s(k, t) against lag time (log t axis).

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    t = np.asarray(t, dtype=np.float64)
    ok = t > 0
    ax.semilogx(t[ok], np.asarray(fs)[ok], "o-", ms=3, lw=1, label=label)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel(r"$t$")
    ax.set_ylabel(r"$F_s(k, t)$")
    if label:
        ax.legend(frameon=False, fontsize="small")
    return ax


def plot_dynamics(t, msd, fs=None, path=None):
    """Side-by-side MSD and (if given) F_s; saved to ``path`` if given.

    Returns:
        The Figure.
    """
    fig, axes = new_figure(2 if fs is not None else 1)
    plot_msd(t, msd, ax=axes[0])
    if fs is not None:
        plot_fs(t, fs, ax=axes[1])
    if path is not None:
        save(fig, path)
    return fig


def plot_order_timeseries(t, psi6, ax=None, label=None):
    """|(1/N) sum_i psi_6,i| against time, to judge the steady state.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    ax.plot(np.asarray(t, dtype=np.float64), np.asarray(psi6, dtype=np.float64), lw=1, label=label)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(r"$t$")
    ax.set_ylabel(r"$|\langle \psi_6 \rangle|$")
    if label:
        ax.legend(frameon=False, fontsize="small")
    return ax
