"""Integrators of science §1: one Euler step, Heun's order, centre of mass, angle statistics,
the lattice start."""

from __future__ import annotations

import numpy as np
import pytest
from disk_reference import direct_forces

import openactive


@pytest.mark.parametrize("model", ["abp", "pabp"])
@pytest.mark.parametrize("route", ["fused", "kernel"])
def test_one_euler_step_moves_by_dt_force_over_zeta(model, route):
    dt, zeta = 0.01, 2.0
    sim = openactive.Simulation(openactive.Scene(model=model, n_x=8, n_y=8, f=0.3, dt=dt,
                                                 zeta=zeta, route=route, platform="Reference",
                                                 seed=11))
    rng = np.random.default_rng(11)
    pos = sim.state().positions + rng.normal(0, 0.3, (64, 2))
    theta = rng.uniform(0, 2 * np.pi, 64)
    sim.set_positions(pos)
    sim.set_angles(theta)
    F, A = direct_forces(pos, theta, sim.state().box, model, 0.3)
    sim.run(1)
    expected = pos + dt * (F + A) / zeta
    # Reference is float64; the kernel route's pABP z-shift is exact to O(eps^2) ~ 1e-6
    tol = 1e-6 if (route == "kernel" and model == "pabp") else 1e-10
    assert np.abs(sim.state().positions - expected).max() <= tol * dt * np.abs(F + A).max()
    assert sim.state().time == pytest.approx(dt)
    assert sim.state().step_count == 1


def _final_positions(model: str, integrator: str, dt: float, T: float, pos0, theta0):
    scene = openactive.Scene(model=model, n_x=8, n_y=8, f=0.2, dt=dt, D_r=0.0,
                             integrator=integrator, platform="Reference",
                             steps=int(round(T / dt)), output_every=int(round(T / dt)),
                             checkpoint_every=int(round(T / dt)))
    sim = openactive.Simulation(scene)
    sim.set_positions(pos0)
    sim.set_angles(theta0)
    sim.run()
    return sim.state().positions


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_heun_is_second_order_and_euler_first(model):
    """A lightly shaken crystal keeps every neighbour pair inside D and every second neighbour
    outside D', so the drift is smooth along the path. With D_r = 0 the run is deterministic;
    halving dt must divide the global error by ~4 (Heun) and ~2 (Euler), measured against
    Heun at dt/16."""
    rng = np.random.default_rng(2)
    base = openactive.Simulation(openactive.Scene(model=model, n_x=8, n_y=8))
    pos0 = base.state().positions + rng.normal(0, 0.04, (64, 2))
    theta0 = rng.uniform(0, 2 * np.pi, 64)
    T, dt = 4.0, 0.2
    exact = _final_positions(model, "heun", dt / 16, T, pos0, theta0)
    for scheme, order in (("heun", 2), ("euler", 1)):
        e1 = np.abs(_final_positions(model, scheme, dt, T, pos0, theta0) - exact).max()
        e2 = np.abs(_final_positions(model, scheme, dt / 2, T, pos0, theta0) - exact).max()
        measured = np.log2(e1 / e2)
        assert abs(measured - order) < 0.25, (scheme, measured)


@pytest.mark.parametrize("route", ["fused", "kernel"])
def test_pabp_centre_of_mass_fixed_over_1e4_steps(route):
    sim = openactive.Simulation(openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.2, tau=1.0,
                                                 dt=0.02, route=route, seed=4))
    com0 = sim.state().positions.mean(axis=0)
    sim.run(10_000)
    pos = sim.state().positions
    # particles themselves move by O(0.1-1); the float64 fused route keeps the centre of mass to
    # rounding (1e-15 per step), the float32 kernel route to ~1e-7 |F| dt per step
    bound = 1e-9 if route == "fused" else 1e-4
    assert np.abs(pos.mean(axis=0) - com0).max() <= bound
    assert np.abs(pos - sim.engine.reference()).max() > 1e-2


def test_abp_centre_of_mass_diffuses_as_predicted():
    """Repulsion cancels in the sum, so V_cm = f/(zeta N) sum_i u_i with <u(t).u(0)> =
    exp(-t/(2 tau)): <|dR(W)|^2> = (4 tau f^2/(zeta^2 N)) [W - 2 tau (1 - exp(-W/(2 tau)))].
    M = 200 windows of W = 16 tau (correlation time 2 tau, so nearly independent), dR ~ a 2D
    Gaussian by the CLT: the mean of |dR|^2 has relative std 1/sqrt(M) = 7%; we allow 4 sigma."""
    N, f, tau, dt, W = 64, 0.5, 0.25, 0.01, 4.0
    M = 200
    sim = openactive.Simulation(openactive.Scene(model="abp", n_x=8, n_y=8, f=f, tau=tau,
                                                 dt=dt, seed=7))
    steps = int(round(W / dt))
    com = [sim.state().positions.mean(axis=0)]
    for _ in range(M):
        sim.run(steps)
        com.append(sim.state().positions.mean(axis=0))
    dR2 = (np.diff(np.array(com), axis=0) ** 2).sum(axis=1)
    theory = 4 * tau * f**2 / N * (W - 2 * tau * (1 - np.exp(-W / (2 * tau))))
    assert dR2.mean() == pytest.approx(theory, rel=4 / np.sqrt(M))


def test_angle_increments_and_orientation_correlation():
    """N = 1024 independent angles (f = 0: the angles do not feel the positions).
    One-step increments: mean 0 (std sqrt(dt/tau/M)) and variance dt/tau (relative std
    sqrt(2/M)), M = N * 50 samples, 5 sigma. <u(t).u(0)> = exp(-t/(2 tau)) at t = tau, 2 tau:
    the per-particle cos(dtheta) has variance (1 + e^{-2t/tau})/2 - e^{-t/tau}, 5 sigma/sqrt(N)."""
    tau, dt, n = 2.0, 0.01, 1024
    sim = openactive.Simulation(openactive.Scene(model="abp", n_x=32, n_y=32, f=0.0, tau=tau,
                                                 dt=dt, seed=9))
    th0 = sim.state().angles
    incs = []
    prev = th0
    for _ in range(50):
        sim.run(1)
        cur = sim.state().angles
        incs.append(cur - prev)
        prev = cur
    incs = np.concatenate(incs)
    M = incs.size
    assert abs(incs.mean()) <= 5 * np.sqrt(dt / tau / M)
    assert incs.var() == pytest.approx(dt / tau, rel=5 * np.sqrt(2 / M))
    for t in (tau, 2 * tau):
        sim.run(int(round(t / dt)) - sim.state().step_count)
        c = np.cos(sim.state().angles - th0)
        expect = np.exp(-t / (2 * tau))
        var = (1 + np.exp(-2 * t / tau)) / 2 - np.exp(-t / tau)
        assert abs(c.mean() - expect) <= 5 * np.sqrt(var / n)


@pytest.mark.parametrize("route", ["fused", "kernel"])
@pytest.mark.parametrize("phi", [1.0, 0.9])
def test_lattice_start_is_force_free_at_requested_phi(route, phi):
    scene = openactive.Scene(model="pabp", n_x=12, n_y=10, phi=phi, route=route)
    sim = openactive.Simulation(scene)
    Lx, Ly = sim.state().box
    assert scene.n * np.pi * (scene.D / 2) ** 2 / (Lx * Ly) == pytest.approx(phi, rel=1e-14)
    assert Ly / Lx == pytest.approx(10 / 12 * np.sqrt(3) / 2, rel=1e-14)
    F = sim.interaction_forces()
    # one bond pushes with k (D - a) ~ 0.1 at phi = 1; the six cancel to rounding: float64 on
    # the fused route; on the float32 kernel route coordinates up to ~23 carry ulp ~2e-6, so
    # each bond force is off by up to ~k * 2e-6
    bound = 1e-12 if route == "fused" else 1e-5
    assert np.abs(F).max() <= bound
    if phi == 1.0:
        r = np.hypot(*(sim.state().positions[1] - sim.state().positions[0]))
        assert r < scene.D  # neighbours overlap at phi = 1 (pre-stressed crystal)


def test_disordered_start_is_relaxed_and_not_a_lattice():
    sim = openactive.Simulation(openactive.Scene(model="abp", n_x=8, n_y=8, initial="disordered",
                                                 seed=3))
    F = sim.interaction_forces()
    assert np.abs(F).max() < 1e-5
    lattice = openactive.Simulation(openactive.Scene(model="abp", n_x=8, n_y=8))
    assert np.abs(sim.state().positions - lattice.state().positions).max() > 0.5
    np.testing.assert_array_equal(sim.engine.reference(), sim.state().positions)
