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

#: Blocks of a block error, and per half-window of the plateau test, at most ...
N_BLOCKS = 5
#: ... and each block at least this many correlation times T long (the larger of the series'
#: own, tau_int - 1/2 with Sokal's window, and a physical one the caller knows, e.g. the
#: crystal's slowest relaxation): for exponential correlations the block error is then low by
#: ~1/6 at most, where blocks shorter than T would be independent in name only.
MIN_TAU_BLOCKS = 3.0
#: Two windows agree when their means differ by at most this many combined standard errors.
PLATEAU_SIGMAS = statistics.PLATEAU_SIGMAS
#: A run counts as a solid (for the plateau of <u^2>, and the melting interval) above this Psi_6.
SOLID_PSI6 = 0.5


def block_length(n: int, series: np.ndarray, n_blocks: int = N_BLOCKS,
                 tau: float | None = None) -> tuple[int, float]:
    """``(samples per block, T)`` for ``n`` samples of ``series``: ``n // n_blocks``, or longer
    where :data:`MIN_TAU_BLOCKS` correlation times need it. T [samples] is the larger of the
    series' own, ``tau_int - 1/2`` (:func:`~openactive.analysis.statistics.
    integrated_autocorrelation_time` about its linear trend; 0 for white noise, the
    exponential's time for a long one; too small for series shorter than ~50 T), and ``tau``
    (a known correlation time [samples], or None)."""
    x = np.asarray(series, dtype=np.float64).ravel()
    own = 0.5
    if x.size >= 4:
        t = np.arange(x.size, dtype=np.float64)
        own = float(statistics.integrated_autocorrelation_time(
            x - np.polyval(np.polyfit(t, x, 1), t)))
    T = max(own - 0.5, float(tau or 0.0))
    return max(1, n // max(int(n_blocks), 1), math.ceil(MIN_TAU_BLOCKS * T)), T


def block_mean(series: Sequence[float], n_blocks: int = N_BLOCKS,
               tau: float | None = None) -> tuple[float, float]:
    """Mean of a time series and its error from consecutive equal blocks: at most
    ``n_blocks``, each at least :data:`MIN_TAU_BLOCKS` correlation times (:func:`block_length`;
    ``tau`` a known correlation time [samples]).

    Returns:
        ``(mean, error)`` [units of the series]; error = std(block means, ddof=1) /
        sqrt(blocks), NaN with fewer than 2 blocks (a series shorter than 2 blocks of 3
        correlation times says nothing of its error).
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    if x.size < 2:
        return (float(x.mean()) if x.size else math.nan), math.nan
    length, _ = block_length(x.size, x, n_blocks, tau)
    if x.size // length < 2:
        return float(x.mean()), math.nan
    est = statistics.block_error(x, block_length=length)
    return float(est.mean), float(est.error)


def plateau_halves(series: Sequence[float], n_blocks: int = N_BLOCKS,
                   tau: float | None = None) -> dict[str, Any]:
    """Steady-state test of a series over the steady window: its two halves' means agree
    within :data:`PLATEAU_SIGMAS` combined block errors (blocks as :func:`block_mean`'s, at
    most ``n_blocks`` per half; ``tau`` a known correlation time [samples]).

    :func:`openactive.analysis.statistics.plateau` (``method="halves"``), with each half's
    mean and error.

    Returns:
        ``{"first": [mean, err], "second": [mean, err], "difference_sigmas", "steady",
        "block_length", "tau_int"}``; ``steady`` None (undecided) where a half holds fewer
        than 2 blocks (the window is shorter than 4 blocks of 3 correlation times), False for
        fewer than 4 values.
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    half = x.size // 2
    m1, m2 = (float(p.mean()) if p.size else math.nan for p in (x[:half], x[half:]))
    if half < 2:
        return {"first": [m1, math.nan], "second": [m2, math.nan],
                "difference_sigmas": math.nan, "steady": False, "block_length": 0,
                "tau_int": math.nan}
    length, tau_int = block_length(half, x, n_blocks, tau)
    if half // length < 2:
        return {"first": [m1, math.nan], "second": [m2, math.nan],
                "difference_sigmas": math.nan, "steady": None, "block_length": length,
                "tau_int": tau_int}
    nb = half // length
    test = statistics.plateau(x, n_blocks=nb, threshold=PLATEAU_SIGMAS)
    a, b = (statistics.block_error(part, n_blocks=nb) for part in (x[:half], x[half:]))
    return {"first": [float(a.mean), float(a.error)], "second": [float(b.mean), float(b.error)],
            "difference_sigmas": float(test.sigmas), "steady": bool(test.steady),
            "block_length": length, "tau_int": tau_int}


def plateau_seeds(tests: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One steady-state test of a grid point from the :func:`plateau_halves` tests of its
    seeds: the seed mean of (second - first half) against its combined block error,
    sqrt(sum(e1^2 + e2^2)) / n_seeds (:func:`openactive.analysis.statistics.plateau_over_seeds`;
    asking every seed to pass at 2 sigma would fail a steady point with 4 seeds and 2
    quantities a third of the time). Undecided (``steady`` None) if any seed's test is.

    Returns:
        ``{"difference": [mean, err], "difference_sigmas", "n_seeds", "steady"}``.
    """
    if any(t.get("steady", False) is None for t in tests):
        d = [t["second"][0] - t["first"][0] for t in tests]
        return {"difference": [float(np.mean(d)), math.nan], "difference_sigmas": math.nan,
                "n_seeds": len(tests), "steady": None}
    test = statistics.plateau_over_seeds(
        [{"drift": t["second"][0] - t["first"][0],
          "error": math.hypot(t["first"][1], t["second"][1])} for t in tests],
        threshold=PLATEAU_SIGMAS)
    return {"difference": [test.drift, test.error], "difference_sigmas": test.sigmas,
            "n_seeds": test.n_seeds, "steady": test.steady}


def over_seeds(per_seed: Sequence[float], series: Sequence[float] | None = None,
               tau: float | None = None) -> dict:
    """Mean and standard error over seeds (n >= 2,
    :func:`openactive.analysis.statistics.mean_error`), or the one seed's value with the
    :func:`block_mean` error of its ``series`` (``tau``: a known correlation time of it
    [samples]).

    Returns:
        ``{"mean", "err", "error"}``, ``"error"`` saying which error it is.
    """
    v = np.asarray(per_seed, dtype=np.float64)
    if v.size >= 2:
        mean, err = statistics.mean_error(v)
        return {"mean": float(mean), "err": float(err),
                "error": f"standard error over {v.size} seeds"}
    mean, err = block_mean(series if series is not None else v, tau=tau)
    return {"mean": float(v[0]) if v.size else mean, "err": err,
            "error": f"block error (up to {N_BLOCKS} blocks of the steady window, each >= "
                     f"{MIN_TAU_BLOCKS:g} correlation times; one seed)"}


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
