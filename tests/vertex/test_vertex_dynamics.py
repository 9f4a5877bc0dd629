"""Active forces and noise of jtVM / SPVM (science §2): OU tensions, angle diffusion, momentum."""

from __future__ import annotations

import json

import numpy as np
import pytest

from openactive.vertex.dynamics import ou_coefficients
from openactive.vertex.engine import VertexEngine


def active_reference(engine: VertexEngine) -> np.ndarray:
    """lambda_mu = sum_{edges mu-nu} T_mu_nu (r_nu - r_mu)/|r_nu - r_mu|, edge by edge."""
    r = engine.vertices()
    L = np.asarray(engine.box)
    lam = np.zeros_like(r)
    for e, (a, b) in enumerate(engine.mesh.edge_vertices):
        d = r[b] - r[a]
        d -= L * np.round(d / L)
        lam[a] += engine.tensions[e] * d / np.linalg.norm(d)
        lam[b] -= engine.tensions[e] * d / np.linalg.norm(d)
    return lam


def test_jtvm_active_forces_and_their_sum():
    eng = VertexEngine(model="jtvm", n_x=6, n_y=4, f=0.3, tau=5.0, dt=0.01, seed=1)
    eng.step(500)
    lam = eng.active_forces()
    np.testing.assert_allclose(lam, active_reference(eng), atol=1e-14)
    assert np.abs(lam.sum(0)).max() < 1e-13  # action = reaction along every edge


def test_jtvm_centre_of_mass_fixed_without_mean_removal():
    eng = VertexEngine(model="jtvm", n_x=6, n_y=6, f=0.2, tau=5.0, dt=0.01, seed=2,
                       remove_mean_force=False)
    r0 = eng.vertices()
    L = np.asarray(eng.box)
    drift = []
    for _ in range(20):
        eng.step(100)
        d = eng.vertices() - r0
        d -= L * np.round(d / L)
        drift.append(np.abs(d.mean(0)).max())
    assert eng.t1_count > 0  # T1s move two vertices about their midpoint: COM kept too
    # sum of all forces is 0 to rounding, so the vertex centre of mass stays put
    assert max(drift) < 1e-12


def test_spvm_active_forces():
    eng = VertexEngine(model="spvm", n_x=4, n_y=4, f=0.7, tau=5.0, dt=0.01, seed=3)
    eng.step(10)
    th = eng.angles
    np.testing.assert_allclose(eng.active_forces(),
                               0.7 * np.column_stack([np.cos(th), np.sin(th)]), atol=1e-15)


def test_ou_update_is_the_exact_formula():
    """One step reproduces T <- T e^{-dt/tau} + f sqrt(1 - e^{-2dt/tau}) xi with the engine's
    own normals (the PCG64 stream restored from checkpoint)."""
    f, tau, dt = 0.05, 5.0, 0.01
    eng = VertexEngine(model="jtvm", n_x=4, n_y=4, f=f, tau=tau, dt=dt, seed=4)
    state = eng.checkpoint()
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = json.loads(str(state["rng_state"]))
    xi = rng.standard_normal(eng.n_edges)
    T0 = eng.tensions
    eng.step(1)
    assert eng.t1_count == 0
    expected = T0 * np.exp(-dt / tau) + f * np.sqrt(1 - np.exp(-2 * dt / tau)) * xi
    np.testing.assert_allclose(eng.tensions, expected, rtol=1e-15, atol=1e-17)
    decay, kick = ou_coefficients(f, tau, dt)
    assert decay == pytest.approx(np.exp(-dt / tau), rel=1e-15)
    assert kick == pytest.approx(f * np.sqrt(1 - np.exp(-2 * dt / tau)), rel=1e-15)


def test_ou_tension_variance_and_correlation():
    """<T^2> = f^2 and <T(t) T(t + s)> = f^2 exp(-s/tau), from a seeded run."""
    f, tau, dt = 0.01, 5.0, 0.05
    eng = VertexEngine(model="jtvm", n_x=6, n_y=6, f=f, tau=tau, dt=dt, seed=5)
    lag = int(round(tau / dt))  # samples spaced by tau
    samples = [eng.tensions]
    for _ in range(120):
        eng.step(lag)
        samples.append(eng.tensions)
    assert eng.t1_count == 0  # no T1 resets at this f
    T = np.array(samples) / f  # (121, 108): 108 independent AR(1) chains, rho = e^-1
    M = T.size
    rho = np.exp(-1.0)
    # variance: the sample mean of x^2 for an AR(1) Gaussian chain has variance
    # (2/M)(1 + rho^2)/(1 - rho^2) -> relative std 0.014; allow 5 sigma
    var = np.mean(T**2)
    sigma_var = np.sqrt(2.0 / M * (1 + rho**2) / (1 - rho**2))
    assert abs(var - 1.0) < 5 * sigma_var
    # lag-tau correlation: mean of x_t x_t+1 has variance (1/M')(1 + rho^2 + 4 rho^2/(1-rho^2))
    # (Isserlis: neighbouring products are correlated by 2 rho^2, 2 rho^4, ...) -> std 0.012
    c1 = np.mean(T[1:] * T[:-1])
    sigma_c1 = np.sqrt((1 + rho**2 + 4 * rho**2 / (1 - rho**2)) / T[1:].size)
    assert abs(c1 - rho) < 5 * sigma_c1
    # lag 2 tau: correlation e^-2 = 0.135
    c2 = np.mean(T[2:] * T[:-2])
    sigma_c2 = np.sqrt((1 + rho**4 + 4 * rho**4 / (1 - rho**4)) / T[2:].size)
    assert abs(c2 - rho**2) < 5 * sigma_c2


@pytest.mark.parametrize("D_r, expected", [(None, 0.1), (0.2, 0.2)])
def test_spvm_angle_diffusion(D_r, expected):
    """<(theta(t+s) - theta(t))^2> = 2 D_r s; D_r defaults to the default 1/(2 tau) (science §1)."""
    tau, dt = 5.0, 0.05
    eng = VertexEngine(model="spvm", n_x=6, n_y=6, f=0.0, tau=tau, dt=dt, seed=6, D_r=D_r)
    assert eng.metadata()["D_r"] == pytest.approx(expected)
    window = 100  # s = 5
    th = [eng.angles]
    for _ in range(40):
        eng.step(window)
        th.append(eng.angles)
    incr = np.diff(np.array(th), axis=0)  # 40 x 72 independent Gaussian increments
    # sample variance of M independent Gaussians: relative std sqrt(2/M) = 0.026; 5 sigma
    M = incr.size
    msd = np.mean(incr**2)
    assert abs(msd / (2 * expected * window * dt) - 1.0) < 5 * np.sqrt(2.0 / M)


def test_mean_force_removal_fixes_spvm_centre_of_mass():
    eng = VertexEngine(model="spvm", n_x=4, n_y=4, f=0.5, tau=5.0, dt=0.01, seed=7)
    r0 = eng.vertices()
    eng.step(200)
    L = np.asarray(eng.box)
    d = eng.vertices() - r0
    d -= L * np.round(d / L)
    assert np.abs(d.mean(0)).max() < 1e-12
    free = VertexEngine(model="spvm", n_x=4, n_y=4, f=0.5, tau=5.0, dt=0.01, seed=7,
                        remove_mean_force=False)
    free.step(200)
    d = free.vertices() - r0
    d -= L * np.round(d / L)
    assert np.abs(d.mean(0)).max() > 1e-4  # particle-wise forces move the centre of mass
