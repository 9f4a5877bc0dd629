"""Static structure factor S(q) on the box's reciprocal grid, its radial average and the Bragg
peak q0 (science §4).

    S(q) = (1/N) < |sum_j exp(-i q . r_j)|^2 >,   q = 2 pi (m / Lx, n / Ly),

computed with finufft's type-1 non-uniform FFT (see :mod:`openactive.analysis._fft`): at the
default tolerance ``eps = 1e-12`` it agrees with the direct O(N M) sum to ~1e-10 relative on
sampled wavevectors (measured at N = 65536 in benchmarks/analysis.py), far inside the 1e-6 the
analysis contract asks for. (freud 3.5's ``StaticStructureFactorDirect``
does not support 2D boxes, so this one is ours.)
"""

from __future__ import annotations

import numpy as np

from openactive.analysis._compute import Compute
from openactive.analysis._fft import nudft2d
from openactive.analysis.system import from_system

#: Most wavevectors of one S(q) grid (each costs ~64 bytes of grid arrays, and a Fourier sum
#: over every particle): 2^24 is ~1 GiB.
MAX_WAVEVECTORS = 1 << 24


def max_q_max(box: tuple[float, float]) -> float:
    """The largest q_max [1/length] whose grid stays within :data:`MAX_WAVEVECTORS`: the
    rectangle ``|m| <= q_max Lx / 2 pi``, ``|n| <= q_max Ly / 2 pi`` holds about
    ``q_max^2 Lx Ly / pi^2`` points."""
    Lx, Ly = _box(box)
    return float(np.pi * np.sqrt(MAX_WAVEVECTORS / (Lx * Ly)))


def check_q_max(box: tuple[float, float], q_max: float) -> float:
    """``q_max`` checked against the grid-size bound (a ValueError naming the bound)."""
    if not np.isfinite(q_max) or q_max <= 0:
        raise ValueError(f"q_max must be a finite number > 0 [1/length], got {q_max!r}")
    most = max_q_max(box)
    if q_max > most:
        Lx, Ly = _box(box)
        count = q_max * q_max * Lx * Ly / np.pi**2
        raise ValueError(f"q_max = {q_max:g} gives ~{count:.2g} wavevectors in this "
                         f"{Lx:g} x {Ly:g} box (~{count * 64 / 2**30:.3g} GiB); allowed: "
                         f"q_max <= {most:.4g} [1/length] ({MAX_WAVEVECTORS} wavevectors)")
    return float(q_max)


def reciprocal_grid(box: tuple[float, float], q_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Every wavevector ``q = 2 pi (m / Lx, n / Ly)`` with ``0 < |q| <= q_max``.

    Args:
        box: ``(Lx, Ly)`` [length].
        q_max: largest ``|q|`` [1/length], > 0.

    Returns:
        ``(q, index)``: ``(M, 2) numpy.ndarray`` wavevectors [1/length] in row-major order of
        ``(m, n)``, and ``(M, 2)`` integer ``(m, n)``.
    """
    Lx, Ly = _box(box)
    check_q_max(box, q_max)
    m_max = int(np.floor(q_max * Lx / (2.0 * np.pi) + 1e-9))
    n_max = int(np.floor(q_max * Ly / (2.0 * np.pi) + 1e-9))
    m, n = np.meshgrid(np.arange(-m_max, m_max + 1), np.arange(-n_max, n_max + 1), indexing="ij")
    q = np.stack([2.0 * np.pi * m / Lx, 2.0 * np.pi * n / Ly], axis=-1).reshape(-1, 2)
    index = np.stack([m, n], axis=-1).reshape(-1, 2)
    qn = np.hypot(q[:, 0], q[:, 1])
    keep = (qn > 0) & (qn <= q_max * (1.0 + 1e-12))
    return q[keep], index[keep]


def structure_factor(
    positions: np.ndarray,
    box: tuple[float, float],
    q_max: float,
    *,
    eps: float = 1e-12,
) -> tuple[np.ndarray, np.ndarray]:
    """S(q) on every wavevector of the box grid with ``0 < |q| <= q_max`` (science §4).

    Args:
        positions: ``(N, 2)`` positions, or ``(T, N, 2)`` frames to average over [length];
            wrapped or unwrapped (the phases are periodic on the grid).
        box: ``(Lx, Ly)`` [length].
        q_max: largest ``|q|`` [1/length].
        eps: tolerance of the non-uniform FFT (relative l2 error of the transform), default
            1e-12.

    Returns:
        ``(q, S)``: ``(M, 2) numpy.ndarray`` wavevectors [1/length] (row-major in ``(m, n)``,
        see :func:`reciprocal_grid`) and ``(M,) numpy.ndarray`` S(q), dimensionless.

    Example:
        >>> import numpy as np
        >>> q, S = structure_factor(np.array([[0.0, 0.0], [0.5, 0.0]]), (1.0, 1.0), 7.0)
        >>> round(float(S[np.argmin(np.abs(q[:, 0] - 2 * np.pi) + np.abs(q[:, 1]))]), 9)
        0.0
    """
    pos = _positions(positions)
    Lx, Ly = _box(box)
    q, index = reciprocal_grid((Lx, Ly), q_max)
    m_max = int(np.abs(index[:, 0]).max(initial=0))
    n_max = int(np.abs(index[:, 1]).max(initial=0))
    frames = pos[None] if pos.ndim == 2 else pos
    power = np.zeros((2 * m_max + 1, 2 * n_max + 1))
    for frame in frames:  # one frame at a time: the grid of F is large at N = 65536
        F = nudft2d(frame, (Lx, Ly), m_max, n_max, eps=eps)
        power += F.real**2 + F.imag**2
    power /= frames.shape[0] * pos.shape[-2]
    S = power[index[:, 0] + m_max, index[:, 1] + n_max]
    return q, S


def radial_average(
    q: np.ndarray, values: np.ndarray, dq: float = 0.01, *, counts: bool = False
) -> tuple[np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Average of ``values`` over shells ``| |q| - q_c | < dq / 2``, ``q_c = k dq`` (science §4).

    Args:
        q: ``(M, 2)`` wavevectors or ``(M,)`` magnitudes [1/length].
        values: ``(M,) numpy.ndarray`` (e.g. S(q) or <|u_q|^2>).
        dq: shell width [1/length], default 0.01.
        counts: also return the number of wavevectors in each shell (the weight of a shell's
            mean, e.g. for its error), default False.

    Returns:
        ``(q_centres, mean)``: the centres ``k dq`` of the non-empty shells, ascending, and the
        mean of ``values`` in each; with ``counts``, ``(q_centres, mean, n)``, ``n`` the
        ``int64`` number of wavevectors per shell (>= 1).
    """
    if not np.isfinite(dq) or dq <= 0:
        raise ValueError(f"dq must be a finite number > 0 [1/length], got {dq!r}")
    q = np.asarray(q, dtype=np.float64)
    qn = np.hypot(q[:, 0], q[:, 1]) if q.ndim == 2 else np.abs(q)
    values = np.asarray(values)
    if values.shape[0] != qn.shape[0]:
        raise ValueError(f"q has {qn.shape[0]} entries but values has {values.shape[0]}")
    k = np.floor(qn / dq + 0.5).astype(np.int64)
    shells, inverse, n = np.unique(k, return_inverse=True, return_counts=True)
    if np.iscomplexobj(values):
        sums = np.bincount(inverse, weights=values.real) + 1j * np.bincount(
            inverse, weights=values.imag
        )
    else:
        sums = np.bincount(inverse, weights=values)
    if counts:
        return shells * dq, sums / n, n.astype(np.int64, copy=False)
    return shells * dq, sums / n


def first_peak(q: np.ndarray, S: np.ndarray) -> np.ndarray:
    """The wavevector q0 of the maximum of S(q) in its first (smallest-|q|) peak (science §4).

    A perfect lattice has S = N on every reciprocal-lattice vector, so "the maximum" is taken in
    the innermost shell that reaches half the global maximum: candidates are the q with
    ``S >= max(S) / 2``; the shell is ``|q| <= 1.15 q_min`` of those (the second Bragg shell of
    a triangular lattice is at sqrt(3) q_min); q0 is the largest S there. Ties (within 1e-9
    relative: the six equivalent peaks of a perfect crystal) go to the upper half plane
    (q_y > 0, or q_y = 0 and q_x > 0) and then to the smallest polar angle, so the result is
    deterministic.

    Args:
        q: ``(M, 2)`` wavevectors [1/length] (e.g. from :func:`structure_factor`).
        S: ``(M,)`` structure factor.

    Returns:
        ``(2,) numpy.ndarray`` q0 [1/length].
    """
    q = np.asarray(q, dtype=np.float64)
    S = np.asarray(S, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 2 or S.shape != (q.shape[0],) or q.shape[0] == 0:
        raise ValueError(
            f"first_peak needs q of shape (M, 2) and S of shape (M,), got {q.shape}, {S.shape}"
        )
    qn = np.hypot(q[:, 0], q[:, 1])
    candidates = S >= 0.5 * S.max()
    q_min = qn[candidates].min()
    shell = candidates & (qn <= 1.15 * q_min)
    best = S[shell].max()
    ties = np.flatnonzero(shell & (S >= best * (1.0 - 1e-9)))
    upper = (q[ties, 1] > 0) | ((q[ties, 1] == 0) & (q[ties, 0] > 0))
    angle = np.mod(np.arctan2(q[ties, 1], q[ties, 0]), 2.0 * np.pi)
    pick = ties[np.lexsort((angle, ~upper))[0]]
    return q[pick].copy()


def _box(box: object) -> tuple[float, float]:
    if hasattr(box, "Lx"):
        return float(box.Lx), float(box.Ly)
    Lx, Ly = (float(v) for v in np.asarray(box, dtype=np.float64).ravel()[:2])
    if not (np.isfinite(Lx) and np.isfinite(Ly) and Lx > 0 and Ly > 0):
        raise ValueError(f"box must be (Lx, Ly) with finite lengths > 0, got {box!r}")
    return Lx, Ly


def _positions(positions: np.ndarray) -> np.ndarray:
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim not in (2, 3) or pos.shape[-1] != 2 or pos.shape[-2] == 0:
        raise ValueError(f"positions must have shape (N, 2) or (T, N, 2), got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions contain NaN or inf")
    return pos


class StaticStructureFactor(Compute):
    """S(q) of science §4 accumulated over frames, with its radial average and Bragg peak q0.

    ``S(q) = (1/N) < |sum_j exp(-i q . r_j)|^2 >`` on every box-grid wavevector with
    ``0 < |q| <= q_max`` (:func:`structure_factor`, exact to ``eps``), averaged over the frames
    of every ``compute(..., reset=False)`` call.

    Args:
        q_max: largest |q| [1/length], > 0.
        dq: shell width of :attr:`S_radial` [1/length], default 0.01 (science §4).
        eps: tolerance of the non-uniform FFT, default 1e-12.

    Example:
        >>> from openactive.crystal import triangular_lattice
        >>> r, box = triangular_lattice(8, 8, 1.0)
        >>> sf = StaticStructureFactor(q_max=8.0).compute((box, r))
        >>> round(float(np.hypot(*sf.q0)), 6), round(float(sf.S_q.max()), 6)
        (7.255197, 64.0)
    """

    def __init__(self, q_max: float, dq: float = 0.01, *, eps: float = 1e-12) -> None:
        if not np.isfinite(q_max) or q_max <= 0:
            raise ValueError(f"q_max must be a finite number > 0 [1/length], got {q_max!r}")
        if not np.isfinite(dq) or dq <= 0:
            raise ValueError(f"dq must be a finite number > 0 [1/length], got {dq!r}")
        if not np.isfinite(eps) or not 0 < eps < 1:
            raise ValueError(f"eps must be in (0, 1), got {eps!r}")
        self._q_max, self._dq, self._eps = float(q_max), float(dq), float(eps)
        self._n_frames = 0

    def compute(self, system, reset: bool = True) -> StaticStructureFactor:
        """Add the frame(s) of ``system`` (see :func:`~openactive.analysis.from_system`)."""
        box, pos = from_system(system)
        if reset or self._n_frames == 0:
            self._n_frames, self._sum, self._box = 0, None, box
        elif box != self._box:
            raise ValueError(f"box {box} differs from the accumulated frames' {self._box}")
        for frame in pos if pos.ndim == 3 else pos[None]:
            q, S = structure_factor(frame, box, self._q_max, eps=self._eps)
            self._sum = S if self._sum is None else self._sum + S
            self._q = q
            self._n_frames += 1
        return self

    @property
    def q_max(self) -> float:
        """Largest |q| [1/length]."""
        return self._q_max

    @property
    def dq(self) -> float:
        """Shell width [1/length]."""
        return self._dq

    @property
    def eps(self) -> float:
        """Tolerance of the non-uniform FFT."""
        return self._eps

    @property
    def q(self) -> np.ndarray:
        """``(M, 2)`` wavevectors [1/length] (row-major in the grid index ``(m, n)``)."""
        self._require("q")
        return self._q

    @property
    def S_q(self) -> np.ndarray:
        """``(M,)`` S(q) averaged over the frames."""
        self._require("S_q")
        return self._sum / self._n_frames

    @property
    def q_radial(self) -> np.ndarray:
        """Shell centres ``k dq`` [1/length] of :attr:`S_radial`."""
        return radial_average(self.q, self.S_q, self._dq)[0]

    @property
    def S_radial(self) -> np.ndarray:
        """S averaged over the shells ``| |q| - k dq | < dq/2`` (science §4)."""
        return radial_average(self.q, self.S_q, self._dq)[1]

    @property
    def q0(self) -> np.ndarray:
        """``(2,)`` the first Bragg peak q0 [1/length] (:func:`first_peak`)."""
        return first_peak(self.q, self.S_q)

    def _repr_args(self) -> str:
        return f"q_max={self._q_max!r}, dq={self._dq!r}, eps={self._eps!r}"
