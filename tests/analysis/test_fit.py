"""u2_fit recovers the constant and the log slope of synthetic <u^2>(N) (science §4)."""

import numpy as np
import pytest

from openactive.analysis import u2_fit

N = np.array([256, 1024, 4096, 16384, 65536])


def test_recovers_constant():
    rng = np.random.default_rng(0)
    u2 = 0.031 * (1 + 1e-3 * rng.standard_normal(N.size))
    fit = u2_fit(N, u2)
    # the mean of 5 values with 0.1 % scatter: within 3 sigma / sqrt(5) of the truth
    assert fit.constant == pytest.approx(0.031, rel=3e-3 / np.sqrt(5))
    assert fit.preferred == "constant"
    assert fit.constant_residual < fit.log_residual


def test_recovers_log_slope_and_eta():
    C = 0.0123
    u2 = C * np.log(np.sqrt(N))
    q0 = np.array([3.3, 1.1])
    fit = u2_fit(N, u2, q0=q0)
    assert fit.C == pytest.approx(C, rel=1e-12)
    assert fit.log_residual == pytest.approx(0.0, abs=1e-20)
    assert fit.preferred == "log"
    assert fit.eta == pytest.approx(np.sum(q0**2) * C / 2, rel=1e-12)
    assert fit["C"] == fit.C
    # with an offset, the two-parameter fit gives the slope exactly
    fit2 = u2_fit(N, 0.02 + u2, sigma=np.full(N.size, 1e-3))
    assert fit2.slope == pytest.approx(C, rel=1e-10)
    assert fit2.intercept == pytest.approx(0.02, rel=1e-10)
    assert set(fit2.as_dict()) >= {"constant", "C", "eta", "slope"}


def test_bad_input():
    with pytest.raises(ValueError):
        u2_fit([1, 100], [0.1, 0.2])
    with pytest.raises(ValueError):
        u2_fit([100], [0.1])
