"""The state log: the run's state every ``log_every`` steps, OpenMM's ``StateDataReporter`` and
HOOMD's ``Table`` for openactive, written to ``DIR/state.csv`` and (with ``gsd`` in
``formats``) into each GSD frame's ``log/openactive/`` chunks, where OVITO and freud show them.

Columns: ``step``, ``time`` [time], ``f`` and ``tau`` in force from that step on (the scene's
values, or its ramps', :mod:`openactive.ramp`; f in the scene's convention), ``energy`` U
[energy], ``Psi_6`` and ``Psi_q0`` (science §4; q0 the first Bragg vector of the reference
lattice, ``(0, 4 pi / (sqrt(3) a))`` with a = Lx / n_x), ``u2`` <u^2> from the reference sites,
centre-of-mass drift removed [length^2], ``t1_count`` (tissues: the T1 transitions so far; empty
otherwise) and ``steps_per_s`` (wall-clock rate since the previous row; empty on the first).
Rows are buffered and written at each checkpoint, so ``state.csv`` always matches the
checkpoint; on resume the rows after it are dropped and the run goes on writing, as for the
trajectory.

The writer protocol it follows (``openactive.writers.writer``) is the one a custom writer
implements: ``trigger``, ``write(frame)``, ``flush(segment)`` (False: it owns no trajectory
segment), ``truncate(segments)`` and ``close()``.
"""

from __future__ import annotations

import csv
import io
import time
from typing import Any

import numpy as np

from openactive.analysis import displacements, global_order, hexatic, mean_u2, translational
from openactive.atomic import atomic_write_text
from openactive.crystal import reciprocal_vectors
from openactive.frame import Frame
from openactive.run_directory import STATE_LOG, RunDirectory
from openactive.trigger import Trigger

COLUMNS = ("step", "time", "f", "tau", "energy", "Psi_6", "Psi_q0", "u2", "t1_count",
           "steps_per_s")


class StateLog:
    """A writer of ``state.csv`` (module docstring).

    Args:
        directory: the run directory.
        trigger: when to take a row (``Periodic(log_every)``).
        engine: the run's engine (its energy, reference sites and T1 count).
        n_x: columns of the reference lattice (its spacing is Lx / n_x).
    """

    def __init__(self, directory: RunDirectory, trigger: Trigger, engine: Any, n_x: int) -> None:
        self.directory, self.trigger, self.engine = directory, trigger, engine
        self.reference = np.asarray(engine.reference(), dtype=np.float64)
        self.q0 = reciprocal_vectors(float(engine.box[0]) / int(n_x))[1]  # (0, 4 pi/(sqrt3 a))
        self._rows: list[dict[str, Any]] = []
        self._last: tuple[int, float] | None = None

    def __repr__(self) -> str:
        return f"StateLog({self.directory!r}, {self.trigger!r})"

    def measure(self, frame: Frame) -> dict[str, float]:
        """The logged quantities of ``frame`` (the engine's current state)."""
        psi6, _ = hexatic(frame.positions, frame.box)
        u = displacements(frame.positions[None], self.reference)
        out = {**self.engine.activity(), "energy": float(self.engine.energy()),
               "Psi_6": global_order(psi6),
               "Psi_q0": global_order(translational(frame.positions, self.q0)),
               "u2": float(mean_u2(u))}
        if hasattr(self.engine, "t1_count"):
            out["t1_count"] = int(self.engine.t1_count)
        return out

    def write(self, frame: Frame) -> None:
        now = time.perf_counter()
        rate = None
        if self._last is not None and frame.step_count > self._last[0]:
            rate = (frame.step_count - self._last[0]) / max(now - self._last[1], 1e-12)
        self._last = (frame.step_count, now)
        self._rows.append({"step": frame.step_count, "time": frame.time,
                           **self.measure(frame), "steps_per_s": rate})

    def flush(self, segment: int) -> bool:
        if self._rows:
            rows, self._rows = self._rows, []
            atomic_write_text(self.path, self._read() + _table(rows))
        return False  # it owns no trajectory segment

    def truncate(self, segments: int) -> None:
        """Keep the rows up to the checkpoint the engine was restored from."""
        self._rows, self._last = [], None
        if self.path.is_file():
            step = self.engine.step_count
            kept = [r for r in csv.DictReader(io.StringIO(self._read()))
                    if int(r["step"]) <= step]
            atomic_write_text(self.path, _table(kept, header=True))

    def close(self) -> None:
        self.flush(0)

    @property
    def path(self):
        return self.directory.file(STATE_LOG)

    def _read(self) -> str:
        """The file so far (just the header if there is none)."""
        text = self.path.read_text() if self.path.is_file() else ""
        return text if text else _table([], header=True)


def _table(rows: list[dict[str, Any]], header: bool = False) -> str:
    """CSV lines of ``rows`` in :data:`COLUMNS` order (empty cells for None)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    if header:
        writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow(["" if row.get(c) is None else row.get(c) for c in COLUMNS])
    return buffer.getvalue()
