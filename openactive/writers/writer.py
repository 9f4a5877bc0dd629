"""The writer protocol: what ``Simulation.writers`` holds (``hoomd/write/custom_writer.py``,
OpenMM's reporters).

A writer has a :class:`~openactive.trigger.Trigger`; at every step where it is due the
simulation builds one :class:`~openactive.Frame` (after the step, HOOMD's order) and calls
:meth:`Writer.write`. Writers buffer frames in memory and commit them to disk in
:meth:`Writer.flush`, which the simulation calls at each checkpoint with the segment number,
so that what is on disk always matches a checkpoint (resume discards anything later, see
:mod:`openactive.run_directory`). :meth:`Writer.close` flushes what is still buffered.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from openactive.run_directory import file_record

if TYPE_CHECKING:  # pragma: no cover
    from openactive.frame import Frame
    from openactive.trigger import Trigger


@runtime_checkable
class Writer(Protocol):
    """A trajectory (or table) writer driven by the run loop."""

    trigger: Trigger

    def write(self, frame: Frame) -> None:
        """Buffer one frame (the simulation calls this when ``trigger(step)`` is true)."""

    def flush(self, segment: int) -> bool:
        """Commit the buffered frames as segment ``segment``, atomically; False when there
        was nothing to write."""

    def truncate(self, segments: int) -> None:
        """Drop everything written after the first ``segments`` segments (on resume, so the
        outputs match the checkpoint)."""

    def close(self) -> None:
        """Flush what is buffered (as the next segment) and release files."""


class SegmentWriter:
    """Base of the writers that commit their buffered frames as one file per segment: keeps
    the buffer and the segment count; a subclass writes one segment in :meth:`_commit`.

    Args:
        directory: the run directory (:class:`~openactive.run_directory.RunDirectory`).
        trigger: when to take a frame.
    """

    def __init__(self, directory, trigger: Trigger) -> None:  # noqa: ANN001 - RunDirectory
        self.directory = directory
        self.trigger = trigger
        self._frames: list[Frame] = []
        self._next_segment = 0
        self._ledger: list[dict] = []

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.directory!r}, {self.trigger!r})"

    def write(self, frame: Frame) -> None:
        self._frames.append(frame)

    def flush(self, segment: int) -> bool:
        if not self._frames:
            return False
        frames, self._frames = self._frames, []
        self._commit(segment, frames)
        self._next_segment = segment + 1
        self._ledger.append({**self._record(segment), "segment": int(segment),
                             "steps": [self._step(frames[0]), self._step(frames[-1])]})
        return True

    def take_ledger(self) -> list[dict]:
        """The ledger entries of the segments committed since the last call (file, byte
        range, SHA-256, segment, first and last step): the checkpoint that follows records
        them, and resume and analyze check every file against them."""
        out, self._ledger = self._ledger, []
        return out

    def truncate(self, segments: int) -> None:
        self._frames = []
        self._next_segment = segments
        self._ledger = []

    def close(self) -> None:
        self.flush(self._next_segment)

    def _commit(self, segment: int, frames: list[Frame]) -> None:  # pragma: no cover
        raise NotImplementedError

    def _record(self, segment: int) -> dict:
        """The ledger record of segment ``segment`` just committed: by default its whole file
        (:meth:`_segment_file`), bytes and SHA-256."""
        root = getattr(self.directory, "path", self.directory)
        return file_record(root, self._segment_file(segment))

    def _segment_file(self, segment: int) -> Path:  # pragma: no cover
        """The file of segment ``segment`` (writers of one file per segment)."""
        raise NotImplementedError

    @staticmethod
    def _step(frame: Frame) -> int:
        return int(frame.step_count)
