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


# ---------------------------------------------------------------------- names that sort as numbers
def test_run_directories_list_in_numeric_order() -> None:
    """Each key's numbers written to one width: a plain sort of the names is the numeric order
    (f = 0.1 before 0.15 and 1.5, n_x = 16 before 128)."""
    spec = SweepSpec.from_dict({"scene": {"model": "lattice"},
                                "grid": {"n_x": [128, 16, 32], "sigma": [1.5, 0.1, 0.15, 0.02],
                                         "noise": ["stress"]}})
    points = spec.points()
    numeric = sorted(points, key=lambda p: (p.params["n_x"], p.params["sigma"]))
    assert sorted(p.name for p in points) == [p.name for p in numeric]
    assert numeric[0].name == "n_x=016_sigma=0.02_noise=stress"
    assert numeric[-1].name == "n_x=128_sigma=1.50_noise=stress"


def test_formats_of_odd_values() -> None:
    from openactive.sweep.spec import parse_point_name, same_value, sortable_formats

    assert list(sortable_formats([1e-5, 0.001]).values()) == ["0.00001", "0.00100"]
    assert sortable_formats([-1.0, 2.0]) == {}  # not all >= 0: written as before
    assert sortable_formats(["a", "b"]) == {}
    assert parse_point_name("n_x=016_f=0.10_seed=1", ["n_x", "f", "seed"]) == {
        "n_x": "016", "f": "0.10", "seed": "1"}
    assert parse_point_name("f=0.1_seed=1", ["n_x", "f", "seed"]) is None
    assert same_value("0.100", 0.1) and same_value("016", 16) and not same_value("0.1", 0.15)
    assert same_value("lattice", "lattice") and not same_value("x", 1)


def _tiny(tmp_path, values):
    return {"scene": {"model": "lattice", "n_x": 4, "n_y": 4, "steps": 20, "output_every": 10,
                      "checkpoint_every": 10},
            "grid": {"sigma": values, "seed": [1]},
            "analysis": {"what": ["order"], "figures": False}}


def test_a_directory_named_the_old_way_is_renamed_and_not_run_again(tmp_path) -> None:
    """Runs written under another name for the same values (an older version's ``repr`` names,
    or widths before the grid gained a value) are renamed to the current names, found finished
    and skipped; results.csv names the new directories."""
    out = tmp_path / "s"
    first = Sweep(_tiny(tmp_path, [0.1, 0.15]), out, workers=1, progress=False).run()
    assert first.ok and sorted(d.name for d in out.iterdir() if d.is_dir()) == [
        "sigma=0.10_seed=1", "sigma=0.15_seed=1"]
    (out / "sigma=0.10_seed=1").rename(out / "sigma=0.1_seed=1")  # the name before widths
    grown = Sweep(_tiny(tmp_path, [0.1, 0.125, 0.15]), out, workers=1, progress=False)
    states = grown.states()  # nothing renamed yet: states only look
    assert (out / "sigma=0.1_seed=1").is_dir()
    assert states == {"sigma=0.100_seed=1": "finished", "sigma=0.125_seed=1": "new",
                      "sigma=0.150_seed=1": "finished"}
    result = grown.run()
    assert result.ok and sorted(result.skipped) == ["sigma=0.100_seed=1", "sigma=0.150_seed=1"]
    assert sorted(d.name for d in out.iterdir() if d.is_dir()) == [
        "sigma=0.100_seed=1", "sigma=0.125_seed=1", "sigma=0.150_seed=1"]
    rows = {r["name"]: r for r in result.rows}
    assert rows["sigma=0.100_seed=1"]["directory"] == str(out / "sigma=0.100_seed=1")


def test_a_directory_in_use_is_not_renamed(tmp_path, monkeypatch) -> None:
    from openactive import SimulationError
    from openactive.sweep import runner

    out = tmp_path / "s"
    assert Sweep(_tiny(tmp_path, [0.1]), out, workers=1, progress=False).run().ok
    (out / "sigma=0.1_seed=1").rename(out / "sigma=0.10000_seed=1")
    holder = RunDirectory(out / "sigma=0.10000_seed=1")
    holder.lock()
    monkeypatch.setattr(runner, "LOCK_WAIT_S", 0.0)
    try:
        with pytest.raises(SimulationError, match="sigma=0.10000_seed=1"):
            Sweep(_tiny(tmp_path, [0.1]), out, workers=1, progress=False).run()
    finally:
        holder.unlock()
    assert (out / "sigma=0.10000_seed=1").is_dir() and not (out / "sigma=0.1_seed=1").exists()
