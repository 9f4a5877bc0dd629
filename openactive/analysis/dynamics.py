"""Dynamics: mean-square displacement and self-intermediate scattering function (science §4).

    MSD(t)    = (1/N) sum_i < |[r_i(t) - rbar(t)] - [r_i(0) - rbar(0)]|^2 >,
    F_s(k, t) = < |(1/N) sum_i exp(i k . ([r_i(t) - rbar(t)] - [r_i(0) - rbar(0)]))| >,

rbar the centre of mass, < > the average over every time origin, on log-spaced lags. Both are
direct sums over particles and origins for each lag (exact; Numba kernels that keep a block of
particles' history in cache), O(T N n_lags).
"""

from __future__ import annotations

import numpy as np

from openactive.analysis import _kernels


def log_lags(n_frames: int, n_lags: int = 40) -> np.ndarray:
    """About ``n_lags`` distinct integer lags, log-spaced from 1 to ``n_frames - 1``.

    Args:
        n_frames: number of frames T (>= 2).
        n_lags: requested number of lags (fewer are returned when they would repeat).

    Returns:
        ``(L,)`` sorted int64 lags in frames.
    """
    if n_frames < 2:
        raise ValueError(f"a lag needs at least 2 frames, got {n_frames}")
    if n_lags < 1:
        raise ValueError(f"n_lags must be >= 1, got {n_lags}")
    lags = np.round(np.geomspace(1, n_frames - 1, num=n_lags)).astype(np.int64)
    return np.unique(lags)


def msd(
    trajectory: np.ndarray, lags: np.ndarray | None = None, n_lags: int = 40
) -> tuple[np.ndarray, np.ndarray]:
    """Mean-square displacement with the centre of mass removed (science §4).

    Args:
        trajectory: ``(T, N, 2) numpy.ndarray`` unwrapped positions [length], frames equally
            spaced in time.
        lags: lags in frames (``1 <= lag < T``); default :func:`log_lags` ``(T, n_lags)``.
        n_lags: number of log-spaced lags when ``lags`` is None, default 40.

    Returns:
        ``(lags, values)``: ``(L,)`` int lags [frames] (multiply by the frame interval for a
        time) and ``(L,)`` MSD [length^2].

    Example:
        >>> traj = np.zeros((3, 2, 2)); traj[:, 0, 0] = [0.0, 1.0, 2.0]  # one particle moves
        >>> lags, values = msd(traj)  # relative to the centre of mass: +-0.5 per step
        >>> lags.tolist(), values.tolist()
        ([1, 2], [0.25, 1.0])
    """
    traj, lags = _prepare(trajectory, lags, n_lags)
    com = _kernels.centre_of_mass(traj)
    values = _kernels.msd_lags(traj, com, lags, 64, _kernels.default_chunks())
    return lags, values


def self_intermediate_scattering(
    trajectory: np.ndarray,
    k: np.ndarray | float,
    lags: np.ndarray | None = None,
    n_lags: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Self-intermediate scattering function F_s(k, t), centre of mass removed (science §4).

    Args:
        trajectory: ``(T, N, 2) numpy.ndarray`` unwrapped positions [length].
        k: wavevector ``(2,)`` [1/length], or its magnitude (taken along x); science §4 uses
            ``k = 2 pi (1/D, 0)``, i.e. ``(pi, 0)`` for D = 2.
        lags: lags in frames; default :func:`log_lags` ``(T, n_lags)``.
        n_lags: number of log-spaced lags when ``lags`` is None, default 40.

    Returns:
        ``(lags, values)``: ``(L,)`` int lags [frames] and ``(L,)`` F_s in [0, 1].
    """
    kv = np.asarray(k, dtype=np.float64).ravel()
    if kv.size == 1:
        kv = np.array([kv[0], 0.0])
    if kv.shape != (2,) or not np.all(np.isfinite(kv)):
        raise ValueError(f"k must be a finite 2-vector or a number [1/length], got {k!r}")
    traj, lags = _prepare(trajectory, lags, n_lags)
    com = _kernels.centre_of_mass(traj)
    values = _kernels.fs_lags(
        traj, com, lags, float(kv[0]), float(kv[1]), 256, _kernels.default_chunks()
    )
    return lags, values


def _prepare(
    trajectory: np.ndarray, lags: np.ndarray | None, n_lags: int
) -> tuple[np.ndarray, np.ndarray]:
    traj = np.ascontiguousarray(trajectory, dtype=np.float64)
    if traj.ndim != 3 or traj.shape[2] != 2 or traj.shape[1] == 0:
        raise ValueError(f"trajectory must have shape (T, N, 2), got {traj.shape}")
    T = traj.shape[0]
    if lags is None:
        lags = log_lags(T, n_lags)
    lags = np.asarray(lags, dtype=np.int64).ravel()
    if lags.size == 0 or lags.min() < 1 or lags.max() >= T:
        raise ValueError(f"lags must lie in [1, T - 1] = [1, {T - 1}], got {lags.tolist()}")
    return traj, lags
