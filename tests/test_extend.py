"""Extending a run (Simulation.resume(steps=/duration=), openactive resume --steps/--duration)
gives, bit for bit, the trajectory of the longer run asked for at the start."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import SceneError, SimulationError
from openactive.cli import main


def _scene(model: str, **kw) -> openactive.Scene:
    keys = dict(model=model, n_x=4, n_y=4, f=0.05, steps=40, output_every=10,
                checkpoint_every=20, formats=["npz", "gsd"], seed=7)
    return openactive.Scene(**{**keys, **kw})


@pytest.mark.parametrize("model", ["pabp", "jtvm"])
def test_an_extended_run_is_the_longer_run(tmp_path, model) -> None:
    keys = {"n_y": 4} if model == "jtvm" else {}
    with openactive.Simulation(_scene(model, steps=100, **keys), output=tmp_path / "long") as s:
        s.run()
    with openactive.Simulation(_scene(model, **keys), output=tmp_path / "short") as s:
        s.run()
    with openactive.Simulation.resume(tmp_path / "short", steps=100) as s:
        assert s.scene.total_steps == 100
        s.run()
    a = openactive.Trajectory.open(tmp_path / "long")
    b = openactive.Trajectory.open(tmp_path / "short")
    np.testing.assert_array_equal(a.steps, b.steps)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert b.scene["steps"] == 100  # scene.toml records the new length
    with openactive.Simulation.resume(tmp_path / "short") as s:  # and a later resume keeps it
        assert s.scene.total_steps == 100 and s.engine.step_count == 100


def test_duration_and_the_command_line(tmp_path, capsys) -> None:
    with openactive.Simulation(_scene("abp"), output=tmp_path / "r") as s:
        s.run()
    dt = s.scene.dt
    assert main(["resume", str(tmp_path / "r"), "-q", "--no-snapshot",
                 "--duration", str(60 * dt)]) == 0
    assert "(20 steps left)" in capsys.readouterr().err
    assert openactive.Trajectory.open(tmp_path / "r").steps[-1] == 60
    assert main(["resume", str(tmp_path / "r"), "-q", "--no-snapshot", "--steps", "70"]) == 0
    assert openactive.Trajectory.open(tmp_path / "r").steps[-1] == 70


def test_a_shorter_or_double_length_is_refused(tmp_path) -> None:
    with openactive.Simulation(_scene("abp"), output=tmp_path / "r") as s:
        s.run()
    with pytest.raises(SimulationError, match=r"steps = 30 is 30 steps, fewer than the 40 "
                                              r"already run; allowed: steps >= 40"):
        openactive.Simulation.resume(tmp_path / "r", steps=30)
    with pytest.raises(SceneError, match="not both"):
        openactive.Simulation.resume(tmp_path / "r", steps=50, duration=5.0)
    with pytest.raises(SceneError, match="'steps'"):
        openactive.Simulation.resume(tmp_path / "r", steps=-5)
    with openactive.Simulation.resume(tmp_path / "r", steps=40) as s:  # the same length: fine
        s.run()
