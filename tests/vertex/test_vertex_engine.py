"""VertexEngine: reproducibility, exact checkpoint/resume, centroid tracking, errors."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.crystal import triangular_lattice
from openactive.errors import SimulationError
from openactive.vertex.engine import VertexEngine
from openactive.vertex.mesh import lattice_spacing

HOT = dict(model="jtvm", n_x=6, n_y=6, f=0.3, tau=5.0, dt=0.01)  # many T1s


def assert_same_state(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if a[key].dtype.kind in "US":
            assert str(a[key]) == str(b[key]), key
        else:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_initial_state_is_the_lattice():
    eng = VertexEngine(model="jtvm", n_x=5, n_y=4, f=0.02, tau=5.0, dt=0.01, A0=2.0)
    r0, box = triangular_lattice(5, 4, lattice_spacing(2.0))
    assert eng.box == pytest.approx(box, rel=1e-15)
    np.testing.assert_allclose(eng.centroids(), r0, atol=1e-13)
    np.testing.assert_array_equal(eng.reference(), eng.centroids())
    assert (eng.n_cells, eng.n_vertices, eng.time, eng.step_count, eng.t1_count) == (
        20, 40, 0.0, 0, 0)
    assert eng.vertices().shape == (40, 2)
    P_hex = 2.0 * np.sqrt(2.0 * np.sqrt(3.0)) * np.sqrt(2.0)  # regular hexagon of area 2
    assert eng.energy() == pytest.approx(20 * 0.5 * (P_hex - 3.72 * np.sqrt(2.0)) ** 2,
                                         rel=1e-9)


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_same_seed_same_trajectory(model):
    kw = dict(HOT, model=model, seed=3)
    a, b, c = VertexEngine(**kw), VertexEngine(**kw), VertexEngine(**dict(kw, seed=4))
    for eng in (a, b, c):
        eng.step(3000)
    assert a.t1_count > 0
    assert_same_state(a.checkpoint(), b.checkpoint())
    assert not np.array_equal(a.vertices(), c.vertices())


@pytest.mark.parametrize("model, integrator", [("jtvm", "euler"), ("jtvm", "heun"),
                                               ("spvm", "euler")])
def test_checkpoint_resume_is_exact(model, integrator, tmp_path):
    kw = dict(HOT, model=model, integrator=integrator, seed=5,
              f=0.3 if model == "jtvm" else 0.6)
    whole = VertexEngine(**kw)
    whole.step(4000)
    first = VertexEngine(**kw)
    first.step(1234)
    np.savez(tmp_path / "checkpoint.npz", **first.checkpoint())
    with np.load(tmp_path / "checkpoint.npz") as data:
        state = {key: data[key] for key in data.files}
    resumed = VertexEngine(**kw)
    resumed.restore(state)
    assert resumed.step_count == 1234 and resumed.t1_count == first.t1_count
    resumed.step(4000 - 1234)
    assert whole.t1_count > 0
    assert_same_state(whole.checkpoint(), resumed.checkpoint())
    np.testing.assert_array_equal(whole.centroids(), resumed.centroids())


def test_splitting_a_run_changes_nothing():
    a, b = VertexEngine(**HOT, seed=6), VertexEngine(**HOT, seed=6)
    a.step(3000)
    for n in (1, 999, 7, 1993):
        b.step(n)
    assert a.t1_count > 0
    assert_same_state(a.checkpoint(), b.checkpoint())


def test_parallel_kernels_give_identical_results():
    kw = dict(HOT, n_x=32, n_y=32, f=0.4, seed=7)  # 8 vertex chunks
    a = VertexEngine(**kw, parallel=False)
    b = VertexEngine(**kw, parallel=True)
    a.step(100)
    b.step(100)
    assert a.t1_count > 0
    assert_same_state(a.checkpoint(), b.checkpoint())


def test_centroids_are_unwrapped():
    eng = VertexEngine(model="jtvm", n_x=4, n_y=4, f=0.0, tau=5.0, dt=0.01)
    shift = np.array([0.37, -0.21])
    for _ in range(30):  # 11 x Lx / 0.37 ... far beyond the box
        eng.set_vertices(eng.vertices() + shift)
    np.testing.assert_allclose(eng.centroids() - eng.reference(),
                               np.broadcast_to(30 * shift, (eng.n_cells, 2)), atol=1e-11)


def test_centroids_track_a_drifting_tissue():
    # particle-wise forces without mean removal: the tissue drifts; unwrapped centroids follow
    eng = VertexEngine(model="spvm", n_x=6, n_y=6, f=0.2, tau=50.0, dt=0.01, seed=1,
                       remove_mean_force=False)
    r0 = eng.vertices()
    L = np.asarray(eng.box)
    drift = np.zeros(2)
    prev = r0
    for _ in range(100):
        eng.step(100)
        d = eng.vertices() - prev
        drift += (d - L * np.round(d / L)).mean(0)
        prev = eng.vertices()
    u = eng.centroids() - eng.reference()
    assert np.linalg.norm(drift) > 0.5
    # the mean centroid displacement follows the vertex drift (cells deform a little)
    np.testing.assert_allclose(u.mean(0), drift, atol=0.05)


def test_forces_and_energy_surface():
    eng = VertexEngine(**HOT, seed=8)
    eng.step(200)
    F, lam = eng.interaction_forces(), eng.active_forces()
    assert F.shape == lam.shape == (eng.n_vertices, 2)
    assert np.isfinite(eng.energy()) and eng.energy() > 0
    assert abs(lam.sum(0)).max() < 1e-12
    c = eng.metadata()
    assert c["tension_variance"] == pytest.approx(0.09)
    assert c["model"] == "jtvm" and c["t1_threshold"] == 0.02
    assert "VertexEngine(model='jtvm'" in repr(eng)


def test_study_conventions_are_recorded():
    eng = VertexEngine(model="spvm", n_x=4, n_y=4, f=0.02, tau=5.0, dt=0.01, D_r=0.2)
    assert eng.metadata()["D_r_convention"].startswith("study")
    eng = VertexEngine(model="spvm", n_x=4, n_y=4, f=0.02, tau=5.0, dt=0.01)
    assert eng.metadata()["D_r"] == pytest.approx(0.1)
    assert eng.metadata()["D_r_convention"].startswith("default")


GOOD = dict(model="jtvm", n_x=4, n_y=4, f=0.1, tau=5.0, dt=0.01)


@pytest.mark.parametrize("key, value", [
    ("model", "vm"), ("n_x", 2), ("n_x", 4.0), ("n_y", 5), ("n_y", 2), ("f", -0.1),
    ("f", float("nan")), ("tau", 0.0), ("dt", -1e-3), ("dt", float("inf")), ("s0", 0.0),
    ("k", -1.0), ("A0", 0.0), ("zeta", 0.0), ("t1_threshold", 0.0),
    ("t1_length", 0.01), ("t1_length", 1.5), ("D_r", -0.1), ("integrator", "rk4"),
    ("remove_mean_force", "yes"), ("seed", -1), ("seed", 1.5), ("f", "0.1"),
    ("parallel", 1),
])
def test_bad_arguments(key, value):
    with pytest.raises(ValueError, match=key):
        VertexEngine(**dict(GOOD, **{key: value}))


def test_bad_step_and_vertices():
    eng = VertexEngine(**GOOD)
    for n in (-1, 1.5, True):
        with pytest.raises(ValueError, match="n must be"):
            eng.step(n)
    with pytest.raises(ValueError, match="shape"):
        eng.set_vertices(np.zeros((3, 2)))
    bad = eng.vertices()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        eng.set_vertices(bad)
    flipped = eng.vertices()
    a, b = eng.mesh.cell_vertices[3, 1], eng.mesh.cell_vertices[3, 2]
    flipped[[a, b]] = flipped[[b, a]]
    before = eng.vertices()
    with pytest.raises(ValueError, match="invalid vertex mesh"):
        eng.set_vertices(flipped)
    np.testing.assert_array_equal(eng.vertices(), before)  # unchanged


def test_invalid_mesh_is_reported_and_rolled_back():
    eng = VertexEngine(**GOOD)
    eng.step(10)
    good = eng.checkpoint()
    flipped = eng.vertices()
    a, b = eng.mesh.cell_vertices[3, 1], eng.mesh.cell_vertices[3, 2]
    flipped[[a, b]] = flipped[[b, a]]
    eng.set_vertices(flipped, check=False)
    with pytest.raises(SimulationError, match="self-intersecting"):
        eng.check()
    with pytest.raises(SimulationError, match="reset to step 10"):
        eng.step(5)
    assert eng.step_count == 10
    np.testing.assert_array_equal(eng.vertices(), flipped)  # the state before the call
    eng.restore(good)
    eng.step(5)
    assert eng.step_count == 15


def test_blow_up_is_reported_and_rolled_back():
    eng = VertexEngine(model="jtvm", n_x=4, n_y=4, f=0.0, tau=5.0, dt=2.0)  # unstable dt
    rng = np.random.default_rng(0)
    eng.set_vertices(eng.vertices() + 0.05 * rng.standard_normal((eng.n_vertices, 2)))
    before = eng.checkpoint()
    with pytest.raises(SimulationError, match="invalid vertex mesh at step"):
        eng.step(200)
    assert_same_state(eng.checkpoint(), before)


def test_restore_errors_say_what_does_not_match():
    eng = VertexEngine(**GOOD)
    state = eng.checkpoint()
    before = eng.checkpoint()
    with pytest.raises(SimulationError, match="not a vertex-model checkpoint.*tension"):
        eng.restore({k: v for k, v in state.items() if k != "tension"})
    with pytest.raises(SimulationError, match="not a vertex-model checkpoint"):
        eng.restore({"openmm_checkpoint": np.zeros(3, np.uint8), "reference": state["reference"],
                     "platform": np.array("CPU")})  # a disk engine's checkpoint
    spvm = VertexEngine(**dict(GOOD, model="spvm")).checkpoint()
    with pytest.raises(SimulationError, match="model 'spvm'; this engine runs 'jtvm'"):
        eng.restore(spvm)
    bigger = VertexEngine(**dict(GOOD, n_x=6)).checkpoint()
    with pytest.raises(SimulationError, match="6 x 4 cells; this engine has 4 x 4"):
        eng.restore(bigger)
    other = VertexEngine(**dict(GOOD, f=0.2)).checkpoint()
    with pytest.raises(SimulationError, match="other parameters.*'f': \\(0.2, 0.1\\)"):
        eng.restore(other)
    broken = dict(state, vertex_neighbours=np.zeros_like(state["vertex_neighbours"]))
    with pytest.raises(SimulationError, match="invalid vertex mesh"):
        eng.restore(broken)
    with pytest.raises(SimulationError, match="tension must have shape"):
        eng.restore(dict(state, tension=np.zeros(3)))
    with pytest.raises(SimulationError, match="rng_state"):
        eng.restore(dict(state, rng_state=np.array('{"bit_generator": "MT19937"}')))
    assert_same_state(eng.checkpoint(), before)  # every refusal left the engine unchanged


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_drawing_ahead_changes_nothing(model, monkeypatch):
    """Normals drawn block by block on the helper thread while the kernel runs are the draws of
    one synchronous block: same stream, same order, bit-identical state."""
    from openactive.vertex import _normals

    kw = dict(HOT, model=model, seed=11)
    ahead = VertexEngine(**kw)
    monkeypatch.setattr(_normals, "_NOISE_BLOCK", 72)  # one step per block: 500 blocks
    ahead.step(500)
    monkeypatch.setattr(_normals, "_NOISE_BLOCK", 1 << 22)
    monkeypatch.setattr(_normals, "_MIN_BLOCKS", 1)  # one block, nothing drawn ahead
    whole = VertexEngine(**kw)
    whole.step(500)
    assert whole.t1_count > 0
    assert_same_state(ahead.checkpoint(), whole.checkpoint())
