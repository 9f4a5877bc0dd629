"""The pipeline draws tissues as tissues: snapshots and movie get each frame's
vertices and cells, and the T1 sites since the previous frame."""

from __future__ import annotations

import numpy as np

import openactive
from openactive import figures
from openactive.pipeline import analyze_run
from openactive.tissue import new_edges


def test_tissue_snapshots_and_movie_get_polygons_and_t1_sites(tmp_path, monkeypatch):
    out = tmp_path / "r"
    scene = openactive.Scene(model="jtvm", n_x=6, n_y=6, f=0.6, dt=0.01, seed=2, steps=600,
                             output_every=100, checkpoint_every=300)
    openactive.Simulation(scene, output=out).run()
    seen = {}
    real_snap, real_movie = figures.plot_snapshots, figures.write_movie

    def snap(*args, **kw):
        seen["snapshot"] = kw
        return real_snap(*args, **kw)

    def movie(*args, **kw):
        seen["movie"] = kw
        return real_movie(*args, **kw)

    monkeypatch.setattr(figures, "plot_snapshots", snap)
    monkeypatch.setattr(figures, "write_movie", movie)
    analyze_run(out, what=["order", "movie"], progress=False)
    traj = openactive.Trajectory.open(out)
    vertices, cells = seen["snapshot"]["tissue"]
    last = len(traj) - 1
    np.testing.assert_array_equal(vertices, traj.vertices[last])
    np.testing.assert_array_equal(cells, traj.cells[last])
    np.testing.assert_array_equal(seen["snapshot"]["t1_edges"],
                                  new_edges(traj.cells[last - 1], traj.cells[last]))
    assert seen["movie"]["cells"].shape[0] == len(seen["movie"]["t1_edges"])
    assert sum(len(e) for e in seen["movie"]["t1_edges"][1:]) > 0, "expected T1s in the movie"
    assert (out / "analysis" / "snapshots.png").is_file()
    assert (out / "analysis" / "movie.gif").is_file()
