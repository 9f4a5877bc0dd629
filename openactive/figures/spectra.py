"""Spectra on log-log axes: S(q) with q^2 and q^0 guides, and <|u_q|^2> (SPEC §3, §4)."""

from __future__ import annotations

import numpy as np

from openactive.figures._common import axes_or_new


def _guide(ax, q, anchor_q, anchor_value, power, label):
    q = np.asarray(q, dtype=np.float64)
    ax.plot(q, anchor_value * (q / anchor_q) ** power, "k--" if power else "k:", lw=1, label=label)


def plot_structure_factor(q, S, ax=None, label=None, guides=True, scale=1.0):
    """S(q) (radially averaged) on log-log axes.

    Args:
        q: ``(K,)`` |q| [1/length] (e.g. from ``radial_average``), > 0.
        S: ``(K,)`` S(q).
        ax: Axes (default: new figure).
        label: legend label.
        guides: draw ``~q^2`` (hyperuniform) and ``~q^0`` guides anchored at the smallest q.
        scale: divide S by this (e.g. f^2 as in the study's S(q)/f^2).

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
    ax.set_xlabel(r"$q$")
    ax.set_ylabel(r"$S(q)$" if scale == 1.0 else r"$S(q)/f^2$")
    ax.legend(frameon=False, fontsize="small")
    return ax


def plot_displacement_spectrum(q, u2q, ax=None, label=None):
    """<|u_q|^2> against |q| on log-log axes, with a q^-2 guide.

    Args:
        q: ``(M,)`` |q| [1/length] or ``(M, 2)`` wavevectors.
        u2q: ``(M,)`` <|u_q|^2> [length^2].

    Returns:
        The Axes.
    """
    fig, ax = axes_or_new(ax)
    q = np.asarray(q, dtype=np.float64)
    qn = np.hypot(q[:, 0], q[:, 1]) if q.ndim == 2 else q
    u2q = np.asarray(u2q, dtype=np.float64)
    ok = (qn > 0) & (u2q > 0)
    ax.loglog(qn[ok], u2q[ok], ".", ms=2, alpha=0.5, label=label)
    if np.count_nonzero(ok) > 1:
        q0 = qn[ok].min()
        span = np.geomspace(q0, q0 * 10, 20)
        _guide(ax, span, q0, np.median(u2q[ok][qn[ok] <= 1.5 * q0]), -2.0, r"$\propto q^{-2}$")
    ax.set_xlabel(r"$|q|$")
    ax.set_ylabel(r"$\langle |u_q|^2 \rangle$")
    ax.legend(frameon=False, fontsize="small")
    return ax
