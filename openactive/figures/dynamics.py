"""MSD(t), F_s(k, t) and the psi_6(t) time series (science §4)."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import (
    NO_LABELS,
    Labels,
    axes_or_new,
    new_figure,
    plain_log_ticks,
    save,
)


def plot_msd(t, msd, ax=None, label=None, u2=None, labels: Labels = NO_LABELS):
    """MSD against lag time on log-log axes, with a ~t (diffusive) guide and, given the
    run's <u^2>, the solid's plateau 2 <u^2> (an arrested solid's MSD tends to it).

    Args:
        t: ``(L,)`` lag times [time], > 0.
        msd: ``(L,)`` MSD [length^2].
        u2: <u^2> [length^2] (default none: no plateau line).
        labels: the title and units.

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
    if u2 is not None and u2 > 0:
        ax.axhline(2.0 * u2, color="C3", ls="--", lw=1,
                   label=rf"$2\langle u^2\rangle$ = {2 * u2:.3g}")
    ax.set_xlabel(labels.t())
    ax.set_ylabel(f"MSD [{labels.area}]")
    plain_log_ticks(ax)
    ax.legend(frameon=False, fontsize="small")
    return ax


def plot_fs(t, fs, ax=None, label=None, k=None, labels: Labels = NO_LABELS):
    """F_s(k, t) against lag time (log t axis), its |k| in the label.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    t = np.asarray(t, dtype=np.float64)
    ok = t > 0
    if label is None and k is not None:
        label = rf"$|k|$ = {float(np.linalg.norm(np.atleast_1d(k))):.3g} / {labels.unit}"
    ax.semilogx(t[ok], np.asarray(fs)[ok], "o-", ms=3, lw=1, label=label)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel(labels.t())
    ax.set_ylabel(r"$F_s(k, t)$")
    if label:
        ax.legend(frameon=False, fontsize="small")
    return ax


def plot_dynamics(t, msd, fs=None, path=None, u2=None, k=None, labels: Labels = NO_LABELS):
    """Side-by-side MSD (with the 2 <u^2> plateau, given u2) and (if given) F_s at k; saved
    to ``path`` if given.

    Returns:
        The Figure.
    """
    fig, axes = new_figure(2 if fs is not None else 1)
    plot_msd(t, msd, ax=axes[0], u2=u2, labels=labels)
    if fs is not None:
        plot_fs(t, fs, ax=axes[1], k=k, labels=labels)
    labels.apply(fig)
    if path is not None:
        save(fig, path)
    return fig


def plot_order_timeseries(t, psi6, ax=None, label=None, steady_from=None,
                          labels: Labels = NO_LABELS):
    """|(1/N) sum_i psi_6,i| against time, to judge the steady state; the steady window (from
    ``steady_from`` [time] on, where the averages are taken) shaded.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    t = np.asarray(t, dtype=np.float64)
    ax.plot(t, np.asarray(psi6, dtype=np.float64), lw=1, label=label)
    if steady_from is not None and t.size:
        ax.axvspan(steady_from, t[-1], color="0.9", zorder=0, label="steady window")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(labels.t())
    ax.set_ylabel(r"$|\langle \psi_6 \rangle|$")
    if label or steady_from is not None:
        ax.legend(frameon=False, fontsize="small")
    labels.apply(fig)
    return ax
