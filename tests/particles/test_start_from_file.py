"""A disk run started from a configuration written before (initial = "file"): a run
directory's frame (float64, exact) or a GSD frame (float32); the start becomes the reference
sites; a file of another N or box, a missing file or frame is a scene error naming the key."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import SceneError
from openactive.simulation import make_engine


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    out = tmp_path_factory.mktemp("start") / "a"
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1, steps=200, output_every=50,
                             checkpoint_every=100, formats=["npz", "gsd"], seed=3)
    with openactive.Simulation(scene, output=out) as sim:
        sim.run()
    return out, openactive.Trajectory.open(out)


@pytest.mark.parametrize("route", ["numba", "fused"])
def test_a_run_directory_frame_is_the_exact_start(first, route) -> None:
    out, traj = first
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1, initial="file",
                             initial_file=str(out), initial_frame=2, route=route, seed=9)
    eng = make_engine(scene)
    state = eng.state()
    np.testing.assert_array_equal(state.positions, traj.positions[2])
    np.testing.assert_array_equal(state.angles, traj.angles[2])
    np.testing.assert_array_equal(eng.reference(), traj.positions[2])  # the reference sites
    last = make_engine(scene.replace(initial_frame=-1)).state()
    np.testing.assert_array_equal(last.positions, traj.positions[-1])


def test_a_gsd_frame_is_the_start_to_float32(first) -> None:
    out, traj = first
    scene = openactive.Scene(model="abp", n_x=8, n_y=8, initial="file",
                             initial_file=str(out / "trajectory.gsd"))
    state = make_engine(scene).state()
    np.testing.assert_allclose(state.positions, traj.positions[-1], atol=2e-5)
    d = np.angle(np.exp(1j * (state.angles - traj.angles[-1])))
    assert np.abs(d).max() < 1e-5


def test_bad_starts_are_scene_errors_naming_the_key(first, tmp_path) -> None:
    out, _ = first
    with pytest.raises(SceneError, match="'initial' = \"file\" and 'initial_file' go together"):
        openactive.Scene(model="pabp", initial="file")
    with pytest.raises(SceneError, match="go together"):
        openactive.Scene(model="pabp", initial_file=str(out))
    cases = [(dict(n_x=10, n_y=10, initial_file=str(out)), "holds 64 particles"),
             (dict(n_x=8, n_y=8, phi=0.9, initial_file=str(out)), "has the box"),
             (dict(n_x=8, n_y=8, initial_file=str(tmp_path / "nothing")), "neither a run"),
             (dict(n_x=8, n_y=8, initial_file=str(out), initial_frame=99), "'initial_frame'")]
    for keys, message in cases:
        scene = openactive.Scene(model="pabp", initial="file", **keys)
        with pytest.raises(SceneError, match=message):
            openactive.Simulation(scene)
