"""Forces of ABP and pABP vs a direct NumPy pair sum (SPEC §1), on both force routes."""

from __future__ import annotations

import numpy as np
import pytest
from disk_reference import direct_energy, direct_forces

import openactive

# Reference computes in float64 (the fused route is float64 everywhere; the kernel route's only
# approximation is the O(eps^2) = 1e-6 z-shift of pABP, so its pABP bound is 1e-5). The CPU
# platform's own kernels store positions in float32: with coordinates up to ~30 the rounding
# is ~2e-6 and, relative to forces of order 1, the errors stay below 1e-5.
TOLERANCE = {("Reference", "fused"): 1e-9, ("Reference", "kernel"): 1e-9,
             ("CPU", "fused"): 1e-9, ("CPU", "kernel"): 1e-5}


def disordered(model: str, platform: str, route: str, f: float = 0.1, seed: int = 3):
    """A 10 x 10 crystal shaken hard (overlaps far beyond the lattice's), random angles."""
    sim = openactive.Simulation(openactive.Scene(model=model, n_x=10, n_y=10, f=f,
                                                 platform=platform, route=route, seed=seed))
    rng = np.random.default_rng(seed)
    pos = sim.state().positions + rng.normal(0.0, 0.4, (sim.scene.n, 2))
    theta = rng.uniform(0.0, 2 * np.pi, sim.scene.n)
    sim.set_positions(pos)
    sim.set_angles(theta)
    return sim, pos, theta


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("model", ["abp", "pabp"])
@pytest.mark.parametrize("route", ["fused", "kernel"])
def test_forces_match_direct_pair_sum(platform, model, route):
    sim, pos, theta = disordered(model, platform, route)
    F_ref, A_ref = direct_forces(pos, theta, sim.state().box, model, 0.1)
    tol = TOLERANCE.get((platform, route), 1e-5)
    if route == "kernel" and model == "pabp":
        tol = max(tol, 1e-5)  # the O(eps^2) z-shift of SPEC §1
    assert rel(sim.interaction_forces(), F_ref) <= tol
    assert rel(sim.active_forces(), A_ref) <= tol
    assert sim.energy() == pytest.approx(direct_energy(pos, sim.state().box), rel=max(tol, 1e-6))


@pytest.mark.parametrize("route", ["fused", "kernel"])
def test_pabp_active_forces_sum_to_zero(route):
    sim, _, _ = disordered("pabp", "CPU", route)
    A = sim.active_forces()
    # each pair's terms cancel exactly in float64 (fused); float32 sums (kernel) to ~1e-7 |A|
    bound = 1e-12 if route == "fused" else 1e-5
    assert np.abs(A.sum(axis=0)).max() <= bound * np.abs(A).sum()


def test_force_prefactor_scales_active_force():
    sim1, pos, theta = disordered("pabp", "CPU", "fused")
    sim2 = openactive.Simulation(sim1.scene.replace(force_prefactor=0.5))
    sim2.set_positions(pos)
    sim2.set_angles(theta)
    np.testing.assert_allclose(sim2.active_forces(), 0.5 * sim1.active_forces(), rtol=1e-12)


def test_larger_system_uses_cell_list_and_agrees():
    """32 x 32: the fused kernel's cell list (not its all-pairs branch) vs the direct sum."""
    sim = openactive.Simulation(openactive.Scene(model="pabp", n_x=32, n_y=32, f=0.2, seed=5))
    rng = np.random.default_rng(5)
    pos = sim.state().positions + rng.normal(0, 0.5, (sim.scene.n, 2))
    theta = rng.uniform(0, 2 * np.pi, sim.scene.n)
    sim.set_positions(pos + np.array([3 * sim.state().box[0], -2 * sim.state().box[1]]))
    sim.set_angles(theta)
    F_ref, A_ref = direct_forces(pos, theta, sim.state().box, "pabp", 0.2)
    assert rel(sim.interaction_forces(), F_ref) <= 1e-12
    assert rel(sim.active_forces(), A_ref) <= 1e-12


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_parallel_kernel_at_large_n_matches_tree_reference(model):
    """96 x 96 > PARALLEL_MIN_N: the multi-threaded branch of the fused kernel."""
    from disk_reference import tree_forces

    from openactive.particles.forces import PARALLEL_MIN_N

    sim = openactive.Simulation(openactive.Scene(model=model, n_x=96, n_y=96, f=0.1, seed=8))
    assert sim.scene.n >= PARALLEL_MIN_N
    rng = np.random.default_rng(8)
    pos = sim.state().positions + rng.normal(0, 0.3, (sim.scene.n, 2))
    theta = rng.uniform(0, 2 * np.pi, sim.scene.n)
    sim.set_positions(pos)
    sim.set_angles(theta)
    F_ref, A_ref = tree_forces(pos, theta, sim.state().box, model, 0.1)
    assert rel(sim.interaction_forces(), F_ref) <= 1e-12
    assert rel(sim.active_forces(), A_ref) <= 1e-12
