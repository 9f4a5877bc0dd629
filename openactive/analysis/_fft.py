"""Private FFT back ends of the analysis layer: pyfftw for grid transforms, finufft for the
exact non-uniform transform of S(q) (science §4).

Why these libraries: FFTW (through pyfftw) is the fastest portable grid FFT and plans once per
shape; finufft is the reference non-uniform FFT (Barnett, Magland, af Klinteberg, SIAM J. Sci.
Comput. 41, C479 (2019)), whose error is set by ``eps`` and which is faster than gridding our
own kernel. Both are optional at import time: without pyfftw the grid transforms fall back to
``numpy.fft`` (same results, slower); without finufft :func:`nudft2d` raises ``ImportError``
saying what to install.
"""

from __future__ import annotations

import sys

import numpy as np

from openactive.threads import current

#: What ``import pyfftw`` imports only to offer its scipy and dask interfaces, which this
#: module does not use: 0.7 s of every analysis process's start. They are hidden while pyfftw
#: loads (where nothing imported them before), so its numpy interface comes alone; a later
#: ``import pyfftw.interfaces.scipy_fft`` (or of dask, scipy) works as usual.
_NOT_FOR_PYFFTW = ("dask", "scipy.fftpack")


def _import_pyfftw():
    """``(pyfftw, pyfftw.interfaces.numpy_fft)`` with the interfaces' cache on, without
    loading :data:`_NOT_FOR_PYFFTW`; ``(None, None)`` where pyfftw is not installed."""
    hidden = [name for name in _NOT_FOR_PYFFTW if name not in sys.modules]
    for name in hidden:
        sys.modules[name] = None  # an import of it raises ImportError, which pyfftw expects
    try:
        import pyfftw
        import pyfftw.interfaces.cache as cache
        import pyfftw.interfaces.numpy_fft as numpy_fft
    except ImportError:  # pragma: no cover
        return None, None
    finally:
        for name in hidden:
            if name in sys.modules and sys.modules[name] is None:
                del sys.modules[name]
    cache.enable()
    cache.set_keepalive_time(30.0)
    return pyfftw, numpy_fft


pyfftw, _pyfftw_fft = _import_pyfftw()

try:  # pragma: no cover - exercised implicitly
    import finufft
except ImportError:  # pragma: no cover
    finufft = None


def n_threads() -> int:
    """Number of threads the transforms may use: the run's one setting
    (:func:`openactive.threads.current`)."""
    return current()


def fft(a: np.ndarray, axis: int = -1) -> np.ndarray:
    """Complex FFT of ``a`` along ``axis`` (numpy sign convention, unnormalised)."""
    if _pyfftw_fft is None:  # pragma: no cover
        return np.fft.fft(a, axis=axis)
    return _pyfftw_fft.fft(a, axis=axis, threads=n_threads(), planner_effort="FFTW_ESTIMATE")


def nudft2d(
    positions: np.ndarray,
    box: tuple[float, float],
    m_max: int,
    n_max: int,
    eps: float = 1e-12,
) -> np.ndarray:
    """Exact (to ``eps``) non-uniform transform on the box's reciprocal grid.

    Computes ``F[m + m_max, n + n_max] = sum_j exp(-i q_mn . r_j)`` with
    ``q_mn = 2 pi (m / Lx, n / Ly)``, ``|m| <= m_max``, ``|n| <= n_max``, for one frame or for
    each frame of a stack.

    Args:
        positions: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` [length], wrapped or not.
        box: ``(Lx, Ly)`` [length].
        m_max, n_max: largest mode index along x and y (>= 0).
        eps: finufft's relative l2 tolerance of the output, default 1e-12.

    Returns:
        ``(2 m_max + 1, 2 n_max + 1)`` (or ``(T, ...)``) complex ``numpy.ndarray``.
    """
    if finufft is None:  # pragma: no cover
        raise ImportError(
            "structure_factor needs finufft for the exact non-uniform FFT: "
            "pip install finufft (>= 2.2)"
        )
    pos = np.asarray(positions, dtype=np.float64)
    single = pos.ndim == 2
    frames = pos[None] if single else pos
    Lx, Ly = float(box[0]), float(box[1])
    shape = (2 * int(m_max) + 1, 2 * int(n_max) + 1)
    n = frames.shape[1]
    # one thread: the multithreaded spreader adds subgrids in thread order, so its sums differ
    # run to run in the last digit; single-threaded the transform is bit-reproducible (and on
    # shared cores faster: 10 ms against 39 ms per frame at N = 16384 here)
    plan = finufft.Plan(1, shape, n_trans=1, eps=eps, isign=-1, nthreads=1)
    strengths = np.ones(n, dtype=np.complex128)
    out = np.empty((frames.shape[0],) + shape, dtype=np.complex128)
    for t, frame in enumerate(frames):
        # fold into [0, 2 pi): exp(-i q.r) is periodic on the box grid, so this is exact
        x = np.ascontiguousarray(2.0 * np.pi * np.mod(frame[:, 0] / Lx, 1.0))
        y = np.ascontiguousarray(2.0 * np.pi * np.mod(frame[:, 1] / Ly, 1.0))
        plan.setpts(x, y)
        out[t] = plan.execute(strengths)
    return out[0] if single else out
