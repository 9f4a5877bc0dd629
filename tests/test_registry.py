"""The model families: each model has one family, whose knowledge agrees with what the engines
and the theory do (keys, routes, stability, linear response, throughput, length scale)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import openactive
from openactive import registry, stability, theory

SCENES = {
    "abp": dict(model="abp", n_x=8, n_y=8, f=0.03, tau=10.0, force_prefactor=0.5, D_r=0.2),
    "pabp": dict(model="pabp", n_x=8, n_y=8, f=0.04, phi=1.05, dprime_ratio=1.4),
    "jtvm": dict(model="jtvm", n_x=6, n_y=6, f=1e-4, s0=3.7, tau=4.0),
    "spvm": dict(model="spvm", n_x=6, n_y=6, f=1e-4, D_r=0.3, force_prefactor=2.0),
    "lattice": dict(model="lattice", n_x=8, n_y=8),
}


def test_every_model_has_one_family_and_the_default_model_is_pabp() -> None:
    names = registry.models()
    assert sorted(names) == sorted(SCENES) and len(set(names)) == len(names)
    assert registry.model_key().default == "pabp" == openactive.Scene().model
    for name in names:
        assert sum(name in fam.models for fam in registry.families()) == 1
        assert set(registry.family(name).keys) >= {name}
    with pytest.raises(ValueError, match="model must be one of"):
        registry.family("avm")


@pytest.mark.parametrize("model", sorted(SCENES))
def test_a_family_states_a_throughput_for_each_of_its_models(model: str) -> None:
    rate = registry.family(model).throughput[model]
    assert 1e5 < rate < 1e9
    assert registry.estimated_seconds(model, 2 * rate) == pytest.approx(2.0)


def test_the_disk_linear_response_of_a_scene_is_the_one_built_by_hand() -> None:
    """Every convention reaches the theory: applied f, D_r, D'/D, phi, bond stiffness 2 c k."""
    for model in ("abp", "pabp"):
        scene = openactive.Scene(**SCENES[model])
        got = registry.family(model).linear_response(scene)
        want = theory.DiskLinearResponse(
            8, 8, scene.f, scene.tau, model, scene.phi, scene.force_prefactor, scene.D_r_value,
            k=2 * scene.pair_energy * scene.k, D=scene.D,
            D_prime=scene.dprime_ratio * scene.D if model == "pabp" else 1.5 * scene.D)
        np.testing.assert_allclose(got.u_q2, want.u_q2, rtol=1e-13, atol=0)
        # the same from a run's stored scene (what analysis reads)
        again = registry.family(model).linear_response(scene.resolved())
        assert again.u2 == pytest.approx(got.u2, rel=1e-14)


def test_the_vertex_linear_response_of_a_scene_uses_the_applied_force_and_its_D_r() -> None:
    for model in ("jtvm", "spvm"):
        scene = openactive.Scene(**SCENES[model])
        got = registry.family(model).linear_response(scene)
        D_r = scene.D_r_value if model == "spvm" else None
        want = theory.VertexLinearResponse(6, 6, scene.force_prefactor * scene.f, scene.tau,
                                           model, scene.s0, D_r)
        np.testing.assert_allclose(got.u_q2, want.u_q2, rtol=1e-13, atol=0)
    assert registry.family("lattice").linear_response(openactive.Scene(model="lattice")) is None


def test_stability_bound_of_a_scene_is_the_family_stiffness_bound() -> None:
    """The bound read from a Scene is the one of its stiffness keys, and changes with them."""
    scene = openactive.Scene(**SCENES["pabp"])
    assert stability.scene_max_stable_dt(scene) == pytest.approx(
        stability.max_stable_dt("pabp", n_x=8, n_y=8, phi=1.05), rel=1e-14)
    # 2 / (6 k - 2 k (D - a) / a): the denser crystal's pre-stress lowers lambda_max
    assert stability.scene_max_stable_dt(scene) > 1.005 * stability.max_stable_dt("pabp")
    tissue = openactive.Scene(**SCENES["jtvm"])
    assert stability.scene_max_stable_dt(tissue) == pytest.approx(
        stability.max_stable_dt("jtvm", n_x=6, n_y=6, s0=3.7), rel=1e-14)
    assert math.isinf(stability.scene_max_stable_dt(openactive.Scene(**SCENES["lattice"])))


def test_length_scale_sets_the_k_of_F_s() -> None:
    """F_s is measured at 2 pi / D for disks, 2 pi / sqrt(A0) for tissues, 2 pi / a for the
    lattice (science §4)."""
    box = (12.0, 10.0)
    assert registry.family("pabp").length_scale({"D": 3.0}, box, 6) == 3.0
    assert registry.family("abp").length_scale({}, box, 6) == 2.0
    assert registry.family("jtvm").length_scale({"A0": 4.0}, box, 6) == 2.0
    assert registry.family("lattice").length_scale({}, box, 6) == 2.0


def test_cross_checks_are_the_family_s() -> None:
    with pytest.raises(openactive.SceneError, match="t1_length"):
        openactive.Scene(model="spvm", t1_threshold=0.05, t1_length=0.04)
    with pytest.raises(openactive.SceneError, match="route"):
        openactive.Scene(model="abp", route="numba", platform="Reference")
