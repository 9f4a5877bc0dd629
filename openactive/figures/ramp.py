"""A ramped run's order against the ramped parameter: Psi_6 and Psi_q0 against f, the way up
and the way down apart (hysteresis: where they part, the solid melts and freezes at different
f), beside f(t) and the order in time."""

from __future__ import annotations

import os

import numpy as np

from openactive.figures._common import NO_LABELS, Labels, new_figure, save


def branches(x: np.ndarray) -> list[tuple[slice, int]]:
    """``(rows, direction)`` runs of ``x`` along which it rises (+1) or falls (-1), rows where
    it holds counted with the run they sit in (a stepped ramp holds between steps); 0 where
    ``x`` never changes. Each run shares its first row with the end of the one before."""
    step = np.sign(np.diff(np.asarray(x, dtype=np.float64)))
    moving = np.flatnonzero(step)
    if len(moving) == 0:
        return [(slice(0, len(x)), 0)]
    for i in range(len(step)):  # a hold takes the direction before it (the first: after it)
        if step[i] == 0:
            step[i] = step[i - 1] if i > 0 else step[moving[0]]
    out, start = [], 0
    for i in range(1, len(step) + 1):
        if i == len(step) or step[i] != step[start]:
            out.append((slice(start, i + 1), int(step[start])))
            start = i
    return out


def plot_ramp(time, value, order: dict[str, np.ndarray], path: str | os.PathLike | None = None,
              name: str = "f", labels: Labels = NO_LABELS):
    """Order parameters against a ramped parameter and against time.

    Args:
        time: ``(T,)`` times of the rows [time].
        value: ``(T,)`` the ramped parameter in force at each row (e.g. the state log's
            ``f``).
        order: ``{label: (T,) values}``, e.g. ``{"Psi_6": ..., "Psi_q0": ...}``.
        path: where to save the PNG (None: not saved).
        name: the parameter's symbol.
        labels: the title and units.

    Returns:
        The Figure.
    """
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    fig, (left, right) = new_figure(2, figsize=(10.0, 4.0))
    style = {1: ("-", "up"), -1: ("--", "down"), 0: (":", "held")}
    for k, (label, y) in enumerate(order.items()):
        y = np.asarray(y, dtype=np.float64)
        said: set[int] = set()
        for rows, direction in branches(value):
            ls, word = style[direction]
            left.plot(value[rows], y[rows], ls, color=f"C{k}", lw=1.2,
                      label=None if direction in said else f"{label}, {word}")
            said.add(direction)
        right.plot(time, y, color=f"C{k}", lw=1.0, label=label)
    left.set_xlabel(rf"${name}$ (in force at each row)")
    left.set_ylabel("order parameter")
    left.set_ylim(-0.02, 1.02)
    left.legend(frameon=False, fontsize="small")
    right.set_xlabel(labels.t())
    right.set_ylabel("order parameter")
    right.set_ylim(-0.02, 1.02)
    twin = right.twinx()
    twin.plot(time, value, color="k", lw=1.0, ls=":", label=rf"${name}(t)$")
    twin.set_ylabel(rf"${name}$")
    lines = right.get_lines() + twin.get_lines()
    right.legend(lines, [ln.get_label() for ln in lines], frameon=False, fontsize="small")
    labels.apply(fig)
    if path is not None:
        save(fig, path)
    return fig
