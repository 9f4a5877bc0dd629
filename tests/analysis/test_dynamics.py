"""MSD and F_s against direct loops and a random walk of known diffusion (science §4)."""

import numpy as np
import pytest

from openactive.analysis import log_lags, msd, self_intermediate_scattering


def direct(traj, lags, k):
    """Reference: explicit centre-of-mass removal and every time origin."""
    c = traj - traj.mean(axis=1, keepdims=True)
    m, f = [], []
    for lag in lags:
        d = c[lag:] - c[:-lag]
        m.append(np.mean(np.sum(d**2, axis=-1)))
        f.append(np.mean(np.abs(np.mean(np.exp(1j * d @ k), axis=1))))
    return np.array(m), np.array(f)


def random_walk(T, N, D, dt, seed):
    rng = np.random.default_rng(seed)
    steps = np.sqrt(2 * D * dt) * rng.standard_normal((T, N, 2))
    steps[0] = rng.uniform(0, 20, (N, 2))
    return np.cumsum(steps, axis=0)


def test_log_lags():
    lags = log_lags(1000, 40)
    assert lags[0] == 1 and lags[-1] == 999
    assert np.all(np.diff(lags) > 0)
    assert log_lags(3).tolist() == [1, 2]


def test_matches_direct_sums():
    traj = random_walk(60, 37, 0.3, 1.0, 0)  # N not a multiple of the block size
    k = np.array([1.1, -0.4])
    lags, m = msd(traj)
    _, f = self_intermediate_scattering(traj, k, lags=lags)
    md, fd = direct(traj, lags, k)
    np.testing.assert_allclose(m, md, rtol=1e-12)
    np.testing.assert_allclose(f, fd, rtol=1e-12)
    # a rigid drift of the whole system is removed with the centre of mass
    drift = np.cumsum(np.full((60, 1, 2), 0.7), axis=0)
    _, m2 = msd(traj + drift, lags=lags)
    np.testing.assert_allclose(m2, m, rtol=1e-10)


def test_random_walk_diffusion():
    D, dt, T, N = 0.25, 0.5, 200, 2000
    traj = random_walk(T, N, D, dt, 1)
    lags, m = msd(traj, lags=np.array([1, 4, 16]))
    t = lags * dt
    # MSD = 4 D t (1 - 1/N) after removing the centre of mass; with N (T - lag) samples of a
    # chi^2 the relative error is ~ sqrt(2 / (2 N (T - lag)) * lag) < 1 %: 3 % is > 3 sigma
    np.testing.assert_allclose(m, 4 * D * t * (1 - 1 / N), rtol=0.03)
    k = 1.0
    _, f = self_intermediate_scattering(traj, k, lags=lags)
    # Gaussian displacements: F_s = exp(-k^2 D t) (0.88, 0.61, 0.14 here). The modulus of a
    # mean of N phasors is biased up by ~ (1 - F^2) / (2 N F) < 2e-3 and fluctuates by
    # ~ 1/sqrt(N (T - lag)) < 1e-3: 0.01 absolute is a safe bound
    np.testing.assert_allclose(f, np.exp(-(k**2) * D * t * (1 - 1 / N)), atol=0.01)


def test_bad_input():
    with pytest.raises(ValueError, match="shape"):
        msd(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="lags"):
        msd(np.zeros((5, 3, 2)), lags=[5])
    with pytest.raises(ValueError, match="k"):
        self_intermediate_scattering(np.zeros((5, 3, 2)), [1.0, 2.0, 3.0])
