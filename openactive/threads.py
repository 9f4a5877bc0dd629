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
    >>> import numba
    >>> threads.configure(None) == min(threads.available(), numba.config.NUMBA_NUM_THREADS)
    True
"""

from __future__ import annotations

import os
import statistics
import sys
import time

_in_force: int | None = None


def available() -> int:
    """CPU cores this process may run on (its affinity mask, else ``os.cpu_count()``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def busy_elsewhere(samples: int = 5, interval: float = 0.01) -> int:
    """Runnable tasks of other processes right now: the median over ``samples`` readings
    ``interval`` s apart of the running-task count of ``/proc/loadavg`` (which includes the
    reader itself, so one less); 0 where that file does not exist. Unlike the load average,
    which lags by a minute, this sees a job that started a second ago."""
    counts = []
    for k in range(samples):
        try:
            with open("/proc/loadavg") as fh:
                running = int(fh.read().split()[3].split("/")[0])
        except (OSError, IndexError, ValueError):  # pragma: no cover - not Linux
            return 0
        counts.append(max(running - 1, 0))
        if k + 1 < samples:
            time.sleep(interval)
    return int(statistics.median(counts))


def free_cores() -> int:
    """Cores this process may run on (:func:`available`) that no other process is using now
    (:func:`busy_elsewhere`), at least 1."""
    return max(1, available() - busy_elsewhere())


#: the OpenMP wait policy :func:`choose_wait_policy` chose at import, and why (metadata)
wait_policy: dict[str, str] = {}


def choose_wait_policy() -> dict[str, str]:
    """Pick GNU OpenMP's wait policy before OpenMP starts (``openactive`` calls this first
    thing on import): its default, spinning, where every core is free, ``PASSIVE`` where
    other jobs are running on them. Spinning threads on shared cores ran 2-12x slower than
    passive ones, which pay a wake-up per parallel region on free cores (the thread-settings
    table of ``benchmarks/RESULTS.md``). A policy the user exported
    (``OMP_WAIT_POLICY`` or ``GOMP_SPINCOUNT``) is kept, and so is whatever an OpenMP runtime
    already loaded in this process read; ``OPENACTIVE_WAIT_POLICY=default`` (or ``PASSIVE``)
    fixes the choice instead of measuring (``auto``, or unset, measures).

    Returns:
        ``{"OMP_WAIT_POLICY": value or "default", "chosen_by": "user" | "user
        (OPENACTIVE_WAIT_POLICY)" | "openactive" | "runtime already loaded"}``, also kept in
        :data:`wait_policy`.

    Raises:
        ValueError: ``OPENACTIVE_WAIT_POLICY`` is not auto, default or PASSIVE.
    """
    fixed = os.environ.get("OPENACTIVE_WAIT_POLICY", "auto")
    if fixed not in ("auto", "default", "PASSIVE"):
        raise ValueError(f"OPENACTIVE_WAIT_POLICY = {fixed!r}: use auto, default or PASSIVE")
    if "OMP_WAIT_POLICY" in os.environ or "GOMP_SPINCOUNT" in os.environ:
        choice = {"OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY", "default"),
                  "chosen_by": "user"}
    elif _openmp_loaded():
        choice = {"OMP_WAIT_POLICY": "default", "chosen_by": "runtime already loaded"}
    elif fixed != "auto":
        if fixed == "PASSIVE":
            os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
        choice = {"OMP_WAIT_POLICY": fixed, "chosen_by": "user (OPENACTIVE_WAIT_POLICY)"}
    else:
        busy = busy_elsewhere(samples=3, interval=0.005)
        policy = "PASSIVE" if busy >= 1 else "default"
        if policy == "PASSIVE":
            os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
        choice = {"OMP_WAIT_POLICY": policy, "chosen_by": "openactive",
                  "busy_elsewhere": str(busy)}
    wait_policy.clear()
    wait_policy.update(choice)
    return dict(choice)


def _openmp_loaded() -> bool:
    """Whether an OpenMP runtime is already mapped into this process (it read its
    environment when it loaded)."""
    try:
        with open("/proc/self/maps") as fh:
            maps = fh.read()
    except OSError:  # pragma: no cover - not Linux
        return False
    return any(name in maps for name in ("libgomp", "libomp", "libiomp"))


def configure(threads: int | None) -> int:
    """Set the thread count of every pool of this process.

    Args:
        threads: threads per run, >= 1; None = all cores (:func:`available`). On cores
            other jobs are using, the wait policy :func:`choose_wait_policy` set at import
            keeps those threads from spinning.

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
    import numba  # here, so that ``import openactive`` stays light (a Ctrl-C at start-up)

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
    import numba

    if numba.get_num_threads() != _in_force:
        numba.set_num_threads(_in_force)
    return _in_force
