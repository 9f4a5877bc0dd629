"""FrameWriter: the float64 frames of a run, ``frames/NNNNNN.npz``, one segment per checkpoint
interval (the format every reader and the analysis use; layout in
:mod:`openactive.run_directory`).

A segment holds ``step (T,)``, ``time (T,)``, ``positions (T, N, 2)`` and, where the model has
them, ``angles (T, N)``, ``vertices (T, V, 2)`` and ``cells (T, N, MAX_SIDES)`` (int32, -1
padded).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive.atomic import atomic_save_npz
from openactive.frame import Frame
from openactive.run_directory import FRAMES
from openactive.writers.writer import SegmentWriter


class FrameWriter(SegmentWriter):
    """Buffers frames and writes them as one npz segment on :meth:`flush`.

    Args:
        directory: the run directory.
        trigger: when to take a frame (``Periodic(output_every)``).
    """

    def _commit(self, segment: int, frames: list[Frame]) -> None:
        atomic_save_npz(self.directory.segment(FRAMES, segment), **stack_frames(frames))

    def _segment_file(self, segment: int) -> Path:
        return self.directory.segment(FRAMES, segment)


def stack_frames(frames: list[Frame]) -> dict[str, np.ndarray]:
    """The arrays of one segment from a list of frames."""
    arrays = {
        "step": np.array([f.step_count for f in frames], dtype=np.int64),
        "time": np.array([f.time for f in frames]),
        "positions": np.stack([f.positions for f in frames]),
    }
    if frames[0].angles is not None:
        arrays["angles"] = np.stack([f.angles for f in frames])
    if frames[0].vertices is not None:
        arrays["vertices"] = np.stack([f.vertices for f in frames])
    if frames[0].cells is not None:
        arrays["cells"] = np.stack([f.cells for f in frames]).astype(np.int32)
    return arrays
