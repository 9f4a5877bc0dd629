"""model = "lattice" on the Scene / Simulation / CLI surface."""

from __future__ import annotations

import json

import numpy as np
import pytest

import openactive
from openactive.cli import main


def scene(**kw):
    params = dict(model="lattice", n_x=16, n_y=16, noise="stress", sigma=1.0, tau=2.0,
                  dt=0.5, steps=200, output_every=10, checkpoint_every=100, seed=2)
    params.update(kw)
    return openactive.Scene(**params)


def test_lattice_run_resume_and_analyze(tmp_path):
    whole = openactive.Simulation(scene(), output=tmp_path / "a")
    whole.run()
    whole.close()
    part = openactive.Simulation(scene(), output=tmp_path / "b")
    part.run(130)
    part.close()
    resumed = openactive.Simulation.resume(tmp_path / "b")
    resumed.run()
    np.testing.assert_array_equal(resumed.state().positions, whole.state().positions)
    traj = openactive.Trajectory.open(tmp_path / "a")
    assert traj.positions.shape == (21, 256, 2) and traj.model == "lattice"
    np.testing.assert_allclose(traj.times, traj.steps * 0.5)
    assert main(["analyze", str(tmp_path / "a"), "-q", "--what", "spectrum", "structure"]) == 0
    summary = json.loads((tmp_path / "a" / "analysis" / "summary.json").read_text())
    assert summary["u2"] > 0


@pytest.mark.parametrize("noise", ["stress", "force", "fdt"])
def test_lattice_noise_kinds_run(noise):
    sim = openactive.Simulation(scene(noise=noise, f=0.5, T1=0.1, T2=0.1, gamma=1.0))
    sim.run(20)
    assert np.all(np.isfinite(sim.state().positions))
    meta = sim.engine.metadata()
    assert meta["noise"] == noise
