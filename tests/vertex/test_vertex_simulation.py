"""jtVM and SPVM on the Scene / Simulation / CLI surface."""

from __future__ import annotations

import json

import numpy as np
import pytest

import openactive
from openactive import SceneError, SimulationError
from openactive.cli import main
from openactive.crystal import triangular_lattice


def scene(**kw):
    params = dict(model="jtvm", n_x=6, n_y=6, f=0.05, dt=0.01, seed=3, steps=400,
                  output_every=50, checkpoint_every=200)
    params.update(kw)
    return openactive.Scene(**params)


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_state_surface(model):
    sim = openactive.Simulation(scene(model=model))
    s = sim.state()
    a = np.sqrt(2 / np.sqrt(3))
    lattice, box = triangular_lattice(6, 6, a)
    np.testing.assert_allclose(s.positions, lattice, atol=1e-10)  # centroids, site numbering
    np.testing.assert_allclose(s.box, box, rtol=1e-12)
    assert s.vertices.shape == (2 * 36, 2) and s.angles is None
    assert sim.energy() == pytest.approx(sim.engine.energy())
    assert sim.interaction_forces().shape == sim.active_forces().shape == (72, 2)
    sim.run(100)
    assert sim.state().step_count == 100 and sim.state().time == pytest.approx(1.0)
    moved = sim.state().vertices + 0.001
    sim.set_vertices(moved)
    np.testing.assert_allclose(sim.state().vertices, np.mod(moved, box), atol=1e-12)
    with pytest.raises(SimulationError, match="set_vertices"):
        sim.set_positions(s.positions)


def test_jtvm_checkpoint_resume_equals_uninterrupted(tmp_path):
    whole = openactive.Simulation(scene(), output=tmp_path / "a")
    whole.run()
    part = openactive.Simulation(scene(), output=tmp_path / "b")
    part.run(250)
    part.close()
    resumed = openactive.Simulation.resume(tmp_path / "b")
    assert resumed.state().step_count == 250
    resumed.run()
    np.testing.assert_array_equal(resumed.state().vertices, whole.state().vertices)
    np.testing.assert_array_equal(openactive.Trajectory.open(tmp_path / "b").positions,
                                  openactive.Trajectory.open(tmp_path / "a").positions)
    traj = openactive.Trajectory.open(tmp_path / "a")
    assert traj.vertices.shape == (9, 72, 2) and traj.model == "jtvm"


def test_cli_run_and_analyze_on_a_tissue(tmp_path):
    scene(model="spvm", D_r=0.2).save(tmp_path / "t.toml")
    out = tmp_path / "t"
    assert main(["run", str(tmp_path / "t.toml"), "-o", str(out), "-q"]) == 0
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["conventions"]["D_r"] == pytest.approx(0.2)
    assert main(["analyze", str(out), "-q", "--what", "structure", "order", "spectrum"]) == 0
    summary = json.loads((out / "analysis" / "summary.json").read_text())
    assert summary["Psi_6"] > 0.9  # a weakly driven tissue keeps its hexagonal order


def test_bad_vertex_scene_is_a_scene_error():
    with pytest.raises(SceneError, match="n_y"):
        openactive.Simulation(scene(n_y=2))
