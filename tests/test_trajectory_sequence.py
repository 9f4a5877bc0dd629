"""A Trajectory is a sequence, as gsd and mdtraj users expect: traj[k] is a Frame, slices and
integer arrays are trajectories of those frames, iteration yields every frame in order."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import Frame


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("seq")
    out = {}
    for model, keys in (("abp", dict(n_x=4, n_y=4)), ("jtvm", dict(n_x=4, n_y=4))):
        scene = openactive.Scene(model=model, f=0.02, steps=60, output_every=10,
                                 checkpoint_every=30, formats=["npz"], **keys)
        with openactive.Simulation(scene, output=root / model) as sim:
            sim.run()
        out[model] = openactive.Trajectory.open(root / model)
    return out


@pytest.mark.parametrize("model", ["abp", "jtvm"])
def test_frames_slices_and_iteration(runs, model) -> None:
    traj = runs[model]
    assert len(traj) == 7
    frame = traj[3]
    assert isinstance(frame, Frame) and frame.step_count == 30 == traj.steps[3]
    np.testing.assert_array_equal(frame.positions, traj.positions[3])
    assert frame.time == pytest.approx(traj.times[3]) and frame.box == traj.box
    if model == "jtvm":
        np.testing.assert_array_equal(frame.vertices, traj.vertices[3])
        np.testing.assert_array_equal(frame.cells, traj.cells[3])
    else:
        np.testing.assert_array_equal(frame.angles, traj.angles[3])
    assert traj[-1].step_count == 60 and traj[-7].step_count == 0
    part = traj[1:6:2]
    assert isinstance(part, openactive.Trajectory) and list(part.steps) == [10, 30, 50]
    np.testing.assert_array_equal(part.positions, traj.positions[1:6:2])
    assert part.reference is traj.reference and part.scene == traj.scene
    assert list(traj[np.array([6, 0])].steps) == [60, 0]
    assert [f.step_count for f in traj] == list(traj.steps)
    for bad, error in ((7, IndexError), (-8, IndexError), (1.5, TypeError), ("0", TypeError)):
        with pytest.raises(error):
            traj[bad]
