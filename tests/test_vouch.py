"""Every file of a run directory is vouched for: the checkpoint records each segment of every
format (its byte range or GSD frames, and SHA-256), and resume and analyze refuse a missing,
truncated, damaged or foreign file by name, change nothing and never advise deleting data;
what follows from the checkpoint alone (scene, reference sites, topology) is rebuilt exactly."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import openactive
from openactive import SimulationError
from openactive.pipeline import analyze_run


def _scene(seed: int, formats=("npz", "dcd", "gsd")) -> openactive.Scene:
    return openactive.Scene(model="abp", n_x=6, n_y=6, f=0.05, steps=80, output_every=10,
                            checkpoint_every=20, formats=list(formats), seed=seed)


def _interrupted(path: Path, seed: int = 1, **kw) -> Path:
    """A run stopped after its checkpoint at step 60 (segments 0-3 committed: the first holds
    frame 0, written by the checkpoint at the start)."""
    sim = openactive.Simulation(_scene(seed, **kw), output=path)
    sim.run(60)
    sim.directory.unlock()  # as if its process had died here
    return path


def _files(path: Path) -> dict[str, bytes]:
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*"))
            if p.is_file() and p.name != ".openactive.lock"}


def _refused(path: Path, pattern: str) -> None:
    before = _files(path)
    with pytest.raises(SimulationError, match=pattern) as err:
        openactive.Simulation.resume(path)
    assert "delete" not in str(err.value) and "another output directory" in str(err.value)
    assert _files(path) == before  # nothing changed


@pytest.fixture
def other(tmp_path) -> Path:
    return _interrupted(tmp_path / "other", seed=2)


@pytest.mark.parametrize("damage, pattern", [
    (lambda d, o: (d / "trajectory.gsd").write_bytes((d / "trajectory.gsd").read_bytes()[
        :len((d / "trajectory.gsd").read_bytes()) // 2]), r"trajectory.gsd .*(readable|frames)"),
    (lambda d, o: (d / "trajectory.gsd").write_bytes(bytes(1000)), r"trajectory.gsd .*readable"),
    (lambda d, o: (d / "trajectory.gsd").unlink(), r"trajectory.gsd .*is missing"),
    (lambda d, o: shutil.copy(o / "trajectory.gsd", d / "trajectory.gsd"),
     r"trajectory.gsd .*other frames 0-"),
    (lambda d, o: shutil.copy(o / "frames" / "000001.npz", d / "frames" / "000001.npz"),
     r"frames/000001.npz .*other bytes"),
    (lambda d, o: (d / "trajectory" / "000001.dcd").unlink(),
     r"trajectory/000001.dcd .*is missing"),
    (lambda d, o: shutil.copy(o / "trajectory" / "000002.dcd", d / "trajectory" / "000002.dcd"),
     r"trajectory/000002.dcd .*other bytes"),
], ids=["gsd-truncated", "gsd-zeroed", "gsd-deleted", "gsd-of-another-seed",
        "npz-of-another-seed", "dcd-deleted", "dcd-of-another-seed"])
def test_resume_refuses_a_bad_file_of_any_format_by_name(tmp_path, other, damage,
                                                         pattern) -> None:
    run = _interrupted(tmp_path / "r")
    damage(run, other)
    _refused(run, pattern)
    with pytest.raises(SimulationError, match=pattern):
        analyze_run(run, figures=False, progress=False)


@pytest.mark.parametrize("damage", ["truncated", "deleted"])
def test_a_dcd_only_run_is_vouched_for_too(tmp_path, damage) -> None:
    run = _interrupted(tmp_path / "r", formats=("dcd",))
    seg = run / "trajectory" / "000001.dcd"
    if damage == "truncated":
        seg.write_bytes(seg.read_bytes()[:200])
        _refused(run, "000001.dcd .*truncated")
    else:
        seg.unlink()
        _refused(run, "000001.dcd .*is missing")


@pytest.mark.parametrize("name", ["reference.npz", "topology.pdb", "scene.toml",
                                  "trajectory.gsd.json"])
def test_what_the_checkpoint_determines_is_rebuilt_exactly(tmp_path, name) -> None:
    whole = tmp_path / "whole"
    with openactive.Simulation(_scene(1), output=whole) as sim:
        sim.run()
    run = _interrupted(tmp_path / "r")
    (run / name).unlink()
    if name == "reference.npz":
        with pytest.raises(SimulationError, match="reference.npz .* is missing; `openactive "
                                                  "resume"):
            analyze_run(run, figures=False, progress=False)
    with openactive.Simulation.resume(run) as sim:
        sim.run()
    if name == "trajectory.gsd.json":  # its byte counts are re-measured as the run goes on
        name = "trajectory.gsd"
    assert (run / name).read_bytes() == (whole / name).read_bytes()
    analyze_run(run, what=["structure"], figures=False, progress=False)


def test_a_finished_run_rebuilds_its_reference_on_resume(tmp_path) -> None:
    run = tmp_path / "r"
    with openactive.Simulation(_scene(1), output=run) as sim:
        sim.run()
    original = (run / "reference.npz").read_bytes()
    (run / "reference.npz").unlink()
    with openactive.Simulation.resume(run) as sim:
        sim.run()  # nothing left to run
    assert (run / "reference.npz").read_bytes() == original


def test_the_checkpoint_records_every_segment_of_every_format(tmp_path) -> None:
    from openactive.writers.checkpoint import read_ledger

    run = _interrupted(tmp_path / "r")
    ledger = read_ledger(run / "checkpoint.npz")
    files = sorted({e["file"] for e in ledger})
    assert files == sorted([*(f"frames/00000{k}.npz" for k in range(4)), "trajectory.gsd",
                            *(f"trajectory/00000{k}.dcd" for k in range(4))])
    gsd = [e for e in ledger if e["file"] == "trajectory.gsd"]
    assert [e["frames"] for e in gsd] == [[0, 1], [1, 3], [3, 5], [5, 7]]  # contiguous
    assert [e["steps"] for e in gsd] == [[0, 0], [10, 20], [30, 40], [50, 60]]
