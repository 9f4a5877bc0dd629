"""Ramps of f and tau (scene keys f_ramp, tau_ramp, ramp_shape, ramp_every): the values are the
exact piecewise-linear or stepped functions of the knots, quantised to blocks; every engine that
takes them steps at the new f exactly (one step against a direct pair sum; no translational
noise, so a step's displacement is h (F + lambda)) and at the new D_r (angle increments'
variance); a ramped run cut, interrupted and resumed anywhere is bit for bit the uninterrupted
one; bad ramps are refused by name."""

from __future__ import annotations

import math

import numpy as np
import pytest

import openactive
from openactive import SceneError, SimulationError
from openactive.figures.ramp import branches
from openactive.ramp import Ramp, Schedule
from openactive.simulation import make_engine
from openactive.trajectory import read_state_log
from tests.particles.disk_reference import direct_forces


# ------------------------------------------------------------------------------ the values
def test_linear_ramp_is_the_interpolant_of_its_knots() -> None:
    r = Ramp(((10.0, 0.1), (30.0, 0.2), (40.0, 0.0)))
    assert r(0.0) == 0.1 and r(10.0) == 0.1  # held before the first knot
    assert r(20.0) == pytest.approx(0.15, abs=1e-15)
    assert r(35.0) == pytest.approx(0.1, abs=1e-15)
    assert r(40.0) == 0.0 and r(1e9) == 0.0  # held after the last


def test_stepped_ramp_holds_each_knot_until_the_next() -> None:
    r = Ramp(((0.0, 0.1), (30.0, 0.2), (40.0, 0.0)), shape="steps")
    assert [r(t) for t in (0.0, 29.999, 30.0, 39.9, 40.0, 99.0)] == [0.1, 0.1, 0.2, 0.2, 0.0, 0.0]


def test_schedule_holds_the_value_of_each_block_start() -> None:
    s = Schedule({"f": Ramp(((0.0, 0.0), (10.0, 1.0)))}, every=7, dt=0.1)
    for step in (0, 6, 7, 13, 14, 99, 100, 101, 500):
        block = (step // 7) * 7
        assert s.values(step)["f"] == pytest.approx(min(block * 0.1 / 10.0, 1.0), abs=1e-15)
    assert s.next_change(0) == 7 and s.next_change(13) == 14
    assert s.next_change(98) == 105  # the block from 98 starts at t = 9.8 <= 10: one more
    assert s.next_change(105) is None  # t = 10.5 > the last knot: constant from here


# ------------------------------------------------------------------------------ the scene
def _scene(model: str = "abp", **kw) -> openactive.Scene:
    keys = dict(model=model, n_x=8, n_y=8, steps=120, seed=5, output_every=20,
                checkpoint_every=40)
    return openactive.Scene(**{**keys, **kw})


def test_f_is_the_ramp_at_t0_and_the_scene_round_trips(tmp_path) -> None:
    s = _scene(f_ramp=[[0, 0.02], [5, 0.1]], ramp_shape="steps", ramp_every=3)
    assert s.f == 0.02
    s.save(tmp_path / "s.toml", resolved=True)
    assert openactive.Scene.load(tmp_path / "s.toml").resolved() == s.resolved()
    assert s.conventions()["ramp"]["keys"] == {"f": [[0.0, 0.02], [5.0, 0.1]]}


@pytest.mark.parametrize("keys, words", [
    (dict(f=0.2, f_ramp=[[0, 0.1]]), "disagree"),
    (dict(f_ramp=[[0, 0.1], [0, 0.2]]), "strictly increasing"),
    (dict(f_ramp=[[-1, 0.1]]), "knot 0 time"),
    (dict(f_ramp=[[0, -0.1]]), "knot 0 value"),
    (dict(f_ramp=[[0, 0.1, 3]]), "[time, value] pair"),
    (dict(f_ramp=[]), "non-empty list"),
    (dict(f_ramp="0.1"), "non-empty list"),
    (dict(tau_ramp=[[0, 0.0]]), "knot 0 value"),
    (dict(tau_ramp=[[0, 5.0]], D_r=0.1), "needs 'D_r' unset"),
    (dict(ramp_shape="cubic"), "ramp_shape"),
    (dict(ramp_every=0), "ramp_every"),
])
def test_bad_ramps_are_refused_by_name(keys, words) -> None:
    with pytest.raises(SceneError, match="ramp|disagree") as err:
        _scene(**keys)
    assert words in str(err.value)


def test_the_exact_lattice_takes_no_ramp() -> None:
    with pytest.raises(SceneError, match="not a key of model 'lattice'"):
        openactive.Scene(model="lattice", f_ramp=[[0, 1.0]])
    engine = make_engine(openactive.Scene(model="lattice", n_x=4, n_y=4))
    with pytest.raises(SimulationError, match="no ramps"):
        engine.set_activity(f=0.1)


# ------------------------------------------------------------------------------ the engines
DISK_ROUTES = [("abp", "numba"), ("pabp", "numba"), ("abp", "fused"), ("pabp", "fused"),
               ("abp", "kernel"), ("pabp", "kernel")]


@pytest.mark.parametrize("model, route", DISK_ROUTES)
def test_a_step_after_set_activity_moves_by_the_new_force(model, route) -> None:
    """No translational noise: x(t + dt) - x(t) = (dt/zeta) (F + lambda_f) exactly (Euler), with
    F and lambda from the direct O(N^2) sum at the new f (times force_prefactor)."""
    scene = _scene(model, route=route, f=0.05, force_prefactor=0.5, initial="disordered",
                   dt=0.01)
    engine = make_engine(scene)
    engine.set_activity(f=0.3)
    assert engine.activity() == {"f": 0.3, "tau": scene.tau}
    x0, theta0 = engine.state().positions, engine.state().angles
    F, lam = direct_forces(x0, theta0, engine.box, model, 0.5 * 0.3)
    engine.run(1)
    moved = engine.state().positions - x0
    # float64 routes: rounding; the kernel route's CPU platform computes forces in float32,
    # within 1e-5 of the direct sum relative to forces of order 1 (test_particle_forces)
    tol = 1e-5 if route == "kernel" else 1e-12
    expected = scene.dt * (F + lam)
    assert np.linalg.norm(moved - expected) <= tol * np.linalg.norm(expected)
    # and not the old f's: the test can fail
    F0, lam0 = direct_forces(x0, theta0, engine.box, model, 0.5 * 0.05)
    assert np.linalg.norm(moved - scene.dt * (F0 + lam0)) > 100 * tol * np.linalg.norm(expected)


@pytest.mark.parametrize("model, route", [("abp", "numba"), ("pabp", "fused"),
                                          ("abp", "kernel")])
def test_a_tau_ramp_moves_the_angle_diffusion(model, route) -> None:
    """After set_activity(tau=5) the angle increments have variance 2 D_r dt = dt/tau = 0.02
    (from 0.004 at tau = 25): 64 disks x 40 steps = 2560 increments, so the sample variance's
    relative standard error is sqrt(2/2560) = 2.8 %; 5 sigma = 14 %, the old value is -80 %."""
    engine = make_engine(_scene(model, route=route, f=0.0, dt=0.1))
    engine.set_activity(tau=5.0)
    increments = []
    for _ in range(40):
        before = engine.state().angles
        engine.run(1)
        increments.append(engine.state().angles - before)
    var = float(np.var(np.concatenate(increments), ddof=1))
    assert var == pytest.approx(0.1 / 5.0, rel=5 * math.sqrt(2 / 2560))


def test_pabp_from_f0_takes_up_its_pair_range() -> None:
    """pABP at f = 0 needs only the contact range; set to f > 0 its Verlet list must grow to
    D' (else pairs between D and D' are missed): compared with the direct sum."""
    scene = _scene("pabp", route="numba", f_ramp=[[0, 0.0]], initial="disordered", dt=0.01)
    engine = make_engine(scene)
    assert engine.neighbour_list.cutoff == scene.D
    engine.set_activity(f=0.2)
    assert engine.neighbour_list.cutoff == pytest.approx(scene.D * scene.dprime_ratio)
    x0, theta0 = engine.state().positions, engine.state().angles
    F, lam = direct_forces(x0, theta0, engine.box, "pabp", 0.2)
    engine.run(1)
    np.testing.assert_allclose(engine.state().positions - x0, scene.dt * (F + lam),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_vertex_set_activity_gives_the_kernels_of_an_engine_built_at_it(model) -> None:
    base = dict(model=model, n_x=6, n_y=6, seed=2)
    ramped = make_engine(openactive.Scene(**base, f=0.01, force_prefactor=0.5))
    ramped.set_activity(f=0.08, tau=2.0)
    built = make_engine(openactive.Scene(**base, f=0.08, tau=2.0, force_prefactor=0.5))
    np.testing.assert_array_equal(ramped._fpar, built._fpar)
    np.testing.assert_array_equal(ramped._ipar, built._ipar)
    assert ramped.activity() == {"f": 0.08, "tau": 2.0}
    if model == "spvm":  # initial angles do not depend on f: the same trajectory
        ramped.run(50)
        built.run(50)
        np.testing.assert_array_equal(ramped.state().vertices, built.state().vertices)


# ------------------------------------------------------------------------------ runs
RAMPED = {"f_ramp": [[0, 0.0], [3, 0.15], [8, 0.02]], "ramp_every": 7, "log_every": 20}


@pytest.mark.parametrize("model", ["abp", "pabp", "jtvm", "spvm"])
def test_a_ramped_run_resumed_mid_block_is_the_uninterrupted_one(tmp_path, model) -> None:
    extra = {"tau_ramp": [[0, 5.0], [6, 2.0]]} if model in ("jtvm", "spvm") else {}
    scene = _scene(model, **RAMPED, **extra)
    with openactive.Simulation(scene, output=tmp_path / "a") as sim:
        sim.run()
        whole = sim.state()
    with openactive.Simulation(scene, output=tmp_path / "b") as sim:
        sim.run(53)  # stops mid-block (7 * 7 = 49) past the checkpoint at 40
    with openactive.Simulation.resume(tmp_path / "b") as sim:
        sim.run()
        resumed = sim.state()
    key = "vertices" if model in ("jtvm", "spvm") else "positions"
    np.testing.assert_array_equal(getattr(resumed, key), getattr(whole, key))
    a, b = read_state_log(tmp_path / "a"), read_state_log(tmp_path / "b")
    for column in ("step", "f", "tau", "Psi_6"):
        np.testing.assert_array_equal(a[column], b[column])
    # the logged f is the ramp at the start of the block holding each row's step
    blocks = (a["step"] // 7) * 7 * scene.dt
    np.testing.assert_allclose(a["f"], np.interp(blocks, [0, 3, 8], [0.0, 0.15, 0.02]),
                               rtol=0, atol=1e-15)


def test_a_ramp_differs_from_the_constant_run_and_a_flat_ramp_does_not() -> None:
    flat = openactive.Simulation(_scene("abp", f=0.1))
    flat.run()
    same = openactive.Simulation(_scene("abp", f_ramp=[[0, 0.1], [5, 0.1]], ramp_every=3))
    same.run()
    moved = openactive.Simulation(_scene("abp", f_ramp=[[0, 0.1], [5, 0.2]], ramp_every=3))
    moved.run()
    np.testing.assert_array_equal(same.state().positions, flat.state().positions)
    assert not np.allclose(moved.state().positions, flat.state().positions)


def test_the_closing_summary_gives_no_verdict_and_draws_the_ramp(tmp_path) -> None:
    from openactive.summary import format_summary, run_summary

    scene = _scene("pabp", **RAMPED, formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    summary = run_summary(tmp_path / "r")
    assert summary["ramped"] == ["f_ramp"]
    assert "no verdict: f_ramp changed the run" in format_summary(summary)
    assert (tmp_path / "r" / "ramp.png").stat().st_size > 0


def test_branches_split_a_ramp_where_it_turns() -> None:
    x = np.array([0.1, 0.1, 0.2, 0.2, 0.3, 0.2, 0.2, 0.1])
    assert [(s.start, s.stop, d) for s, d in branches(x)] == [(0, 5, 1), (4, 8, -1)]
    assert branches(np.ones(4))[0][1] == 0


def test_a_state_log_that_is_not_one_is_refused(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="log_every"):
        read_state_log(tmp_path)
    (tmp_path / "state.csv").write_text("step,f\n0,zero\n")
    with pytest.raises(ValueError, match="row 2, column 'f'"):
        read_state_log(tmp_path)
