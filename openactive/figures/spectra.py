"""Spectra on log-log axes: S(q) with q^2 and q^0 guides, and <|u_q|^2> with its radial
average and q^0, q^-2 guides through it (science §3, §4)."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import NO_LABELS, Labels, axes_or_new, plain_log_ticks


def _guide(ax, q, anchor_q, anchor_value, power, label):
    q = np.asarray(q, dtype=np.float64)
    ax.plot(q, anchor_value * (q / anchor_q) ** power, "k--" if power else "k:", lw=1, label=label)


def plot_structure_factor(q, S, ax=None, label=None, guides=True, scale=1.0,
                          labels: Labels = NO_LABELS):
    """S(q) (radially averaged) on log-log axes.

    Args:
        q: ``(K,)`` |q| [1/length] (e.g. from ``radial_average``), > 0.
        S: ``(K,)`` S(q).
        ax: Axes (default: new figure).
        label: legend label.
        guides: draw ``~q^2`` (hyperuniform) and ``~q^0`` guides anchored at the smallest q.
        scale: divide S by this (e.g. f^2 as in the study's S(q)/f^2).
        labels: the title and units (:class:`~openactive.figures.Labels`).

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    q = np.asarray(q, dtype=np.float64)
    S = np.asarray(S, dtype=np.float64) / scale
    ok = (q > 0) & (S > 0)
    ax.loglog(q[ok], S[ok], ".-", ms=3, lw=0.8, label=label)
    if guides and np.count_nonzero(ok) > 1:
        q_ok, S_ok = q[ok], S[ok]
        first = np.argmin(q_ok)
        span = np.geomspace(q_ok[first], q_ok[first] * 10, 20)
        _guide(ax, span, q_ok[first], S_ok[first], 2.0, r"$\propto q^2$")
        _guide(ax, span, q_ok[first], S_ok[first], 0.0, r"$\propto q^0$")
    ax.set_xlabel(labels.q())
    ax.set_ylabel(r"$S(q)$" if scale == 1.0 else r"$S(q)/f^2$")
    plain_log_ticks(ax)
    ax.legend(frameon=False, fontsize="small")
    labels.apply(fig)
    return ax


def plot_displacement_spectrum(q, u2q, ax=None, label=None, q_radial=None, u2q_radial=None,
                               labels: Labels = NO_LABELS):
    """<|u_q|^2> against |q| on log-log axes: every mode, its radial average (when given), and
    ``~q^0`` (pair-wise forcing) and ``~q^-2`` (particle-wise) guides through the average's
    smallest-q shell.

    Args:
        q: ``(M,)`` |q| [1/length] or ``(M, 2)`` wavevectors.
        u2q: ``(M,)`` <|u_q|^2> [length^2].
        q_radial, u2q_radial: the radial average (shell centres and values).
        labels: the title and units.

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    q = np.asarray(q, dtype=np.float64)
    qn = np.hypot(q[:, 0], q[:, 1]) if q.ndim == 2 else q
    u2q = np.asarray(u2q, dtype=np.float64)
    ok = (qn > 0) & (u2q > 0)
    ax.loglog(qn[ok], u2q[ok], ".", ms=2, alpha=0.35, label=label or "modes")
    anchor = None
    if q_radial is not None and u2q_radial is not None:
        qr, ur = np.asarray(q_radial, dtype=np.float64), np.asarray(u2q_radial, dtype=np.float64)
        good = (qr > 0) & (ur > 0) & np.isfinite(ur)
        if np.any(good):
            ax.loglog(qr[good], ur[good], "o-", ms=3, lw=1, color="C1", label="radial average")
            anchor = (qr[good][0], ur[good][0])
    if anchor is None and np.count_nonzero(ok) > 1:
        q0 = qn[ok].min()
        anchor = (q0, float(np.median(u2q[ok][qn[ok] <= 1.5 * q0])))
    if anchor is not None:
        span = np.geomspace(anchor[0], anchor[0] * 10, 20)
        _guide(ax, span, *anchor, 0.0, r"$\propto q^0$")
        _guide(ax, span, *anchor, -2.0, r"$\propto q^{-2}$")
    ax.set_xlabel(labels.q())
    ax.set_ylabel(rf"$\langle |u_q|^2 \rangle$ [{labels.area}]")
    plain_log_ticks(ax)
    ax.legend(frameon=False, fontsize="small")
    labels.apply(fig)
    return ax
