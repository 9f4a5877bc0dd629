"""VertexParameters (openactive/vertex/parameters.py): checks, the D_r convention, the kernels'
parameter vectors against the formulas of science §2, and the engine's use of them."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from openactive.vertex import VertexEngine, VertexParameters, _kernel_vectors

BASE = dict(model="spvm", n_x=4, n_y=4, f=0.1, tau=5.0, dt=0.01)


def test_values_are_checked_and_plain():
    p = VertexParameters(**dict(BASE, n_x=np.int64(5), f=np.float32(0.25)))
    assert type(p.n_x) is int and p.n_x == 5
    assert type(p.f) is float and p.f == 0.25
    assert p.D_r == 1 / (2 * 5.0)  # None -> the default 1/(2 tau) (science §1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.f = 0.3
    with pytest.raises(ValueError, match=r"VertexEngine: n_y = 5 must be even"):
        VertexParameters(**dict(BASE, n_y=5))
    with pytest.raises(ValueError, match=r"VertexEngine: t1_length = 0.01 is out of range; "
                                         r"allowed: 0.02 < t1_length < 1.0"):
        VertexParameters(**dict(BASE, t1_length=0.01))
    with pytest.raises(ValueError, match=r"VertexEngine: D_r = -1.0 is out of range"):
        VertexParameters(**dict(BASE, D_r=-1.0))
    with pytest.raises(ValueError, match=r"VertexEngine: integrator = 'rk4' is not allowed"):
        VertexParameters(**dict(BASE, integrator="rk4"))


@pytest.mark.parametrize("D_r, convention", [(None, "default: D_r = 1/(2 tau)"),
                                              (0.1, "default: D_r = 1/(2 tau)"),
                                              (0.2, "study: D_r = 1/tau"), (0.3, "custom"),
                                              (0.0, "custom")])
def test_D_r_convention(D_r, convention):
    assert VertexParameters(**dict(BASE, D_r=D_r)).D_r_convention == convention


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_kernel_vectors_follow_the_formulas(model):
    """fpar/ipar entries against science §2: area modulus k/A0, P0 = s0 sqrt(A0), dt/zeta, the exact
    OU step (e^{-dt/tau}, f sqrt(1 - e^{-2 dt/tau})) and the angle kick sqrt(2 D_r dt)."""
    p = VertexParameters(model=model, n_x=5, n_y=6, f=0.3, tau=4.0, dt=0.02, s0=3.6, k=2.0,
                         A0=1.5, zeta=0.5, t1_threshold=0.03, t1_length=0.04, D_r=0.7,
                         integrator="heun", remove_mean_force=False, seed=4)
    fpar, ipar = p.kernel_vectors((7.0, 8.0))
    expect = {
        _kernel_vectors.F_LX: 7.0, _kernel_vectors.F_LY: 8.0, _kernel_vectors.F_KA: 2.0 / 1.5,
        _kernel_vectors.F_A0: 1.5, _kernel_vectors.F_KP: 2.0,
        _kernel_vectors.F_P0: 3.6 * math.sqrt(1.5), _kernel_vectors.F_DTZ: 0.02 / 0.5,
        _kernel_vectors.F_F: 0.3, _kernel_vectors.F_OU_DECAY: math.exp(-0.02 / 4.0),
        _kernel_vectors.F_OU_KICK: 0.3 * math.sqrt(1 - math.exp(-0.04 / 4.0)),
        _kernel_vectors.F_ANGLE_KICK: math.sqrt(2 * 0.7 * 0.02), _kernel_vectors.F_T1_THR: 0.03,
        _kernel_vectors.F_T1_LEN: 0.04,
    }
    n_fpar = _kernel_vectors.N_FPAR
    assert fpar.shape == (n_fpar,) and set(expect) == set(range(n_fpar))
    for index, value in expect.items():
        assert fpar[index] == pytest.approx(value, rel=1e-14), index
    assert ipar.tolist() == [_kernel_vectors.MODELS[model], _kernel_vectors.HEUN, 0]


def test_engine_holds_its_parameters():
    eng = VertexEngine(**dict(BASE, D_r=0.2, seed=7))
    p = VertexParameters(**dict(BASE, D_r=0.2, seed=7))
    assert eng.parameters == p
    assert eng.metadata() == p.metadata()
    assert eng.metadata()["D_r_convention"] == "study: D_r = 1/tau"
    assert json.loads(str(eng.checkpoint()["parameters"])) == p.as_dict()
    assert list(p.as_dict()) == [field.name for field in dataclasses.fields(p)]
