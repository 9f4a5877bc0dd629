"""Simulation.open, the one run-or-resume, and RunDirectory's readers of what a run wrote."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import Simulation, SimulationError
from openactive.run_directory import RunDirectory

SCENE = dict(model="abp", n_x=4, n_y=4, f=0.05, steps=40, output_every=10,
             checkpoint_every=20, formats=["npz"], seed=3)


def test_open_starts_resumes_and_finishes_like_one_uninterrupted_run(tmp_path) -> None:
    scene = openactive.Scene(**SCENE)
    with Simulation(scene, output=tmp_path / "whole") as sim:
        sim.run()
    whole = sim.state().positions

    with Simulation.open(tmp_path / "parts", scene) as sim:  # fresh
        sim.run(20)
    with Simulation.open(tmp_path / "parts", scene) as sim:  # resumed from its checkpoint
        assert sim.engine.step_count == 20
        sim.run()
    np.testing.assert_array_equal(sim.state().positions, whole)
    with Simulation.open(tmp_path / "parts", scene) as sim:  # finished: nothing left
        assert sim.engine.step_count == 40
        sim.run()
        assert sim.engine.step_count == 40
    # threads change the speed, not the result: not a different scene
    with Simulation.open(tmp_path / "parts", scene.replace(threads=1)):
        pass


def test_open_refuses_a_directory_of_another_scene_and_leaves_it(tmp_path) -> None:
    scene = openactive.Scene(**SCENE)
    with Simulation.open(tmp_path / "r", scene) as sim:
        sim.run(20)
    before = sorted(p.name for p in (tmp_path / "r").rglob("*"))
    with pytest.raises(SimulationError, match=r"another scene \(keys f differ"):
        Simulation.open(tmp_path / "r", scene.replace(f=0.06))
    assert sorted(p.name for p in (tmp_path / "r").rglob("*")) == before
    with Simulation.open(tmp_path / "r", scene) as sim:  # the lock was not left behind
        sim.run()


def test_run_directory_reads_metadata_and_analysis(tmp_path) -> None:
    from openactive.pipeline import analyze_run

    scene = openactive.Scene(**SCENE)
    with Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    d = RunDirectory(tmp_path / "r")
    assert d.metadata()["status"] == "completed" and d.metadata()["step_count"] == 40
    assert not d.has_analysis("order")
    with pytest.raises(SimulationError, match="openactive analyze .* --what order"):
        d.analysis("order")
    summary = analyze_run(tmp_path / "r", what=["structure", "order"], figures=False,
                          progress=False)
    assert d.analysis_summary()["Psi_6"] == summary["Psi_6"]
    order = d.analysis("order")
    assert d.has_analysis("order") and order["psi6"].ndim >= 1
    with pytest.raises(ValueError, match="is not one of structure, spectrum"):
        d.analysis("orders")
    (tmp_path / "r" / "metadata.json").write_text("{not json")
    with pytest.raises(SimulationError, match="metadata.json' cannot be read"):
        d.metadata()
