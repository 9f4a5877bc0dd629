"""A tissue run started from a configuration written before (initial = "file"): a run
directory's frame (exact) or its GSD frame (float32). The vertices and cells are the frame's
(the topology after its T1s, rebuilt from the cells), the reference sites its centroids, jtVM
tensions drawn fresh, SPVM angles carried from a matching checkpoint; a file that does not fit
is a scene error naming the key and what the file holds."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import SceneError
from openactive.simulation import make_engine
from openactive.tissue import cell_edges
from openactive.vertex.mesh import Mesh

SIZE = dict(n_x=6, n_y=6)


def _run(out, **keys):
    scene = openactive.Scene(**SIZE, output_every=50, checkpoint_every=100,
                             formats=["npz", "gsd"], **keys)
    with openactive.Simulation(scene, output=out) as sim:
        sim.run()
        t1 = sim.engine.t1_count
    return out, openactive.Trajectory.open(out), t1


@pytest.fixture(scope="module")
def jtvm(tmp_path_factory):
    """300 steps at f = 0.1: the topology has changed by T1s."""
    return _run(tmp_path_factory.mktemp("tissue") / "jtvm", model="jtvm", f=0.1, steps=300,
                seed=1)


@pytest.fixture(scope="module")
def spvm(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("tissue") / "spvm", model="spvm", f=0.3, steps=100,
                seed=4)


def _scene(out, model="jtvm", **keys):
    keys = {**SIZE, "f": 0.05, "seed": 9, **keys}
    return openactive.Scene(model=model, initial="file", initial_file=str(out), **keys)


def test_the_topology_is_rebuilt_from_the_cells() -> None:
    hexagonal = Mesh.hexagonal(6, 4)
    mesh = Mesh.from_cells(hexagonal.positions, hexagonal.cell_vertices, hexagonal.box)
    mesh.check()
    np.testing.assert_array_equal(mesh.edge_vertices, cell_edges(hexagonal.cell_vertices))
    # every vertex has the same neighbours and cells in the same cyclic order
    same = np.zeros(mesh.n_vertices, dtype=bool)
    for r in range(3):
        same |= (np.all(np.roll(mesh.vertex_neighbours, r, axis=1)
                        == hexagonal.vertex_neighbours, axis=1)
                 & np.all(np.roll(mesh.vertex_cells, r, axis=1) == hexagonal.vertex_cells,
                          axis=1))
    assert same.all()
    broken = hexagonal.cell_vertices.copy()
    broken[0, 0] = broken[1, 0]
    with pytest.raises(ValueError, match="is a corner of"):
        Mesh.from_cells(hexagonal.positions, broken, hexagonal.box)


def test_a_run_directory_frame_is_the_exact_start(jtvm) -> None:
    out, traj, t1 = jtvm
    assert t1 > 0  # the frames' topology is not the tiling's
    assert not np.array_equal(traj.cells[-1], traj.cells[0])
    scene = _scene(out, initial_frame=3)
    eng = make_engine(scene)
    np.testing.assert_array_equal(eng.vertices(), traj.vertices[3])
    np.testing.assert_array_equal(eng.mesh.cell_vertices, traj.cells[3])
    np.testing.assert_array_equal(eng.reference(), traj.positions[3])  # the reference sites
    np.testing.assert_array_equal(eng.centroids(), traj.positions[3])
    # tensions are drawn as a new run draws them, at the scene's f
    fresh = make_engine(scene.replace(initial="tiling", initial_file=None))
    np.testing.assert_array_equal(eng.tensions, fresh.tensions)
    last = make_engine(scene.replace(initial_frame=-1))
    np.testing.assert_array_equal(last.mesh.cell_vertices, traj.cells[-1])


def test_the_run_starts_at_u_zero_and_goes_on(jtvm, tmp_path) -> None:
    out, traj, _ = jtvm
    scene = _scene(out, f=0.1, steps=200, output_every=50, checkpoint_every=100,
                   formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "b") as sim:
        sim.run()
        sim.engine.check()
        assert sim.engine.step_count == 200
    again = openactive.Trajectory.open(tmp_path / "b")
    np.testing.assert_array_equal(again.positions[0], traj.positions[-1])
    np.testing.assert_array_equal(again.reference, traj.positions[-1])
    assert not np.array_equal(again.positions[-1], again.positions[0])
    with np.load(tmp_path / "b" / "reference.npz") as ref:
        np.testing.assert_array_equal(ref["r0"], traj.positions[-1])
    # extended by a resume, it is bit for bit the longer run from the same start
    with openactive.Simulation.resume(tmp_path / "b", steps=300) as sim:
        sim.run()
    with openactive.Simulation(scene.replace(steps=300), output=tmp_path / "c") as sim:
        sim.run()
    longer, straight = (openactive.Trajectory.open(tmp_path / n) for n in "bc")
    np.testing.assert_array_equal(longer.vertices[-1], straight.vertices[-1])
    np.testing.assert_array_equal(longer.cells[-1], straight.cells[-1])


def test_spvm_angles_come_from_the_checkpoint_of_the_frame(spvm) -> None:
    out, traj, _ = spvm
    with np.load(out / "checkpoint.npz") as cp:
        theta = cp["engine__theta"]
    eng = make_engine(_scene(out, "spvm"))
    np.testing.assert_array_equal(eng.angles, theta)
    np.testing.assert_array_equal(eng.vertices(), traj.vertices[-1])
    earlier = make_engine(_scene(out, "spvm", initial_frame=0))  # no angles stored there
    fresh = make_engine(openactive.Scene(model="spvm", **SIZE, f=0.05, seed=9))
    np.testing.assert_array_equal(earlier.angles, fresh.angles)


def test_a_gsd_frame_is_the_start_to_float32(jtvm) -> None:
    out, traj, _ = jtvm
    eng = make_engine(_scene(out / "trajectory.gsd", initial_frame=-2))
    np.testing.assert_array_equal(eng.mesh.cell_vertices, traj.cells[-2])
    L = np.asarray(eng.box)
    d = eng.vertices() - traj.vertices[-2]
    assert np.abs(d - L * np.round(d / L)).max() < 1e-5
    assert np.abs(eng.reference() - traj.positions[-2]).max() < 1e-5
    eng.step(50)
    eng.check()


def test_bad_starts_are_scene_errors_naming_the_key(jtvm, tmp_path) -> None:
    out, _, _ = jtvm
    with pytest.raises(SceneError, match="'initial' = \"file\" and 'initial_file' go together"):
        openactive.Scene(model="jtvm", initial="file")
    with pytest.raises(SceneError, match="go together"):
        openactive.Scene(model="spvm", initial_file=str(out))
    with pytest.raises(SceneError, match="'initial'.*'lattice'.*tiling"):
        openactive.Scene(model="jtvm", initial="lattice")
    disks = tmp_path / "disks"
    with openactive.Simulation(openactive.Scene(model="pabp", n_x=4, n_y=4, steps=20,
                                                output_every=10, checkpoint_every=20,
                                                formats=["npz", "gsd"]), output=disks) as sim:
        sim.run()
    cases = [(dict(initial_file=str(tmp_path / "nothing")), "neither a run"),
             (dict(initial_frame=99), r"'initial_frame' = 99 is out of range.*7 frames"),
             (dict(initial_frame=-8), "'initial_frame' = -8 is out of range"),
             (dict(n_x=8), "holds 36 cells; the scene has N = n_x n_y = 48"),
             (dict(A0=2.0), "has the box"),
             (dict(initial_file=str(disks)), "holds a pabp run .*no vertices and cells"),
             (dict(initial_file=str(disks / "trajectory.gsd")), r"types \[.disk.\], not a tissue")]
    for keys, message in cases:
        scene = _scene(keys.pop("initial_file", out), **keys)
        with pytest.raises(SceneError, match=message):
            openactive.Simulation(scene)
    # and a tissue given to a disk scene
    for source, message in ((out, "holds a jtvm run"), (out / "trajectory.gsd", "of a tissue")):
        scene = openactive.Scene(model="pabp", n_x=6, n_y=6, initial="file",
                                 initial_file=str(source))
        with pytest.raises(SceneError, match=message):
            openactive.Simulation(scene)


def test_the_engine_refuses_a_start_that_does_not_fit() -> None:
    from openactive.vertex.engine import VertexEngine

    kw = dict(model="jtvm", n_x=6, n_y=6, f=0.1, tau=5.0, dt=0.05)
    tiling = Mesh.hexagonal(6, 6)
    with pytest.raises(ValueError, match="the mesh has 24 cells; n_x n_y = 36"):
        VertexEngine(**kw, mesh=Mesh.hexagonal(6, 4))
    with pytest.raises(ValueError, match="the jtvm model has no vertex angles"):
        VertexEngine(**kw, mesh=tiling, angles=np.zeros(72))
    centres = VertexEngine(**kw).reference()
    with pytest.raises(ValueError, match="not of the same frame"):
        VertexEngine(**kw, mesh=tiling, centroids=centres + 0.1)
    eng = VertexEngine(**kw, mesh=tiling, centroids=centres + np.asarray(tiling.box))
    np.testing.assert_allclose(eng.reference(), centres + np.asarray(tiling.box), atol=1e-12)
