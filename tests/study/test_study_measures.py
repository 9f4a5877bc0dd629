"""The summaries' statistics of :mod:`openactive.study.measures` on exact data: block errors
of equal blocks, the plateau test of the halves and over seeds, the mean over seeds, the power
law over a range, the melting interval, and a measurement at every f of a part."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from openactive import study
from openactive.analysis import statistics


def blocks_of(x: np.ndarray, n: int) -> np.ndarray:
    """The n equal consecutive blocks' means, the oldest ``len(x) % n`` samples left out."""
    length = x.size // n
    return x[x.size - n * length:].reshape(n, length).mean(axis=1)


def test_block_mean_is_the_error_of_five_equal_blocks():
    x = np.random.default_rng(8).standard_normal(50) ** 2  # uncorrelated: tau_int ~ 1/2
    mean, err = study.block_mean(x)
    b = blocks_of(x, 5)
    assert mean == pytest.approx(x.mean(), rel=1e-15)
    assert err == pytest.approx(b.std(ddof=1) / math.sqrt(5), rel=1e-13)
    # 52 samples: the 2 oldest are left out of the blocks, not of the mean
    y = np.concatenate([[1e6, -1e6], x])
    mean, err = study.block_mean(y)
    assert mean == pytest.approx(y.mean(), rel=1e-15)
    assert err == pytest.approx(b.std(ddof=1) / math.sqrt(5), rel=1e-13)


def ar1(n: int, rho: float, seed: int) -> np.ndarray:
    """An AR(1) series x_t = rho x_{t-1} + noise: tau_int = (1 + rho) / (2 (1 - rho))."""
    rng = np.random.default_rng(seed)
    x = np.empty(n)
    x[0] = rng.standard_normal() / math.sqrt(1 - rho**2)
    for t in range(1, n):
        x[t] = rho * x[t - 1] + rng.standard_normal()
    return x


def test_blocks_are_at_least_three_correlation_times():
    """Blocks of n / 5 samples are independent only if they span several correlation times:
    an AR(1) series with tau_int = 9.5 (rho = 0.9) has T = tau_int - 1/2 = 9; 50 000 samples
    (~5000 T, where Sokal's window is good to ~10 %) keep 5 blocks of 10 000. 100 samples (~10 T)
    are too short for its own estimate (it comes out well below 9): a known T makes the blocks
    long enough."""
    long = ar1(50_000, 0.9, seed=3)
    length, T = study.measures.block_length(50_000, long)
    assert T == pytest.approx(9.0, rel=0.15) and length == 10_000
    x = ar1(100, 0.9, seed=3)
    assert study.measures.block_length(100, x)[1] < 9.0 / 2
    # a known correlation time: tau = 12 samples gives blocks of 36, two of them in 100 ...
    mean, err = study.block_mean(x, tau=12.0)
    b = x[100 - 72:].reshape(2, 36).mean(axis=1)  # the newest 2 x 36 samples
    assert err == pytest.approx(b.std(ddof=1) / math.sqrt(2), rel=1e-12)
    # ... and tau = 20 (blocks of 60) leaves one block: no error
    assert math.isnan(study.block_mean(x, tau=20.0)[1])
    # white noise keeps five equal blocks whatever a short tau says
    w = np.random.default_rng(1).standard_normal(100)
    assert study.measures.block_length(100, w, tau=1.0)[0] == 20


def test_a_window_shorter_than_its_blocks_is_undecided():
    """The plateau test needs two blocks of >= 3 correlation times per half: with a known tau
    of 10 samples a window of 120 passes or fails; of 40, it is undecided, and so is the grid
    point whose seeds include it."""
    x = ar1(200, 0.5, seed=2)
    decided = study.plateau_halves(x[:120], tau=10.0)
    assert decided["steady"] in (True, False) and decided["block_length"] == 30
    short = study.plateau_halves(x[:40], tau=10.0)
    assert short["steady"] is None and math.isnan(short["difference_sigmas"])
    assert short["tau_int"] == 10.0 and short["block_length"] == 30
    assert study.plateau_seeds([decided, short])["steady"] is None


def test_block_mean_of_too_short_a_series_has_no_error():
    mean, err = study.block_mean([3.0])
    assert mean == 3.0 and math.isnan(err)
    mean, err = study.block_mean([])
    assert math.isnan(mean) and math.isnan(err)
    # 3 values: 3 blocks of one sample each
    mean, err = study.block_mean([1.0, 2.0, 6.0])
    assert mean == 3.0 and err == pytest.approx(np.std([1, 2, 6], ddof=1) / math.sqrt(3))


def test_plateau_halves_records_both_halves_and_the_library_verdict():
    rng = np.random.default_rng(4)
    x = rng.standard_normal(100)
    test = study.plateau_halves(x)
    for key, part in (("first", x[:50]), ("second", x[50:])):
        mean, err = test[key]
        assert mean == pytest.approx(part.mean(), rel=1e-14)
        assert err == pytest.approx(blocks_of(part, 5).std(ddof=1) / math.sqrt(5), rel=1e-12)
    (m1, e1), (m2, e2) = test["first"], test["second"]
    assert test["difference_sigmas"] == pytest.approx(abs(m2 - m1) / math.hypot(e1, e2))
    lib = statistics.plateau(x, n_blocks=5)
    assert test["difference_sigmas"] == pytest.approx(lib.sigmas, rel=1e-12)
    assert test["steady"] is bool(lib.steady) is (test["difference_sigmas"] <= 2.0)
    # a drift of many errors across the window fails it
    assert not study.plateau_halves(x + np.linspace(0.0, 5.0, 100))["steady"]


def test_plateau_halves_of_a_short_series_is_not_steady():
    test = study.plateau_halves([1.0, 2.0, 3.0])
    assert test["first"][0] == 1.0 and test["second"][0] == 2.5
    assert math.isnan(test["first"][1]) and math.isnan(test["difference_sigmas"])
    assert test["steady"] is False


def test_plateau_seeds_combines_the_drifts_of_the_seeds():
    tests = [{"first": [1.0, 0.3], "second": [1.5, 0.4], "steady": True},
             {"first": [2.0, 0.1], "second": [2.1, 0.2], "steady": True}]
    out = study.plateau_seeds(tests)
    drift = (0.5 + 0.1) / 2
    err = math.sqrt(0.3**2 + 0.4**2 + 0.1**2 + 0.2**2) / 2
    assert out["difference"] == [pytest.approx(drift), pytest.approx(err)]
    assert out["difference_sigmas"] == pytest.approx(drift / err)
    assert out["n_seeds"] == 2 and out["steady"] is True
    far = [{"first": [0.0, 0.01], "second": [1.0, 0.01]}] * 3
    assert study.plateau_seeds(far)["steady"] is False


def test_plateau_over_seeds_fails_a_steady_point_at_its_nominal_rate():
    """4 seeds of a stationary series (white noise, 100 frames, 5 blocks per half): the
    combined test fails near its nominal 2-sigma rate (~5 %, a little more from the 4 degrees
    of freedom of each block error), where asking every seed to pass fails ~25 %; a drift
    of 1.5 sigma across the series is caught."""
    rng = np.random.default_rng(11)
    trials = 600

    def rates(drift: float) -> tuple[float, float]:
        combined = per_seed = 0
        for _ in range(trials):
            series = rng.standard_normal((4, 100)) + drift * np.arange(100) / 100
            tests = [study.plateau_halves(x) for x in series]
            combined += not study.plateau_seeds(tests)["steady"]
            per_seed += not all(t["steady"] for t in tests)
        return combined / trials, per_seed / trials

    steady, every_seed = rates(0.0)
    # binomial sd of a 600-trial rate near 0.07 is 0.01: the bounds are > 3 sd away
    assert 0.02 < steady < 0.12, steady
    assert every_seed > 0.2, every_seed
    caught, _ = rates(1.5)
    assert caught > 0.9, caught


def test_over_seeds_uses_the_seeds_or_the_one_series_blocks():
    out = study.over_seeds([1.0, 2.0, 4.0])
    assert out["mean"] == pytest.approx(7 / 3)
    assert out["err"] == pytest.approx(np.std([1, 2, 4], ddof=1) / math.sqrt(3))
    assert out["error"] == "standard error over 3 seeds"
    series = np.arange(20.0)
    one = study.over_seeds([9.5], series)
    assert one["mean"] == 9.5 and one["err"] == pytest.approx(study.block_mean(series)[1])
    assert one["error"].startswith("block error (up to 5 blocks")


def test_power_law_over_a_range():
    x = np.geomspace(0.1, 100.0, 31)
    y = 2.0 * x**1.5
    y[0] = -1.0  # left out: not positive
    fit = study.power_law(x, y, 0.5, 50.0)
    inside = (x >= 0.5) & (x <= 50.0)
    assert fit["slope"] == pytest.approx(1.5, rel=1e-12)
    assert fit["amplitude"] == pytest.approx(2.0, rel=1e-12)
    assert fit["slope_error"] == pytest.approx(0.0, abs=1e-12)
    assert fit["range"] == [x[inside].min(), x[inside].max()]
    assert fit["n_points"] == int(inside.sum())
    # with noise: the least-squares slope and its error from the residuals
    rng = np.random.default_rng(2)
    noisy = y * np.exp(0.1 * rng.standard_normal(x.size))
    fit = study.power_law(x, noisy, 0.0, np.inf)
    lx, ly = np.log(x[1:]), np.log(noisy[1:])
    slope, intercept = np.polyfit(lx, ly, 1)
    resid = ly - intercept - slope * lx
    sxx = np.sum((lx - lx.mean()) ** 2)
    assert fit["slope"] == pytest.approx(slope, rel=1e-10)
    assert fit["slope_error"] == pytest.approx(
        math.sqrt(np.sum(resid**2) / (lx.size - 2) / sxx), rel=1e-10)
    with pytest.raises(ValueError):
        study.power_law(x, y, 1e3, 1e4)  # no point in range


def test_melting_interval_on_exact_data():
    # unsorted grid: the largest solid f below the smallest liquid f above it
    assert study.melting_interval([0.3, 0.1, 0.2], [0.2, 0.9, 0.6]) == [0.2, 0.3]
    # Psi_6 at the threshold counts as solid
    assert study.melting_interval([0.1, 0.2], [0.5, 0.49]) == [0.1, 0.2]
    assert study.melting_interval([0.1, 0.2], [0.9, 0.8]) is None  # all solid
    assert study.melting_interval([0.1, 0.2], [0.1, 0.2]) is None  # liquid, then re-ordered
    assert study.melting_interval([0.1, 0.2, 0.3], [0.9, 0.95, 0.1], threshold=0.92) == [
        0.2, 0.3]
    with pytest.raises(ValueError):
        study.melting_interval([0.1, 0.2], [0.9])


def test_over_f_measures_every_f_in_order():
    runs = [study.Run(name=f"f={f}_seed={s}", params={"f": f, "seed": s},
                      directory=Path("."), row={}) for f in (0.2, 0.1) for s in (1, 2)]
    part = study.Part(name="p", sweep_file=Path("p_small.toml"), tables={},
                      directory=Path("."), runs=runs)
    points, curves = study.over_f(part, lambda f, rs: ({"n": len(rs)}, sorted(
        r.params["seed"] for r in rs)))
    assert points == [{"f": 0.1, "n": 2}, {"f": 0.2, "n": 2}]
    assert curves == [[1, 2], [1, 2]]
