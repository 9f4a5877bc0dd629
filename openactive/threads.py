"""One thread count for every thread pool of a run: Numba, OpenMM's CPU platform, FFTW, finufft.

A scene's ``threads`` (None = every core this process may use) goes through :func:`configure`
once, when the run starts; every pool then reads :func:`current`:

- Numba (the fused disk kernel, the vertex kernels, the analysis kernels):
  ``numba.set_num_threads``, applied again in any thread that asks :func:`current` (Numba's
  setting is per thread, and Dask runs tasks in its own threads);
- OpenMM's CPU platform: the ``Threads`` context property (``str(current())``), and the
  platform's default for it when OpenMM is already imported, so a context made without the
  property gets the same number (this module never imports OpenMM: analysis must not);
- FFTW (pyfftw's ``threads=``) and finufft (``nthreads=``) in :mod:`openactive.analysis._fft`.

More threads than Numba's pool (``NUMBA_NUM_THREADS``, all cores by default) never helps, so the
number in force is capped there; :func:`configure` returns it.

Example:
    >>> from openactive import threads
    >>> threads.configure(1)
    1
    >>> threads.current()
    1
    >>> threads.configure(None) == min(threads.available(), numba.config.NUMBA_NUM_THREADS)
    True
"""

from __future__ import annotations

import os
import sys

import numba

_in_force: int | None = None


def available() -> int:
    """CPU cores this process may run on (its affinity mask, else ``os.cpu_count()``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def configure(threads: int | None) -> int:
    """Set the thread count of every pool of this process.

    Args:
        threads: threads per run, >= 1; None = all cores (:func:`available`).

    Returns:
        The number in force: ``threads`` capped at Numba's pool size.

    Raises:
        ValueError: ``threads`` is not None nor an integer >= 1.
    """
    global _in_force
    if threads is None:
        wanted = available()
    elif isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads = {threads!r} must be None (all cores) or an integer >= 1")
    else:
        wanted = threads
    n = min(wanted, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(n)
    _in_force = n
    openmm = sys.modules.get("openmm")
    if openmm is not None:
        try:
            cpu = openmm.Platform.getPlatformByName("CPU")
        except Exception:  # pragma: no cover - an OpenMM build without the CPU platform
            cpu = None
        if cpu is not None:
            cpu.setPropertyDefaultValue("Threads", str(n))
    return n


def current() -> int:
    """The thread count in force (configured with None = all cores on first use); re-applies
    it to Numba in the calling thread if that thread's setting differs."""
    if _in_force is None:
        return configure(None)
    if numba.get_num_threads() != _in_force:
        numba.set_num_threads(_in_force)
    return _in_force
