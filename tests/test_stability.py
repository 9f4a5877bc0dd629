"""openactive.stability: the linear time-step bound of the explicit integrators against a closed
form and against the measured blow-up of short runs; the discrete-time stationary covariance
against an independent Lyapunov solution and against the continuous-time limit."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import openactive
from openactive import stability, theory
from openactive.crystal import lattice_spacing
from openactive.errors import SimulationError


def test_disk_bound_equals_the_nearest_neighbour_closed_form():
    """At phi = 1 only first neighbours overlap (sqrt(3) a = 3.30 > D = 2), and the Hessian
    peaks at the M point q = (0, 2 pi / (sqrt(3) a)) with lambda = 6 k_par + 2 k_perp,
    k_par = U'' = 2 c k, k_perp = U'(a)/a = -2 c k (D - a)/a (pre-stress)."""
    for phi, c, k in ((1.0, 0.5, 1.0), (1.1, 0.5, 2.0), (0.95, 1.0, 1.0)):
        a = lattice_spacing(phi, 2.0)
        k_par, k_perp = 2 * c * k, -2 * c * k * (2.0 - a) / a
        expected = 2.0 / (6 * k_par + 2 * k_perp)
        got = stability.max_stable_dt("pabp", phi=phi, pair_energy=c, k=k)
        assert got == pytest.approx(expected, rel=1e-12)
        assert stability.max_stable_dt("abp", phi=phi, pair_energy=c, k=k, zeta=3.0) == \
            pytest.approx(3 * expected, rel=1e-12)
    # a finite lattice has its own modes; an even n_y contains the M point
    assert stability.max_stable_dt("pabp", n_x=8, n_y=8) == \
        pytest.approx(stability.max_stable_dt("pabp"), rel=1e-12)
    # no contacts, no bound; the exact lattice engine has none either
    assert stability.max_stable_dt("pabp", phi=0.8) == math.inf
    assert stability.max_stable_dt("lattice") == math.inf


def test_both_schemes_share_the_bound_and_arguments_are_checked():
    x = np.array([1e-3, 1.0, 1.999, 2.001])
    for scheme in stability.SCHEMES:
        stable = np.abs(stability.amplification(x, scheme)) < 1
        assert stable.tolist() == [True, True, True, False]
        assert stability.max_stable_dt("jtvm", integrator=scheme) == \
            stability.max_stable_dt("jtvm")
    with pytest.raises(ValueError, match="integrator"):
        stability.max_stable_dt("pabp", integrator="rk4")
    with pytest.raises(ValueError, match="model"):
        stability.max_stable_dt("avm")
    with pytest.raises(ValueError, match="zeta"):
        stability.max_stable_dt("pabp", zeta=0.0)
    scene = openactive.Scene(model="spvm", n_x=6, n_y=6, integrator="heun")
    assert stability.scene_max_stable_dt(scene) == stability.max_stable_dt("spvm", n_x=6, n_y=6)


def _lyapunov_reference(Dq, C, nu, dt, scheme):
    """Independent route: the augmented AR(1) system z = (u, lambda) and scipy's discrete
    Lyapunov solver. lambda_{n+1} = rho lambda_n + sqrt(1 - rho^2) C^(1/2) xi_n."""
    n = Dq.shape[0]
    h = dt
    rho = math.exp(-nu * dt)
    S = scipy.linalg.sqrtm(C).real * math.sqrt(1 - rho * rho)
    eye = np.eye(n)
    if scheme == "euler":
        A, B0, B1 = eye - h * Dq, h * eye, 0 * eye
    else:
        A = eye - h * Dq + 0.5 * h * h * Dq @ Dq
        B0, B1 = 0.5 * h * (eye - h * Dq), 0.5 * h * eye
    M = np.block([[A, B0 + rho * B1], [np.zeros((n, n)), rho * eye]])
    W = np.vstack([B1 @ S, S])
    Z = scipy.linalg.solve_discrete_lyapunov(M, W @ W.T)
    return Z[:n, :n]


@pytest.mark.parametrize("scheme", stability.SCHEMES)
def test_discrete_covariance_matches_an_independent_lyapunov_solution(scheme):
    rng = np.random.default_rng(5)
    X = rng.normal(size=(3, 3))
    Dq = X @ X.T + 0.3 * np.eye(3)
    Y = rng.normal(size=(3, 3))
    C = Y @ Y.T
    dt_max = 2.0 / np.linalg.eigvalsh(Dq).max()
    for dt in (0.05 * dt_max, 0.5 * dt_max, 0.95 * dt_max):
        got = stability.discrete_covariance(Dq, C, 0.3, dt, scheme)
        assert np.allclose(got, _lyapunov_reference(Dq, C, 0.3, dt, scheme), rtol=1e-9,
                           atol=1e-12)
    with pytest.raises(ValueError, match="unstable"):
        stability.discrete_covariance(Dq, C, 0.3, 1.01 * dt_max, scheme)


def test_discrete_response_tends_to_the_continuous_one():
    """Euler's error is O(dt), Heun's O(dt^2), both towards theory.stationary_covariance."""
    resp = theory.DiskLinearResponse(8, 8, 0.01, 2.0, "pabp")
    err = {s: [stability.discrete_u2(resp, dt, s) / resp.u2 - 1 for dt in (1e-2, 5e-3)]
           for s in stability.SCHEMES}
    assert abs(err["euler"][0] / err["euler"][1] - 2.0) < 0.05
    assert abs(err["heun"][0] / err["heun"][1] - 4.0) < 0.2
    assert abs(err["euler"][1]) < 2e-3
    vresp = theory.VertexLinearResponse(4, 4, 1e-4, 5.0, "spvm")
    assert stability.discrete_u2(vresp, 1e-4, "euler") == pytest.approx(vresp.u2, rel=1e-4)


def _late_u2(scene: openactive.Scene, steps: int) -> float:
    """Mean <u^2> over the second half of a ``steps``-step run; ``inf`` on a non-finite state
    or on the engines' own blow-up errors (NaN, inverted cell)."""
    sim = openactive.Simulation(scene)
    ref = sim.state().positions
    values = []
    try:
        for _ in range(steps // 50):
            sim.run(50)
            u = sim.state().positions - ref
            u -= u.mean(axis=0)
            values.append(float(np.mean(np.sum(u * u, axis=1))))
    except (SimulationError, ZeroDivisionError, FloatingPointError):
        return math.inf
    late = values[len(values) // 2:]
    return float(np.mean(late)) if np.all(np.isfinite(late)) else math.inf


@pytest.mark.parametrize("model, f, n", [("pabp", 0.01, 8), ("abp", 0.01, 8),
                                         ("jtvm", 0.005, 6), ("spvm", 0.005, 6)])
@pytest.mark.parametrize("scheme", stability.SCHEMES)
def test_bound_predicts_the_failure_of_short_runs(model, f, n, scheme):
    """Measured (benchmarks/stability.py, docs/stability.md): the dt at which a run fails lies
    within 3 % of the bound. Above it the disks do not produce NaNs: the unstable zone-boundary
    mode grows until the bonds it stretches lose contact, and the crystal settles into a
    bounded period-2 oscillation with <u^2> ~ 30x the true value at 1.03 dt_max (40x at 1.1).
    So the failure criterion is <u^2> (second half of 2000 steps) more than 5x that of the same
    run at 0.9 dt_max (which is within 10 % of the exact value), or a blow-up error."""
    dt_max = stability.max_stable_dt(model, n_x=n, n_y=n)
    base = openactive.Scene(model=model, n_x=n, n_y=n, f=f, integrator=scheme, seed=3,
                            threads=1, output_every=50, checkpoint_every=50)
    stable = _late_u2(base.replace(dt=0.9 * dt_max), 2000)
    assert math.isfinite(stable)
    assert _late_u2(base.replace(dt=1.1 * dt_max, allow_unstable_dt=True), 2000) > 5 * stable


def test_the_scene_guard_refuses_a_dt_above_the_bound():
    """Simulation refuses dt >= max_stable_dt before any work, unless allow_unstable_dt."""
    from openactive.errors import SceneError

    dt_max = stability.max_stable_dt("pabp", n_x=8, n_y=8)
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, dt=1.05 * dt_max)
    with pytest.raises(SceneError, match="dt"):
        openactive.Simulation(scene)
    openactive.Simulation(scene.replace(allow_unstable_dt=True))
    openactive.Simulation(scene.replace(dt=0.95 * dt_max))
