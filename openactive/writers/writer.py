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

from typing import TYPE_CHECKING, Protocol, runtime_checkable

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
