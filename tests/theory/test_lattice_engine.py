"""LatticeEngine (openactive/lattice/engine.py): the exact mode-by-mode simulation of science §3.

Statistics: with ``start="stationary"`` and dt far beyond every relaxation time, successive
frames are independent exact samples, and each mode u_q is Gaussian. Then
``X_q = |u_q|^2 / (N s_q)`` (s_q = theory.lattice_spectrum) is chi^2_4/4 (mean 1, variance 1/2)
for a mode whose partner -q is a different grid point, and chi^2_2/2 (variance 1) for a
self-conjugate mode; the tolerances below are derived from these variances.
"""

import json

import numpy as np
import pytest

from openactive import crystal, theory
from openactive.crystal import triangular_lattice
from openactive.errors import SimulationError
from openactive.lattice import LatticeEngine
from openactive.lattice.exact_update import ou_driven_update, white_update

CASES = [
    ("stress", {"sigma": 0.8, "tau": 3.0}),
    ("stress", {"sigma": 0.8, "tau": 3.0, "gamma": 4.0}),
    ("force", {"f": 0.5, "tau": 3.0, "gamma": 1.0}),
    ("fdt", {"T1": 0.4, "T2": 1.0, "gamma": 2.0}),
    ("fdt", {"T2": 1.0, "gamma": 2.0}),
]


def test_stationary_spectrum_and_u2_match_theory():
    n_x = n_y = 16
    N, M = n_x * n_y, 40
    r0 = triangular_lattice(n_x, n_y, 1.0)[0]
    q = crystal.lattice_wavevectors(n_x, n_y, 1.0).reshape(-1, 2)
    F = np.exp(-1j * q @ (r0 - r0[0]).T)
    self_conj = np.all(np.isclose(F.imag, 0.0, atol=1e-9), axis=1)
    var_x = np.where(self_conj, 1.0, 0.5)[1:]
    weight = np.where(self_conj, 1.0, 0.5)[1:]  # each pair appears twice on the grid
    for seed, (noise, p) in enumerate(CASES):
        eng = LatticeEngine(
            n_x=n_x, n_y=n_y, noise=noise, dt=1e4, seed=seed, start="stationary", **p
        )
        s_q = theory.lattice_spectrum(q, 1.0, noise, **p)[1:]
        X = np.zeros((M, N - 1))
        u2 = np.zeros(M)
        for frame in range(M):
            u = eng.positions() - eng.reference()
            uq = F @ u
            X[frame] = np.sum(np.abs(uq[1:]) ** 2, axis=1) / (N * s_q)
            du = u - u.mean(0)
            u2[frame] = np.mean(np.sum(du**2, axis=1))
            eng.step()
        # global ratio: Var = 1 / (M (N - 1)) (module docstring), 4 sigma
        assert abs(X.mean() - 1.0) < 4.0 / np.sqrt(M * (N - 1)), (noise, p, X.mean())
        # per-mode chi-square over the independent modes: dof ~ N/2, 6 sigma band
        z2 = (X.mean(0) - 1.0) ** 2 / (var_x / M)
        chi2, dof = np.sum(weight * z2), np.sum(weight)
        assert abs(chi2 - dof) < 6 * np.sqrt(2 * dof), (noise, p, chi2, dof)
        # <u^2>(N): exact Gaussian variance of a snapshot estimate, 4 sigma
        exact = theory.lattice_u2(n_x, n_y, 1.0, noise, **p)
        sd = np.sqrt(theory.lattice_u2_variance(n_x, n_y, 1.0, noise, **p) / M)
        assert abs(u2.mean() - exact) < 4 * sd, (noise, p, u2.mean(), exact, sd)


@pytest.mark.parametrize("noise, p", [CASES[0], CASES[2], CASES[3]])
def test_transient_from_lattice_start(noise, p):
    """Many small steps from u = 0 reach the exact transient variance at t = n dt (so the
    one-step update composes correctly). Sum over modes of E|u_q|^2 with its Gaussian
    variance; 10 replicas, 4 sigma."""
    n_x = n_y = 16
    N, dt, n = n_x * n_y, 0.1, 15
    t = n * dt
    Q2 = theory.lattice_kernel(crystal.lattice_wavevectors(n_x, n_y, 1.0), 1.0).ravel()[1:]
    zeta_q = 1.0 + p.get("gamma", 0.0) * Q2
    rate = Q2 / zeta_q
    if noise == "fdt":
        D = (p.get("T1", 0.0) + p.get("T2", 0.0) * p["gamma"] * Q2) / zeta_q**2
        expect = 2 * D * white_update(rate, t)["q"]
    else:
        s2 = (p["sigma"] ** 2 * Q2 if noise == "stress" else p["f"] ** 2) / (2 * zeta_q**2)
        c = ou_driven_update(rate, 1 / p["tau"], t)
        expect = 2 * s2 * (c["phi"] ** 2 + c["qxx"])  # x(0) = 0, y(0) stationary
    total, R = 0.0, 10
    for seed in range(R):
        eng = LatticeEngine(n_x=n_x, n_y=n_y, noise=noise, dt=dt, seed=100 + seed, **p)
        eng.step(n)
        u = eng.displacements()
        du = u - u.mean(0)
        total += np.mean(np.sum(du**2, axis=1))
    measured = total / R
    mean = np.sum(expect) / N
    sd = np.sqrt(np.sum(expect**2) / N**2 / R)
    assert abs(measured - mean) < 4 * sd, (measured, mean, sd)


def test_checkpoint_resume_is_bit_identical(tmp_path):
    kw = {"n_x": 8, "n_y": 6, "noise": "force", "f": 0.3, "tau": 2.0, "dt": 0.05}
    a = LatticeEngine(seed=7, **kw)
    a.step(5)
    state = a.checkpoint()
    np.savez(tmp_path / "ck.npz", **state)
    a.step(5)
    ref = a.positions()
    b = LatticeEngine(seed=999, **kw)
    with np.load(tmp_path / "ck.npz") as data:
        b.restore({key: data[key] for key in data.files})
    assert b.step_count == 5 and b.time == pytest.approx(0.25)
    b.step(5)
    assert np.array_equal(b.positions(), ref)
    # grouping of steps does not change the realisation
    c = LatticeEngine(seed=7, **kw)
    for _ in range(10):
        c.step(1)
    assert np.array_equal(c.positions(), ref)
    with pytest.raises(SimulationError, match="parameters"):
        LatticeEngine(seed=7, **{**kw, "f": 0.4}).restore(state)
    with pytest.raises(SimulationError, match="lacks"):
        b.restore({"u_q": state["u_q"]})


def test_surface_and_centre_of_mass():
    eng = LatticeEngine(n_x=8, n_y=4, noise="stress", sigma=1.0, tau=1.0, dt=0.5, seed=1)
    r0, box = triangular_lattice(8, 4, 1.0)
    assert np.array_equal(eng.reference(), r0) and eng.box == box
    assert np.array_equal(eng.positions(), r0)  # lattice start
    eng.step(0)
    assert eng.step_count == 0
    eng.step(4)
    assert eng.time == pytest.approx(2.0) and eng.positions().shape == (32, 2)
    # action = reaction: the centre of mass of a stress-driven lattice never moves
    assert np.allclose(eng.displacements().mean(0), 0.0, atol=1e-14)
    assert np.abs(eng.displacements()).max() > 1e-3
    force = LatticeEngine(n_x=8, n_y=4, noise="force", f=1.0, tau=1.0, dt=0.5, seed=1)
    force.step(4)
    assert np.abs(force.displacements().mean(0)).max() > 1e-3
    json.dumps(eng.metadata())
    assert "LatticeEngine(n_x=8" in repr(eng)
    assert np.allclose(
        eng.spectrum(),
        theory.lattice_spectrum(crystal.lattice_wavevectors(8, 4, half=True), 1.0, "stress",
                                sigma=1.0, tau=1.0),
    )  # fmt: skip


def test_large_lattice_smoke():
    eng = LatticeEngine(n_x=256, n_y=256, noise="force", f=1.0, tau=25.0, dt=1.0, seed=3,
                        start="stationary")  # fmt: skip
    eng.step(1)
    u = eng.displacements()
    assert np.all(np.isfinite(u)) and u.shape == (65536, 2)


BASE = {"n_x": 4, "n_y": 4, "noise": "stress", "sigma": 1.0, "dt": 0.1, "seed": 0}


@pytest.mark.parametrize(
    "change, name",
    [({"n_x": 1}, "n_x"), ({"n_y": 5}, "n_y"), ({"n_y": 4.0}, "n_y"), ({"noise": "heat"}, "noise"),
     ({"sigma": -1.0}, "sigma"), ({"tau": 0.0}, "tau"), ({"k": np.inf}, "k"),
     ({"zeta": 0.0}, "zeta"), ({"gamma": -0.1}, "gamma"), ({"dt": 0.0}, "dt"),
     ({"a": -1.0}, "a"), ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"), ({"f": -0.2}, "f"),
     ({"T1": np.nan}, "T1"), ({"start": "hot"}, "start"), ({"T2": -1.0}, "T2")],
)  # fmt: skip
def test_invalid_arguments_name_the_argument(change, name):
    with pytest.raises(ValueError, match=name):
        LatticeEngine(**{**BASE, **change})


def test_parameters_of_other_noises_are_ignored():
    """The Scene passes every amplitude; only the chosen noise's ones act."""
    kw = {"n_x": 8, "n_y": 4, "tau": 2.0, "dt": 0.3, "seed": 4}
    a = LatticeEngine(noise="stress", sigma=1.0, **kw)
    b = LatticeEngine(noise="stress", sigma=1.0, f=0.05, T1=2.0, T2=1.0, **kw)
    a.step(3)
    b.step(3)
    assert np.array_equal(a.positions(), b.positions())
    assert "f" not in b.metadata()["parameters_in_use"]
    assert "tau" not in LatticeEngine(noise="fdt", T1=1.0, **kw).metadata()["parameters_in_use"]


def test_analysis_layer_reproduces_the_lattice_spectrum():
    """openactive.analysis.spectrum on engine frames vs theory.lattice_spectrum (science §3: the
    place where the analysis layer is checked against a formula). Ratio over all modes and
    M = 30 independent frames: standard deviation 1/sqrt(M (N-1)), 4 sigma."""
    from openactive.analysis.spectrum import displacement_spectrum, displacements

    n_x, n_y, M = 12, 10, 30
    p = {"sigma": 0.5, "tau": 2.0, "gamma": 1.0}
    eng = LatticeEngine(n_x=n_x, n_y=n_y, noise="stress", dt=1e4, seed=8, start="stationary", **p)
    frames = []
    for _ in range(M):
        frames.append(eng.positions())
        eng.step()
    u = displacements(np.array(frames), eng.reference())
    q, u2q = displacement_spectrum(u, n_x, n_y, eng.box)
    ratio = u2q / (n_x * n_y * theory.lattice_spectrum(q, 1.0, "stress", **p))
    assert abs(ratio.mean() - 1) < 4 / np.sqrt(M * (n_x * n_y - 1))
