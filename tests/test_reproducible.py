"""Bit for bit: two identical runs write identical trajectory bytes (no wall-clock time in a
DCD or PDB header), and two analyses of one run write identical numbers."""

from __future__ import annotations

import json
import time

import numpy as np

import openactive
from openactive.pipeline import analyze_run

SCENE = dict(model="pabp", n_x=8, n_y=8, f=0.1, steps=60, output_every=10,
             checkpoint_every=30, formats=["npz", "dcd", "gsd"], seed=5)


def _run(path) -> None:
    with openactive.Simulation(openactive.Scene(**SCENE), output=path) as sim:
        sim.run()


def test_identical_runs_write_identical_trajectory_files(tmp_path, monkeypatch) -> None:
    _run(tmp_path / "a")
    import datetime

    class Later(datetime.datetime):  # the second run "happens" a day later
        @classmethod
        def now(cls, tz=None):
            return datetime.datetime(2031, 1, 2, 3, 4, 5, tzinfo=tz)

    monkeypatch.setattr(datetime, "datetime", Later)
    monkeypatch.setattr(time, "localtime", lambda *a: time.struct_time(
        (2031, 1, 2, 3, 4, 5, 3, 2, 0)))
    _run(tmp_path / "b")
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*")
                   if p.is_file() and p.name not in ("metadata.json", ".openactive-run",
                                                     ".openactive.lock"))
    assert any(f.suffix == ".dcd" for f in files) and any(f.name == "topology.pdb"
                                                          for f in files)
    for name in files:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    from openactive.writers.dcd import DCD_REMARK

    header = (tmp_path / "a" / "trajectory" / "000000.dcd").read_bytes()[:512]
    assert b"Created 1" not in header and b"Created 2" not in header and DCD_REMARK in header
    assert "CREATED" not in (tmp_path / "a" / "topology.pdb").read_text()
    import mdtraj

    segs = sorted(str(p) for p in (tmp_path / "a" / "trajectory").glob("*.dcd"))
    t = mdtraj.load(segs, top=str(tmp_path / "a" / "topology.pdb"))
    frames = openactive.Trajectory.open(tmp_path / "a")
    assert t.n_frames == len(frames)


def test_two_analyses_of_a_run_are_bit_identical(tmp_path) -> None:
    _run(tmp_path / "r")
    results = []
    for _ in range(2):
        summary = analyze_run(tmp_path / "r", figures=False, progress=False)
        arrays = {p.name: dict(np.load(p)) for p in sorted((tmp_path / "r" / "analysis")
                                                           .glob("*.npz"))}
        results.append((json.dumps(summary, sort_keys=True, default=str), arrays))
    assert results[0][0] == results[1][0]
    for name, arrays in results[0][1].items():
        for key, value in arrays.items():
            np.testing.assert_array_equal(value, results[1][1][name][key], err_msg=name + key)
