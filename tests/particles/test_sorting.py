"""The numba route's re-ordering in space (scene key ``sort_every``): the disks are stored in
cell order, and nothing the user sees changes. Against the same scene with ``sort_every = 0``
(the start's order kept, the code path of before the sorter): every array in and out in the
disks' own order and bit-identical, trajectories and frames bit-identical, resumes across a
re-sort bit for bit, any threads; forces after a re-sort against the direct pair sum."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive.particles import numba_engine
from openactive.simulation import make_engine
from tests.particles.disk_reference import direct_forces


@pytest.fixture(autouse=True)
def sort_small_systems(monkeypatch):
    """The route re-orders only from SORT_MIN_N disks up; these tests make it re-order their
    16 x 16 disks (and check that it did)."""
    monkeypatch.setattr(numba_engine, "SORT_MIN_N", 1)


def _scene(model: str = "pabp", sort_every: int = 1, **keys) -> openactive.Scene:
    base = dict(model=model, n_x=16, n_y=16, f=0.1, dt=0.05, seed=5, route="numba",
                initial="disordered", sort_every=sort_every)
    return openactive.Scene(**{**base, **keys})


def _same(a, b) -> None:
    np.testing.assert_array_equal(a.positions(), b.positions())
    np.testing.assert_array_equal(a.angles(), b.angles())
    ca, cb = a.checkpoint(), b.checkpoint()
    assert sorted(ca) == sorted(cb)
    for key in ca:
        np.testing.assert_array_equal(ca[key], cb[key], err_msg=key)
    for name in ("interaction", "active"):
        np.testing.assert_array_equal(a.forces()[name], b.forces()[name], err_msg=name)
    assert a.energy() == b.energy()
    np.testing.assert_array_equal(a.reference(), b.reference())
    sa, sb = a.state(), b.state()
    np.testing.assert_array_equal(sa.positions, sb.positions)
    np.testing.assert_array_equal(sa.angles, sb.angles)
    assert sa.step_count == sb.step_count


def _stored_order_is_not_the_identity(eng) -> None:
    assert eng.sorts > 1  # re-sorted during the run, not only at the start
    assert eng._order is not None and not np.array_equal(eng._order, np.arange(eng.n))
    np.testing.assert_array_equal(eng._slot[eng._order], np.arange(eng.n))


@pytest.mark.parametrize("integrator", ["euler", "heun"])
@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_a_sorted_run_is_the_unsorted_one_bit_for_bit(model: str, integrator: str) -> None:
    plain = make_engine(_scene(model, 0, integrator=integrator))
    plain.run(300)
    assert plain.sorts == 0 and plain._order is None
    for every in (1, 37):
        eng = make_engine(_scene(model, every, integrator=integrator))
        eng.run(300)
        _stored_order_is_not_the_identity(eng)
        _same(eng, plain)


def test_set_state_and_the_forces_after_a_re_sort_are_in_the_disks_own_order() -> None:
    """After re-sorts: what is set comes back as it was set, disk by disk; the forces (the
    step's own pass, mapped back, and forces()) are the direct O(N^2) pair sum."""
    eng = make_engine(_scene("pabp", 1))
    eng.run(200)
    _stored_order_is_not_the_identity(eng)
    rng = np.random.default_rng(4)
    pos = eng.positions() + rng.uniform(-0.3, 0.3, (eng.n, 2))
    theta = rng.uniform(0.0, 2 * np.pi, eng.n)
    eng.set_state(positions=pos, angles=theta)
    np.testing.assert_array_equal(eng.positions(), pos)
    np.testing.assert_array_equal(eng.angles(), theta)
    np.testing.assert_array_equal(eng.directions(),
                                  np.column_stack([np.cos(theta), np.sin(theta)]))
    m = eng.model
    F, A = direct_forces(pos, theta, eng.box, m.model, m.f, D=m.D, Dprime=m.Dprime, k=m.k,
                         c=m.pair_energy)
    forces = eng.forces()
    np.testing.assert_allclose(forces["interaction"], F, rtol=0, atol=1e-12)
    np.testing.assert_allclose(forces["active"], A, rtol=0, atol=1e-12)
    gx, gy = np.empty(eng.n), np.empty(eng.n)
    eng._force(gx, gy)  # storage order
    np.testing.assert_allclose(np.column_stack([gx, gy])[eng._slot], F + A, rtol=0,
                               atol=1e-12)
    np.testing.assert_array_equal(eng.reference(), make_engine(_scene("pabp", 0)).reference())


@pytest.mark.parametrize("integrator", ["euler", "heun"])
def test_resume_across_a_re_sort_is_bit_for_bit(integrator: str) -> None:
    """A checkpoint holds no ordering state: restored into a fresh engine (start order) or
    into one re-sorted otherwise (another seed, another run), the run goes on bit for bit,
    and equals the unsorted run."""
    eng = make_engine(_scene(sort_every=25, integrator=integrator))
    eng.run(40)
    saved = eng.checkpoint()
    sorts = eng.sorts
    eng.run(160)
    assert eng.sorts > sorts  # a re-sort after the checkpoint
    fresh = make_engine(_scene(sort_every=25, integrator=integrator, seed=9))
    busy = make_engine(_scene(sort_every=3, integrator=integrator, seed=9))
    busy.run(50)
    plain = make_engine(_scene(sort_every=0, integrator=integrator, seed=9))
    for other in (fresh, busy, plain):
        other.restore(saved)
        assert other.step_count == 40
        other.run(160)
        _same(other, eng)


def test_threads_do_not_change_a_sorted_trajectory() -> None:
    serial = make_engine(_scene(n_x=32, n_y=32))
    serial.run(150)
    threaded = make_engine(_scene(n_x=32, n_y=32))
    threaded._parallel = True  # the prange compilations on (up to) every core
    threaded.neighbour_list.parallel = True
    threaded.run(150)
    _stored_order_is_not_the_identity(threaded)
    _same(threaded, serial)


def test_frames_written_by_a_sorted_run_are_the_unsorted_run_s(tmp_path) -> None:
    trajectories = []
    for every in (0, 1):
        scene = _scene(sort_every=every, steps=120, output_every=20, checkpoint_every=60,
                       formats=["npz", "gsd"])
        sim = openactive.Simulation(scene, output=tmp_path / str(every))
        sim.run()
        sim.close()
        trajectories.append(openactive.Trajectory.open(tmp_path / str(every)))
    plain, ordered = trajectories
    np.testing.assert_array_equal(ordered.steps, plain.steps)
    np.testing.assert_array_equal(ordered.positions, plain.positions)
    np.testing.assert_array_equal(ordered.angles, plain.angles)


def test_sort_every_is_checked_and_a_run_may_continue_with_another(tmp_path) -> None:
    with pytest.raises(openactive.SceneError, match="sort_every"):
        _scene(sort_every=-1)
    sim = openactive.Simulation(_scene(sort_every=0, steps=40, output_every=20,
                                       checkpoint_every=20), output=tmp_path / "run")
    sim.run(20)
    sim.close()
    resumed = openactive.Simulation.open(tmp_path / "run", _scene(sort_every=7, steps=40,
                                                                  output_every=20,
                                                                  checkpoint_every=20))
    assert resumed.state().step_count == 20
    resumed.close()


def test_below_the_threshold_the_route_does_not_reorder(monkeypatch) -> None:
    monkeypatch.setattr(numba_engine, "SORT_MIN_N", 10**6)
    eng = make_engine(_scene(sort_every=1))
    eng.run(20)
    assert eng.sort_every == 0 and eng._order is None
