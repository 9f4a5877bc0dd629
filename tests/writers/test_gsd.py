"""GSDWriter and the GSD reader: the file read back by gsd.hoomd, freud and OVITO, the
tissue's bonds, atomic commits, kill -9, and byte-identical resume."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import openactive
from openactive.frame import Frame
from openactive.tissue import cell_edges
from openactive.trajectory.gsdfile import read_gsd
from openactive.trigger import Periodic
from openactive.writers.gsd import (
    COMMITS_NAME,
    GSDWriter,
    quaternion_from_angle,
    wrap_with_images,
)

gsd_hoomd = pytest.importorskip("gsd.hoomd")
gsd_fl = pytest.importorskip("gsd.fl")

EVERY = 5


def _float32_tol(box) -> float:
    """Rounding of a wrapped float32 coordinate (|x| <= L/2), with a factor 2 for the sum."""
    return 2.0 * float(np.spacing(np.float32(0.5 * max(box))))


def _frames_of(sim, n_frames: int, every: int = EVERY) -> list[Frame]:
    frames = []
    for k in range(n_frames):
        if k:
            sim.run(every)
        frame = sim.state()
        if frame.vertices is not None and frame.cells is None:  # until the engine fills it
            frame = dataclasses.replace(frame, cells=sim.engine.mesh.cell_vertices.copy())
        frames.append(frame)
    return frames


@pytest.fixture(scope="module")
def disk_run():
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.3, seed=3, output_every=200)
    sim = openactive.Simulation(scene)
    return scene, sim.engine.reference(), _frames_of(sim, 6, every=200)


@pytest.fixture(scope="module")
def tissue_run():
    # large tension noise so that T1s happen between frames
    scene = openactive.Scene(model="jtvm", n_x=6, n_y=6, f=0.6, dt=0.01, seed=2, output_every=100)
    sim = openactive.Simulation(scene)
    frames = _frames_of(sim, 6, every=100)
    assert sim.engine.t1_count > 0, "the tissue fixture needs T1 transitions"
    return scene, sim.engine.reference(), frames


def _write(directory: Path, scene, reference, frames, per_segment: int = 2) -> Path:
    w = GSDWriter(directory, Periodic(EVERY), scene=scene.to_dict(), reference=reference,
                  conventions={"force_prefactor": 1.0})
    for k, frame in enumerate(frames):
        w.write(frame)
        if (k + 1) % per_segment == 0:
            assert w.flush(k // per_segment)
    w.close()
    return directory / "trajectory.gsd"


def test_helpers_against_direct_formulas():
    theta = np.array([0.0, 0.5, -2.0, 3.0, 7.0])
    q = quaternion_from_angle(theta).astype(np.float64)
    # rotate (1, 0, 0) by the quaternion: x' = (w^2 - z^2, 2 w z)
    w, z = q[:, 0], q[:, 3]
    np.testing.assert_allclose(np.column_stack([w * w - z * z, 2 * w * z]),
                               np.column_stack([np.cos(theta), np.sin(theta)]), atol=2e-7)
    box = (3.0, 2.0)
    r = np.array([[0.0, 0.0], [2.9999999999, 1.0], [-4.2, 7.1], [1.5, 1.0], [3.0, 2.0]])
    pos, img = wrap_with_images(r, box)
    assert np.all(pos[:, :2] >= -np.float32(1.5)) and np.all(pos[:, 0] < np.float32(1.5))
    assert np.all(pos[:, 1] < np.float32(1.0)) and np.all(pos[:, 2] == 0)
    back = pos[:, :2].astype(np.float64) + img[:, :2] * np.array(box) + 0.5 * np.array(box)
    np.testing.assert_allclose(back, r, atol=_float32_tol(box))
    # a hexagon and a triangle sharing vertices 1-2: 6 + 3 - 1 distinct edges
    cells = np.array([[0, 1, 2, 3, 4, 5, -1], [2, 1, 6, -1, -1, -1, -1]])
    edges = cell_edges(cells)
    expected = {(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (0, 5), (1, 6), (2, 6)}
    assert {tuple(e) for e in edges.tolist()} == expected


def test_disks_read_back_by_gsd_hoomd(tmp_path, disk_run):
    scene, reference, frames = disk_run
    path = _write(tmp_path, scene, reference, frames)
    box = frames[0].box
    tol = _float32_tol(box)
    with gsd_hoomd.open(path) as traj:
        assert len(traj) == len(frames)
        for frame, snap in zip(frames, traj, strict=True):
            assert snap.configuration.step == frame.step_count
            assert snap.configuration.dimensions == 2
            np.testing.assert_array_equal(snap.configuration.box,
                                          np.float32([box[0], box[1], 0, 0, 0, 0]))
            p = snap.particles
            assert p.N == 64 and p.types == ["disk"] and np.all(p.typeid == 0)
            np.testing.assert_array_equal(p.diameter, np.float32(scene.D))
            assert np.all(p.position[:, 2] == 0)
            assert np.all(np.abs(p.position[:, :2]) <= 0.5 * np.float32(box))
            unwrapped = p.position[:, :2] + p.image[:, :2] * np.array(box) + 0.5 * np.array(box)
            np.testing.assert_allclose(unwrapped, frame.positions, rtol=0, atol=tol)
            theta = 2 * np.arctan2(p.orientation[:, 3], p.orientation[:, 0])
            d = np.angle(np.exp(1j * (theta - frame.angles)))
            assert np.abs(d).max() < 1e-6
            assert snap.log["openactive/time"][0] == frame.time
        log = traj[0].log
        assert json.loads(bytes(log["openactive/scene"])) == json.loads(
            json.dumps(scene.to_dict(), sort_keys=True, default=str))
        assert json.loads(bytes(log["openactive/conventions"])) == {"force_prefactor": 1.0}
        np.testing.assert_array_equal(log["openactive/reference"], reference)
    # the motion in between was real (images change, so the test above means something)
    assert np.abs(frames[-1].positions - frames[0].positions).max() > 0.05


def test_freud_reads_a_frame(tmp_path, disk_run):
    freud = pytest.importorskip("freud")
    from openactive.analysis import hexatic

    scene, reference, frames = disk_run
    path = _write(tmp_path, scene, reference, frames)
    with gsd_hoomd.open(path) as traj:
        snap = traj[-1]
    box = freud.box.Box.from_box(snap.configuration.box, snap.configuration.dimensions)
    assert box.is2D and (box.Lx, box.Ly) == tuple(np.float32(frames[-1].box))
    # freud's own unwrap by the image flags gives the run's positions (GSD's origin shifted)
    unwrapped = box.unwrap(snap.particles.position, snap.particles.image)[:, :2]
    np.testing.assert_allclose(unwrapped + 0.5 * np.array(frames[-1].box),
                               frames[-1].positions, atol=_float32_tol(frames[-1].box))
    # a freud computation on the frame: psi_6 over Voronoi neighbours equals ours (Delaunay)
    voro = freud.locality.Voronoi()
    voro.compute((box, snap.particles.position))
    psi_freud = freud.order.Hexatic(k=6).compute(
        (box, snap.particles.position), neighbors=voro.nlist).particle_order
    psi_ours, _ = hexatic(frames[-1].positions, frames[-1].box)
    np.testing.assert_allclose(psi_freud, psi_ours, atol=1e-5)


def test_tissue_vertices_edges_and_centroids(tmp_path, tissue_run):
    scene, reference, frames = tissue_run
    path = _write(tmp_path, scene, reference, frames, per_segment=3)
    box = np.array(frames[0].box)
    tol = _float32_tol(frames[0].box)
    n_c, n_v = frames[0].positions.shape[0], frames[0].vertices.shape[0]
    groups = []
    with gsd_hoomd.open(path) as traj:
        assert len(traj) == len(frames)
        for frame, snap in zip(frames, traj, strict=True):
            p = snap.particles
            assert p.types == ["V", "C"] and p.N == n_v + n_c
            np.testing.assert_array_equal(p.typeid, np.r_[np.zeros(n_v), np.ones(n_c)])
            r = p.position[:, :2] + p.image[:, :2] * box + 0.5 * box
            np.testing.assert_allclose(r[:n_v], frame.vertices, atol=tol)
            np.testing.assert_allclose(r[n_v:], frame.positions, atol=tol)
            b = snap.bonds
            assert b.N == 3 * n_c and b.types == ["edge"]  # 3-fold vertices: E = 3 N
            # the bonds are exactly the cell edges of this frame, each once
            cells = frame.cells
            direct = set()
            for row in cells:
                ring = [v for v in row if v >= 0]
                for a, c in zip(ring, ring[1:] + ring[:1], strict=True):
                    direct.add((min(a, c), max(a, c)))
            assert {tuple(e) for e in b.group.tolist()} == direct
            groups.append({tuple(e) for e in b.group.tolist()})
            np.testing.assert_array_equal(snap.log["openactive/cells"], cells)
    assert any(g != groups[0] for g in groups[1:]), "T1s must change the bond topology"


def test_trajectory_open_reads_gsd_without_frames(tmp_path, disk_run, tissue_run):
    for name, (scene, reference, frames) in (("disks", disk_run), ("tissue", tissue_run)):
        d = tmp_path / name
        d.mkdir()
        _write(d, scene, reference, frames)
        scene.save(d / "scene.toml", resolved=True)
        np.savez(d / "reference.npz", r0=reference, box=np.array(frames[0].box),
                 n_x=np.int64(scene.n_x), n_y=np.int64(scene.n_y))
        traj = openactive.Trajectory.open(d)
        tol = _float32_tol(frames[0].box)
        np.testing.assert_array_equal(traj.steps, [f.step_count for f in frames])
        np.testing.assert_array_equal(traj.times, [f.time for f in frames])
        np.testing.assert_allclose(traj.positions, np.stack([f.positions for f in frames]),
                                   atol=tol)
        raw = read_gsd(d / "trajectory.gsd")
        np.testing.assert_array_equal(raw["reference"], reference)
        if name == "disks":
            d_theta = np.angle(np.exp(1j * (traj.angles - np.stack([f.angles for f in frames]))))
            assert np.abs(d_theta).max() < 1e-6
        else:
            np.testing.assert_allclose(traj.vertices, np.stack([f.vertices for f in frames]),
                                       atol=tol)
            np.testing.assert_array_equal(raw["cells"], np.stack([f.cells for f in frames]))


def test_ovito_imports_the_file(tmp_path, disk_run, tissue_run):
    ovito_io = pytest.importorskip("ovito.io")
    for name, (scene, reference, frames) in (("disks", disk_run), ("tissue", tissue_run)):
        path = _write(tmp_path / name, scene, reference, frames)
        pipeline = ovito_io.import_file(str(path))
        assert pipeline.source.num_frames == len(frames)
        for k in (0, len(frames) - 1):
            data = pipeline.compute(k)
            n_c = frames[k].positions.shape[0]
            if name == "tissue":
                n_v = frames[k].vertices.shape[0]
                assert data.particles.count == n_v + n_c
                assert data.particles.bonds.count == 3 * n_c
                topo = np.sort(np.asarray(data.particles.bonds.topology), axis=1)
                assert {tuple(e) for e in topo.tolist()} == {
                    tuple(e) for e in cell_edges(frames[k].cells).tolist()}
            else:
                assert data.particles.count == n_c
            assert data.cell.is2D


def test_flush_truncate_and_errors(tmp_path, disk_run):
    scene, reference, frames = disk_run
    w = GSDWriter(tmp_path, Periodic(1), scene=scene.to_dict(), reference=reference)
    assert not w.flush(0) and not (tmp_path / "trajectory.gsd").exists()
    w.write(frames[0])
    assert w.flush(0)
    commits = json.loads((tmp_path / COMMITS_NAME).read_text())["segments"]
    assert commits == [{"segment": 0, "frames": 1,
                        "bytes": (tmp_path / "trajectory.gsd").stat().st_size}]
    bad = dataclasses.replace(frames[1], positions=frames[1].positions[:10],
                              angles=frames[1].angles[:10])
    with pytest.raises(ValueError, match="the run started with"):
        w.write(bad)
    with pytest.raises(ValueError, match="reference must be"):
        GSDWriter(tmp_path, Periodic(1), scene={}, reference=np.zeros(3))
    w.truncate(0)
    assert not (tmp_path / "trajectory.gsd").exists() and not (tmp_path / COMMITS_NAME).exists()
    assert not list(tmp_path.glob(".*tmp"))


def test_resume_after_a_torn_flush_is_byte_identical(tmp_path, tissue_run):
    scene, reference, frames = tissue_run
    kwargs = dict(scene=scene.to_dict(), reference=reference)
    # uninterrupted: four segments of (2, 1, 2, 1) frames
    sizes = [2, 1, 2, 1]
    bounds = np.cumsum([0] + sizes)
    ref_dir = tmp_path / "ref"
    ref = GSDWriter(ref_dir, Periodic(1), **kwargs)
    after = {}
    for s in range(4):
        for f in frames[bounds[s]:bounds[s + 1]]:
            ref.write(f)
        ref.flush(s)
        after[s + 1] = (ref_dir / "trajectory.gsd").read_bytes()
    # interrupted: segments 0, 1 committed (checkpoint says 2), segment 2 flushed but not
    # checkpointed, then a kill inside a session: data of a frame written, part indexed
    run = tmp_path / "run"
    w = GSDWriter(run, Periodic(1), **kwargs)
    for s in range(3):
        for f in frames[bounds[s]:bounds[s + 1]]:
            w.write(f)
        w.flush(s)
    with gsd_fl.open(str(run / "trajectory.gsd"), "r+") as f:
        f.write_chunk("particles/position", np.zeros((10, 3), np.float32))
        f.end_frame()  # a frame with one chunk: what a torn index leaves
        f.flush()
        f.write_chunk("particles/position", np.ones((10, 3), np.float32))
        f.flush()  # data written, never indexed
    # the torn file is still a valid GSD file, and the reader stops before the torn frame
    with gsd_hoomd.open(run / "trajectory.gsd") as t:
        assert len(t) == 6
    assert read_gsd(run / "trajectory.gsd")["step"].shape == (5,)
    # resume: a new writer (a new process) truncates to the checkpoint's 2 segments
    w2 = GSDWriter(run, Periodic(1), **kwargs)
    w2.truncate(2)
    assert (run / "trajectory.gsd").read_bytes() == after[2]
    for s in (2, 3):
        for f in frames[bounds[s]:bounds[s + 1]]:
            w2.write(f)
        w2.flush(s)
    assert (run / "trajectory.gsd").read_bytes() == after[4]
    # truncating to what is there already touches nothing
    mtime = (run / "trajectory.gsd").stat().st_mtime_ns
    GSDWriter(run, Periodic(1), **kwargs).truncate(4)
    assert (run / "trajectory.gsd").stat().st_mtime_ns == mtime
    # truncating to fewer segments rebuilds the shorter file
    GSDWriter(run, Periodic(1), **kwargs).truncate(3)
    assert (run / "trajectory.gsd").read_bytes() == after[3]
    # without its commit record the committed frames are unknown: a clear error
    (run / COMMITS_NAME).unlink()
    with pytest.raises(openactive.SimulationError, match="trajectory.gsd.json"):
        GSDWriter(run, Periodic(1), **kwargs).truncate(3)


_KILL_SCRIPT = r"""
import sys, numpy as np
from openactive.frame import Frame
from openactive.trigger import Periodic
from openactive.writers.gsd import GSDWriter
n, box = 5000, (75.0, 70.0)
def frame(t):
    rng = np.random.default_rng(t)
    return Frame(rng.uniform(-300, 300, (n, 2)), rng.uniform(-9, 9, n), None, box, 0.1 * t, t)
w = GSDWriter(sys.argv[1], Periodic(1), scene={"model": "abp", "D": 2.0},
              reference=np.zeros((n, 2)))
start = int(sys.argv[2])
w.truncate(start)
for s in range(start, 2000):
    for t in range(3 * s, 3 * s + 3):
        w.write(frame(t))
    w.flush(s)
    print(s, flush=True)
"""


def test_kill_9_leaves_a_valid_file_and_resume_is_byte_identical(tmp_path):
    script = tmp_path / "writer.py"
    script.write_text(_KILL_SCRIPT)
    env = dict(os.environ, PYTHONPATH=str(Path(openactive.__file__).parents[1]))
    run = tmp_path / "run"
    committed = 0
    for delay in (0.05, 0.3, 0.6):  # after the writer's first flush of each start
        proc = subprocess.Popen([sys.executable, str(script), str(run), str(committed)],
                                stdout=subprocess.PIPE, env=env, text=True)
        first = proc.stdout.readline()  # blocks until a segment is flushed (imports done)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        out, _ = proc.communicate()
        done = [int(s) for s in (first + out).split()]
        path = run / "trajectory.gsd"
        if not path.exists():
            assert not done and committed == 0
            continue
        # valid at the kill: gsd opens it; every flushed segment's frames are there
        with gsd_hoomd.open(path) as t:
            n_frames = len(t)
        data = read_gsd(path)
        last = done[-1] if done else committed - 1
        assert n_frames >= 3 * (last + 1) and data["step"].shape[0] >= 3 * (last + 1)
        np.testing.assert_array_equal(data["step"][:3 * (last + 1)], np.arange(3 * (last + 1)))
        committed = last + 1  # as if the checkpoint had followed the last flush
    assert committed >= 2, "the writer must have committed segments before the kills"
    # finish the interrupted run, and an uninterrupted one, to the same number of segments
    for directory, start in ((run, committed), (tmp_path / "clean", 0)):
        stop = committed + 1
        script2 = _KILL_SCRIPT.replace("range(start, 2000)", f"range(start, {stop})")
        subprocess.run([sys.executable, "-c", script2, str(directory), str(start)],
                       check=True, env=env, stdout=subprocess.DEVNULL)
    assert (run / "trajectory.gsd").read_bytes() == \
        (tmp_path / "clean" / "trajectory.gsd").read_bytes()
    shutil.rmtree(tmp_path / "clean")


def test_docstring_examples():
    import doctest

    import openactive.writers.gsd as module

    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_run_writes_gsd_and_resume_is_byte_identical(tmp_path):
    keys = dict(model="pabp", n_x=6, n_y=6, f=0.2, seed=5, steps=120, output_every=10,
                checkpoint_every=40)
    with openactive.Simulation(openactive.Scene(**keys), output=tmp_path / "a") as sim:
        sim.run()
    npz = openactive.Trajectory.open(tmp_path / "a")
    data = read_gsd(tmp_path / "a" / "trajectory.gsd")
    np.testing.assert_array_equal(data["step"], npz.steps)
    np.testing.assert_allclose(data["positions"], npz.positions, atol=_float32_tol(npz.box))
    # stopped and resumed, the GSD file is byte for byte the uninterrupted run's
    with openactive.Simulation(openactive.Scene(**keys), output=tmp_path / "b") as sim:
        sim.run(50)
    with openactive.Simulation.resume(tmp_path / "b") as sim:
        sim.run()
    assert (tmp_path / "b" / "trajectory.gsd").read_bytes() == \
        (tmp_path / "a" / "trajectory.gsd").read_bytes()
    # a run that keeps only its GSD trajectory opens the same
    with openactive.Simulation(openactive.Scene(**keys, formats=["gsd"]),
                               output=tmp_path / "c") as sim:
        sim.run()
    assert not (tmp_path / "c" / "frames").exists()
    gsd_only = openactive.Trajectory.open(tmp_path / "c")
    np.testing.assert_array_equal(gsd_only.steps, npz.steps)
    np.testing.assert_allclose(gsd_only.positions, npz.positions, atol=_float32_tol(npz.box))
