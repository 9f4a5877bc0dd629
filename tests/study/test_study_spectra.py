"""The tissue's mode spectra (:mod:`openactive.study.spectra`): the shells and their mode
counts, the exact approach from the tiling's weights against a direct sum, the stationary
spectra against the linear response's own covariance, and the per-shell correlation time of
mode amplitudes against Sokal's window summed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from openactive import theory
from openactive.study import spectra
from openactive.theory.linear_response import transient_weights


def test_transient_weights_against_a_direct_sum():
    """The exact approach from the tiling, ``W_kl(t) = int int e^{-G_k x - G_l y - nu|x - y|}``,
    against a slow midpoint double sum, and its limit the stationary weights."""
    rate, nu = np.array([0.004, 0.3, 2.0]), 0.2
    a, b = rate[:, None], rate[None, :]
    for t in (0.5, 7.0, 40.0):
        n = 1500
        x = (np.arange(n) + 0.5) * t / n
        X, Y = np.meshgrid(x, x, indexing="ij")
        ref = np.array([[np.sum(np.exp(-p * X - q * Y - nu * np.abs(X - Y))) * (t / n) ** 2
                         for q in rate] for p in rate])
        np.testing.assert_allclose(transient_weights(a, b, nu, t), ref, rtol=2e-3)
    stationary = (1.0 / (a + b)) * (1.0 / (a + nu) + 1.0 / (b + nu))
    np.testing.assert_allclose(transient_weights(a, b, nu, 1e6), stationary, rtol=1e-12)


def test_shells_count_the_modes_of_each_shell():
    lr = theory.VertexLinearResponse(8, 8, 1e-4, 5.0, "jtvm")
    q = lr.q.reshape(-1, 2)
    qc, mean, n = spectra.shell(lr.q, np.ones(q.shape[0]), 1.0, counts=True)
    qn = np.linalg.norm(q, axis=-1)
    for c, k in zip(qc, n, strict=True):
        assert k == np.sum((qn > 0) & (qn <= 1.0) & (np.abs(qn - c) < spectra.DQ / 2 + 1e-12))
    assert n.dtype == np.float64 and np.all(mean == 1.0)
    first = spectra.first_shells(lr.q, 2)
    assert first.sum() == n[0] + n[1]
    assert sorted(set(spectra.shell_index(lr.q, first).tolist())) == [0, 1]


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_stationary_spectra_are_the_linear_responses_covariance(model):
    lr = theory.VertexLinearResponse(6, 6, 1e-4, 5.0, model, D_r=0.2)
    theo = spectra.tissue_modes(lr, 10.0, np.array([1e6]))
    small = theo["small"]
    assert small.sum() == lr.N - 1  # every mode but q = 0
    trace = np.real(np.trace(lr.covariance, axis1=-2, axis2=-1))
    np.testing.assert_allclose((theo["L"] + theo["T"])[small], trace[small], rtol=1e-10)
    qn2 = np.sum(lr.q**2, axis=-1)
    np.testing.assert_allclose(theo["S"][small], theo["L"][small] * qn2[small], rtol=1e-12)
    # long after the start, the run's average is the stationary spectrum
    for key in ("L", "T", "S"):
        np.testing.assert_allclose(theo[f"{key}_run"][small], theo[key][small], rtol=1e-8)
    early = spectra.tissue_modes(lr, 10.0, np.array([1.0, 2.0]))
    assert np.all(early["T_run"][small] < theo["T"][small])  # u = 0 at the start
    assert theo["nu"] == lr.noise_rate
    assert np.all(theo["t_T"][small] > 0) and np.all(np.isnan(theo["t_T"][~small]))


def sokal_by_hand(series: np.ndarray, shell_of: np.ndarray, dt: float) -> np.ndarray:
    """tau_int per shell, the unbiased autocorrelation averaged over the shell's modes and
    Sokal's window M >= 5 tau summed lag by lag."""
    x = series - series.mean(axis=0)
    n = x.shape[0]
    out = []
    for s in range(int(shell_of.max()) + 1):
        cols = x[:, shell_of == s]
        c = np.array([np.mean(np.sum((np.conj(cols[: n - lag]) * cols[lag:]).real, axis=0))
                      / (n - lag) for lag in range(n)])
        c = c / c[0]
        tau = 0.5
        for m in range(1, n // 2):
            tau += c[m]
            if m >= 5 * tau:
                break
        out.append(dt * tau)
    return np.array(out)


def test_shell_correlation_time_of_ar1_amplitudes():
    rng = np.random.default_rng(5)
    phi = np.array([0.5, 0.5, 0.9, 0.9, 0.9])  # two shells: 2 and 3 modes
    shell_of = np.array([0, 0, 1, 1, 1])
    n = 4000
    z = np.zeros((n, 5), dtype=complex)
    noise = rng.standard_normal((n, 5)) + 1j * rng.standard_normal((n, 5))
    for t in range(1, n):
        z[t] = phi * z[t - 1] + noise[t]
    tau = spectra.shell_correlation_time(z, shell_of, 2.0)
    np.testing.assert_allclose(tau, sokal_by_hand(z, shell_of, 2.0), rtol=1e-10)
    expected = 2.0 * (1 + phi[[0, 2]]) / (2 * (1 - phi[[0, 2]]))  # AR(1), in time units
    np.testing.assert_allclose(tau, expected, rtol=0.15)
