"""Spatial correlation functions C_x(r) of local order parameters (science §4).

    C_x(r) = < sum_{i != j} psi_x,i psi_x,j* delta(r - r_ij) / sum_{i != j} delta(r - r_ij) >,

binned in ``[k dr, (k + 1) dr)``, ``k = 0 .. r_max/dr - 1``, with minimum-image distances.
Each unordered pair contributes ``psi_i psi_j* + psi_j psi_i* = 2 Re(psi_i psi_j*)`` to the
ordered sum, so C_x(r) is real. The pairs are enumerated exactly by a Numba cell-list kernel
(every pair closer than r_max once, no gridding), parallel over cells.
"""

from __future__ import annotations

import numpy as np

from openactive.analysis import _kernels
from openactive.analysis._compute import Compute
from openactive.analysis.structure import _box, _positions
from openactive.analysis.system import from_system


def correlation(
    positions: np.ndarray,
    box: tuple[float, float],
    values: np.ndarray,
    r_max: float,
    dr: float,
) -> tuple[np.ndarray, np.ndarray]:
    """C(r) of (complex) per-particle ``values`` (science §4).

    Args:
        positions: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` [length]; frames are averaged
            (C is computed per frame, then averaged over the frames with a pair in the bin).
        box: ``(Lx, Ly)`` [length].
        values: ``(N,)`` or ``(T, N)`` real or complex values (e.g. psi_6,i); a trailing axis
            ``(..., N, K)`` computes K correlation functions in one pass over the pairs.
        r_max: largest distance [length], ``0 < r_max <= min(Lx, Ly) / 2``.
        dr: bin width [length]; there are ``floor(r_max / dr)`` bins.

    Returns:
        ``(r, C)``: ``(n_bins,)`` bin centres ``(k + 1/2) dr`` [length] and ``(n_bins,)`` (or
        ``(n_bins, K)``) real C; NaN in a bin with no pair.
    """
    counts, sums, single_channel = _frame_pair_sums(positions, box, values, r_max, dr)
    has = counts > 0
    defined = has.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(has[..., None], sums / counts[..., None], 0.0)
        # the frame average of the per-frame ratio, over the frames with a pair in the bin
        result = np.where(defined[:, None] > 0, ratio.sum(axis=0) / defined[:, None], np.nan)
    r = (np.arange(counts.shape[1]) + 0.5) * dr
    return r, result[:, 0] if single_channel else result


def _frame_pair_sums(
    positions: np.ndarray,
    box: tuple[float, float],
    values: np.ndarray,
    r_max: float,
    dr: float,
) -> tuple[np.ndarray, np.ndarray, bool]:
    """Checked arguments of :func:`correlation`, then per frame the unordered pair counts
    ``(T, n_bins)`` and sums of ``Re(v_i v_j*)`` ``(T, n_bins, K)`` (:func:`pair_sums`), and
    whether ``values`` had one channel (no trailing axis)."""
    pos = _positions(positions)
    Lx, Ly = _box(box)
    vals = np.asarray(values)
    single_channel = vals.ndim == pos.ndim - 1
    if single_channel:
        vals = vals[..., None]
    if vals.shape[:-1] != pos.shape[:-1]:
        raise ValueError(
            f"values of shape {np.shape(values)} do not match positions of shape {pos.shape}"
        )
    if not (np.isfinite(dr) and dr > 0):
        raise ValueError(f"dr must be a finite number > 0 [length], got {dr!r}")
    half = 0.5 * min(Lx, Ly)
    if not (np.isfinite(r_max) and 0 < r_max <= half * (1.0 + 1e-12)):
        raise ValueError(
            f"r_max must be in (0, min(Lx, Ly)/2] = (0, {half:.6g}] so that the minimum image "
            f"is unique, got {r_max!r}"
        )
    n_bins = int(np.floor(r_max / dr + 1e-9))
    if n_bins < 1:
        raise ValueError(f"r_max / dr = {r_max / dr:.3g} gives no bin: choose dr <= r_max")
    r_edge = min(n_bins * dr, half)
    frames = pos[None] if pos.ndim == 2 else pos
    frame_vals = vals[None] if pos.ndim == 2 else vals
    per_frame = [pair_sums(frame, (Lx, Ly), v, r_edge, dr, n_bins)
                 for frame, v in zip(frames, frame_vals, strict=True)]
    counts = np.array([c for c, _ in per_frame])
    sums = np.array([s for _, s in per_frame])
    return counts, sums, single_channel


def pair_sums(
    positions: np.ndarray,
    box: tuple[float, float],
    values: np.ndarray,
    r_max: float,
    dr: float,
    n_bins: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Unordered pair counts and ``sum Re(v_i v_j*)`` per bin, one frame (exact).

    Args:
        positions: ``(N, 2)`` [length].
        box: ``(Lx, Ly)`` [length].
        values: ``(N, K)`` real or complex.
        r_max: pairs with ``r_ij < r_max`` are counted [length], ``<= min(Lx, Ly)/2``.
        dr: bin width [length].
        n_bins: number of bins (``n_bins dr >= r_max``).

    Returns:
        ``(counts (n_bins,), sums (n_bins, K))``.
    """
    Lx, Ly = _box(box)
    L = np.array([Lx, Ly])
    p = np.mod(np.asarray(positions, dtype=np.float64), L)
    # cells of about r_max / 8 (at least 3 per side): few wasted pairs at the circle's edge
    target = max(r_max / 8.0, 1e-12)
    ncx = max(3, min(int(Lx / target), 4096))
    ncy = max(3, min(int(Ly / target), 4096))
    cx = np.minimum((p[:, 0] * (ncx / Lx)).astype(np.int64), ncx - 1)
    cy = np.minimum((p[:, 1] * (ncy / Ly)).astype(np.int64), ncy - 1)
    cell = cy * ncx + cx
    order = np.argsort(cell, kind="stable")
    start = np.searchsorted(cell[order], np.arange(ncx * ncy + 1)).astype(np.int64)
    v = np.asarray(values)[order].T  # (K, N): one contiguous row per channel
    wr = np.ascontiguousarray(v.real, dtype=np.float64)
    wi = np.ascontiguousarray(v.imag if np.iscomplexobj(v) else np.zeros_like(wr))
    counts, sums = _kernels.pair_histogram(
        np.ascontiguousarray(p[order, 0]),
        np.ascontiguousarray(p[order, 1]),
        wr,
        wi,
        start,
        ncx,
        ncy,
        Lx,
        Ly,
        float(r_max),
        float(dr),
        int(n_bins),
        8 * _kernels.default_chunks(),
    )
    return counts, sums.T


class Correlation(Compute):
    """C_x(r) of science §4 accumulated over frames (:func:`correlation` frame by frame).

    The result is the mean of the per-frame C(r) over every accumulated frame; a bin in which
    some frame has no pair (its ratio undefined) is NaN, so every value averages the same
    frames. (:func:`correlation` on a stack instead averages over the frames with a pair.)

    Args:
        r_max: largest distance [length], ``0 < r_max <= min(Lx, Ly)/2`` of the frames.
        dr: bin width [length], > 0.
    """

    def __init__(self, r_max: float, dr: float) -> None:
        for name, value in (("r_max", r_max), ("dr", dr)):
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a finite number > 0 [length], got {value!r}")
        self._r_max, self._dr = float(r_max), float(dr)
        self._n_frames = 0

    def compute(self, system, values: np.ndarray, reset: bool = True) -> Correlation:
        """Add the frame(s) of ``system`` with their per-particle ``values`` ``(N,)``,
        ``(N, K)`` (K functions in one pass) or ``(T, N[, K])``."""
        box, pos = from_system(system)
        counts, sums, single = _frame_pair_sums(pos, box, values, self._r_max, self._dr)
        if reset or self._n_frames == 0:
            self._counts, self._sums, self._single, self._n_frames = [], [], single, 0
        elif (sums.shape[1:] != self._sums[0].shape or single != self._single):
            raise ValueError(f"C of shape {sums.shape[1:]} cannot join the accumulated "
                             f"{self._sums[0].shape}: same channels and box needed")
        self._counts.extend(counts)
        self._sums.extend(sums)
        self._n_frames += len(counts)
        return self

    @property
    def r_max(self) -> float:
        """Largest distance [length]."""
        return self._r_max

    @property
    def dr(self) -> float:
        """Bin width [length]."""
        return self._dr

    @property
    def r(self) -> np.ndarray:
        """Bin centres ``(k + 1/2) dr`` [length]."""
        self._require("r")
        return (np.arange(len(self._counts[0])) + 0.5) * self._dr

    @property
    def C(self) -> np.ndarray:
        """``(n_bins,)`` or ``(n_bins, K)`` real C(r), the mean over the frames of each frame's
        ratio; NaN where a frame has no pair."""
        self._require("C")
        counts, sums = self.pair_counts, self.pair_sums
        if self._single:
            sums = sums[..., None]
        with np.errstate(invalid="ignore", divide="ignore"):
            C = np.where(counts[..., None] > 0, sums / counts[..., None], np.nan).mean(axis=0)
        return C[:, 0] if self._single else C

    @property
    def pair_counts(self) -> np.ndarray:
        """``(n_frames, n_bins)`` unordered pair counts per frame and bin."""
        self._require("pair_counts")
        return np.array(self._counts)

    @property
    def pair_sums(self) -> np.ndarray:
        """``(n_frames, n_bins)`` (or ``(n_frames, n_bins, K)``) sums of ``Re(v_i v_j*)`` over
        the unordered pairs of each frame and bin: with :attr:`pair_counts`, the pair average
        over any range of bins (a ratio of sums, not a mean of ratios)."""
        self._require("pair_sums")
        sums = np.array(self._sums)
        return sums[..., 0] if self._single else sums

    def _repr_args(self) -> str:
        return f"r_max={self._r_max!r}, dr={self._dr!r}"
