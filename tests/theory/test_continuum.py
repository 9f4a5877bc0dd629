"""Continuum formulas of science §3: closed forms vs quadrature, and their limits."""

import numpy as np
import pytest

from openactive import theory

MATERIAL = {"tau": 5.0, "zeta": 1.3, "B": 0.7, "mu": 0.4, "a": 1.1}


def test_u2_inf_stress_matches_quadrature():
    """<u^2>_inf^sigma (closed form) = int_0^{2 pi/a} q dq/(2 pi) S_sigma(q)."""
    sigma = 0.8
    closed = theory.u2_inf_stress(sigma, **MATERIAL)
    numeric = theory.u2_from_spectrum(
        lambda q: theory.spectrum_stress(q, sigma, **MATERIAL), 0.0, 2 * np.pi / MATERIAL["a"]
    )
    assert closed == pytest.approx(numeric, rel=1e-10)


@pytest.mark.parametrize("L", [3.0, 20.0, 1e3, 1e6])
def test_finite_L_closed_forms_match_quadrature(L):
    sigma, f, a = 0.8, 0.3, MATERIAL["a"]
    lo, hi = 2 * np.pi / L, 2 * np.pi / a
    s = theory.u2_from_spectrum(lambda q: theory.spectrum_stress(q, sigma, **MATERIAL), lo, hi)
    assert theory.u2_stress(L, sigma, **MATERIAL) == pytest.approx(s, rel=1e-10)
    fq = theory.u2_from_spectrum(lambda q: theory.spectrum_force(q, f, **MATERIAL), lo, hi)
    assert theory.u2_force(L, f, **MATERIAL) == pytest.approx(fq, rel=1e-10)


def test_large_L_limits():
    """Stress: <u^2>(L) -> <u^2>_inf; force: <u^2>(L) - C^f log(L/a) -> constant."""
    sigma, f = 0.8, 0.3
    assert theory.u2_stress(np.inf, sigma, **MATERIAL) == pytest.approx(
        theory.u2_inf_stress(sigma, **MATERIAL), rel=1e-14
    )
    assert theory.u2_stress(1e8, sigma, **MATERIAL) == pytest.approx(
        theory.u2_inf_stress(sigma, **MATERIAL), rel=1e-10
    )
    cf = theory.c_force(f, **MATERIAL)
    slope = (theory.u2_force(1e8, f, **MATERIAL) - theory.u2_force(1e6, f, **MATERIAL)) / np.log(
        100.0
    )
    assert slope == pytest.approx(cf, rel=1e-9)
    # the equivalent form C^f = f^2 tau a^2/(4 pi zeta) (1/(B+mu) + 1/mu)
    tau, zeta, B, mu, a = (MATERIAL[k] for k in ("tau", "zeta", "B", "mu", "a"))
    assert cf == pytest.approx(f**2 * tau * a**2 / (4 * np.pi * zeta) * (1 / (B + mu) + 1 / mu))


def test_q_to_zero():
    """S_sigma(q -> 0) is finite; q^2 S_f(q) -> the same finite value; S_f(0) = inf."""
    sigma = 0.8
    tau, zeta, a = MATERIAL["tau"], MATERIAL["zeta"], MATERIAL["a"]
    xi = theory.correlation_lengths(tau, zeta, MATERIAL["B"], MATERIAL["mu"])
    limit = sigma**2 * tau**2 * a**2 / (2 * zeta**2) * sum(x**-2 for x in xi)
    q = np.array([1e-6, 1e-4])
    assert np.allclose(theory.spectrum_stress(q, sigma, **MATERIAL), limit, rtol=1e-7)
    assert np.allclose(q**2 * theory.spectrum_force(q, sigma, **MATERIAL), limit, rtol=1e-7)
    assert np.isinf(theory.spectrum_force(0.0, sigma, **MATERIAL))


def test_tau_to_zero_white_noise_limit():
    """tau -> 0 at fixed sigma^2 tau: the stress spectrum flattens to sigma^2 tau a^2/(2 zeta K)
    per polarisation and <u^2>_inf -> pi sigma^2 tau/(2 zeta) (1/(B+mu) + 1/mu)."""
    zeta, B, mu, a = MATERIAL["zeta"], MATERIAL["B"], MATERIAL["mu"], MATERIAL["a"]
    D = 0.5  # sigma^2 tau held fixed
    limit = np.pi * D / (2 * zeta) * (1 / (B + mu) + 1 / mu)
    values = [theory.u2_inf_stress(np.sqrt(D / t), t, zeta, B, mu, a) for t in (1e-4, 1e-6)]
    assert values[1] == pytest.approx(limit, rel=1e-5)
    assert abs(values[1] - limit) < abs(values[0] - limit)


def test_structure_factor_small_q_scaling():
    """S ~ q^2 under stress noise (hyperuniform), S -> const under force noise."""
    q = np.array([1e-3, 2e-3])
    N = 10_000
    s_sigma = theory.structure_factor_small_q(q, N * theory.spectrum_stress(q, 1.0, **MATERIAL), N)
    s_f = theory.structure_factor_small_q(q, N * theory.spectrum_force(q, 1.0, **MATERIAL), N)
    assert s_sigma[1] / s_sigma[0] == pytest.approx(4.0, rel=1e-5)
    assert s_f[1] / s_f[0] == pytest.approx(1.0, rel=1e-5)


def test_c_q0_limits():
    """Long-range order: exp(-|q0|^2 <u^2>/2); quasi-long-range: (r/a)^-eta, eta = |q0|^2 C^f/2;
    and the power law is what the finite-L force result predicts between two distances."""
    q0 = np.array([0.0, 4 * np.pi / np.sqrt(3)])
    u2 = theory.u2_inf_stress(0.05, **MATERIAL)
    assert theory.c_q0_long_range(q0, u2) == pytest.approx(np.exp(-np.sum(q0**2) * u2 / 2))
    cf = theory.c_force(0.05, **MATERIAL)
    eta = theory.eta_exponent(q0, cf)
    assert eta == pytest.approx(np.sum(q0**2) * cf / 2)
    assert theory.eta_exponent(np.linalg.norm(q0), cf) == pytest.approx(eta)
    r = np.array([10.0, 1000.0])
    c = theory.c_q0_power_law(r, q0, cf, MATERIAL["a"])
    # <|u_i - u_j|^2> ~ 2 (u2(r) - const): the ratio follows exp(-|q0|^2 [u2(r2) - u2(r1)]/2)
    du2 = theory.u2_force(1e8 * r[1], 0.05, **MATERIAL) - theory.u2_force(
        1e8 * r[0], 0.05, **MATERIAL
    )
    assert c[1] / c[0] == pytest.approx(np.exp(-np.sum(q0**2) * du2 / 2), rel=1e-6)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"tau": 0.0}, "tau"),
        ({"zeta": -1.0}, "zeta"),
        ({"mu": 0.0}, "mu"),
        ({"B": -0.1}, "B"),
        ({"a": np.nan}, "a"),
    ],
)
def test_invalid_material_raises(kwargs, name):
    params = {**MATERIAL, **kwargs}
    with pytest.raises(ValueError, match=name):
        theory.u2_inf_stress(1.0, **params)
