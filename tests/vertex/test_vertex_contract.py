"""VertexEngine against the engine contract of openactive/engine.py."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import openactive
from openactive.engine import Engine, engine_class
from openactive.errors import SceneError, SimulationError
from openactive.frame import Frame
from openactive.vertex import engine as vertex_engine
from openactive.vertex.engine import VertexEngine
from openactive.vertex.mesh import MAX_SIDES

KW = dict(model="jtvm", n_x=6, n_y=6, f=0.3, tau=5.0, dt=0.01, seed=2)


def test_registered_and_satisfies_the_protocol():
    assert engine_class("jtvm") is VertexEngine and engine_class("spvm") is VertexEngine
    eng = VertexEngine(**KW)
    assert isinstance(eng, Engine)
    for name in ("from_scene", "run", "state", "set_state", "reference", "forces", "energy",
                 "check", "checkpoint", "restore", "metadata"):
        assert callable(getattr(eng, name)), name


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_from_scene_translates_the_scene(model):
    scene = openactive.Scene(model=model, n_x=6, n_y=4, f=0.04, force_prefactor=0.5, tau=3.0,
                             dt=0.02, s0=3.8, k=1.5, A0=2.0, zeta=0.5, t1_threshold=0.03,
                             t1_length=0.04, integrator="heun", remove_mean_force=False,
                             seed=9)
    eng = VertexEngine.from_scene(scene)
    direct = VertexEngine(model=model, n_x=6, n_y=4, f=0.02, tau=3.0, dt=0.02, s0=3.8, k=1.5,
                          A0=2.0, zeta=0.5, t1_threshold=0.03, t1_length=0.04,
                          D_r=1.0 / 6.0, integrator="heun", remove_mean_force=False, seed=9)
    assert repr(eng) == repr(direct)
    assert eng.metadata() == direct.metadata()
    eng.run(50)
    direct.step(50)
    np.testing.assert_array_equal(eng.vertices(), direct.vertices())
    with pytest.raises(SceneError, match="n_y"):
        VertexEngine.from_scene(openactive.Scene(model=model, n_x=6, n_y=2))
    # a value that only the engine refuses is a SceneError too, naming the engine's range
    bad = SimpleNamespace(**{key: getattr(scene, key) for key in (
        "model", "n_x", "f", "force_prefactor", "tau", "dt", "s0", "k", "A0", "zeta",
        "t1_threshold", "t1_length", "D_r_value", "integrator", "remove_mean_force", "seed",
        "initial")},
        n_y=2)
    with pytest.raises(SceneError, match=f"rejected by the {model} engine: VertexEngine: n_y = 2 "
                                         "is out of range; allowed: 4 <= n_y"):
        VertexEngine.from_scene(bad)


def test_state_is_a_frame_of_centroids_vertices_and_cells():
    eng = VertexEngine(**KW)
    eng.run(300)
    assert eng.t1_count > 0
    s = eng.state()
    assert isinstance(s, Frame)
    np.testing.assert_array_equal(s.positions, eng.centroids())
    np.testing.assert_array_equal(s.vertices, eng.vertices())
    assert s.angles is None and s.box == eng.box
    assert (s.step_count, s.time) == (300, eng.time)
    assert s.cells.shape == (36, MAX_SIDES) and s.cells.dtype.kind == "i"
    sides = (s.cells >= 0).sum(1)
    np.testing.assert_array_equal(sides, eng.mesh.cell_sides)
    assert sorted(set(sides)) != [6]  # T1s changed some cells
    for i in range(36):  # padded with -1 after the cell's vertices
        assert np.all(s.cells[i, sides[i]:] == -1) and np.all(s.cells[i, :sides[i]] >= 0)
    # the Frame is a snapshot: later steps do not change it
    cells = s.cells.copy()
    eng.run(300)
    np.testing.assert_array_equal(s.cells, cells)


def test_set_state_sets_vertices_only():
    eng = VertexEngine(**dict(KW, f=0.0))
    moved = eng.vertices() + np.array([0.1, -0.05])
    eng.set_state(vertices=moved)
    np.testing.assert_allclose(eng.vertices(), np.mod(moved, eng.box), atol=1e-13)
    np.testing.assert_allclose(eng.centroids() - eng.reference(),
                               np.broadcast_to([0.1, -0.05], (36, 2)), atol=1e-12)
    with pytest.raises(SimulationError, match="jtvm model has no settable positions"):
        eng.set_state(positions=eng.centroids())
    spvm = VertexEngine(**dict(KW, model="spvm"))
    with pytest.raises(SimulationError, match="spvm model has no particle angles"):
        spvm.set_state(angles=np.zeros(36))


def test_forces_dict_and_checkpoint_round_trip():
    eng = VertexEngine(**KW)
    eng.run(100)
    F = eng.forces()
    assert sorted(F) == ["active", "interaction"]
    np.testing.assert_array_equal(F["interaction"], eng.interaction_forces())
    np.testing.assert_array_equal(F["active"], eng.active_forces())
    saved = eng.checkpoint()
    eng.run(200)
    later = eng.checkpoint()
    other = VertexEngine(**KW)
    other.restore(saved)
    other.run(200)
    for key, value in later.items():
        if value.dtype.kind not in "US":
            np.testing.assert_array_equal(other.checkpoint()[key], value, err_msg=key)


def test_argument_errors_name_the_field_and_the_range():
    with pytest.raises(ValueError, match=r"VertexEngine: dt = -0.1 is out of range; allowed: "
                                         r"0.0 < dt \(finite\)"):
        VertexEngine(**dict(KW, dt=-0.1))
    with pytest.raises(ValueError, match=r"VertexEngine: t1_length = 2.0 is out of range; "
                                         r"allowed: 0.02 < t1_length < 1.0"):
        VertexEngine(**dict(KW, t1_length=2.0))
    with pytest.raises(ValueError, match=r"VertexEngine: model = 'vm' is not allowed; choose "
                                         r"one of 'jtvm', 'spvm'"):
        VertexEngine(**dict(KW, model="vm"))
    with pytest.raises(ValueError, match=r"VertexEngine: n_y = 5 must be even"):
        VertexEngine(**dict(KW, n_y=5))


def test_automatic_kernel_choice_follows_the_crossover(monkeypatch):
    monkeypatch.setattr(vertex_engine, "PARALLEL_MIN_CELLS", {"jtvm": 40, "spvm": 40})
    monkeypatch.setattr(vertex_engine.numba, "get_num_threads", lambda: 2)
    assert not VertexEngine(**KW).parallel  # 36 cells
    assert VertexEngine(**dict(KW, n_x=8)).parallel  # 48 cells
    assert not VertexEngine(**dict(KW, n_x=8), parallel=False).parallel
    monkeypatch.setattr(vertex_engine.numba, "get_num_threads", lambda: 1)
    assert not VertexEngine(**dict(KW, n_x=8)).parallel
