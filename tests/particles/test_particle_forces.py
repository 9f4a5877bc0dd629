"""Forces of ABP and pABP vs a direct NumPy pair sum (science §1), on both force routes."""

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
        tol = max(tol, 1e-5)  # the O(eps^2) z-shift of science §1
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

    from openactive.particles._kernels import PARALLEL_MIN_N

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


# --- the Verlet list of the fused pass ------------------------------------------------


def moving_force(model: str, f: float = 0.1, n_x: int = 10, n_y: int = 10, seed: int = 11):
    """The DiskForces of a 10 x 10 scene, its lattice, box and a generator."""
    from openactive.crystal import lattice_spacing, triangular_lattice
    from openactive.particles.pair_forces import DiskForces

    lattice, box = triangular_lattice(n_x, n_y, lattice_spacing(1.0, 2.0))
    f_self, f_pair = (f, 0.0) if model == "abp" else (0.0, f)
    return (DiskForces(2.0, 1.0, 0.5, f_self, f_pair, 3.0, *box), lattice,
            np.asarray(box), np.random.default_rng(seed))


def assert_matches_direct(force, pos, theta, box, model, f):
    F_ref, A_ref = direct_forces(pos, theta, box, model, f)
    # both ranges: D alone (interaction only: the list of cutoff D) and D' (pABP's active part)
    assert rel(force.evaluate(pos, theta, active=False)[1][:, :2], F_ref) <= 1e-12
    assert rel(force.evaluate(pos, theta, interaction=False)[1][:, :2], A_ref) <= 1e-12
    assert rel(force.evaluate(pos, theta)[1][:, :2], F_ref + A_ref) <= 1e-12


@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_verlet_pass_matches_direct_sum_after_arbitrary_motion(model, parallel, monkeypatch):
    """Random walks of every size: small ones reuse the list, large ones rebuild it; every
    evaluation equals the O(N^2) pair sum. ``parallel`` picks the threaded compilation."""
    from openactive.particles import pair_forces

    monkeypatch.setattr(pair_forces, "PARALLEL_MIN_N", 0 if parallel else 10**9)
    force, pos, box, rng = moving_force(model)
    theta = rng.uniform(0.0, 2 * np.pi, len(pos))
    reused = rebuilt = 0
    for step in range(8):
        pos = pos + rng.normal(0.0, 0.5 if step % 4 == 3 else 0.02, pos.shape)
        theta = theta + rng.normal(0.0, 0.3, len(theta))
        lists = [force.neighbour_list(len(pos), a) for a in (False, True)]
        before = [nl.builds for nl in lists]
        assert_matches_direct(force, pos + box * rng.integers(-3, 4, pos.shape), theta, box,
                              model, 0.1)
        grew = [nl.builds - b for nl, b in zip(lists, before, strict=True)]
        rebuilt += sum(g > 0 for g in grew)
        reused += sum(g == 0 for g in grew)
        assert all(nl.parallel == parallel for nl in lists)
    assert reused > 0 and rebuilt > 0  # both paths were exercised
    assert force.neighbour_list(len(pos), True).cutoff == (3.0 if model == "pabp" else 2.0)


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_verlet_pass_sees_a_particle_that_crosses_the_skin_in_one_step(model):
    force, pos, box, rng = moving_force(model, seed=12)
    pos = pos + rng.normal(0.0, 0.1, pos.shape)  # off the lattice, where forces are ~1e-15
    theta = rng.uniform(0.0, 2 * np.pi, len(pos))
    assert_matches_direct(force, pos, theta, box, model, 0.1)
    nl = force.neighbour_list(len(pos), True)
    far = 70
    assert far not in nl.neighbours[nl.start[0]:nl.start[1]]
    pos = pos.copy()
    pos[0] = pos[far] + np.array([0.9, 0.6])  # from beyond r_c + skin to overlapping, one step
    builds = nl.builds
    assert_matches_direct(force, pos, theta, box, model, 0.1)
    assert nl.builds == builds + 1


def test_openmm_call_reuses_its_buffers_and_the_force_still_pickles():
    import pickle

    sim, pos, theta = disordered("pabp", "CPU", "fused")
    fused = sim.engine._fused
    sim.engine.run(3)
    out = fused._buffers(sim.scene.n).out
    assert fused._forces(np.column_stack([pos, theta]), True, True, out)[1] is out
    clone = pickle.loads(pickle.dumps(fused))
    np.testing.assert_array_equal(clone.evaluate(pos, theta)[1], fused.evaluate(pos, theta)[1])


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_verlet_pass_does_not_depend_on_its_history(model):
    """Along small moves (disks change cell between rebuilds, so rows are reordered one by one)
    the pass equals, bit for bit, a fresh force object (no list yet) at the same positions:
    each disk's summation order depends on the positions alone."""
    force, pos, box, rng = moving_force(model, seed=13)
    theta = rng.uniform(0.0, 2 * np.pi, len(pos))
    pos = pos + rng.normal(0.0, 0.2, pos.shape)
    nl = force.neighbour_list(len(pos), True)
    changed = 0
    for _ in range(40):
        pos = pos + rng.normal(0.0, 0.01, pos.shape)
        got = force.evaluate(pos, theta)[1]
        changed += int(nl.changed.sum())
        fresh = moving_force(model)[0].evaluate(pos, theta)[1]
        np.testing.assert_array_equal(got, fresh)
    assert nl.builds < 40 and changed > 0  # reused lists, and reordered rows, were exercised
