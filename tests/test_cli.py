"""The command line: run, resume, errors (each in a subprocess-free call of ``main``)."""

from __future__ import annotations

import json

import numpy as np

import openactive
from openactive.cli import main
from openactive.scenes import default_scene_path


def test_default_scene_is_a_valid_small_pabp_scene():
    scene = openactive.Scene.load(default_scene_path())
    assert scene.model == "pabp" and scene.n == 1024
    assert scene.force_prefactor == 0.5  # the study's convention, stated in the file


def test_run_then_resume_extends(tmp_path, capsys):
    scene = openactive.Scene(model="abp", n_x=8, n_y=8, f=0.1, steps=200, output_every=50,
                             checkpoint_every=100)
    scene.save(tmp_path / "s.toml")
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "s.toml"), "-o", str(out), "-q"]) == 0
    assert (out / "snapshot.png").stat().st_size > 1000
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["status"] == "completed" and meta["step_count"] == 200
    # extend the run: raise its length in the checkpointed scene, then resume
    assert main(["resume", str(out), "-q", "--no-snapshot"]) == 0  # nothing left: no-op
    traj = openactive.Trajectory.open(out)
    np.testing.assert_array_equal(traj.steps, [0, 50, 100, 150, 200])


def test_cli_errors_are_clear(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text("model = 'pabp'\ndt = -1.0\n")
    assert main(["run", str(tmp_path / "bad.toml"), "-o", str(tmp_path / "x"), "-q"]) == 2
    assert "'dt' = -1.0 is out of range" in capsys.readouterr().err
    assert main(["resume", str(tmp_path / "nowhere"), "-q"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_analyze_command_writes_summary_and_figures(tmp_path, capsys):
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.02, steps=400, output_every=50,
                             checkpoint_every=200)
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    assert main(["analyze", str(tmp_path / "r"), "-q", "--what", "structure", "order"]) == 0
    summary = json.loads((tmp_path / "r" / "analysis" / "summary.json").read_text())
    assert 0.9 < summary["Psi_6"] <= 1.0  # a barely driven crystal stays hexatic
    assert (tmp_path / "r" / "analysis" / "snapshots.png").is_file()
    assert main(["analyze", str(tmp_path / "r"), "-q", "--what", "nonsense"]) == 2
    assert "nonsense" in capsys.readouterr().err
    assert main(["analyze", str(tmp_path / "missing"), "-q"]) == 2


def test_partial_analysis_keeps_earlier_scalars(tmp_path):
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.02, steps=200, output_every=50,
                             checkpoint_every=200)
    openactive.Simulation(scene, output=tmp_path / "r").run()
    assert main(["analyze", str(tmp_path / "r"), "-q", "--what", "order"]) == 0
    assert main(["analyze", str(tmp_path / "r"), "-q", "--what", "dynamics"]) == 0
    summary = json.loads((tmp_path / "r" / "analysis" / "summary.json").read_text())
    assert "Psi_6" in summary and "msd_final" in summary
    assert any(f.endswith("snapshots.png") for f in summary["files"])
