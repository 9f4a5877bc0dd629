"""Numba compilation of one loop body twice, serial and threaded, each cached on disk.

Two dispatchers of the same Python function share Numba's cache files (they are named after
the function's qualified name and line): the threaded one then loads the serial compilation
and runs on one thread (measured: a cached ``prange`` pass used 1.0 of the process's CPU time
on the main thread, a fresh one 0.5 on 2 threads). :func:`serial_and_threaded` compiles the
threaded version from a copy of the function under another name, so both can be cached and
a process starts without recompiling either.
"""

from __future__ import annotations

import types
from collections.abc import Callable

from numba import njit

__all__ = ["serial_and_threaded"]


def serial_and_threaded(body: Callable, **options) -> dict[bool, Callable]:
    """``{False: serial, True: threaded}`` Numba dispatchers of ``body`` (``njit`` with
    ``cache=True`` and ``options``; the threaded one with ``parallel=True``)."""
    twin = types.FunctionType(body.__code__, body.__globals__, body.__name__ + "_threaded",
                              body.__defaults__, body.__closure__)
    twin.__qualname__ = body.__qualname__ + "_threaded"
    twin.__doc__ = body.__doc__
    return {False: njit(cache=True, **options)(body),
            True: njit(parallel=True, cache=True, **options)(twin)}
