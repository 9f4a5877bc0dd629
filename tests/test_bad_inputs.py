"""Bad input refused before any work, with one line naming the key or argument and its bound;
Ctrl-C at any moment of the command line, start-up included, exits 130 with one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import openactive
from openactive import SceneError
from openactive.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("duration", [1e13, 1e300, 1e308])
def test_a_duration_of_more_steps_than_the_steps_bound_is_refused(duration) -> None:
    with pytest.raises(SceneError, match=r"'duration' = .* allowed: duration / dt <= 1e\+12"):
        openactive.Scene(duration=duration, dt=0.01)
    assert openactive.Scene(duration=1e10, dt=0.01).total_steps == 10**12


def _cli(capsys, *argv: str) -> tuple[int, str]:
    rc = main(list(argv))
    err = capsys.readouterr().err
    return rc, err


def test_an_empty_output_directory_is_refused(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    rc, err = _cli(capsys, "run", "-o", "")
    assert rc == 2 and "-o/--output is empty" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_resume_of_a_run_s_checkpoint_file_points_to_its_directory(tmp_path, capsys) -> None:
    scene = openactive.Scene(model="abp", n_x=4, n_y=4, steps=40, checkpoint_every=20,
                             output_every=10, formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run(20)
    rc, err = _cli(capsys, "resume", str(tmp_path / "r" / "checkpoint.npz"))
    assert rc == 2 and "resume the directory (openactive resume" in err
    loose = tmp_path / "state.npz"
    sim.checkpoint(loose)
    rc, err = _cli(capsys, "resume", str(loose))
    assert rc == 2 and "is a file" in err
    assert openactive.Simulation.resume(loose).engine.step_count == 20  # the API reads it


def test_analyze_bounds_q_max_by_the_grid_it_would_build(tmp_path, capsys) -> None:
    scene = openactive.Scene(model="abp", n_x=4, n_y=4, steps=20, checkpoint_every=10,
                             output_every=10, formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    rc, err = _cli(capsys, "analyze", str(tmp_path / "r"), "--q-max", "1e9", "-q")
    assert rc == 2 and "q_max = 1e+09 gives" in err and "allowed: q_max <=" in err
    assert not (tmp_path / "r" / "analysis").exists()  # refused before any work
    from openactive.analysis.structure import MAX_WAVEVECTORS, max_q_max, reciprocal_grid

    box = sim.engine.box
    q, _ = reciprocal_grid(box, 0.99 * max_q_max(box))  # the bound itself is accepted ...
    assert 0.7 * MAX_WAVEVECTORS < len(q) <= MAX_WAVEVECTORS  # ... and is what it says


SWEEP = '[scene]\nmodel = "abp"\nn_x = 4\nn_y = 4\nsteps = 20\n[grid]\nf = [0.01]\n'


@pytest.mark.parametrize("args, message", [
    (["--scheduler", "not a url"], "is not a Dask scheduler address"),
    (["--scheduler", "tcp://127.0.0.1"], "is not a Dask scheduler address"),
    (["--workers", "100000"], "workers = 100000 is out of range; allowed: 1 <= workers"),
    (["--workers", "0"], "workers = 0 is out of range"),
])
def test_bad_sweep_arguments_are_refused_and_leave_no_directory(tmp_path, capsys, args,
                                                                message) -> None:
    (tmp_path / "s.toml").write_text(SWEEP)
    rc, err = _cli(capsys, "sweep", str(tmp_path / "s.toml"), "-o", str(tmp_path / "out"),
                   "-q", *args)
    assert rc == 2 and message in err
    assert not (tmp_path / "out").exists()


def test_an_unreachable_scheduler_is_one_line_and_leaves_no_directory(tmp_path, capsys,
                                                                       monkeypatch) -> None:
    from openactive.sweep import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1.0)
    (tmp_path / "s.toml").write_text(SWEEP)
    rc, err = _cli(capsys, "sweep", str(tmp_path / "s.toml"), "-o", str(tmp_path / "out"),
                   "-q", "--scheduler", "tcp://127.0.0.1:9")
    assert rc == 2 and "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in err
    assert not (tmp_path / "out").exists()


def test_import_openactive_is_light() -> None:
    """The command line's start-up imports nothing heavy before main() can catch Ctrl-C."""
    code = ("import sys, openactive.cli; heavy = [m for m in ('numba', 'numpy', 'openmm', "
            "'scipy', 'dask') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("delay", [0.15, 0.4, 0.8, 1.5])
def test_ctrl_c_at_start_up_exits_130_with_one_line(tmp_path, delay) -> None:
    """SIGINT while the command is still importing and building the run: exit 130, one line,
    no traceback (the delays fall in the imports and the engine's construction here)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from openactive.cli import "
                             "main; sys.exit(main())", "run", "-o", str(tmp_path / "r"), "-q"],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                            cwd=tmp_path, env=env)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # finished before the signal: nothing to test at this delay
        pytest.skip(f"the run finished within {delay} s")
    assert proc.returncode == 130, err
    said = [line for line in err.splitlines()
            if line.strip() and not line.startswith("openactive: running")]
    assert "Traceback" not in err and len(said) == 1 and "interrupted" in said[0], err


def test_version_is_printed(capsys) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"openactive {openactive.__version__}"


def test_a_slow_start_says_what_it_is_doing_and_how_long_it_took(capsys) -> None:
    import time as _time

    from openactive.simulation import notice_if_slow

    with notice_if_slow(True, "compiling the step kernels", after_s=0.05):
        _time.sleep(0.3)
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "openactive: compiling the step kernels ..."
    assert err[1].startswith("openactive: ... ready after 0.")
    with notice_if_slow(True, "quick", after_s=1.0):
        pass
    with notice_if_slow(False, "disabled", after_s=0.0):
        _time.sleep(0.1)
    assert capsys.readouterr().err == ""


def test_a_ctrl_c_during_a_write_is_delivered_after_it(tmp_path) -> None:
    """SIGINT while a checkpoint is being written waits for the write, then interrupts: the
    file is whole and the interrupt is a KeyboardInterrupt, not the error of a half-closed
    zip (seen when Ctrl-C hit the first checkpoint of a run)."""
    from openactive.atomic import atomic_save_npz
    from openactive.simulation import whole_against_ctrl_c

    path = tmp_path / "x.npz"
    with pytest.raises(KeyboardInterrupt):
        with whole_against_ctrl_c():
            os.kill(os.getpid(), signal.SIGINT)  # arrives mid-write
            atomic_save_npz(path, a=np.arange(10**6))
    assert np.load(path)["a"].size == 10**6
    flagged = []
    previous = signal.signal(signal.SIGINT, lambda s, f: flagged.append(s))
    try:  # inside the run loop's deferral the signal reaches its flag, after the write
        with whole_against_ctrl_c():
            os.kill(os.getpid(), signal.SIGINT)
            assert flagged == []
        assert flagged == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, previous)
