"""Statistics of correlated series and fits with covariance against exact cases (science §4).

Convention: tau_int = 1/2 + sum_{t>=1} rho(t) [samples], so an AR(1) process
x_t = phi x_{t-1} + e_t has tau_int = (1 + phi) / (2 (1 - phi)) and white noise 1/2; the exact
variance of the mean of m consecutive AR(1) samples is v(m) below.
"""

import json

import numpy as np
import pytest
from scipy.optimize import curve_fit
from scipy.signal import lfilter

from openactive.analysis import (
    autocorrelation,
    block_error,
    integrated_autocorrelation_time,
    log_law_fit,
    mean_error,
    plateau,
    plateau_over_seeds,
    power_law_fit,
    tau_from_autocorrelation,
)
from openactive.analysis.statistics import Plateau

PHI, N, SERIES = 0.8, 20_000, 200
TAU = (1 + PHI) / (2 * (1 - PHI))  # 4.5 samples


def ar1(phi: float, shape: tuple[int, ...], seed: int) -> np.ndarray:
    """Stationary AR(1) with unit innovations (500 samples of burn-in: phi^500 ~ 1e-49)."""
    e = np.random.default_rng(seed).standard_normal(shape[:-1] + (shape[-1] + 500,))
    return lfilter([1.0], [1.0, -phi], e, axis=-1)[..., 500:]


def var_of_mean(m: int, phi: float = PHI) -> float:
    """Exact variance of the mean of m consecutive samples of the stationary AR(1)."""
    s2 = 1.0 / (1.0 - phi**2)
    return s2 / m * ((1 + phi) / (1 - phi) - 2 * phi * (1 - phi**m) / (m * (1 - phi) ** 2))


@pytest.fixture(scope="module")
def series() -> np.ndarray:
    return ar1(PHI, (SERIES, N), 1)


def test_tau_int_of_ar1_and_white_noise(series):
    tau = integrated_autocorrelation_time(series)
    assert tau.shape == (SERIES,)
    # Sokal: each estimate scatters by sqrt(2 (2M + 1) / n) ~ 7 % (M ~ 5 tau = 23), so the mean
    # of 200 by ~0.5 %; the window's truncation bias is -phi^(M+1) / (1 - phi) / tau ~ -0.5 %
    assert tau.mean() == pytest.approx(TAU, rel=0.03)
    assert 0.03 < tau.std() / TAU < 0.12
    white = integrated_autocorrelation_time(np.random.default_rng(2).standard_normal(100_000))
    assert isinstance(white, float)
    assert white == pytest.approx(0.5, abs=0.03)  # M = 3: scatter 0.5 sqrt(14 / 1e5) = 0.006
    # the exact autocorrelation phi^t gives the truncated sum exactly: M = 23 for phi = 0.8
    rho = PHI ** np.arange(200)
    tau_m = 0.5 + np.cumsum(rho[1:])
    m = 1 + int(np.argmax(np.arange(1, 200) >= 5 * tau_m))
    assert tau_from_autocorrelation(rho) == pytest.approx(tau_m[m - 1], rel=1e-12)
    assert tau_from_autocorrelation(rho) == pytest.approx(TAU - PHI ** (m + 1) / (1 - PHI))
    # a constant series is uncorrelated by convention; complex series are allowed
    assert integrated_autocorrelation_time(np.full(50, 0.1)) == 0.5
    z = series[0] + 1j * series[1]
    assert autocorrelation(z)[1] == pytest.approx(
        (autocorrelation(series[0])[1] * series[0].var() + autocorrelation(series[1])[1]
         * series[1].var()) / (series[0].var() + series[1].var()), rel=1e-10)


def test_block_error_of_ar1_matches_the_exact_variance_of_the_mean(series):
    # with a fixed block length L the expectation of error^2 is exact:
    # (v(L) - v(nb L)) / (nb - 1); each estimate scatters by sqrt(2 / (nb - 1)) ~ 7 %, the
    # mean over 200 series by 0.5 %
    L = 45  # 10 tau
    est = block_error(series, block_length=L)
    nb = N // L
    assert (est.n_blocks, est.block_length) == (nb, L) and est.error.shape == (SERIES,)
    expected = (var_of_mean(L) - var_of_mean(nb * L)) / (nb - 1)
    assert np.mean(est.error**2) == pytest.approx(expected, rel=0.03)
    np.testing.assert_allclose(est.mean, series.mean(axis=1), rtol=1e-12)
    # the automatic length (10 tau_int, the largest of the series) gives the true error of the
    # mean within the documented bias, ~tau / L = 10 % low in variance, 5 % in error
    auto = block_error(series)
    assert auto.block_length >= 10 * TAU
    ratio = np.sqrt(np.mean(auto.error**2) / var_of_mean(N))
    assert 0.9 < ratio < 1.02
    one = block_error(series[0])
    assert one.block_length == int(np.ceil(10 * one.tau_int)) and isinstance(one.error, float)


def test_block_error_of_white_noise():
    sigma, n = 2.0, 100_000
    x = sigma * np.random.default_rng(3).standard_normal(n)
    est = block_error(x)
    # tau = 1/2: blocks of 5 or 6 samples, ~18 000 blocks: the error scatters by 0.5 %
    assert est.block_length in (5, 6)
    used = est.n_blocks * est.block_length
    assert est.error == pytest.approx(sigma / np.sqrt(used), rel=0.03)
    assert est.mean == pytest.approx(x.mean(), rel=1e-12)
    # explicit number of blocks: exactly std(block means, ddof=1) / sqrt(n_blocks)
    est = block_error(x, 100)
    blocks = x.reshape(100, 1000).mean(axis=1)
    assert est.error == pytest.approx(blocks.std(ddof=1) / 10, rel=1e-12)
    two = block_error(np.stack([x, 3 * x]), 100)
    np.testing.assert_allclose(two.error, [est.error, 3 * est.error], rtol=1e-12)
    assert json.dumps(two.as_dict()) and two["n_blocks"] == 100
    m, e = mean_error(blocks)
    assert (m, e) == (pytest.approx(blocks.mean()), pytest.approx(blocks.std(ddof=1) / 10))
    m2, e2 = mean_error(np.stack([blocks, 2 * blocks], axis=1))
    np.testing.assert_allclose(e2, [e, 2 * e], rtol=1e-12)


def test_plateau_passes_stationary_ar1(series):
    # steady series: the sigma count is ~|N(0, 1)| (errors ~5 % low, see above): ~94 % pass at
    # 2 sigma (200 series: binomial scatter 1.7 %) and <z^2> ~ 1.1 (scatter sqrt(2 / 200) = 0.1)
    for method in ("halves", "trend"):
        tests = [plateau(x, method=method) for x in series]
        assert np.mean([t.steady for t in tests]) > 0.87
        assert 0.7 < np.mean([t.sigmas**2 for t in tests]) < 1.5
        assert all(t.block_length >= 10 * 0.8 * TAU for t in tests)
        combined = plateau_over_seeds(tests[:4])
        assert combined.n_seeds == 4 and combined.method == method


def test_plateau_flags_a_linear_drift():
    x = ar1(PHI, (N,), 4)
    # error of the halves' difference: sqrt(2) sqrt(2 tau s^2 / (N / 2)), s^2 = 1 / (1 - phi^2)
    error = np.sqrt(2 * 2 * TAU / (1 - PHI**2) / (N / 2))
    drift = 10 * error  # a ramp whose halves differ by 10 standard errors
    y = x + drift * np.arange(N) / (N / 2)
    for method in ("halves", "trend"):
        t = plateau(y, method=method)
        assert not t.steady and t.sigmas > 5  # 10 +- 1.2 (trend's error ~15 % larger)
        assert abs(t.drift - drift) < 5 * t.error
        assert t.error == pytest.approx(error, rel=0.3)
    # detrended tau: a steep ramp over little noise is a drift, not a long correlation time
    y = np.linspace(0, 1, 1000) + 0.01 * np.random.default_rng(5).standard_normal(1000)
    ramp = plateau(y)
    assert ramp.drift == pytest.approx(0.5, rel=0.01) and ramp.block_length <= 10
    # halves: the ramp inside each half spreads its ~83 block means by 0.5 / sqrt(12), so the
    # error is ~sqrt(2) 0.144 / sqrt(83) = 0.022 and the drift ~22 sigma; the trend's error is
    # the noise's alone
    assert not ramp.steady and ramp.sigmas > 15
    assert plateau(y, method="trend").sigmas > 500  # 0.5 / 5.5e-4 ~ 900
    assert plateau(x, n_blocks=5).n_blocks == 5


def test_plateau_over_seeds_combines_the_errors():
    tests = [Plateau(d, e, abs(d) / e, True, 2.0, "halves", 5, 10)
             for d, e in [(0.1, 0.1), (0.3, 0.2), (-0.1, 0.2), (0.5, 0.1)]]
    out = plateau_over_seeds(tests)
    err = np.sqrt(0.01 + 0.04 + 0.04 + 0.01) / 4
    assert out.drift == pytest.approx(0.2) and out.error == pytest.approx(err)
    assert out.sigmas == pytest.approx(0.2 / err) and not out.steady  # 2.53 sigma
    assert plateau_over_seeds(tests, threshold=3.0).steady
    as_maps = plateau_over_seeds([{"drift": t.drift, "error": t.error} for t in tests])
    assert as_maps.sigmas == pytest.approx(out.sigmas) and as_maps.n_seeds == 4


X = np.logspace(-1, 1, 20)


def test_power_law_fit_exact_and_against_scipy():
    fit = power_law_fit(X, 2.5 * X**-1.7)
    assert fit.exponent == pytest.approx(-1.7, rel=1e-12)
    assert fit.amplitude == pytest.approx(2.5, rel=1e-12)
    assert fit.chi2_dof < 1e-25 and fit.n_points == 20 and fit.range == [X[0], X[-1]]
    y = 2.5 * X**-1.7
    y[3], y[4] = 0.0, np.nan
    fit = power_law_fit(X, y, np.full(20, 0.1), lo=0.15, hi=5.0)
    inside = (X >= 0.15) & (X <= 5.0)
    assert fit.n_points == inside.sum() - 2 and fit.exponent == pytest.approx(-1.7, rel=1e-12)

    rng = np.random.default_rng(6)
    yerr = 0.05 * 2.5 * X**-1.7 * (1 + X / 10)
    y = 2.5 * X**-1.7 + yerr * rng.standard_normal(X.size)
    lx, ly, s = np.log(X), np.log(y), yerr / y
    # unweighted: numpy.polyfit(cov=True) scales by chi2 / (n - 2), as documented
    c, cov = np.polyfit(lx, ly, 1, cov=True)
    fit = power_law_fit(X, y)
    np.testing.assert_allclose([fit.exponent, fit.log_amplitude], c, rtol=1e-10)
    # (X is symmetric in log x: the off-diagonal covariance is zero up to rounding)
    np.testing.assert_allclose(fit.covariance, cov, rtol=1e-10, atol=1e-12 * cov.max())
    assert fit.amplitude_error == pytest.approx(fit.amplitude * np.sqrt(cov[1, 1]), rel=1e-12)
    # weighted: absolute covariance, as curve_fit(absolute_sigma=True) in log y (linear model,
    # exact Jacobian: converged to rounding)
    def line(t, p, a):
        return a + p * t

    def jac(t, p, a):
        return np.column_stack([t, np.ones_like(t)])

    popt, pcov = curve_fit(line, lx, ly, p0=[-1, 1], sigma=s, absolute_sigma=True, jac=jac)
    fit = power_law_fit(X, y, yerr)
    np.testing.assert_allclose([fit.exponent, fit.log_amplitude], popt, rtol=1e-8)
    np.testing.assert_allclose(fit.covariance, pcov, rtol=1e-8, atol=1e-12 * pcov.max())
    c, cov = np.polyfit(lx, ly, 1, w=1 / s, cov="unscaled")
    np.testing.assert_allclose(fit.covariance, cov, rtol=1e-10, atol=1e-12 * cov.max())
    chi2 = np.sum(((ly - line(lx, *c)) / s) ** 2) / (X.size - 2)
    assert fit.chi2_dof == pytest.approx(chi2, rel=1e-10)
    assert fit.exponent_error == pytest.approx(np.sqrt(cov[0, 0]), rel=1e-10)
    assert json.dumps(fit.as_dict()) and fit["exponent"] == fit.exponent


def test_log_law_fit_exact_and_against_scipy():
    N_ = np.array([64, 256, 1024, 4096, 16384, 65536], dtype=float)
    fit = log_law_fit(N_, 0.3 + 0.05 * np.log(N_))
    assert (fit.slope, fit.offset) == (pytest.approx(0.05, rel=1e-12), pytest.approx(0.3))
    assert fit.chi2_dof < 1e-28 and fit.covariance.shape == (2, 2) and fit.n_points == 6
    fit = log_law_fit(N_, 0.05 * np.log(N_), through_origin=True)
    assert fit.slope == pytest.approx(0.05, rel=1e-12) and fit.offset == 0.0
    assert fit.covariance.shape == (1, 1)

    rng = np.random.default_rng(7)
    yerr = 0.01 * (1 + np.arange(6) / 3)
    y = 0.3 + 0.05 * np.log(N_) + yerr * rng.standard_normal(6)
    l = np.log(N_)
    c, cov = np.polyfit(l, y, 1, cov=True)
    fit = log_law_fit(N_, y)
    np.testing.assert_allclose([fit.slope, fit.offset], c, rtol=1e-10)
    np.testing.assert_allclose(fit.covariance, cov, rtol=1e-10)
    popt, pcov = curve_fit(lambda t, C, b: b + C * t, l, y, sigma=yerr, absolute_sigma=True,
                           jac=lambda t, C, b: np.column_stack([t, np.ones_like(t)]))
    fit = log_law_fit(N_, y, yerr)
    np.testing.assert_allclose([fit.slope, fit.offset], popt, rtol=1e-8)
    np.testing.assert_allclose(fit.covariance, pcov, rtol=1e-8)
    assert fit.offset_error == pytest.approx(np.sqrt(pcov[1, 1]), rel=1e-8)
    # through the origin: C = sum w l y / sum w l^2, var C = 1 / sum w l^2 (weighted) or
    # chi2 / (n - 1) / sum l^2 (unweighted)
    w = 1 / yerr**2
    fit = log_law_fit(N_, y, yerr, through_origin=True)
    C = np.sum(w * l * y) / np.sum(w * l * l)
    assert fit.slope == pytest.approx(C, rel=1e-12)
    assert fit.slope_error == pytest.approx(1 / np.sqrt(np.sum(w * l * l)), rel=1e-12)
    fit = log_law_fit(N_, y, through_origin=True)
    C = np.sum(l * y) / np.sum(l * l)
    var = np.sum((y - C * l) ** 2) / 5 / np.sum(l * l)
    assert fit.slope_error == pytest.approx(np.sqrt(var), rel=1e-10)


def test_bad_input():
    x = np.random.default_rng(8).standard_normal(100)
    for bad, match in [([], "series needs >= 2"), ([1.0, np.nan, 2.0], "finite"),
                       (np.float64(1.0), "series needs")]:
        with pytest.raises(ValueError, match=match):
            block_error(bad)
    with pytest.raises(ValueError, match=r"n_blocks must be an integer in \[2, 100\]"):
        block_error(x, 1)
    with pytest.raises(ValueError, match=r"block_length must be an integer in \[1, 50\]"):
        block_error(x, block_length=51)
    with pytest.raises(ValueError, match="not both"):
        block_error(x, 5, block_length=5)
    with pytest.raises(ValueError, match="min_block must be a finite number > 0"):
        block_error(x, min_block=0.0)
    with pytest.raises(ValueError, match="fewer than 2 blocks"):
        block_error(x, min_block=300)  # tau ~ 1/2 +- 0.1: blocks of >= 120 samples
    with pytest.raises(ValueError, match="c must"):
        integrated_autocorrelation_time(x, c=-1)
    with pytest.raises(ValueError, match="samples needs >= 2"):
        mean_error([1.0])
    with pytest.raises(ValueError, match="method"):
        plateau(x, method="slope")
    with pytest.raises(ValueError, match="threshold"):
        plateau(x, threshold=0)
    with pytest.raises(ValueError, match=r"n_blocks must be an integer in \[3, 100\]"):
        plateau(x, method="trend", n_blocks=2)
    with pytest.raises(ValueError, match="too short"):
        plateau(x, min_block=60)  # blocks of >= 24 samples, 4 of them
    with pytest.raises(ValueError, match="1-D"):
        plateau(np.ones((2, 10)))
    with pytest.raises(ValueError, match=">= 1 plateau"):
        plateau_over_seeds([])
    with pytest.raises(ValueError, match="needs >= 3 points"):
        power_law_fit(X, X, lo=7.0)  # 2 points: 7.8, 10
    with pytest.raises(ValueError, match="matching"):
        power_law_fit(X, X[:-1])
    with pytest.raises(ValueError, match="yerr must be finite and > 0"):
        power_law_fit(X, X, np.zeros(20))
    with pytest.raises(ValueError, match="yerr must be a scalar"):
        power_law_fit(X, X, np.ones(3))
    with pytest.raises(ValueError, match="x must be finite and > 0"):
        log_law_fit(np.r_[0.0, X], np.r_[0.0, X])
    with pytest.raises(ValueError, match="distinct"):
        log_law_fit(np.ones(5), np.arange(5.0))
    with pytest.raises(ValueError, match="needs >= 3 points"):
        log_law_fit(X[:2], X[:2])
