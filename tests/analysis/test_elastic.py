"""The polarised displacement spectrum and the moduli it gives (science §3): the split sums to
<|u_q|^2> and sorts a pure longitudinal or transverse wave; inverted with the exact stationary
covariance of the linear theory it returns the crystal's own mode stiffnesses (the Hessian's
moduli as q -> 0); from a simulated ABP crystal in its linear range it returns them within the
statistical error."""

from __future__ import annotations

import math

import numpy as np
import pytest

import openactive
from openactive.analysis import displacement_spectrum, displacements, polarized_spectrum
from openactive.analysis.elastic import moduli_from_spectrum
from openactive.crystal import lattice_spacing, lattice_wavevectors, triangular_lattice
from openactive.study.moduli import measured_moduli
from openactive.theory.disk_response import DiskLinearResponse


def test_the_split_sums_to_the_spectrum_and_sorts_plane_waves():
    rng = np.random.default_rng(0)
    n_x, n_y = 8, 6
    sites, box = triangular_lattice(n_x, n_y, 1.0)
    u = rng.normal(0.0, 0.1, (3, n_x * n_y, 2))
    q, L, T = polarized_spectrum(u, n_x, n_y, box)
    q2, total = displacement_spectrum(u, n_x, n_y, box)
    np.testing.assert_allclose(q, q2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(L + T, total, rtol=1e-12)
    # a longitudinal plane wave at one lattice q: all its power is longitudinal
    k = lattice_wavevectors(n_x, n_y, 1.0)[0, 1]  # [n, m] = [0, 1]
    k_hat = k / np.linalg.norm(k)
    wave = np.cos(sites @ k)[:, None] * k_hat[None, :]
    q, L, T = polarized_spectrum(wave, n_x, n_y, box)
    at = np.isclose(np.linalg.norm(q, axis=-1), np.linalg.norm(k))  # +k and -k
    assert L[at].sum() == pytest.approx(np.sum(L), rel=1e-12) and T.max() < 1e-20 * L.max()
    shear = np.cos(sites @ k)[:, None] * np.array([-k_hat[1], k_hat[0]])[None, :]
    q, L, T = polarized_spectrum(shear, n_x, n_y, box)
    assert T[at].sum() == pytest.approx(np.sum(T), rel=1e-12) and L.max() < 1e-20 * T.max()


def _exact(lr: DiskLinearResponse) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The linear theory's stationary <|u_q,L|^2>, <|u_q,T|^2> in polarized_spectrum's layout."""
    q = lr.q
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    q_hat = np.divide(q, norm, out=np.zeros_like(q), where=norm > 0)
    perp = np.stack([-q_hat[..., 1], q_hat[..., 0]], axis=-1)
    parts = [np.real(np.einsum("...i,...ij,...j->...", d, lr.covariance, d)) * lr.N
             for d in (q_hat, perp)]
    flat = [np.swapaxes(x, 0, 1).ravel()[1:] for x in parts]
    return np.swapaxes(q, 0, 1).reshape(-1, 2)[1:], flat[0], flat[1]


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_the_exact_spectrum_inverts_to_the_hessians_moduli(model):
    """At 64 x 64 the smallest |q| is 0.05 / a: the lattice's dispersion there is < 0.2 % of
    the continuum q^2 law, so the inverted stiffnesses are the Hessian's moduli to 0.2 %."""
    lr = DiskLinearResponse(64, 64, 0.05, 25.0, model)
    q, L, T = _exact(lr)
    k = np.linalg.norm(q, axis=-1)
    out = moduli_from_spectrum(q, L, T, lr.N, lr.polarised_noise(q), lr.noise_rate, lr.zeta,
                               lr.site_area, 1.01 * k[k > 0].min())
    B, mu = lr.elastic_moduli()
    assert out["B"] == pytest.approx(B, rel=2e-3) and out["mu"] == pytest.approx(mu, rel=2e-3)
    with pytest.raises(ValueError, match="no mode"):
        moduli_from_spectrum(q, L, T, lr.N, lr.polarised_noise(q), lr.noise_rate, lr.zeta,
                             lr.site_area, 1e-9)


def test_a_simulated_abp_crystal_measures_its_moduli():
    """ABP, 16 x 16, f = 0.02 (linear to 0.2 %), tau = 2 (D_r = 0.25): frames every 1 time
    unit over t = 4000, about 200 slowest-mode relaxation times. The moduli from the 8 modes of
    |q| <= 1.8 q_min agree with the same modes' inversion of the exact covariance (the
    lattice's dispersion included) within 4 standard errors of the mean over the modes; each
    mode's variance is a mean of ~200 independent samples, ~10 % each."""
    scene = openactive.Scene(model="abp", n_x=16, n_y=16, f=0.02, tau=2.0, dt=0.1, seed=7,
                             route="numba")
    sim = openactive.Simulation(scene)
    sim.run(2000)  # 200 time units: past the slowest relaxation (20)
    frames = []
    for _ in range(4000):
        sim.run(10)
        frames.append(sim.state().positions)
    ref = sim.engine.reference()
    box = sim.state().box
    u = displacements(np.array(frames), ref, box)
    out = measured_moduli(u, scene.resolved(), box)
    lr = DiskLinearResponse(16, 16, 0.02, 2.0, "abp")
    q, L, T = _exact(lr)
    exact = moduli_from_spectrum(q, L, T, lr.N, lr.polarised_noise(q), lr.noise_rate, lr.zeta,
                                 lr.site_area, out["q_max"])
    assert out["modes"] == exact["modes"] == 8
    for key in ("B", "mu"):
        assert abs(out[key] - exact[key]) < 4 * out[f"{key}_err"], (key, out, exact)
        assert out[f"{key}_err"] < 0.1 * exact[key]  # the test resolves them
    assert out["mu_hessian"] == pytest.approx(lr.elastic_moduli()[1], rel=1e-12)
    assert lattice_spacing(1.0, 2.0) == pytest.approx(math.sqrt(2 * math.pi / math.sqrt(3)))
