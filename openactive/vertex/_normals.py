"""The standard normals that drive the vertex kernel, drawn ahead in blocks on a helper thread.

A call of n steps needs ``n x width`` normals from the engine's PCG64 stream (``width`` = E
per step for jtVM's tensions, V for SPVM's angles, 0 for jtVM at f = 0). They are drawn in
blocks: while the Numba kernel (which releases the GIL) runs on one block, the one helper
thread draws the next into the other of two reused buffers. The draws are those of one
synchronous draw, in the same order, so results do not depend on the blocking
(tests/vertex/test_vertex_engine.py).
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

_NOISE_BLOCK = 1 << 21
"""Normals drawn per block at most (16 MiB). Large enough for several steps per block at every
N (42 at jtVM's N = 16384, 10 at 65536): each call of the kernel ends with a geometry pass that
the next call repeats, so one step per block (what 512 KiB gave from N ~ 11000 up) costs a
third more per step (measured at N = 16384)."""

_MIN_BLOCKS = 4
"""A call is cut into at least this many blocks, so that drawing the normals overlaps with the
kernel for most of it, ..."""

_MIN_NOISE = 1 << 14
"""... unless that makes a block smaller than this many normals (the hand-over to the helper
thread costs tens of microseconds)."""

_PREFETCH: list[ThreadPoolExecutor] = []


def _prefetcher() -> ThreadPoolExecutor:
    """The one worker thread that draws normals ahead of the kernel (made on first use)."""
    if not _PREFETCH:
        _PREFETCH.append(ThreadPoolExecutor(1, thread_name_prefix="openactive-vertex-noise"))
    return _PREFETCH[0]


def noise_blocks(n: int, width: int) -> list[int]:
    """Block sizes (steps) that split a call of ``n`` steps with ``width`` normals per step."""
    w = max(width, 1)
    size = max(1, min(_NOISE_BLOCK // w, max(-(-n // _MIN_BLOCKS), -(-_MIN_NOISE // w))))
    blocks = [size] * (n // size)
    if n % size:
        blocks.append(n % size)
    return blocks


class NormalBlocks:
    """Two reused ``(rows, width)`` buffers of normals: one is filled while the kernel reads the
    other."""

    def __init__(self) -> None:
        self._buf = np.empty((2, 0, 0))

    def _buffers(self, rows: int, width: int) -> tuple[np.ndarray, np.ndarray]:
        buf = self._buf
        if buf.shape[1] < rows or buf.shape[2] != width:
            self._buf = buf = np.empty((2, rows, width))
        return buf[0], buf[1]

    def run(self, rng: np.random.Generator, n: int, width: int,
            kernel: Callable[[np.ndarray, int], bool]) -> bool:
        """Call ``kernel(noise, b)`` on each block of ``b`` steps of a call of ``n`` steps, with
        its ``(b, width)`` normals from ``rng``, drawing the next block's meanwhile.

        Stops after the first block whose kernel returns False, and returns False then (True
        when every block ran). No draw is left running on return, so the caller may reset
        ``rng`` (a roll-back).
        """
        blocks = noise_blocks(n, width)
        buffers = self._buffers(blocks[0], width)
        draw = rng.standard_normal
        if width:
            draw(out=buffers[0][:blocks[0]])
        for i, b in enumerate(blocks):
            noise = buffers[i % 2][:b]
            # the next block's normals are drawn while the kernel (which releases the GIL)
            # runs: the same stream in the same order, so the results do not change
            ahead = None
            if width and i + 1 < len(blocks):
                ahead = _prefetcher().submit(draw, out=buffers[(i + 1) % 2][:blocks[i + 1]])
            try:
                ok = kernel(noise, b)
            finally:
                if ahead is not None:
                    ahead.result()  # never leave a draw running (roll-back resets the stream)
            if not ok:
                return False
        return True
