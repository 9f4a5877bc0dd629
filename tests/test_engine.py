"""The engine contract: every registered engine satisfies ``Engine``, and the
contract's promises hold for each: exact checkpoint/restore, forces of the right shape that are
minus the gradient of the energy (finite differences), state setters that refuse what the
model does not have."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive import SimulationError, engine
from openactive.simulation import make_engine

SCENES = {
    "abp": dict(model="abp", n_x=8, n_y=8, f=0.05),
    "pabp": dict(model="pabp", n_x=8, n_y=8, f=0.1),
    "jtvm": dict(model="jtvm", n_x=6, n_y=6, f=0.02),
    "spvm": dict(model="spvm", n_x=6, n_y=6, f=0.02),
    "lattice": dict(model="lattice", n_x=8, n_y=8, noise="stress", sigma=0.1),
}


def test_every_model_has_an_engine_and_every_engine_a_scene() -> None:
    assert sorted(engine.models()) == sorted(SCENES) == sorted(openactive.registry.models())
    with pytest.raises(ValueError, match="has no engine; known"):
        engine.engine_class("vm")
    with pytest.raises(ValueError, match="route 'fused' has no engine"):
        engine.engine_class("jtvm", "fused")


ROUTE_CLASSES = {"numba": "NumbaDiskEngine", "fused": "FusedDiskEngine",
                 "kernel": "KernelDiskEngine"}


@pytest.mark.parametrize("route", sorted(ROUTE_CLASSES))
@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_each_disk_route_is_one_engine_class_resolved_once(model: str, route: str) -> None:
    """(model, route) -> class, as OpenMM resolves a Platform: the scene's route picks the
    class, and the class is that route's alone."""
    cls = engine.engine_class(model, route)
    assert cls.__name__ == ROUTE_CLASSES[route] and cls.route == route
    scene = openactive.Scene(model=model, n_x=8, n_y=8, route=route)
    assert engine.engine_key(scene) == (model, route)
    assert type(make_engine(scene)) is cls


def test_the_auto_route_follows_the_platform() -> None:
    key = engine.engine_key
    assert key(openactive.Scene(model="pabp")) == ("pabp", "numba")
    assert key(openactive.Scene(model="abp", platform="Reference")) == ("abp", "fused")
    assert key(openactive.Scene(model="pabp", platform="CPU", precision="mixed")) == (
        "pabp", "fused")
    for gpu in ("CUDA", "OpenCL", "HIP"):
        assert key(openactive.Scene(model="pabp", platform=gpu)) == ("pabp", "kernel")
    assert key(openactive.Scene(model="jtvm", n_x=6, n_y=6)) == ("jtvm", None)


def test_no_disk_engine_branches_on_its_route() -> None:
    """One class per route: no engine module asks which route it is on."""
    from pathlib import Path

    particles = Path(openactive.__file__).parent / "particles"
    for path in [particles / "numba_engine.py", particles / "_disk_engine.py",
                 *sorted((particles / "openmm").glob("*.py"))]:
        text = path.read_text()
        for needle in ('route == "', "route != \"", "_fused is not None", "_fused is None"):
            assert needle not in text, f"{path.name} branches on its route: {needle}"


#: the disks' OpenMM route on the CPU (``SCENES`` runs them on the default, numba route)
FUSED = {f"{m}_fused": {**SCENES[m], "route": "fused"} for m in ("abp", "pabp")}


@pytest.mark.parametrize("model", sorted(SCENES) + sorted(FUSED))
def test_engine_satisfies_the_protocol_and_restores_exactly(model: str) -> None:
    keys = {**SCENES, **FUSED}[model]
    eng = make_engine(openactive.Scene(**keys, seed=2))
    assert isinstance(eng, engine.Engine)
    eng.run(30)
    frame = eng.state()
    assert frame.step_count == 30 and frame.positions.shape == eng.reference().shape
    saved = eng.checkpoint()
    eng.run(20)
    after = eng.state().positions
    other = make_engine(openactive.Scene(**keys, seed=2))  # fresh, at step 0
    other.restore(saved)
    assert other.step_count == 30
    other.run(20)
    np.testing.assert_array_equal(other.state().positions, after)
    forces = eng.forces()
    assert set(forces) == {"interaction", "active"}
    for value in forces.values():
        assert value.ndim == 2 and value.shape[1] == 2 and np.all(np.isfinite(value))
    assert isinstance(eng.metadata(), dict)
    eng.check()


@pytest.mark.parametrize("model", ["abp", "abp_fused", "lattice"])
def test_interaction_force_is_minus_the_energy_gradient(model: str) -> None:
    """Central differences of energy() against forces()["interaction"] (positions are the
    configuration of these models; the error of the difference is O(h^2))."""
    eng = make_engine(openactive.Scene(**{**SCENES, **FUSED}[model], seed=4))
    eng.run(50)
    pos = eng.state().positions
    force = eng.forces()["interaction"]
    h = 1e-6
    for i, c in [(0, 0), (5, 1), (17, 0), (40, 1)]:
        plus, minus = pos.copy(), pos.copy()
        plus[i, c] += h
        minus[i, c] -= h
        eng.set_state(positions=plus)
        e_plus = eng.energy()
        eng.set_state(positions=minus)
        e_minus = eng.energy()
        assert -(e_plus - e_minus) / (2 * h) == pytest.approx(force[i, c], rel=1e-5, abs=1e-8)
    eng.set_state(positions=pos)


def test_pair_wise_active_forces_sum_to_zero_and_particle_wise_do_not() -> None:
    """pABP and the lattice's link stresses are action-reaction: their total is 0 (science §1);
    ABP and lattice force noise are not."""
    totals = {}
    for name, keys in [("pabp", SCENES["pabp"]), ("abp", SCENES["abp"]),
                       ("stress", SCENES["lattice"]),
                       ("force", {**SCENES["lattice"], "noise": "force", "f": 0.1})]:
        eng = make_engine(openactive.Scene(**keys, seed=1))
        eng.run(10)
        active = eng.forces()["active"]
        totals[name] = np.abs(active.sum(axis=0)).max() / np.abs(active).max()
    assert totals["pabp"] < 1e-12 and totals["stress"] < 1e-12
    assert totals["abp"] > 1e-3 and totals["force"] > 1e-3


@pytest.mark.parametrize(("model", "field"), [("pabp", "vertices"), ("jtvm", "angles"),
                                              ("jtvm", "positions"), ("lattice", "angles")])
def test_set_state_refuses_what_the_model_does_not_have(model: str, field: str) -> None:
    eng = make_engine(openactive.Scene(**SCENES[model]))
    with pytest.raises(SimulationError, match=model):
        eng.set_state(**{field: np.zeros((eng.reference().shape[0], 2))})


def test_restore_refuses_another_models_checkpoint() -> None:
    disk = make_engine(openactive.Scene(**SCENES["pabp"]))
    for model in ("jtvm", "lattice"):
        with pytest.raises(SimulationError):
            make_engine(openactive.Scene(**SCENES[model])).restore(disk.checkpoint())
    with pytest.raises(SimulationError, match="N = "):
        make_engine(openactive.Scene(**{**SCENES["pabp"], "n_x": 10})).restore(
            disk.checkpoint())
