"""A GSD frame as analysis input: a tissue frame gives its cell centroids (type "C"), the
same points and the same Psi_6 as the run's Trajectory; a mix of types without centroids is
refused."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import openactive
from openactive import analysis


def test_a_tissue_gsd_frame_is_analysed_as_its_centroids(tmp_path) -> None:
    gsd_hoomd = pytest.importorskip("gsd.hoomd")
    scene = openactive.Scene(model="jtvm", n_x=6, n_y=6, f=0.02, steps=40, output_every=20,
                             checkpoint_every=40, formats=["npz", "gsd"])
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
    traj = openactive.Trajectory.open(tmp_path / "r")
    with gsd_hoomd.open(str(tmp_path / "r" / "trajectory.gsd")) as frames:
        last = frames[-1]
        assert set(last.particles.types) == {"V", "C"}
        box, points = analysis.from_system(last)
    assert points.shape == (36, 2)
    L = np.asarray(traj.box)
    # GSD's box is centred on the origin (HOOMD's convention): r_gsd = r - L/2, wrapped
    d = traj.positions[-1][:, None, :] - (points[None, :, :] + L / 2)
    d -= L * np.round(d / L)  # minimum image: GSD stores wrapped float32 positions
    nearest = np.sqrt((d**2).sum(-1)).min(axis=1)
    assert nearest.max() < 1e-4  # every centroid, to float32 precision
    psi_gsd = analysis.global_order(analysis.hexatic(points, box)[0])
    psi_traj = analysis.global_order(analysis.hexatic(traj.positions[-1], traj.box)[0])
    assert psi_gsd == pytest.approx(psi_traj, abs=1e-5)  # float32 positions


def test_a_gsd_frame_of_several_types_without_centroids_is_refused() -> None:
    particles = SimpleNamespace(position=np.zeros((3, 3)), types=["A", "B"],
                                typeid=np.array([0, 1, 1]))
    frame = SimpleNamespace(configuration=SimpleNamespace(box=[4.0, 4.0, 0, 0, 0, 0]),
                            particles=particles)
    with pytest.raises(ValueError, match=r"mixes particle types \{'A': 1, 'B': 2\}"):
        analysis.from_system(frame)
    particles.types = ["A"]
    particles.typeid = np.zeros(3, int)
    assert analysis.from_system(frame)[1].shape == (3, 2)
