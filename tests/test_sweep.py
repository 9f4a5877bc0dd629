"""Sweeps on Dask: the grid, results and means, skipping, resume after a kill, failing points,
the dry run and bad sweep files."""

from __future__ import annotations

import csv
import doctest
import json
import logging
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import openactive
from openactive import threads
from openactive.cli import main
from openactive.pipeline import analyze_run
from openactive.registry import family
from openactive.sweep import Sweep, SweepError, SweepSpec, estimate

distributed = pytest.importorskip("distributed")

WHAT = ["structure", "spectrum", "order"]
BASE = {"model": "pabp", "n_x": 8, "n_y": 8, "steps": 400, "output_every": 50,
        "checkpoint_every": 100}
PHYSICS = ("name", "f", "seed", "n_x", "n_y", "Psi_6", "Psi_q0", "u2", "q0_abs",
           "defect_fraction", "S_small_q", "S_max", "model", "N", "steps", "status")


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of 2 single-threaded worker processes, started apart from the sweeps
    and passed to them by address (what ``--scheduler ADDRESS`` does with a real cluster)."""
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.ERROR)
    yield cluster.scheduler_address
    cluster.close()


def _read(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _toml(path, text):
    path.write_text(text)
    return path


def test_grid_on_two_workers_results_means_figures_and_skip(tmp_path, scheduler):
    spec = {"scene": BASE, "zip": {"n_x": [8, 12], "n_y": [8, 12]},
            "grid": {"f": [0.02, 0.05], "seed": [1, 2]},
            "analysis": {"what": WHAT, "figures": False}}
    out = tmp_path / "sweep"
    assert set(Sweep(spec, out).states().values()) == {"new"}  # nothing there yet
    result = Sweep(spec, out, scheduler=scheduler, progress=False).run()
    assert result.ok and not result.skipped
    states = Sweep(spec, out).states()
    assert len(states) == 8 and set(states.values()) == {"finished"}
    rows = _read(out / "results.csv")
    assert [r["name"] for r in rows] == [  # numbers of one key written to one width
        f"n_x={n}_n_y={n}_f={f}_seed={s}" for n in ("08", "12") for f in (0.02, 0.05)
        for s in (1, 2)]
    assert sorted(r["name"] for r in rows) == [r["name"] for r in rows]  # ls is numeric
    assert all(r["status"] == "completed" for r in rows)
    assert {r["threads"] for r in rows} == {str(max(1, threads.available() // 2))}
    assert json.loads((out / "failed.json").read_text()) == []

    # a point run by hand in this process gives the same numbers as the worker did
    threads.configure(1)
    scene = openactive.Scene(**{**BASE, "n_x": 12, "n_y": 12, "f": 0.05, "seed": 2})
    openactive.Simulation(scene, output=tmp_path / "direct").run()
    direct = analyze_run(tmp_path / "direct", what=WHAT, progress=False, figures=False)
    threads.configure(None)
    row = next(r for r in rows if r["name"] == "n_x=12_n_y=12_f=0.05_seed=2")
    for key in ("Psi_6", "Psi_q0", "u2", "q0_abs"):
        assert float(row[key]) == direct[key], key

    # means and standard errors over the two seeds, against numpy
    means = _read(out / "means.csv")
    assert len(means) == 4 and all(m["n_seeds"] == "2" for m in means)
    for m in means:
        group = [r for r in rows if (r["n_x"], r["f"]) == (m["n_x"], m["f"])]
        for key in ("Psi_6", "u2"):
            x = np.array([float(r[key]) for r in group])
            assert float(m[f"{key}_mean"]) == pytest.approx(x.mean(), rel=1e-14)
            assert float(m[f"{key}_sem"]) == pytest.approx(x.std(ddof=1) / np.sqrt(2),
                                                           rel=1e-12)
    assert {m["N"] for m in means} == {"64", "144"}
    for png in ("order_vs_f.png", "u2_vs_N.png"):
        assert (out / png).stat().st_size > 5000

    # finished runs are skipped: the same sweep again runs nothing and writes the same table
    before = (out / "results.csv").read_text()
    again = Sweep(spec, out, scheduler=scheduler, progress=False).run()
    assert sorted(again.skipped) == sorted(r["name"] for r in rows)
    assert (out / "results.csv").read_text() == before
    listing = Sweep(spec, out, scheduler=scheduler).dry_run().splitlines()
    assert sum(line.endswith("  finished") for line in listing) == 8


def test_failing_points_are_reported_and_do_not_stop_the_others(tmp_path, scheduler, capsys):
    sweep_file = _toml(tmp_path / "sweep.toml", """
[scene]
model = "pabp"
n_x = 8
n_y = 8
steps = 200
output_every = 50
checkpoint_every = 100
[grid]
f = [0.05, 50.0, -1.0]
[analysis]
what = ["order"]
figures = false
""")
    out = tmp_path / "out"
    code = main(["sweep", str(sweep_file), "-o", str(out), "--scheduler", scheduler, "-q"])
    assert code == 1
    err = capsys.readouterr().err
    assert "failed f=50.0" in err and "failed f=-1.0" in err
    failed = json.loads((out / "failed.json").read_text())
    assert [f["params"] for f in failed] == [{"f": 50.0}, {"f": -1.0}]
    assert "blow-up" in failed[0]["message"]
    assert "'f' = -1.0 is out of range" in failed[1]["message"]
    rows = {r["name"]: r for r in _read(out / "results.csv")}
    assert rows["f=0.05"]["status"] == "completed" and float(rows["f=0.05"]["Psi_6"]) > 0.9
    assert rows["f=50.0"]["status"] == "failed" and rows["f=50.0"]["Psi_6"] == ""
    # a failed run is not finished (the next sweep tries it again); an invalid scene never runs
    states = Sweep(sweep_file, out).states()
    assert states["f=0.05"] == "finished" and states["f=-1.0"] == "invalid"
    assert states["f=50.0"] in ("new", "resume")


def test_resume_after_kill_gives_the_uninterrupted_results(tmp_path, scheduler):
    text = """
[scene]
model = "pabp"
n_x = 16
n_y = 16
f = 0.05
steps = 24000
output_every = 1000
checkpoint_every = 2000
[grid]
seed = [1, 2, 3, 4]
[analysis]
what = ["structure", "spectrum", "order"]
figures = false
"""
    sweep_file = _toml(tmp_path / "sweep.toml", text)
    reference = Sweep(sweep_file, tmp_path / "reference", scheduler=scheduler,
                      progress=False).run()
    assert reference.ok, [r["message"] for r in reference.failed]

    out = tmp_path / "killed"
    rng = np.random.default_rng(9)
    proc = subprocess.Popen(
        [sys.executable, "-m", "openactive.cli", "sweep", str(sweep_file), "-o", str(out),
         "--workers", "2", "-q"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("*/checkpoint.npz")):
            assert proc.poll() is None, "the sweep ended before any run started"
            assert time.monotonic() < deadline, "no run started within 120 s"
            time.sleep(0.05)
        time.sleep(rng.uniform(0.2, 1.0))  # each run takes seconds: 2 of 4 have not begun
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, at once
        proc.wait()  # its workers may take a moment more to exit: the restart waits for them
    started = {p.parent.name for p in out.glob("*/checkpoint.npz")}
    finished = {p.parent.name for p in out.glob("*/sweep.json")}
    assert started - finished, "the kill came after every run had finished"
    states = Sweep(sweep_file, out).states()
    assert {n for n, st in states.items() if st == "finished"} == finished
    assert {n for n, st in states.items() if st == "resume"} == started - finished

    again = Sweep(sweep_file, out, scheduler=scheduler, progress=False).run()
    assert again.ok, [r["message"] for r in again.failed]
    assert set(again.skipped) == finished
    got, want = _read(out / "results.csv"), _read(tmp_path / "reference" / "results.csv")
    assert [{k: r.get(k) for k in PHYSICS} for r in got] == \
        [{k: r.get(k) for k in PHYSICS} for r in want]
    for row in want:
        a = openactive.Trajectory.open(out / row["name"])
        b = openactive.Trajectory.open(tmp_path / "reference" / row["name"])
        np.testing.assert_array_equal(a.steps, b.steps)
        np.testing.assert_array_equal(a.positions, b.positions)


def test_dry_run_lists_points_and_costs_and_runs_nothing(tmp_path, capsys):
    sweep_file = _toml(tmp_path / "sweep.toml", """
scene = "base.toml"
[grid]
f = {start = 0.1, stop = 0.12, step = 0.005}
seed = [1, 2]
""")
    (tmp_path / "base.toml").write_text('model = "abp"\nn_x = 16\nn_y = 16\nsteps = 2000\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep_file), "-o", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("10 points")
    names = [f"f={f}_seed={s}" for f in ("0.100", "0.105", "0.110", "0.115", "0.120")
             for s in (1, 2)]
    lines = text.splitlines()
    rate = family("abp").throughput["abp"]
    # a point's wall time: its steps at the family's throughput, its start, its analysis of
    # 2000 / 100 + 1 frames of 256 disks with figures (the default)
    point = 2000 * 256 / rate + estimate.POINT_START_S + estimate.analysis_seconds(
        256, 21, None, True)
    assert point > 10 * 2000 * 256 / rate  # a small point is its overheads
    for name in names:
        line = next(x for x in lines if x.startswith(name + " "))
        cols = line.split()
        assert cols[1:5] == ["abp", "256", "2000", f"{2000 * 256:.3g}"]
        assert float(cols[5]) == pytest.approx(point, rel=1e-2)
        assert cols[6] == "new"
    workers = min(threads.available(), 10)
    total = estimate.SWEEP_START_S + 10 * point / workers + estimate.SWEEP_TAIL_S
    assert f"~{total:.3g} s on {workers} workers" in lines[-1]
    cold = estimate.ANALYSIS_COMPILE_S + family("abp").compile_s
    assert f"plus ~{cold:.0f} s per worker if this machine's Numba cache is cold" in lines[-1]
    assert not out.exists()


def test_ranges_and_names():
    spec = SweepSpec.from_dict({"scene": {"model": "lattice"},
                                "grid": {"n_x": {"start": 4, "stop": 10, "step": 3},
                                         "tau": {"start": 1.0, "stop": 1.3, "step": 0.1},
                                         "noise": ["stress", "force"]}})
    assert spec.grid["n_x"] == [4, 7, 10]
    assert spec.grid["tau"] == [1.0, 1.1, 1.2, 1.3]
    points = spec.points()
    assert len(points) == 24 and points[0].name == "n_x=04_tau=1.0_noise=stress"
    assert [p.name for p in points[::8]] == ["n_x=04_tau=1.0_noise=stress",
                                              "n_x=07_tau=1.0_noise=stress",
                                              "n_x=10_tau=1.0_noise=stress"]
    assert points[0].n == 4 * 16 and points[0].error is None


BAD = {
    "unknown table": ("[scene]\nmodel = 'pabp'\n[grid]\nf = [0.1]\n[extra]\nx = 1\n",
                      "unknown sweep table"),
    "empty grid": ("[scene]\nmodel = 'pabp'\n[grid]\n", "the grid is empty"),
    "no grid": ("[scene]\nmodel = 'pabp'\n", "the grid is empty"),
    "empty list": ("[grid]\nf = []\n", "empty list"),
    "not a list": ("[grid]\nf = 0.1\n", "must be a list of values"),
    "nested list": ("[grid]\nf = [[0.1, 0.2]]\n", "must be a single number"),
    "not a scene key": ("[grid]\nfoo = [1, 2]\n", "'foo' is not a scene key"),
    "other model's key": ("[scene]\nmodel = 'pabp'\n[grid]\ns0 = [3.7]\n",
                          "'s0' is not a key of model"),
    "bad base key": ("[scene]\nmodel = 'pabp'\nfff = 1\n[grid]\nf = [0.1]\n", "fff"),
    "bad range": ("[grid]\nf = {start = 0.1, stop = 0.2}\n", "a range is"),
    "backward range": ("[grid]\nf = {start = 0.2, stop = 0.1, step = 0.01}\n", "step > 0"),
    "duplicates": ("[grid]\nf = [0.1, 0.1]\n", "appears twice"),
    "zip lengths": ("[zip]\nn_x = [8, 16]\nn_y = [8]\n", "one length"),
    "grid and zip": ("[zip]\nf = [0.1]\n[grid]\nf = [0.2]\n", "both [grid] and [zip]"),
    "analysis name": ("[grid]\nf = [0.1]\n[analysis]\nwhat = ['nope']\n", "unknown analysis"),
    "missing scene file": ("scene = 'nowhere.toml'\n[grid]\nf = [0.1]\n", "does not exist"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_sweep_files_are_clear_errors_before_any_work(tmp_path, capsys, case):
    text, message = BAD[case]
    sweep_file = _toml(tmp_path / "sweep.toml", text)
    with pytest.raises(SweepError, match=message.replace("[", r"\[").replace("]", r"\]")):
        SweepSpec.load(sweep_file)
    out = tmp_path / "out"
    assert main(["sweep", str(sweep_file), "-o", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_bad_arguments():
    spec = {"grid": {"f": [0.1]}}
    with pytest.raises(ValueError, match="workers"):
        Sweep(spec, "x", workers=0)
    with pytest.raises(ValueError, match="not both"):
        Sweep(spec, "x", workers=2, scheduler="tcp://127.0.0.1:1")


def test_docstring_example():
    from openactive.sweep import runner

    result = doctest.testmod(runner, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_progress_line_counts_and_eta(monkeypatch):
    import io

    from openactive.sweep import progress

    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    stream = io.StringIO()
    bar = progress.Progress(total=10, cost=4000.0, stream=stream)
    bar.update(done=2, skipped=2)
    assert "ETA ?" in bar.line()
    clock[0] += 30.0  # a quarter of the cost in 30 s: 90 s to go
    bar.update(done=5, running=2, failed=1, cost_done=1000.0)
    assert bar.line() == ("sweep: 5/10 done (2 already done), 2 running, 1 failed | "
                          "0:30 elapsed, ETA 1:30")
    bar.close()
    assert stream.getvalue().count("\n") == 3  # not a terminal: one line per change, + final
