"""A one-line terminal progress display of a sweep: runs done / running / failed, ETA."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def _clock(seconds: float) -> str:
    seconds = int(round(max(seconds, 0.0)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Counts of a sweep's runs and an ETA from the cost (steps x N) finished so far.

    Args:
        total: runs in the sweep. cost: their summed cost (steps x N) still to run.
        stream: where to draw (default stderr); on a terminal the line is redrawn in place,
            elsewhere a line is printed each time the counts change.
        enabled: draw anything at all.
    """

    def __init__(self, total: int, cost: float, stream: TextIO | None = None,
                 enabled: bool = True) -> None:
        self.total = total
        self.cost = float(cost)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.done = self.running = self.failed = self.skipped = self.resumed = 0
        self.cost_done = 0.0
        self._start = time.monotonic()
        self._last = ""

    def line(self) -> str:
        """The current status line."""
        elapsed = time.monotonic() - self._start
        if self.cost_done > 0 and self.cost > self.cost_done:
            eta = _clock(elapsed * (self.cost - self.cost_done) / self.cost_done)
        elif self.cost_done >= self.cost and self.cost > 0:
            eta = _clock(0)
        else:
            eta = "?"
        skipped = f" ({self.skipped} already done)" if self.skipped else ""
        if self.resumed:
            skipped += f", {self.resumed} resuming from checkpoints"
        return (f"sweep: {self.done}/{self.total} done{skipped}, {self.running} running, "
                f"{self.failed} failed | {_clock(elapsed)} elapsed, ETA {eta}")

    def update(self, *, done: int | None = None, running: int | None = None,
               failed: int | None = None, skipped: int | None = None,
               resumed: int | None = None,
               cost_done: float | None = None) -> None:
        """Set some counts and redraw."""
        for name, value in (("done", done), ("running", running), ("failed", failed),
                            ("skipped", skipped), ("resumed", resumed),
                            ("cost_done", cost_done)):
            if value is not None:
                setattr(self, name, value)
        self.draw()

    def draw(self, force: bool = False) -> None:
        """Redraw (on a terminal always; elsewhere only when the counts changed)."""
        if not self.enabled:
            return
        text = self.line()
        tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        if tty:
            self.stream.write("\r" + text.ljust(len(self._last)))
        else:
            counts = text.split(" | ")[0]
            if not force and counts == self._last.split(" | ")[0]:
                return
            self.stream.write(text + "\n")
        self.stream.flush()
        self._last = text

    def close(self) -> None:
        """Final line (and a newline on a terminal)."""
        if not self.enabled:
            return
        self.draw(force=True)
        if hasattr(self.stream, "isatty") and self.stream.isatty():
            self.stream.write("\n")
            self.stream.flush()
