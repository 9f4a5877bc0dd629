"""Density fluctuations in windows: the number variance sigma^2(R) of the points in discs of
radius R, the direct-space measure of hyperuniformity (Torquato and Stillinger, Phys. Rev. E
68, 041113 (2003)).

For points of density rho in 2D, sigma^2(R) = <N(R)^2> - <N(R)>^2 grows as the window's area,
rho pi R^2, for Poisson points and for any S(0) > 0; a hyperuniform system grows slower: as
R log R for S ~ q, as R (the window's perimeter) for S ~ q^alpha with alpha > 1 (pair-wise
forcing's S ~ q^2, crystals), as R^(2 - alpha) for 0 < alpha < 1. :class:`NumberVariance`
places window centres uniformly in the periodic box (a fixed seed: a reproducible estimate)
and counts the points in each with a periodic k-d tree; the exponent of sigma^2(R) ~ R^lambda
(:meth:`NumberVariance.exponent`) is then 2 without hyperuniformity and below 2 with it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from openactive.analysis.statistics import power_law_fit
from openactive.analysis.system import from_system
from openactive.errors import NotComputedError

__all__ = ["NumberVariance", "number_variance"]


class NumberVariance:
    """sigma^2(R) of the points in discs of radius R, averaged over frames (freud style).

    Args:
        radii: window radii [length], increasing, each below half the shorter box side.
        windows: window centres per frame (uniform in the box), default 4000.
        seed: seed of the centres.
    """

    def __init__(self, radii: np.ndarray, windows: int = 4000, seed: int = 0) -> None:
        r = np.asarray(radii, dtype=np.float64).ravel()
        if r.size == 0 or not np.all(np.isfinite(r)) or np.any(r <= 0) or np.any(np.diff(r) <= 0):
            raise ValueError(f"radii must be finite, > 0 and increasing [length], got {radii!r}")
        if isinstance(windows, bool) or int(windows) != windows or windows < 2:
            raise ValueError(f"windows must be an integer >= 2, got {windows!r}")
        self.radii, self.windows = r, int(windows)
        self._rng = np.random.default_rng(seed)
        self._sum = self._sum2 = None
        self._count = 0
        self._density: list[float] = []

    def compute(self, system: Any, reset: bool = True) -> NumberVariance:
        """Count the points of ``system`` (a Frame, a Trajectory, a ``(box, positions)``
        pair or a GSD frame) in the windows of each frame; returns ``self``."""
        from scipy.spatial import cKDTree

        box, positions = from_system(system)
        L = np.asarray(box, dtype=np.float64)
        if self.radii[-1] >= 0.5 * L.min():
            raise ValueError(f"radii must stay below half the box's shorter side "
                             f"{0.5 * L.min():g}, got {self.radii[-1]:g}")
        if reset:
            self._sum = self._sum2 = None
            self._count, self._density = 0, []
        frames = positions[None] if positions.ndim == 2 else positions
        for frame in frames:
            tree = cKDTree(np.mod(frame, L), boxsize=L)
            centres = self._rng.uniform(0.0, 1.0, (self.windows, 2)) * L
            counts = np.stack([tree.query_ball_point(centres, r, return_length=True)
                               for r in self.radii], axis=1).astype(np.float64)
            s, s2 = counts.sum(axis=0), (counts**2).sum(axis=0)
            self._sum = s if self._sum is None else self._sum + s
            self._sum2 = s2 if self._sum2 is None else self._sum2 + s2
            self._count += self.windows
            self._density.append(frame.shape[0] / float(L[0] * L[1]))
        return self

    def _need(self) -> None:
        if self._count == 0:
            raise NotComputedError("NumberVariance: call compute() first")

    @property
    def mean(self) -> np.ndarray:
        """<N(R)> per radius."""
        self._need()
        return self._sum / self._count

    @property
    def variance(self) -> np.ndarray:
        """sigma^2(R) = <N^2> - <N>^2 per radius (over every window of every frame)."""
        self._need()
        m = self._sum / self._count
        return self._sum2 / self._count - m * m

    @property
    def poisson(self) -> np.ndarray:
        """rho pi R^2, the number variance of Poisson points of the same density."""
        self._need()
        return float(np.mean(self._density)) * np.pi * self.radii**2

    def exponent(self, lo: float | None = None, hi: float | None = None) -> dict[str, Any]:
        """The exponent lambda of sigma^2(R) ~ R^lambda over ``[lo, hi]`` (default: every
        radius), a least-squares power law (:func:`~openactive.analysis.statistics.
        power_law_fit`, its error from the residuals): 2 without hyperuniformity, 1 for
        S ~ q^alpha with alpha > 1."""
        fit = power_law_fit(self.radii, self.variance, lo=lo, hi=hi)
        return {"exponent": fit.exponent, "exponent_error": fit.exponent_error,
                "R_range": list(fit.range), "n_radii": fit.n_points}


def number_variance(system: Any, radii: np.ndarray, windows: int = 4000,
                    seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``(radii, sigma^2(R))`` of one frame or a trajectory (:class:`NumberVariance`)."""
    nv = NumberVariance(radii, windows, seed).compute(system)
    return nv.radii, nv.variance
