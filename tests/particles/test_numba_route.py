"""The ``numba`` route: the disk models stepped by Numba kernels alone.

Checked against independent references: one step against the direct O(N^2) pair sum and the
Generator's own draws (exact to rounding), the step's force pass against the direct sum after
arbitrary motion (including a disk crossing the Verlet skin in one step), and the stationary
<u^2> against the exact discrete linear theory. Reproducibility: chunks, threads and
checkpoints do not change a trajectory by one bit."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import openactive
from openactive import SceneError, SimulationError, stability
from openactive.particles.numba_engine import NumbaDiskEngine
from openactive.particles.pair_forces import DiskForces
from openactive.simulation import make_engine
from openactive.theory import DiskLinearResponse
from tests.particles.disk_reference import direct_forces, tree_forces


def _scene(model: str = "pabp", **keys) -> openactive.Scene:
    base = dict(model=model, n_x=8, n_y=8, f=0.1, dt=0.05, seed=5, route="numba")
    return openactive.Scene(**{**base, **keys})


def _direct_G(eng: NumbaDiskEngine, positions: np.ndarray, angles: np.ndarray) -> np.ndarray:
    m = eng.model
    F, A = direct_forces(positions, angles, eng.box, m.model, m.f, D=m.D, Dprime=m.Dprime,
                         k=m.k, c=m.pair_energy)
    return F + A


def test_the_scene_picks_the_numba_engine_and_it_refuses_openmm_platforms() -> None:
    assert isinstance(make_engine(_scene()), NumbaDiskEngine)
    with pytest.raises(SceneError, match="'route' = 'numba'.*platform"):
        _scene(platform="Reference")
    with pytest.raises(SceneError, match="precision"):
        _scene(precision="mixed")


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_one_euler_step_is_the_direct_sum_and_the_generators_draws(model: str) -> None:
    eng = make_engine(_scene(model, initial="disordered"))
    r0, theta0 = eng.positions(), eng.angles()
    xi = np.random.default_rng((5, 1)).standard_normal(eng.n)  # the engine's stream
    eng.run(1)
    m = eng.model
    expected = r0 + m.dt / m.zeta * _direct_G(eng, r0, theta0)
    np.testing.assert_allclose(eng.positions(), expected, rtol=0, atol=1e-13)
    np.testing.assert_allclose(eng.angles(), theta0 + np.sqrt(2 * m.D_r * m.dt) * xi,
                               rtol=0, atol=1e-14)


@pytest.mark.parametrize("D_r", [None, 0.3])
def test_the_angle_increments_follow_the_scene_s_tau_or_its_D_r(D_r) -> None:
    """science §1: dtheta/dt = sqrt(1/tau) eta, so one step adds sqrt(dt / tau) xi with the
    engine's normals xi (written from the Scene, not from the engine's own D_r); an explicit
    D_r adds sqrt(2 D_r dt) xi. A rule that doubled D_r fails here."""
    keys = {} if D_r is None else {"D_r": D_r}
    scene = _scene("pabp", initial="disordered", tau=4.0, **keys)
    eng = make_engine(scene)
    theta0 = eng.angles()
    xi = np.random.default_rng((5, 1)).standard_normal(eng.n)  # the engine's stream
    eng.run(1)
    width = np.sqrt(scene.dt / scene.tau) if D_r is None else np.sqrt(2 * D_r * scene.dt)
    np.testing.assert_allclose(eng.angles(), theta0 + width * xi, rtol=0, atol=1e-14)


def test_one_heun_step_is_the_predictor_corrector_of_direct_sums() -> None:
    eng = make_engine(_scene(integrator="heun", initial="disordered"))
    r0, theta0 = eng.positions(), eng.angles()
    xi = np.random.default_rng((5, 1)).standard_normal(eng.n)
    eng.run(1)
    m = eng.model
    h = m.dt / m.zeta
    theta1 = theta0 + np.sqrt(2 * m.D_r * m.dt) * xi
    g0 = _direct_G(eng, r0, theta0)
    r_star = r0 + h * g0
    expected = r0 + 0.5 * h * (g0 + _direct_G(eng, r_star, theta1))
    np.testing.assert_allclose(eng.positions(), expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_the_step_force_pass_is_the_direct_sum_after_arbitrary_motion(model: str) -> None:
    """Random kicks up to 0.6 (past the skin/2 = 0.2 of the list: rebuilds), then one kick of
    a single disk by 0.45 (more than the skin in one step): the pass of the step must still
    equal the pair sum of a scipy tree, every time."""
    eng = make_engine(_scene(model, n_x=16, n_y=16))
    rng = np.random.default_rng(3)
    gx, gy = np.empty(eng.n), np.empty(eng.n)
    builds = eng.neighbour_list.builds
    for amplitude in (0.0, 0.05, 0.15, 0.6, "one"):
        pos = eng.positions()
        if amplitude == "one":
            pos[7] += (0.45, 0.0)
        else:
            pos += rng.uniform(-amplitude, amplitude, pos.shape)
        eng.set_state(positions=pos, angles=rng.uniform(0, 2 * np.pi, eng.n))
        eng._force(gx, gy)
        F, A = tree_forces(pos, eng.angles(), eng.box, model, eng.model.f)
        np.testing.assert_allclose(np.column_stack([gx, gy]), F + A, rtol=0, atol=1e-12)
    assert eng.neighbour_list.builds > builds + 1  # the list was rebuilt on the way


def test_a_trajectory_does_not_depend_on_chunks_or_threads() -> None:
    whole = make_engine(_scene(n_x=16, n_y=16))
    whole.run(100)
    chunked = make_engine(_scene(n_x=16, n_y=16))
    for steps in (1, 29, 70):
        chunked.run(steps)
    threaded = make_engine(_scene(n_x=16, n_y=16))
    threaded._parallel = True  # the prange compilations on (up to) every core
    threaded.neighbour_list.parallel = True
    threaded.run(100)
    for other in (chunked, threaded):
        np.testing.assert_array_equal(other.positions(), whole.positions())
        np.testing.assert_array_equal(other.angles(), whole.angles())


def test_checkpoint_resumes_bit_for_bit_and_other_routes_are_refused() -> None:
    eng = make_engine(_scene(integrator="heun"))
    eng.run(40)
    saved = eng.checkpoint()
    eng.run(60)
    other = make_engine(_scene(integrator="heun", seed=9))  # another seed: all state restored
    other.restore(saved)
    assert other.step_count == 40
    other.run(60)
    np.testing.assert_array_equal(other.positions(), eng.positions())
    np.testing.assert_array_equal(other.angles(), eng.angles())
    fused = make_engine(_scene(route="fused"))
    with pytest.raises(SimulationError, match="OpenMM route"):
        other.restore(fused.checkpoint())
    with pytest.raises(SimulationError, match="numba route"):
        fused.restore(saved)
    bad = {**saved, "numba_rng": np.array("{not json")}
    with pytest.raises(SimulationError, match="random-number state is corrupt"):
        other.restore(bad)


def test_the_rotated_unit_vectors_stay_unit_and_on_theta() -> None:
    """u is rotated, not recomputed: after 20000 steps it is still u(theta) to 1e-12."""
    eng = make_engine(_scene(n_x=4, n_y=4, tau=0.5, dt=0.05))  # |delta| up to ~0.3: both paths
    eng.run(20000)
    u = np.column_stack([eng._cos, eng._sin])
    theta = eng.angles()
    np.testing.assert_allclose(u, np.column_stack([np.cos(theta), np.sin(theta)]), atol=1e-12)


def test_the_route_starts_where_the_openmm_routes_start() -> None:
    for initial in ("lattice", "disordered"):
        ours = make_engine(_scene(initial=initial))
        fused = make_engine(_scene(initial=initial, route="fused"))
        np.testing.assert_array_equal(ours.positions(), fused.positions())
        np.testing.assert_array_equal(ours.angles(), fused.angles())
        np.testing.assert_allclose(ours.forces()["active"], fused.forces()["active"],
                                   atol=1e-15)


@pytest.mark.parametrize(("model", "f", "blocks"), [("pabp", 0.01, 40), ("abp", 0.005, 160)])
def test_stationary_u2_is_the_exact_discrete_theory(model: str, f: float, blocks: int) -> None:
    """<u^2> of a weakly driven 8 x 8 crystal against the linear response of the same Euler
    scheme (``stability.discrete_u2``, exact at O(f^2)). Error from blocks of 100 time units,
    twice the orientation correlation time 2 tau = 50; 4 standard errors. The standard error
    is then 1.2 % (pABP) and 1.9 % (ABP, whose few soft modes fluctuate more): a 5 % error
    in f (10 % in <u^2>) fails (measured)."""
    scene = _scene(model, f=f, dt=0.1, seed=11)
    eng = make_engine(scene)
    predicted = stability.discrete_u2(DiskLinearResponse(8, 8, f, scene.tau, model),
                                      scene.dt, "euler")
    eng.run(2000)  # burn-in: 8 tau
    ref = eng.reference()
    samples = []
    for _ in range(blocks * 40):
        eng.run(25)
        u = eng.positions() - ref
        u -= u.mean(axis=0)
        samples.append(np.mean(np.sum(u * u, axis=1)))
    means = np.asarray(samples).reshape(blocks, 40).mean(axis=1)
    mean, err = means.mean(), means.std(ddof=1) / np.sqrt(blocks)
    assert abs(mean - predicted) < 4 * err, (mean, err, predicted)
    assert err < 0.03 * predicted


def test_pass_matches_the_fused_routes_force_on_the_same_state() -> None:
    """The two Numba passes (index order here, cell order on the fused route) agree to
    rounding on a large disordered state."""
    eng = make_engine(_scene(n_x=64, n_y=64, initial="disordered", seed=2))
    gx, gy = np.empty(eng.n), np.empty(eng.n)
    eng._force(gx, gy)
    twin = DiskForces(2.0, 1.0, 0.5, 0.0, eng.model.f, 3.0, *eng.box)
    _, G = twin.evaluate(eng.positions(), eng.angles())
    np.testing.assert_allclose(np.column_stack([gx, gy]), G[:, :2], rtol=0, atol=1e-12)


def test_a_numba_route_run_imports_no_openmm(tmp_path) -> None:
    """The numba route is free of OpenMM: a pABP run, written to npz and GSD, in a fresh
    interpreter never imports it (DCD output goes through mdtraj, which imports OpenMM's units;
    the route itself does not)."""
    code = (
        "import sys, openactive\n"
        "scene = openactive.Scene(model='pabp', n_x=8, n_y=8, f=0.1, steps=40, "
        "output_every=20, checkpoint_every=20, formats=['npz', 'gsd'])\n"
        f"sim = openactive.Simulation(scene, output={str(tmp_path / 'run')!r})\n"
        "sim.run()\n"
        "assert type(sim.engine).__name__ == 'NumbaDiskEngine'\n"
        "print('openmm' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=tmp_path)
    assert out.stdout.strip().splitlines()[-1] == "False", out.stdout + out.stderr
