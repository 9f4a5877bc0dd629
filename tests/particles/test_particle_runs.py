"""Runs, outputs, determinism, checkpoint/resume, Ctrl-C, blow-ups and bad scenes."""

from __future__ import annotations

import glob
import json
import os
import signal

import mdtraj
import numpy as np
import pytest

import openactive
from openactive import SceneError, SimulationError


def small(**kw):
    params = dict(model="pabp", n_x=8, n_y=8, f=0.2, tau=2.0, dt=0.02, seed=5, steps=300,
                  output_every=50, checkpoint_every=100)
    params.update(kw)
    return openactive.Scene(**params)


def test_same_seed_same_trajectory_other_seed_differs():
    a, b, c = (openactive.Simulation(small(seed=s)) for s in (5, 5, 6))
    for sim in (a, b, c):
        sim.run(200)
    np.testing.assert_array_equal(a.state().positions, b.state().positions)
    np.testing.assert_array_equal(a.state().angles, b.state().angles)
    assert np.abs(a.state().angles - c.state().angles).max() > 0.1


def test_run_directory_contents_and_mdtraj(tmp_path):
    out = tmp_path / "run"
    sim = openactive.Simulation(small(), output=out)
    sim.run()
    traj = openactive.Trajectory.open(out)
    np.testing.assert_array_equal(traj.steps, np.arange(0, 301, 50))
    np.testing.assert_allclose(traj.times, traj.steps * 0.02)
    assert traj.positions.shape == (7, 64, 2) and traj.angles.shape == (7, 64)
    np.testing.assert_array_equal(traj.positions[-1], sim.state().positions)
    np.testing.assert_array_equal(traj.reference, sim.engine.reference())
    md = mdtraj.load(sorted(glob.glob(str(out / "trajectory" / "*.dcd"))),
                     top=str(out / "topology.pdb"))
    # DCD is float32: coordinates ~20 keep ~1e-6
    np.testing.assert_allclose(md.xyz[:, :, :2], traj.positions, atol=1e-5)
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["status"] == "completed" and meta["step_count"] == 300
    assert meta["conventions"]["force_prefactor"] == 1.0
    assert meta["conventions"]["D_r"] == pytest.approx(1 / (2 * 2.0))
    assert meta["conventions"]["route"] == "numba" and meta["seed"] == 5  # the CPU's default
    assert meta["steps_per_s"] > 0
    assert openactive.Scene.load(out / "scene.toml").resolved() == sim.scene.resolved()


def test_checkpoint_resume_equals_uninterrupted(tmp_path):
    whole = openactive.Simulation(small(), output=tmp_path / "a")
    whole.run()
    part = openactive.Simulation(small(), output=tmp_path / "b")
    part.run(170)  # ends with a checkpoint at step 170
    part.close()  # the directory is locked until then
    # a crash between writing a segment and the checkpoint leaves a stale segment behind:
    stale = tmp_path / "b" / "frames" / "000099.npz"
    stale.write_bytes(b"stale")
    resumed = openactive.Simulation.resume(tmp_path / "b")
    assert resumed.state().step_count == 170 and not stale.exists()
    resumed.run()
    np.testing.assert_array_equal(resumed.state().positions, whole.state().positions)
    np.testing.assert_array_equal(resumed.state().angles, whole.state().angles)
    ta, tb = openactive.Trajectory.open(tmp_path / "a"), openactive.Trajectory.open(tmp_path / "b")
    np.testing.assert_array_equal(ta.steps, tb.steps)
    np.testing.assert_array_equal(ta.positions, tb.positions)


def test_checkpoint_file_round_trip(tmp_path):
    a = openactive.Simulation(small(model="abp", integrator="heun"))
    a.run(60)
    a.checkpoint(tmp_path / "c.npz")
    a.run(90)
    b = openactive.Simulation.resume(tmp_path / "c.npz")
    assert b.state().step_count == 60 and b.state().time == pytest.approx(1.2)
    b.run(90)
    np.testing.assert_array_equal(a.state().positions, b.state().positions)


def test_ctrl_c_leaves_a_resumable_directory(tmp_path, monkeypatch):
    whole = openactive.Simulation(small(), output=tmp_path / "a")
    whole.run()
    sim = openactive.Simulation(small(), output=tmp_path / "b")
    real_run = sim.engine.run

    def interrupted(n):  # a real SIGINT in the middle of a chunk: deferred to its end
        real_run(n // 2)
        if sim.engine.step_count == 225:
            os.kill(os.getpid(), signal.SIGINT)
        real_run(n - n // 2)

    monkeypatch.setattr(sim.engine, "run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    meta = json.loads((tmp_path / "b" / "metadata.json").read_text())
    assert meta["status"] == "interrupted"
    sim.close()  # an interrupted Simulation keeps its lock (it could run on) until closed
    resumed = openactive.Simulation.resume(tmp_path / "b")
    assert resumed.state().step_count == 250
    resumed.run()
    np.testing.assert_array_equal(resumed.state().positions, whole.state().positions)
    np.testing.assert_array_equal(openactive.Trajectory.open(tmp_path / "b").positions,
                                  openactive.Trajectory.open(tmp_path / "a").positions)


def test_blow_up_stops_with_message_and_keeps_last_checkpoint(tmp_path):
    scene = small(dt=5.0, f=1.0, steps=100, output_every=1, checkpoint_every=1,
                  allow_unstable_dt=True)
    sim = openactive.Simulation(scene, output=tmp_path / "r")
    with pytest.raises(SimulationError, match="blow-up"):
        sim.run()
    # the failed Simulation is over: it refuses to run on and has let go of the directory
    with pytest.raises(SimulationError, match="this Simulation stopped: .*Simulation.resume"):
        sim.run(1)
    good = openactive.Simulation.resume(tmp_path / "r")
    pos = good.state().positions
    assert np.all(np.isfinite(pos)) and good.state().step_count < 100
    meta = json.loads((tmp_path / "r" / "metadata.json").read_text())
    assert meta["status"].startswith("failed: blow-up")


def test_existing_run_directory_is_not_overwritten(tmp_path):
    openactive.Simulation(small(), output=tmp_path / "r")
    with pytest.raises(SimulationError, match="already holds a run"):
        openactive.Simulation(small(), output=tmp_path / "r")


@pytest.mark.parametrize("params, message", [
    (dict(model="xyz"), "'model' = 'xyz' is not allowed"),
    (dict(n_x=-4), "'n_x' = -4 is out of range"),
    (dict(n_y=7), "'n_y' = 7 must be even"),
    (dict(n_x=2.5), "'n_x' = 2.5 must be an integer"),
    (dict(dt=0.0), "'dt' = 0.0 is out of range; allowed: 0.0 < dt"),
    (dict(dt=-1.0), "'dt' = -1.0 is out of range"),
    (dict(f=float("nan")), "'f' = nan is out of range"),
    (dict(phi=3.0), "'phi' = 3.0 is out of range"),
    (dict(tau=0.0), "'tau' = 0.0 is out of range"),
    (dict(seed=-1), "'seed' = -1 is out of range"),
    (dict(platform="TPU"), "'platform' = 'TPU' is not allowed"),
    (dict(integrator="rk4"), "'integrator' = 'rk4' is not allowed"),
    (dict(initial="gas"), "'initial' = 'gas' is not allowed"),
    (dict(route="fast"), "'route' = 'fast' is not allowed"),
    (dict(steps=10, duration=1.0), "both set"),
    (dict(output_every=30, checkpoint_every=100), "multiple of 'output_every'"),
    (dict(precision="double"), "not available on the CPU platform"),
    (dict(D_r=-0.1), "'D_r' = -0.1 is out of range"),
    (dict(force_prefactor=0.0), "'force_prefactor' = 0.0 is out of range"),
])
def test_bad_scenes_name_field_value_and_range(params, message):
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace(")", r"\)")):
        openactive.Scene(**params)


def test_scene_files_round_trip_and_reject_bad_input(tmp_path):
    scene = small(force_prefactor=0.5, D_r=0.2)
    scene.save(tmp_path / "s.toml")
    assert openactive.Scene.load(tmp_path / "s.toml") == scene
    (tmp_path / "bad.toml").write_text("model = 'pabp'\nspeed = 3\n")
    with pytest.raises(SceneError, match=r"unknown scene key 'speed'; did you mean 'seed'"):
        openactive.Scene.load(tmp_path / "bad.toml")
    (tmp_path / "corrupt.toml").write_text("model = \n")
    with pytest.raises(SceneError, match="not valid TOML"):
        openactive.Scene.load(tmp_path / "corrupt.toml")
    with pytest.raises(SceneError, match="does not exist"):
        openactive.Scene.load(tmp_path / "missing.toml")


def test_corrupt_checkpoint_and_missing_directory(tmp_path):
    (tmp_path / "c.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(SimulationError, match="corrupt"):
        openactive.Simulation.resume(tmp_path / "c.npz")
    with pytest.raises(SimulationError, match="does not exist"):
        openactive.Trajectory.open(tmp_path / "nowhere")
    with pytest.raises(SimulationError, match="does not exist"):
        openactive.Simulation.resume(tmp_path / "nowhere.npz")


def test_unavailable_platform_is_a_clear_error():
    if "CUDA" in {p for p in ("CUDA",) if _has(p)}:
        pytest.skip("CUDA is present")
    with pytest.raises(SimulationError, match="'CUDA' is not available"):
        openactive.Simulation(small(platform="CUDA"))


def _has(name: str) -> bool:
    import openmm

    return any(openmm.Platform.getPlatform(i).getName() == name
               for i in range(openmm.Platform.getNumPlatforms()))
