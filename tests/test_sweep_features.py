"""Sweep conveniences: a did-you-mean for a mistyped grid key, the f convention in every row,
resumed points counted on the progress line, and runs left "running" by a Ctrl-C'd sweep
marked "interrupted"."""

from __future__ import annotations

import io

import pytest

import openactive
from openactive.run_directory import RunDirectory
from openactive.sweep.progress import Progress
from openactive.sweep.runner import Sweep, mark_interrupted
from openactive.sweep.spec import SweepError, SweepSpec

BASE = {"model": "pabp", "n_x": 4, "n_y": 4, "steps": 40, "output_every": 10,
        "checkpoint_every": 20, "formats": ["npz"]}


def test_a_mistyped_grid_key_gets_a_did_you_mean() -> None:
    with pytest.raises(SweepError, match="grid key 'froce_prefactor' is not a scene key; did "
                                         "you mean 'force_prefactor'?"):
        SweepSpec.from_dict({"scene": BASE, "grid": {"froce_prefactor": [0.5]}})


def test_every_row_carries_the_f_convention(tmp_path) -> None:
    sweep = Sweep({"scene": {**BASE, "force_prefactor": 0.5}, "grid": {"f": [0.1, 0.2]}},
                  tmp_path / "s", progress=False)
    rows = [sweep._row(p) for p in sweep.points]
    assert [r["force_prefactor"] for r in rows] == [0.5, 0.5]
    plain = Sweep({"scene": BASE, "grid": {"f": [0.1]}}, tmp_path / "t", progress=False)
    assert plain._row(plain.points[0])["force_prefactor"] == 1.0
    from openactive.sweep.results import TAIL

    assert "force_prefactor" in TAIL


def test_the_progress_line_counts_resumed_points() -> None:
    bar = Progress(total=6, cost=10.0, stream=io.StringIO(), enabled=True)
    bar.update(done=2, skipped=2, resumed=3)
    assert "2/6 done (2 already done), 3 resuming from checkpoints" in bar.line()


def test_a_run_left_running_by_a_dead_worker_is_marked_interrupted(tmp_path) -> None:
    sim = openactive.Simulation(openactive.Scene(**BASE), output=tmp_path / "r")
    sim.run(20)
    run = RunDirectory(tmp_path / "r")
    assert run.metadata()["status"] == "stopped"  # a run() call ended, not the run
    run.write_metadata({**run.metadata(), "status": "running"})  # as its last checkpoint says
    assert not mark_interrupted(tmp_path / "r")  # its worker still holds the lock
    sim.directory.unlock()  # the worker is gone
    assert mark_interrupted(tmp_path / "r")
    assert run.metadata()["status"] == "interrupted"
    assert not mark_interrupted(tmp_path / "r")  # only "running" is changed
    with openactive.Simulation.resume(tmp_path / "r") as again:  # and it resumes
        again.run()
    assert RunDirectory(tmp_path / "r").metadata()["status"] == "completed"
