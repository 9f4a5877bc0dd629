"""The state log of a run directory read back (``DIR/state.csv``, written by
:mod:`openactive.state_log`): one NumPy array per column, NaN where a cell is empty."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from openactive.run_directory import STATE_LOG

__all__ = ["read_state_log"]


def read_state_log(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """``{column: (rows,) float64}`` of a run directory's ``state.csv`` (or of the file).

    Raises:
        FileNotFoundError: the run has no state log (``log_every`` unset).
        ValueError: the file is not a state log (no ``step`` column, or a cell that is not
            a number), naming the file and the row.
    """
    p = Path(path)
    if p.is_dir():
        p = p / STATE_LOG
    if not p.is_file():
        raise FileNotFoundError(f"{str(p)!r} does not exist: the run has no state log (set "
                                "the scene key 'log_every')")
    with open(p, newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows or "step" not in rows[0]:
        raise ValueError(f"{str(p)!r} is not a state log: its first row has no 'step' column")
    header, body = rows[0], rows[1:]
    out = np.full((len(body), len(header)), np.nan)
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise ValueError(f"{str(p)!r} row {i + 2} has {len(row)} cells; the header has "
                             f"{len(header)}")
        for j, cell in enumerate(row):
            if cell != "":
                try:
                    out[i, j] = float(cell)
                except ValueError:
                    raise ValueError(f"{str(p)!r} row {i + 2}, column {header[j]!r}: {cell!r} "
                                     "is not a number") from None
    return {name: out[:, j] for j, name in enumerate(header)}
