"""The DCD segments of a run joined for mdtraj: the positions and times of the run's frames,
and no DCD plugin chatter on stdout (resume reads every DCD segment)."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive.trajectory import load_mdtraj


def test_mdtraj_gets_every_frame_at_its_time(tmp_path, capfd) -> None:
    scene = openactive.Scene(model="abp", n_x=4, n_y=4, steps=70, output_every=10,
                             checkpoint_every=20, formats=["npz", "dcd"], dt=0.05, seed=3)
    sim = openactive.Simulation(scene, output=tmp_path / "r")
    sim.run(40)
    sim.directory.unlock()  # interrupted: resume reads (checks) every DCD segment
    capfd.readouterr()
    with openactive.Simulation.resume(tmp_path / "r") as again:
        again.run()
    assert "dcdplugin" not in capfd.readouterr().out
    md = load_mdtraj(tmp_path / "r")
    traj = openactive.Trajectory.open(tmp_path / "r")
    assert md.n_frames == len(traj) == 8
    np.testing.assert_allclose(md.time, traj.times, rtol=0, atol=1e-12)
    wrapped = np.mod(traj.positions, np.asarray(traj.box))
    np.testing.assert_allclose(np.mod(md.xyz[..., :2], np.asarray(traj.box)), wrapped,
                               atol=2e-5)  # float32 in the DCD
    assert "dcdplugin" not in capfd.readouterr().out


def test_a_run_without_dcd_says_so(tmp_path) -> None:
    scene = openactive.Scene(model="abp", n_x=4, n_y=4, steps=20, output_every=10,
                             checkpoint_every=20, formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    with pytest.raises(openactive.SimulationError, match="holds no DCD segments"):
        load_mdtraj(tmp_path / "r")
