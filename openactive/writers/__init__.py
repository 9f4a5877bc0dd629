"""Writers fired by ``Simulation``'s triggers: float64 frames (npz), DCD, GSD, checkpoints."""

from openactive.writers.dcd import DCDWriter
from openactive.writers.frames import FrameWriter
from openactive.writers.gsd import GSDWriter
from openactive.writers.writer import SegmentWriter, Writer

__all__ = ["DCDWriter", "FrameWriter", "GSDWriter", "SegmentWriter", "Writer"]
