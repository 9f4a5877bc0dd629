"""The statistics of the scene summaries (science §4), in the format the summaries record.

Each wraps :mod:`openactive.analysis.statistics` with the study's choices: block errors of
:data:`N_BLOCKS` equal blocks (:func:`block_mean`), the plateau test of the steady window's
halves (:func:`plateau_halves`) and of a grid point's seeds together
(:func:`plateau_seeds`), the mean over seeds with its error (:func:`over_seeds`), a power law
over a stated range (:func:`power_law`); and the melting interval on an f grid
(:func:`melting_interval`), a measurement at every f of a part (:func:`over_f`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from openactive.analysis import statistics

#: Blocks of a block error, and per half-window of the plateau test.
N_BLOCKS = 5
#: Two windows agree when their means differ by at most this many combined standard errors.
PLATEAU_SIGMAS = statistics.PLATEAU_SIGMAS
#: A run counts as a solid (for the plateau of <u^2>, and the melting interval) above this Psi_6.
SOLID_PSI6 = 0.5


def block_mean(series: Sequence[float], n_blocks: int = N_BLOCKS) -> tuple[float, float]:
    """Mean of a time series and its error from ``n_blocks`` consecutive equal blocks.

    :func:`openactive.analysis.statistics.block_error` with ``min(n_blocks, n)`` blocks.

    Returns:
        ``(mean, error)`` [units of the series]; error = std(block means, ddof=1) /
        sqrt(blocks), NaN with fewer than 2 values.
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    n = min(int(n_blocks), x.size)
    if n < 2:
        return (float(x.mean()) if x.size else math.nan), math.nan
    est = statistics.block_error(x, n_blocks=n)
    return float(est.mean), float(est.error)


def plateau_halves(series: Sequence[float], n_blocks: int = N_BLOCKS) -> dict[str, Any]:
    """Steady-state test of a series over the steady window: its two halves' means agree
    within :data:`PLATEAU_SIGMAS` combined block errors (``n_blocks`` blocks per half).

    :func:`openactive.analysis.statistics.plateau` (``method="halves"``), with each half's
    mean and error.

    Returns:
        ``{"first": [mean, err], "second": [mean, err], "difference_sigmas", "steady"}``
        (a series of fewer than 4 values: NaN errors, not steady).
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    half = x.size // 2
    nb = min(int(n_blocks), half)
    if nb < 2:
        m1, m2 = (float(p.mean()) if p.size else math.nan for p in (x[:half], x[half:]))
        return {"first": [m1, math.nan], "second": [m2, math.nan],
                "difference_sigmas": math.nan, "steady": False}
    test = statistics.plateau(x, n_blocks=nb, threshold=PLATEAU_SIGMAS)
    a, b = (statistics.block_error(part, n_blocks=nb) for part in (x[:half], x[half:]))
    return {"first": [float(a.mean), float(a.error)], "second": [float(b.mean), float(b.error)],
            "difference_sigmas": float(test.sigmas), "steady": bool(test.steady)}


def plateau_seeds(tests: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One steady-state test of a grid point from the :func:`plateau_halves` tests of its
    seeds: the seed mean of (second - first half) against its combined block error,
    sqrt(sum(e1^2 + e2^2)) / n_seeds (:func:`openactive.analysis.statistics.plateau_over_seeds`;
    asking every seed to pass at 2 sigma would fail a steady point with 4 seeds and 2
    quantities a third of the time).

    Returns:
        ``{"difference": [mean, err], "difference_sigmas", "n_seeds", "steady"}``.
    """
    test = statistics.plateau_over_seeds(
        [{"drift": t["second"][0] - t["first"][0],
          "error": math.hypot(t["first"][1], t["second"][1])} for t in tests],
        threshold=PLATEAU_SIGMAS)
    return {"difference": [test.drift, test.error], "difference_sigmas": test.sigmas,
            "n_seeds": test.n_seeds, "steady": test.steady}


def over_seeds(per_seed: Sequence[float], series: Sequence[float] | None = None) -> dict:
    """Mean and standard error over seeds (n >= 2,
    :func:`openactive.analysis.statistics.mean_error`), or the one seed's value with the
    :func:`block_mean` error of its ``series``.

    Returns:
        ``{"mean", "err", "error"}``, ``"error"`` saying which error it is.
    """
    v = np.asarray(per_seed, dtype=np.float64)
    if v.size >= 2:
        mean, err = statistics.mean_error(v)
        return {"mean": float(mean), "err": float(err),
                "error": f"standard error over {v.size} seeds"}
    mean, err = block_mean(series if series is not None else v)
    return {"mean": float(v[0]) if v.size else mean, "err": err,
            "error": f"block error ({N_BLOCKS} blocks of the steady window, one seed)"}


def power_law(x: Sequence[float], y: Sequence[float], lo: float, hi: float) -> dict[str, Any]:
    """``y = A x^slope`` fitted over ``lo <= x <= hi`` (positive, finite points only),
    :func:`openactive.analysis.statistics.power_law_fit`; slope error from the residuals.

    Returns:
        ``{"slope", "slope_error", "amplitude", "range": [x_min, x_max], "n_points"}``.
    """
    fit = statistics.power_law_fit(x, y, lo=lo, hi=hi)
    return {"slope": fit.exponent, "slope_error": fit.exponent_error,
            "amplitude": fit.amplitude, "range": fit.range, "n_points": fit.n_points}


def melting_interval(f: Sequence[float], psi6: Sequence[float], threshold: float = 0.5
                     ) -> list[float] | None:
    """``[lo, hi]``: the largest f whose Psi_6 >= ``threshold`` below the smallest larger f
    whose Psi_6 < ``threshold`` (None if the grid does not bracket melting)."""
    pairs = sorted(zip(f, psi6, strict=True))
    for (f1, p1), (f2, p2) in zip(pairs, pairs[1:], strict=False):
        if p1 >= threshold > p2:
            return [float(f1), float(f2)]
    return None


def over_f(part: Any, point: Callable[[float, list], tuple[dict, Any]]
           ) -> tuple[list[dict], list[Any]]:
    """``point(f, runs)`` -> ``(values, curve)`` at every f of a :class:`~openactive.study.Part`
    (the runs of its seeds), in increasing f.

    Returns:
        The points (``{"f": f, **values}``) and the curves.
    """
    points, curves = [], []
    for f in part.values("f"):
        values, curve = point(f, part.select(f=f))
        points.append({"f": f, **values})
        curves.append(curve)
    return points, curves
