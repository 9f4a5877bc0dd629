"""Never lose or mix a run: Ctrl-C at random moments, concurrent processes, files the
user owns, corrupt or inconsistent directories, disk and path errors, input that is accepted
but not meant, determinism.

The subprocess tests drive the real command line (``python -m openactive.cli``) the way a user
does, with fixed seeds for the scenes and for the moments at which signals are sent.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import openactive
from openactive import SceneError, SimulationError, cli
from openactive.run_directory import RunDirectory

#: One scene per model, each running about 4-5 s on 2 cores (well past the latest SIGINT of
#: the test, 1.2 s after the first checkpoint), checkpointing often. The disks run on the
#: numba route (the CPU's default), ~0.1 ms (pABP) and ~0.04 ms (ABP) a step at N = 256.
LONG = {
    "pabp": dict(model="pabp", n_x=16, n_y=16, f=0.1, steps=40000, output_every=400,
                 checkpoint_every=2000, seed=3),
    "abp": dict(model="abp", n_x=16, n_y=16, f=0.05, steps=100000, output_every=1000,
                checkpoint_every=5000, seed=3),
    "jtvm": dict(model="jtvm", n_x=32, n_y=32, f=0.02, steps=30000, output_every=500,
                 checkpoint_every=1000, seed=3),
    "spvm": dict(model="spvm", n_x=32, n_y=32, f=0.02, steps=30000, output_every=500,
                 checkpoint_every=1000, seed=3),
    "lattice": dict(model="lattice", n_x=64, n_y=64, sigma=0.1, steps=16000, output_every=200,
                    checkpoint_every=1000, seed=3),
}


def _cli(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "openactive.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _finish(proc: subprocess.Popen, timeout: float = 600) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def _write_scene(path: Path, keys: dict) -> Path:
    path.write_text(tomli_w.dumps(keys))
    return path


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while not path.exists():
        if proc.poll() is not None:
            raise AssertionError(f"process ended early: {_finish(proc)}")
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"{path} did not appear")
        time.sleep(0.02)


def _same_run(a: Path, b: Path) -> None:
    ta, tb = openactive.Trajectory.open(a), openactive.Trajectory.open(b)
    np.testing.assert_array_equal(ta.steps, tb.steps)
    np.testing.assert_array_equal(ta.positions, tb.positions)
    for name in ("angles", "vertices", "cells"):
        x, y = getattr(ta, name), getattr(tb, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_array_equal(x, y, err_msg=name)
    if (a / "trajectory.gsd").is_file():
        assert (a / "trajectory.gsd").read_bytes() == (b / "trajectory.gsd").read_bytes()


# ------------------------------------------------------------------------------ Ctrl-C
@pytest.mark.parametrize("model", sorted(LONG))
def test_sigint_at_a_random_moment_then_resume_is_bit_identical(model, tmp_path) -> None:
    scene = _write_scene(tmp_path / "scene.toml", LONG[model])
    whole = _cli("run", str(scene), "-o", str(tmp_path / "whole"), "-q", "--no-snapshot")
    code, _, err = _finish(whole)
    assert code == 0, err
    rng = np.random.default_rng(sorted(LONG).index(model))
    part = tmp_path / "part"
    proc = _cli("run", str(scene), "-o", str(part), "-q", "--no-snapshot")
    _wait_for(part / "checkpoint.npz", proc)
    time.sleep(rng.uniform(0.2, 1.2))
    proc.send_signal(signal.SIGINT)
    code, out, err = _finish(proc)
    assert code == 130, (out, err)
    assert "openactive resume" in err and "Traceback" not in err
    meta = RunDirectory(part).metadata()
    assert meta["status"] == "interrupted" and 0 < meta["step_count"] < LONG[model]["steps"]
    resumed = _cli("resume", str(part), "-q", "--no-snapshot")
    code, _, err = _finish(resumed)
    assert code == 0, err
    _same_run(part, tmp_path / "whole")


# ------------------------------------------------------------------ concurrency and ownership
def test_two_runs_into_one_directory_one_wins_and_nothing_is_mixed(tmp_path) -> None:
    out = tmp_path / "r"
    scenes = [_write_scene(tmp_path / f"s{seed}.toml", {**LONG["pabp"], "seed": seed,
                                                       "steps": 3000}) for seed in (3, 4)]
    procs = [_cli("run", str(s), "-o", str(out), "-q", "--no-snapshot") for s in scenes]
    done = [_finish(p) for p in procs]
    codes, errs = [d[0] for d in done], [d[2] for d in done]
    assert sorted(codes) == [0, 2], (codes, errs)
    loser = errs[codes.index(2)]
    assert "Traceback" not in loser and ("in use" in loser or "already holds a run" in loser)
    winner_seed = (3, 4)[codes.index(0)]
    traj = openactive.Trajectory.open(out)
    assert traj.scene["seed"] == winner_seed
    fresh = openactive.Simulation(openactive.Scene(**{**LONG["pabp"], "seed": winner_seed,
                                                      "steps": 3000}), output=tmp_path / "x")
    fresh.run()
    _same_run(out, tmp_path / "x")


def test_resume_while_running_is_refused(tmp_path) -> None:
    scene = _write_scene(tmp_path / "s.toml", LONG["pabp"])
    proc = _cli("run", str(scene), "-o", str(tmp_path / "r"), "-q", "--no-snapshot")
    _wait_for(tmp_path / "r" / "checkpoint.npz", proc)
    second = subprocess.run([sys.executable, "-m", "openactive.cli", "resume",
                             str(tmp_path / "r"), "-q", "--no-snapshot"],
                            capture_output=True, text=True, timeout=600)
    proc.send_signal(signal.SIGINT)
    _finish(proc)
    assert second.returncode == 2 and "in use by another openactive process" in second.stderr


def _small(**kw) -> openactive.Scene:
    keys = dict(model="pabp", n_x=8, n_y=8, f=0.1, steps=300, output_every=50,
                checkpoint_every=100, seed=1)
    keys.update(kw)
    return openactive.Scene(**keys)


def test_resume_touches_only_files_the_package_wrote(tmp_path) -> None:
    out = tmp_path / "r"
    sim = openactive.Simulation(_small(), output=out)
    sim.run(150)  # segments 0, 1 committed; the checkpoint at step 100
    sim.directory.unlock()  # as if its process had died here
    (out / "frames" / "NOTES.txt").write_text("mine")
    (out / "trajectory" / "my_analysis").mkdir()
    (out / "trajectory" / "my_analysis" / "x.npz").write_bytes(b"mine")
    resumed = openactive.Simulation.resume(out)
    resumed.run()
    assert (out / "frames" / "NOTES.txt").read_text() == "mine"
    assert (out / "trajectory" / "my_analysis" / "x.npz").read_bytes() == b"mine"
    openactive.Trajectory.open(out)  # user files do not disturb reading


@pytest.mark.parametrize("name", ["scene.toml", "metadata.json", "snapshot.png", "frames"])
def test_a_run_never_overwrites_a_users_files(tmp_path, name) -> None:
    target = tmp_path / name
    if name == "frames":
        target.mkdir()
    else:
        target.write_text("# my own notes\n")
    with pytest.raises(SimulationError, match=f"already contains {name}"):
        openactive.Simulation(_small(), output=tmp_path)
    if name != "frames":
        assert target.read_text() == "# my own notes\n"
    assert not (tmp_path / "checkpoint.npz").exists()


def test_a_start_killed_before_its_first_checkpoint_can_be_run_again(tmp_path) -> None:
    out = tmp_path / "r"
    with openactive.Simulation(_small(), output=out) as sim:
        sim.run()
    for name in ("checkpoint.npz", "metadata.json"):
        (out / name).unlink()  # as if killed while writing its first checkpoint
    for kind in ("frames", "trajectory"):
        for seg in (out / kind).glob("00000[1-9].*"):
            seg.unlink()
    ours = out / ".reference.npz.oa-4242-a1b2c3.tmp"
    ours.write_bytes(b"half")
    with pytest.raises(SimulationError, match="stopped before its first checkpoint"):
        openactive.Simulation.resume(out)
    with openactive.Simulation(_small(), output=out) as sim:  # starts it again, cleanly
        sim.run()
    assert not ours.exists()
    assert len(openactive.Trajectory.open(out)) == 7


def test_a_lost_checkpoint_is_named_and_nothing_is_deleted(tmp_path) -> None:
    """Segments past the first and no checkpoint: neither resume nor a new run into the
    directory continues or deletes anything, and no message advises deleting data."""
    out = tmp_path / "r"
    with openactive.Simulation(_small(), output=out) as sim:
        sim.run()
    (out / "checkpoint.npz").unlink()
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    for attempt in (lambda: openactive.Simulation.resume(out),
                    lambda: openactive.Simulation(_small(), output=out)):
        with pytest.raises(SimulationError, match="its checkpoint is lost") as err:
            attempt()
        assert "another output directory" in str(err.value)
        assert "delete" not in str(err.value) and "openactive run" not in str(err.value)
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before


def test_a_run_deletes_only_its_own_temporary_files(tmp_path) -> None:
    """Users' .tmp files survive a resume; the run's own interrupted writes (its pid/token
    pattern, a name it owns) do not."""
    out = tmp_path / "r"
    sim = openactive.Simulation(_small(), output=out)
    sim.run(150)
    sim.directory.unlock()  # as if its process had died here
    users = [out / ".mynotes.tmp", out / "frames" / ".keep.tmp", out / "notes.tmp",
             out / ".scene.toml.backup.tmp", out / ".mydata.npz.oa-12-abc.tmp"]
    ours = [out / ".metadata.json.oa-12-x1y2z3.tmp", out / "frames" / ".000003.npz.oa-7-q9.tmp"]
    for p in users + ours:
        p.write_text("x")
    with openactive.Simulation.resume(out) as resumed:
        resumed.run()
    assert all(p.read_text() == "x" for p in users)
    assert not any(p.exists() for p in ours)
    from openactive.atomic import atomic_path

    with atomic_path(out / "extra.json") as tmp:  # what this process writes has its pid
        assert f".oa-{os.getpid()}-" in tmp.name


# ------------------------------------------------------------------ corrupt directories
def _finished(tmp_path: Path, **kw) -> Path:
    out = tmp_path / "r"
    openactive.Simulation(_small(**kw), output=out).run()
    return out


@pytest.mark.parametrize("damage", ["zero-byte", "garbage", "deleted-middle", "wrong-N"])
def test_bad_segments_are_named_by_resume_and_by_the_reader(tmp_path, damage) -> None:
    out = _finished(tmp_path)
    seg = out / "frames" / "000001.npz"
    if damage == "zero-byte":
        seg.write_bytes(b"")
    elif damage == "garbage":
        seg.write_bytes(os.urandom(300))
    elif damage == "deleted-middle":
        seg.unlink()
    else:
        other = tmp_path / "other"
        openactive.Simulation(_small(n_x=10), output=other).run()
        shutil.copy(other / "frames" / "000001.npz", seg)
    pattern = "000001.npz"
    with pytest.raises(SimulationError, match=pattern):
        openactive.Simulation.resume(out)
    if damage == "deleted-middle":
        pattern = "000002.npz"  # the reader sees the gap at the next segment
    with pytest.raises(SimulationError, match=pattern):
        openactive.Trajectory.open(out)


def test_a_truncated_dcd_is_named_on_resume(tmp_path) -> None:
    out = _finished(tmp_path)
    dcd = out / "trajectory" / "000001.dcd"
    dcd.write_bytes(dcd.read_bytes()[: len(dcd.read_bytes()) // 2])
    with pytest.raises(SimulationError, match="000001.dcd"):
        openactive.Simulation.resume(out)


def test_a_checkpoint_of_another_run_is_refused(tmp_path) -> None:
    out = _finished(tmp_path)
    other = tmp_path / "big"
    openactive.Simulation(_small(n_x=16, n_y=16), output=other).run()
    shutil.copy(other / "checkpoint.npz", out / "checkpoint.npz")
    with pytest.raises(SimulationError, match="does not belong to this run directory.*n_x"):
        openactive.Simulation.resume(out)


# ------------------------------------------------------------------ disk and paths (CLI)
def _main(capsys, *argv: str) -> tuple[int, str]:
    code = cli.main(list(argv))
    return code, capsys.readouterr().err


def test_paths_that_are_not_what_they_should_be_are_one_line_errors(tmp_path, capsys) -> None:
    scene = _write_scene(tmp_path / "s.toml", _small().to_dict())
    (tmp_path / "afile").write_text("x")
    for argv, pattern in (
        (["run", str(scene), "-o", str(tmp_path / "afile"), "-q"], "is a file"),
        (["run", str(tmp_path), "-o", str(tmp_path / "o"), "-q"], "is a directory"),
        (["run", str(tmp_path / "missing.toml"), "-q"], "does not exist"),
        (["resume", str(tmp_path / "nothing"), "-q"], "does not exist"),
        (["resume", str(scene), "-q"], "is a file: openactive resume continues a run directory"),
    ):
        code, err = _main(capsys, *argv)
        assert code == 2 and pattern in err and "Traceback" not in err, (argv, err)
        assert len(err.strip().splitlines()) <= 2


@pytest.mark.parametrize("code_", [errno.ENOSPC, errno.EACCES, errno.EROFS])
def test_os_errors_while_writing_are_clean_cli_errors(tmp_path, capsys, monkeypatch,
                                                      code_) -> None:
    """A full disk, a read-only directory (simulated: these tests may run as root)."""
    scene = _write_scene(tmp_path / "s.toml", _small().to_dict())
    from openactive.writers import frames

    real = frames.atomic_save_npz

    def failing(path, **arrays):
        if Path(path).name == "000002.npz":
            raise OSError(code_, os.strerror(code_), str(path))
        return real(path, **arrays)

    monkeypatch.setattr(frames, "atomic_save_npz", failing)
    code, err = _main(capsys, "run", str(scene), "-o", str(tmp_path / "r"), "-q",
                      "--no-snapshot")
    assert code == 2 and "000002.npz" in err and os.strerror(code_) in err, err
    assert "Traceback" not in err
    meta = RunDirectory(tmp_path / "r").metadata()
    assert meta["status"].startswith("failed") and os.strerror(code_) in meta["status"]


def test_files_get_the_users_umask(tmp_path) -> None:
    old = os.umask(0o027)
    try:
        out = _finished(tmp_path)
    finally:
        os.umask(old)
    for path in [out / "scene.toml", out / "checkpoint.npz", out / "frames" / "000000.npz",
                 out / "trajectory" / "000000.dcd", out / "topology.pdb"]:
        assert path.stat().st_mode & 0o777 == 0o640, path


# ------------------------------------------------------------------ accepted but not meant
def test_runs_that_would_write_no_frames_are_refused(tmp_path) -> None:
    with pytest.raises(SceneError, match="only its initial frame"):
        openactive.Simulation(_small(steps=50, output_every=100, checkpoint_every=100),
                              output=tmp_path / "r")
    assert not (tmp_path / "r").exists()


def test_non_finite_positions_are_named(tmp_path) -> None:
    sim = openactive.Simulation(_small())
    pos = sim.state().positions
    pos[5, 1] = np.nan
    with pytest.raises(ValueError, match="particle 5 is not finite"):
        sim.set_positions(pos)


def test_an_interaction_range_beyond_the_kernel_routes_z_box_is_a_scene_error() -> None:
    with pytest.raises(SceneError, match="half the kernel route's z box"):
        openactive.Simulation(_small(route="kernel", dprime_ratio=3.5, n_x=16, n_y=16))


# ------------------------------------------------------------------ determinism
@pytest.mark.parametrize("keys", [dict(route="fused"), dict(route="kernel", threads=1),
                                  dict(route="kernel", platform="Reference")],
                         ids=["fused", "kernel-cpu-1-thread", "kernel-reference"])
def test_same_seed_is_bit_identical_where_documented(keys) -> None:
    runs = []
    for _ in range(2):
        sim = openactive.Simulation(_small(**keys, n_x=16, n_y=16))
        sim.run(200)
        runs.append(sim.state().positions)
    np.testing.assert_array_equal(runs[0], runs[1])


# ------------------------------------------------------------------ guards
@pytest.mark.parametrize("model", ["pabp", "abp", "jtvm", "spvm"])
def test_a_dt_above_the_stability_bound_is_refused_before_any_work(model, tmp_path) -> None:
    from openactive.stability import max_stable_dt

    dt_max = max_stable_dt(model, n_x=8, n_y=8)
    scene = openactive.Scene(model=model, n_x=8, n_y=8, dt=1.05 * dt_max, steps=100)
    with pytest.raises(SceneError, match=r"'dt' = .* linear stability bound dt_max = "):
        openactive.Simulation(scene, output=tmp_path / "r")
    assert not (tmp_path / "r").exists()
    sim = openactive.Simulation(scene.replace(allow_unstable_dt=True))  # explicit override
    assert sim.scene.allow_unstable_dt
    openactive.Simulation(scene.replace(dt=0.95 * dt_max))  # below the bound: accepted


@pytest.mark.parametrize("route", ["fused", "numba"])
def test_a_nan_during_the_run_stops_it_with_the_cause_and_keeps_the_checkpoint(tmp_path, route):
    sim = openactive.Simulation(_small(route=route), output=tmp_path / "r")
    sim.run(100)
    if route == "fused":
        sim.engine._claim()  # write straight into the Context, as a numerical blow-up would
        xyz = np.zeros((64, 3))
        xyz[:, :2], xyz[:, 2] = sim.state().positions, sim.state().angles
        xyz[3] = [np.nan, 0.0, 0.0]
        sim.engine.context.setPositions(xyz)
    else:
        sim.engine._x[3] = np.nan  # straight into the engine's state, past set_state's check
        sim.engine._xw[3] = np.nan
    with pytest.raises(SimulationError, match="non-finite|not finite|NaN"):
        sim.run(100)
    good = openactive.Simulation.resume(tmp_path / "r")
    assert good.state().step_count == 100 and np.all(np.isfinite(good.state().positions))


# ------------------------------------------------------------------ analyze
def test_analyze_does_what_it_can_on_a_short_run_and_says_what_it_skipped(tmp_path, capsys):
    out = tmp_path / "r"
    openactive.Simulation(_small(model="spvm", dt=0.01, steps=100, output_every=100,
                                 checkpoint_every=100, n_x=6, n_y=6, D_r=0.2),
                          output=out).run()
    code, err = _main(capsys, "analyze", str(out), "-q")
    assert code == 0 and "skipped dynamics: needs at least 2 frames" in err, err
    summary = RunDirectory(out).analysis_summary()
    assert "dynamics" in summary["skipped"] and summary["Psi_6"] > 0.9
    code, err = _main(capsys, "analyze", str(out), "-q", "--steady-fraction", "0")
    summary = RunDirectory(out).analysis_summary()
    assert code == 0 and summary["skipped"] == {} and (out / "analysis" / "dynamics.npz").is_file()


def test_analyze_notes_an_unfinished_run_and_refuses_a_running_one(tmp_path, capsys):
    out = _finished(tmp_path)
    meta = RunDirectory(out).metadata()
    RunDirectory(out).write_metadata({**meta, "status": "interrupted"})
    code, err = _main(capsys, "analyze", str(out), "-q", "--what", "structure")
    assert code == 0 and "not finished (status: interrupted)" in err
    holder = RunDirectory(out)
    holder.lock()
    try:
        code, err = _main(capsys, "analyze", str(out), "-q", "--what", "structure")
    finally:
        holder.unlock()
    assert code == 2 and "in use by another openactive process" in err


def test_analyze_into_a_path_that_is_a_file_is_a_clean_error(tmp_path, capsys):
    out = _finished(tmp_path)
    (out / "analysis").write_text("not a folder")
    code, err = _main(capsys, "analyze", str(out), "-q", "--what", "structure")
    assert code == 2 and "analysis" in err and "Traceback" not in err


def test_a_nan_inside_an_openmm_step_names_the_cause_and_a_safe_setting():
    sim = openactive.Simulation(_small(route="fused"))
    xyz = np.zeros((64, 3))
    xyz[:, :2] = sim.state().positions
    xyz[3] = [np.nan, 0.0, 0.0]
    sim.engine._claim()
    sim.engine.context.setPositions(xyz)
    with pytest.raises(SimulationError, match=r"NaN.*lower dt \(now 0.1\) or f \(now 0.1\)"):
        sim.engine.run(1)


def _small_run_scene() -> openactive.Scene:
    return openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1, steps=400, output_every=50,
                            checkpoint_every=100, formats=["npz", "gsd"], seed=4)


def test_a_simulation_holds_its_lock_between_runs_until_closed(tmp_path):
    """The lock is the Simulation's for its whole life: between two run() calls a resume (in
    this process or from the command line) is refused, and the stale writer cannot be
    overtaken; close() releases it."""
    out = tmp_path / "run"
    sim = openactive.Simulation(_small_run_scene(), output=out)
    sim.run(100)
    with pytest.raises(SimulationError, match="in use by another openactive process"):
        openactive.Simulation.resume(out)
    cmd = subprocess.run([sys.executable, "-m", "openactive.cli", "resume", str(out), "-q"],
                         capture_output=True, text=True)
    assert cmd.returncode == 2 and "in use by another openactive process" in cmd.stderr
    sim.run(100)  # the owner carries on
    sim.close()
    resumed = openactive.Simulation.resume(out)
    assert resumed.engine.step_count == 200
    with resumed:
        resumed.run()
    traj = openactive.Trajectory.open(out)
    np.testing.assert_array_equal(traj.steps, np.arange(0, 401, 50))  # one history, no repeats


def test_a_collected_simulation_releases_its_lock(tmp_path):
    import gc

    out = tmp_path / "run"
    sim = openactive.Simulation(_small_run_scene(), output=out)
    sim.run(100)
    del sim
    gc.collect()
    with openactive.Simulation.resume(out) as again:
        assert again.engine.step_count == 100


def test_a_closed_simulation_that_runs_again_holds_the_lock_until_closed_again(tmp_path):
    out = tmp_path / "run"
    sim = openactive.Simulation(_small_run_scene(), output=out)
    sim.run(100)
    sim.close()
    sim.run(100)  # takes the lock again
    with pytest.raises(SimulationError, match="in use by another openactive process"):
        openactive.Simulation.resume(out)
    sim.close()
    with openactive.Simulation.resume(out) as again:
        assert again.engine.step_count == 200
