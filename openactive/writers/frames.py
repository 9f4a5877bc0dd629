"""FrameWriter: the float64 frames of a run, ``frames/NNNNNN.npz``, one segment per checkpoint
interval (the format every reader and the analysis use; layout in
:mod:`openactive.run_directory`).

A segment holds ``step (T,)``, ``time (T,)``, ``positions (T, N, 2)`` and, where the model has
them, ``angles (T, N)``, ``vertices (T, V, 2)`` and ``cells (T, N, MAX_SIDES)`` (int32, -1
padded).
"""

from __future__ import annotations

import numpy as np

from openactive.atomic import atomic_save_npz
from openactive.frame import Frame
from openactive.run_directory import FRAMES, RunDirectory
from openactive.trigger import Trigger


class FrameWriter:
    """Buffers frames and writes them as one npz segment on :meth:`flush`.

    Args:
        directory: the run directory.
        trigger: when to take a frame (``Periodic(output_every)``).
    """

    def __init__(self, directory: RunDirectory, trigger: Trigger) -> None:
        self.directory = directory
        self.trigger = trigger
        self._frames: list[Frame] = []
        self._next_segment = 0

    def __repr__(self) -> str:
        return f"FrameWriter({self.directory!r}, {self.trigger!r})"

    def write(self, frame: Frame) -> None:
        self._frames.append(frame)

    def flush(self, segment: int) -> bool:
        if not self._frames:
            return False
        frames, self._frames = self._frames, []
        atomic_save_npz(self.directory.segment(FRAMES, segment), **stack_frames(frames))
        self._next_segment = segment + 1
        return True

    def truncate(self, segments: int) -> None:
        self._frames = []
        self._next_segment = segments

    def close(self) -> None:
        self.flush(self._next_segment)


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
