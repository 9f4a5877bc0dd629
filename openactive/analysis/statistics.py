"""Errors of correlated time series, the steady-state test and fits with covariance (science §4).

Series: :func:`autocorrelation`, :func:`integrated_autocorrelation_time` (Sokal's window),
:func:`block_error` (blocks several tau_int long), :func:`mean_error` (independent samples:
seeds). Steady state: :func:`plateau`, :func:`plateau_over_seeds`. Fits: :func:`power_law_fit`,
:func:`log_law_fit`, :func:`small_q_slope` (the small-q exponent of S(q)).

Convention: ``tau_int = 1/2 + sum_{t>=1} rho(t)`` in units of the sampling interval, so the
variance of the mean of ``n >> tau_int`` samples of variance ``sigma^2`` is
``2 tau_int sigma^2 / n``; white noise has ``tau_int = 1/2``, an AR(1) process
``x_t = phi x_{t-1} + noise`` has ``tau_int = (1 + phi) / (2 (1 - phi))``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields

import numpy as np

#: Sokal's window: the sum over rho(t) stops at the first lag M with M >= SOKAL_C tau_int(M).
SOKAL_C = 5.0
#: Default length of an automatic block [tau_int] (see :func:`block_error`).
MIN_BLOCK = 10.0
#: Default threshold of the steady-state test [standard errors of the drift].
PLATEAU_SIGMAS = 2.0


class _Result:
    """Mapping-style access (``r["error"]``) and a JSON-ready :meth:`as_dict`."""

    def __getitem__(self, key: str) -> object:
        return getattr(self, key)

    def as_dict(self) -> dict:
        """Plain dict of the fields, arrays as (nested) lists."""
        return {f.name: v.tolist() if isinstance(v := getattr(self, f.name), np.ndarray
                                                 | np.generic) else v for f in fields(self)}


def _series(series: object, name: str = "series", min_size: int = 2) -> np.ndarray:
    x = np.asarray(series)
    x = x.astype(np.complex128 if np.iscomplexobj(x) else np.float64)
    if x.ndim == 0 or x.shape[-1] < min_size:
        raise ValueError(f"{name} needs >= {min_size} values on its last axis, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be finite, got {int(np.sum(~np.isfinite(x)))} NaN/inf")
    return x


def _positive(value: float, name: str, unit: str = "") -> float:
    if isinstance(value, bool) or not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0{unit}, got {value!r}")
    return float(value)


def _integer(value: int, name: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or int(value) != value or not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


# ------------------------------------------------------------------------------- correlations
def autocorrelation(series: np.ndarray) -> np.ndarray:
    """Normalised autocorrelation ``rho(t) = C(t) / C(0)`` on the last axis, by FFT.

    ``C(t) = (1/n) sum_i Re(conj(dx_i) dx_{i+t})``, ``dx`` the deviation from the mean (the
    biased, positive-definite estimator); complex series (mode amplitudes) are allowed. A
    constant series (to 1e-12 of its largest value) has rho = 0 after lag 0 (tau_int = 1/2).

    Args:
        series: ``(..., n)`` samples at a fixed interval, n >= 2, finite.

    Returns:
        ``(..., n) numpy.ndarray``: rho at lags 0..n-1 [sampling intervals].
    """
    x = _series(series)
    n = x.shape[-1]
    f = np.fft.fft(x - x.mean(axis=-1, keepdims=True), n=2 * n, axis=-1)
    c = np.fft.ifft(f * np.conj(f), axis=-1)[..., :n].real / n
    flat = c[..., :1] <= (1e-12 * np.max(np.abs(x), axis=-1, keepdims=True)) ** 2
    rho = np.divide(c, c[..., :1], out=np.zeros_like(c), where=~flat)
    rho[..., 0] = 1.0
    return rho


def tau_from_autocorrelation(rho: np.ndarray, c: float = SOKAL_C) -> np.ndarray | float:
    """``tau_int = 1/2 + sum_{t=1}^{M} rho(t)`` with Sokal's automatic window, last axis.

    M is the first lag with ``M >= c tau_int(M)``: the noise of the sum grows like M, its
    truncation bias falls like ``exp(-M / tau)``; c ~ 5 balances them for exponential
    correlations (Sokal 1997). Reliable for series >~ 50 tau_int long: shorter ones come out
    (much) too small. Apply it to an autocorrelation averaged over equivalent series (the
    modes of one q shell) for their common tau_int.

    Args:
        rho: ``(..., n)`` normalised autocorrelation, as :func:`autocorrelation` gives.
        c: window factor, > 0, default 5.

    Returns:
        tau_int [sampling intervals]: a float for one series, else an array of shape ``(...)``.
    """
    c = _positive(c, "c")
    rho = np.asarray(rho, dtype=np.float64)
    if rho.ndim == 0 or rho.shape[-1] < 2:
        raise ValueError(f"rho needs >= 2 lags on its last axis, got shape {rho.shape}")
    tau = np.cumsum(rho, axis=-1) - 0.5
    lags = np.arange(rho.shape[-1])
    ok = (lags >= c * tau) & (lags >= 1)
    ok[..., -1] = True  # the last lag, if nothing earlier (a series too short for its tau)
    out = np.take_along_axis(tau, np.argmax(ok, axis=-1)[..., None], axis=-1)[..., 0]
    return float(out) if out.ndim == 0 else out


def integrated_autocorrelation_time(series: np.ndarray, c: float = SOKAL_C
                                    ) -> np.ndarray | float:
    """``tau_int = 1/2 + sum_{t=1}^{M} rho(t)`` of series on the last axis, Sokal's window.

    :func:`tau_from_autocorrelation` of :func:`autocorrelation`: M the first lag with
    ``M >= c tau_int(M)``, c = 5 by default.

    Args:
        series: ``(..., n)`` samples at a fixed interval, n >= 2, finite.
        c: window factor, > 0.

    Returns:
        tau_int [sampling intervals]: a float for a 1-D series, else one per series.

    Example:
        >>> rng = np.random.default_rng(0)
        >>> print(f"{integrated_autocorrelation_time(rng.standard_normal(100_000)):.2f}")
        0.50
    """
    return tau_from_autocorrelation(autocorrelation(series), c)


# ------------------------------------------------------------------------------- errors
@dataclass(frozen=True, eq=False)
class BlockEstimate(_Result):
    """Result of :func:`block_error`: the ``mean`` of the series and its standard ``error``
    [units of the series], ``n_blocks`` blocks of ``block_length`` samples, and each series'
    ``tau_int`` [sampling intervals]; mean, error, tau_int are arrays for several series."""

    mean: float | np.ndarray
    error: float | np.ndarray
    n_blocks: int
    block_length: int
    tau_int: float | np.ndarray


def _blocks(x: np.ndarray, length: int) -> np.ndarray:
    nb = x.shape[-1] // length
    return x[..., x.shape[-1] - nb * length:].reshape(*x.shape[:-1], nb, length).mean(axis=-1)


def block_error(series: np.ndarray, n_blocks: int | None = None, *,
                block_length: int | None = None, min_block: float = MIN_BLOCK
                ) -> BlockEstimate:
    """Mean of a correlated series and its standard error from consecutive block means.

    ``error = std(block means, ddof=1) / sqrt(n_blocks)``, blocks of equal length (the
    ``n mod block_length`` oldest samples are left out of the blocks, not of the mean). By
    default the block length is ``ceil(min_block tau_int)`` (the largest tau_int of the
    series when there are several): block means are then nearly independent. For exponential
    correlations a block of length L has a variance low by about ``tau_int / L``, so the
    default 10 tau_int keeps the error within ~5 % (3 tau_int: ~18 % low). Refused
    (ValueError): fewer than 2 values or 2 blocks, non-finite values.

    Args:
        series: ``(..., n)`` samples on the last axis, finite.
        n_blocks: number of blocks, in ``[2, n]``, instead of the automatic length.
        block_length: samples per block, in ``[1, n // 2]``, instead of the automatic length.
        min_block: automatic block length [tau_int], > 0, default 10.

    Returns:
        :class:`BlockEstimate`.
    """
    x = _series(series)
    n = x.shape[-1]
    tau = integrated_autocorrelation_time(x)
    if n_blocks is not None and block_length is not None:
        raise ValueError("give n_blocks or block_length, not both")
    if n_blocks is not None:
        length = n // _integer(n_blocks, "n_blocks", 2, n)
    elif block_length is not None:
        length = _integer(block_length, "block_length", 1, n // 2)
    else:
        m, t = _positive(min_block, "min_block", " [tau_int]"), float(np.max(tau))
        length = max(1, math.ceil(m * t))
        if n < 2 * length:
            raise ValueError(
                f"series of {n} samples holds fewer than 2 blocks of min_block * tau_int = "
                f"{m:g} * {t:.3g} samples: need n >= {2 * length}, or a smaller min_block "
                f"(> 0), or an explicit n_blocks in [2, {n}]")
    b = _blocks(x, length)
    err, mean = b.std(axis=-1, ddof=1) / math.sqrt(b.shape[-1]), x.mean(axis=-1)
    if x.ndim == 1:
        mean, err = mean.item(), float(err)
    return BlockEstimate(mean, err, b.shape[-1], length, tau)


def mean_error(samples: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error ``std(ddof=1) / sqrt(n)`` of independent samples (seeds' time
    averages, long blocks) along ``axis`` (>= 2 of them, finite).

    Returns:
        ``(mean, error)``, floats or arrays of the other axes' shape [units of the samples].
    """
    x = _series(np.moveaxis(np.asarray(samples), axis, -1), "samples")
    mean, err = x.mean(axis=-1), x.std(axis=-1, ddof=1) / math.sqrt(x.shape[-1])
    return (mean.item(), err.item()) if x.ndim == 1 else (mean, err)


# ------------------------------------------------------------------------------- steady state
@dataclass(frozen=True)
class Plateau(_Result):
    """Result of :func:`plateau` and :func:`plateau_over_seeds`.

    Attributes:
        drift: second-half mean minus first-half mean [units of the series] (``"trend"``: the
            fitted line's change between the halves' centres, the same for a linear drift;
            over seeds: the seeds' mean), ``error`` its standard error.
        sigmas: ``|drift| / error``; ``steady``: ``sigmas <= threshold`` [standard errors].
        method: ``"halves"`` or ``"trend"`` (``"mixed"`` over seeds of both).
        n_blocks, block_length: blocks per half (halves) or in all (trend), samples per block.
        n_seeds: number of series combined, 1 for :func:`plateau`.
    """

    drift: float
    error: float
    sigmas: float
    steady: bool
    threshold: float
    method: str
    n_blocks: int
    block_length: int
    n_seeds: int = 1


def _verdict(drift: float, error: float, threshold: float, **kw: object) -> Plateau:
    z = abs(drift) / error if error > 0 else (0.0 if drift == 0 else math.inf)
    return Plateau(float(drift), float(error), float(z), bool(z <= threshold), threshold, **kw)


def plateau(series: np.ndarray, *, method: str = "halves", n_blocks: int | None = None,
            min_block: float = MIN_BLOCK, threshold: float = PLATEAU_SIGMAS) -> Plateau:
    """Steady-state test of a series over its window: is its drift within errors of zero?

    ``"halves"`` (default): the means of the first and second halves, each with its
    :func:`block_error`, differ by ``drift`` with error ``hypot(e1, e2)``. ``"trend"``: a
    least-squares line through the block means against time, the block means taken as
    independent (error from their scatter about the line, >= 3 blocks). The automatic block
    length is ``ceil(min_block tau_int)``, tau_int of the series about its own linear trend (a
    drift would otherwise pass for a long correlation time). For stationary data the sigma
    count is about ``|N(0, 1)|``: the default threshold 2 passes ~95 % of steady series.

    Args:
        series: ``(n,)`` samples of the window (e.g. the run's second half), n >= 4, finite.
        method: ``"halves"`` or ``"trend"``.
        n_blocks: blocks per half (halves, in ``[2, n // 2]``) or in all (trend, in
            ``[3, n]``) instead of the automatic length.
        min_block: automatic block length [tau_int], > 0, default 10.
        threshold: steady when ``sigmas <= threshold``, > 0, default 2.

    Returns:
        :class:`Plateau`.
    """
    threshold = _positive(threshold, "threshold", " [standard errors]")
    if method not in ("halves", "trend"):
        raise ValueError(f"method must be 'halves' or 'trend', got {method!r}")
    x = _series(series, min_size=4)
    if x.ndim != 1 or np.iscomplexobj(x):
        raise ValueError(f"series must be a real 1-D array, got shape {x.shape}, {x.dtype}")
    n, t, half = x.size, np.arange(x.size, dtype=np.float64), x.size // 2
    if n_blocks is not None:
        hi = half if method == "halves" else n
        length = hi // _integer(n_blocks, "n_blocks", 2 if method == "halves" else 3, hi)
    else:
        m = _positive(min_block, "min_block", " [tau_int]")
        tau = integrated_autocorrelation_time(x - np.polyval(np.polyfit(t, x, 1), t))
        length = max(1, math.ceil(m * tau))
        if n < (need := (4 if method == "halves" else 3) * length):
            raise ValueError(
                f"series of {n} samples is too short for the {method} test with blocks of "
                f"min_block * tau_int = {m:g} * {tau:.3g} samples: need n >= {need}, a "
                f"smaller min_block (> 0), or n_blocks")
    if method == "halves":
        a, b = (block_error(part, n_blocks) if n_blocks is not None else
                block_error(part, block_length=length) for part in (x[:half], x[half:]))
        return _verdict(b.mean - a.mean, math.hypot(a.error, b.error), threshold,
                        method=method, n_blocks=a.n_blocks, block_length=a.block_length)
    means = _blocks(x, length)
    nb = means.size
    centres = (n - nb * length) + length * (np.arange(nb) + 0.5)
    coef, cov, _ = _least_squares(np.column_stack([centres, np.ones(nb)]), means, None)
    span = nb * length / 2.0
    return _verdict(coef[0] * span, math.sqrt(cov[0, 0]) * span, threshold, method=method,
                    n_blocks=nb, block_length=length)


def plateau_over_seeds(tests: Sequence[Plateau | Mapping], threshold: float = PLATEAU_SIGMAS
                       ) -> Plateau:
    """One steady-state test of a grid point from the :func:`plateau` tests of its seeds: the
    seeds' mean drift against its error ``sqrt(sum e_i^2) / n_seeds`` (asking every seed to
    pass at 2 sigma fails a steady point with 4 seeds and 2 quantities a third of the time).

    Args:
        tests: one :class:`Plateau` (or mapping with ``"drift"``, ``"error"``) per seed, >= 1.
        threshold: steady when ``sigmas <= threshold``, > 0, default 2.

    Returns:
        :class:`Plateau` with ``n_seeds`` = ``len(tests)``.
    """
    threshold = _positive(threshold, "threshold", " [standard errors]")
    if len(tests) == 0:
        raise ValueError("tests must hold >= 1 plateau test, got none")

    def get(t: Plateau | Mapping, key: str, default: object = None) -> object:
        return t.get(key, default) if isinstance(t, Mapping) else getattr(t, key)

    d = np.array([get(t, "drift") for t in tests], dtype=np.float64)
    e = np.array([get(t, "error") for t in tests], dtype=np.float64)
    methods = {get(t, "method", "halves") for t in tests}
    return _verdict(d.mean(), math.sqrt(np.sum(e**2)) / d.size, threshold,
                    method=methods.pop() if len(methods) == 1 else "mixed",
                    n_blocks=int(get(tests[0], "n_blocks", 0)),
                    block_length=int(get(tests[0], "block_length", 0)), n_seeds=int(d.size))


# ------------------------------------------------------------------------------- fits
def _least_squares(X: np.ndarray, y: np.ndarray, sigma: np.ndarray | None
                   ) -> tuple[np.ndarray, np.ndarray, float]:
    """Weighted least squares: coefficients, their covariance, chi2 / dof (see the fits)."""
    n, p = X.shape
    w = np.ones(n) if sigma is None else 1.0 / sigma
    A, b = X * w[:, None], y * w
    if np.linalg.matrix_rank(A) < p:
        raise ValueError("x must hold at least 2 distinct values (the fit is degenerate)")
    coef = np.linalg.lstsq(A, b, rcond=None)[0]
    chi2_dof = float(np.sum((b - A @ coef) ** 2) / (n - p)) if n > p else math.nan
    cov = np.linalg.inv(A.T @ A)
    return coef, cov * chi2_dof if sigma is None else cov, chi2_dof


def _points(x: object, y: object, yerr: object | None) -> tuple[np.ndarray, ...]:
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"x and y must be matching 1-D arrays, got {x.shape} and {y.shape}")
    if yerr is None:
        return x, y, None
    e = np.asarray(yerr, dtype=np.float64)
    if e.shape not in ((), y.shape):
        raise ValueError(f"yerr must be a scalar or match y's shape {y.shape}, got {e.shape}")
    return x, y, np.broadcast_to(e, y.shape)


@dataclass(frozen=True, eq=False)
class PowerLawFit(_Result):
    """Result of :func:`power_law_fit`, ``y = amplitude x^exponent``: ``exponent`` and
    ``amplitude`` [units of y / x^exponent] with their standard errors (the amplitude's
    ``A sigma(log A)``), ``log_amplitude``, the ``(2, 2)`` ``covariance`` of
    ``(exponent, log_amplitude)``, ``chi2_dof`` in log y (NaN without a degree of freedom),
    the ``range`` ``[x_min, x_max]`` and number ``n_points`` of the points used."""

    exponent: float
    exponent_error: float
    amplitude: float
    amplitude_error: float
    log_amplitude: float
    covariance: np.ndarray
    chi2_dof: float
    range: list
    n_points: int


def power_law_fit(x: np.ndarray, y: np.ndarray, yerr: np.ndarray | None = None,
                  lo: float | None = None, hi: float | None = None) -> PowerLawFit:
    """Least-squares ``log y = log A + p log x`` over ``lo <= x <= hi``.

    Points with ``x <= 0``, ``y <= 0`` or non-finite values are left out. With ``yerr``
    (standard errors of y, > 0) the fit is weighted by ``(y / yerr)^2`` (the error of log y to
    first order) and the covariance is the absolute ``(J^T W J)^-1``; without, it is the
    unweighted one scaled by chi2/dof (the residuals' variance), as ``numpy.polyfit(cov=True)``.

    Args:
        x: ``(K,)`` abscissae; y: ``(K,)`` values; yerr: ``(K,)`` or scalar errors of y.
        lo, hi: fit range of x (inclusive), default all.

    Returns:
        :class:`PowerLawFit`. Raises ValueError with fewer than 3 points (2 with yerr).
    """
    x, y, e = _points(x, y, yerr)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    keep &= (-np.inf if lo is None else lo) <= x
    keep &= x <= (np.inf if hi is None else hi)
    if keep.sum() < (need := 3 if e is None else 2):
        raise ValueError(f"the power-law fit needs >= {need} points with x > 0, y > 0 in "
                         f"[lo, hi] = [{lo}, {hi}], got {int(keep.sum())}")
    if e is not None and not np.all(np.isfinite(e[keep]) & (e[keep] > 0)):
        raise ValueError("yerr must be finite and > 0 on the fitted points")
    lx = np.log(x[keep])
    coef, cov, chi2 = _least_squares(np.column_stack([lx, np.ones(lx.size)]), np.log(y[keep]),
                                     None if e is None else e[keep] / y[keep])
    A = math.exp(coef[1])
    return PowerLawFit(float(coef[0]), float(np.sqrt(cov[0, 0])), A,
                       A * float(np.sqrt(cov[1, 1])), float(coef[1]), cov, chi2,
                       [float(x[keep].min()), float(x[keep].max())], int(keep.sum()))


@dataclass(frozen=True, eq=False)
class LogLawFit(_Result):
    """Result of :func:`log_law_fit`, ``y = offset + slope log x``: ``slope`` and ``offset``
    [units of y] with their standard errors (offset and its error 0 through the origin), the
    ``covariance`` of ``(slope, offset)`` (``(1, 1)``, the slope's, through the origin),
    ``chi2_dof`` (NaN without a degree of freedom) and ``n_points``."""

    slope: float
    slope_error: float
    offset: float
    offset_error: float
    covariance: np.ndarray
    chi2_dof: float
    n_points: int


def log_law_fit(x: np.ndarray, y: np.ndarray, yerr: np.ndarray | None = None,
                through_origin: bool = False) -> LogLawFit:
    """Least-squares ``y = b + C log x``, or ``y = C log x`` with ``through_origin``.

    Weighted by ``1 / yerr^2`` with the absolute covariance when ``yerr`` is given; else
    unweighted, the covariance scaled by chi2/dof (see :func:`power_law_fit`).

    Args:
        x: ``(K,)`` abscissae, finite and > 0 (e.g. system sizes or lengths).
        y: ``(K,)`` values, finite; yerr: ``(K,)`` or scalar standard errors of y, > 0.
        through_origin: fit the slope alone (``y = 0`` at ``x = 1``).

    Returns:
        :class:`LogLawFit`. Raises ValueError on bad points or too few (parameters + 1;
        with yerr, as many as parameters).
    """
    x, y, e = _points(x, y, yerr)
    if not (np.all(np.isfinite(x) & (x > 0)) and np.all(np.isfinite(y))):
        raise ValueError("x must be finite and > 0 and y finite")
    if e is not None and not np.all(np.isfinite(e) & (e > 0)):
        raise ValueError("yerr must be finite and > 0")
    if x.size < (need := (1 if through_origin else 2) + (e is None)):
        raise ValueError(f"the log-law fit needs >= {need} points, got {x.size}")
    X = np.log(x)[:, None] if through_origin else np.column_stack([np.log(x), np.ones(x.size)])
    coef, cov, chi2 = _least_squares(X, y, e)
    b, be = (0.0, 0.0) if through_origin else (float(coef[1]), float(np.sqrt(cov[1, 1])))
    return LogLawFit(float(coef[0]), float(np.sqrt(cov[0, 0])), b, be, cov, chi2, int(x.size))


def small_q_slope(q: np.ndarray, S: np.ndarray, n_shells: int = 10) -> dict:
    """Power law ``S = A q^slope`` fitted to the smallest-q shells of a radial average.

    Args:
        q: ``(K,)`` shell centres [1/length], ascending (as
            :func:`openactive.analysis.radial_average` gives).
        S: ``(K,)`` S(q) of the shells.
        n_shells: how many of the smallest shells with ``q > 0`` and ``S > 0`` to fit, >= 3.

    Returns:
        ``{"slope", "slope_error", "amplitude", "q_range": [q_min, q_max], "n_shells"}``: the
        least-squares slope of ``log S`` against ``log q``, its standard error
        ``sqrt(sum r^2 / (n - 2) / sum (x - xbar)^2)``, ``A`` [length^slope], and the range.
    """
    if isinstance(n_shells, bool) or int(n_shells) != n_shells or n_shells < 3:
        raise ValueError(f"n_shells must be an integer >= 3, got {n_shells!r}")
    q = np.asarray(q, dtype=np.float64)
    S = np.asarray(S, dtype=np.float64)
    if q.shape != S.shape or q.ndim != 1:
        raise ValueError(f"q and S must be matching 1D arrays, got {q.shape} and {S.shape}")
    ok = np.flatnonzero((q > 0) & (S > 0) & np.isfinite(S))
    pick = ok[np.argsort(q[ok], kind="stable")][: int(n_shells)]
    if pick.size < 3:
        raise ValueError(f"the small-q fit needs 3 shells with q > 0 and S > 0, got {pick.size}")
    x, y = np.log(q[pick]), np.log(S[pick])
    xm = x - x.mean()
    slope = float(np.sum(xm * (y - y.mean())) / np.sum(xm * xm))
    intercept = float(y.mean() - slope * x.mean())
    resid = y - intercept - slope * x
    error = float(np.sqrt(np.sum(resid**2) / max(pick.size - 2, 1) / np.sum(xm * xm)))
    return {"slope": slope, "slope_error": error, "amplitude": float(np.exp(intercept)),
            "q_range": [float(q[pick].min()), float(q[pick].max())],
            "n_shells": int(pick.size)}
