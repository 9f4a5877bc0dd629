"""The harmonic triangular lattice of science §3: kernel, spectra, exact lattice sums.

References kept here: the formulas of science §3 written out, and a real-space Lyapunov solution
of the lattice (an N x N graph Laplacian from the site positions, scipy's Lyapunov solver).
"""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from openactive import crystal, theory
from openactive.crystal import triangular_lattice

A = 1.3


def test_kernel_small_q_periodic_and_symmetric():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(50, 2))
    Q2 = theory.lattice_kernel(q, A)
    b = crystal.reciprocal_vectors(A)
    assert np.allclose(theory.lattice_kernel(q + b[0] - 2 * b[1], A), Q2)
    rot = np.array([[0.5, -np.sqrt(3) / 2], [np.sqrt(3) / 2, 0.5]])  # 60 degrees
    assert np.allclose(theory.lattice_kernel(q @ rot.T, A), Q2)
    small = 1e-4 * q
    assert np.allclose(
        theory.lattice_kernel(small, A), 1.5 * A**2 * np.sum(small**2, -1), rtol=1e-6
    )
    assert np.linalg.norm(b[0]) == pytest.approx(4 * np.pi / (np.sqrt(3) * A))
    red = crystal.brillouin_zone_reduce(q * 10, A)
    assert np.allclose(theory.lattice_kernel(red, A), theory.lattice_kernel(q * 10, A))
    assert np.all(np.linalg.norm(red, axis=-1) <= np.linalg.norm(b[0]) / np.sqrt(3) + 1e-9)


def test_wavevectors_label_each_mode_once():
    """exp(-i q . r_i^0) over the N grid vectors is a unitary (orthogonal) transform."""
    r0, _ = triangular_lattice(6, 4, A)
    q = crystal.lattice_wavevectors(6, 4, A).reshape(-1, 2)
    F = np.exp(-1j * q @ r0.T)
    assert np.allclose(F @ F.conj().T, 24 * np.eye(24))
    half = crystal.lattice_wavevectors(6, 4, A, half=True)
    assert half.shape == (4, 4, 2)


def test_spectra_are_the_spec_formulas():
    q = np.array([[0.3, -0.2], [1.0, 2.0], [2.5, 0.1]])
    Q2 = theory.lattice_kernel(q, A)
    s, f, tau, k, zeta, gamma, T1, T2 = 0.7, 0.4, 3.0, 1.7, 0.9, 0.6, 0.8, 1.9
    got = theory.lattice_spectrum(q, A, "stress", sigma=s, tau=tau, k=k, zeta=zeta)
    assert np.allclose(got, s**2 * A**-2 * tau / (k * (zeta + Q2 * k * tau)))
    got = theory.lattice_spectrum(q, A, "stress", sigma=s, tau=tau, k=k, zeta=zeta, gamma=gamma)
    assert np.allclose(got, s**2 * A**-2 * tau / (k * (zeta + gamma * Q2 + Q2 * k * tau)))
    got = theory.lattice_spectrum(q, A, "force", f=f, tau=tau, k=k, zeta=zeta, gamma=gamma)
    assert np.allclose(got, f**2 * tau / (k * Q2 * (zeta + gamma * Q2 + Q2 * k * tau)))
    got = theory.lattice_spectrum(q, A, "fdt", T1=T1, T2=T2, k=k, zeta=zeta, gamma=gamma)
    zq = zeta + Q2 * gamma
    assert np.allclose(got, T1 * zeta / (zq * Q2 * k) + T2 * gamma / (zq * k))


def test_limits():
    q = np.array([[1e-7, 0.0], [0.4, 0.3]])
    # q -> 0: stress finite, force divergent
    st = theory.lattice_spectrum(q, A, "stress", sigma=1.0, tau=2.0, k=1.0, zeta=1.0)
    assert st[0] == pytest.approx(2.0 / A**2, rel=1e-10)
    assert theory.lattice_spectrum(np.zeros(2), A, "stress", sigma=1.0, tau=2.0) == pytest.approx(
        2.0 / A**2
    )
    assert np.isinf(theory.lattice_spectrum(np.zeros(2), A, "force", f=1.0))
    # gamma -> 0 is continuous
    for noise, amp in (("stress", {"sigma": 1.0}), ("force", {"f": 1.0})):
        a0 = theory.lattice_spectrum(q, A, noise, tau=2.0, **amp)
        a1 = theory.lattice_spectrum(q, A, noise, tau=2.0, gamma=1e-9, **amp)
        assert np.allclose(a0, a1, rtol=1e-8)
    # T1 -> 0: the fdt spectrum stays finite at q -> 0 (pair noise only) ...
    pair = theory.lattice_spectrum(np.zeros(2), A, "fdt", T2=1.0, gamma=2.0, zeta=1.0, k=1.0)
    assert pair == pytest.approx(2.0)
    assert np.isinf(theory.lattice_spectrum(np.zeros(2), A, "fdt", T1=1e-12, T2=1.0, gamma=2.0))
    # ... and with gamma = 0 it is equipartition of the total <|u_q|^2> at kB T1 (science §3)
    eq = theory.lattice_spectrum(q[1], A, "fdt", T1=0.5, k=2.0)
    assert eq == pytest.approx(0.5 / (theory.lattice_kernel(q[1], A) * 2.0))
    # tau -> 0 at fixed sigma^2 tau: stress noise becomes white link noise, flat spectrum
    flat = theory.lattice_spectrum(q, A, "stress", sigma=np.sqrt(1e8), tau=1e-8)
    assert np.allclose(flat, 1.0 / A**2, rtol=1e-6)


def _real_space_u2(n_x, n_y, noise, **p):
    """<u^2> from the N x N real-space Lyapunov equation of the lattice (independent path)."""
    r0, box = triangular_lattice(n_x, n_y, A)
    L = np.asarray(box)
    d = r0[None, :, :] - r0[:, None, :]
    d -= L * np.round(d / L)
    adj = np.isclose(np.hypot(d[..., 0], d[..., 1]), A).astype(float)
    lap = np.diag(adj.sum(1)) - adj  # graph Laplacian, = -lap of science §3
    N = n_x * n_y
    assert np.allclose(adj.sum(1), 6)
    # basis orthogonal to the uniform mode (the centre of mass decouples)
    basis = np.linalg.svd(np.eye(N) - 1.0 / N)[0][:, : N - 1]
    k, zeta, gamma = p.get("k", 1.0), p.get("zeta", 1.0), p.get("gamma", 0.0)
    Finv = np.linalg.inv(zeta * np.eye(N) + gamma * lap)
    drift = -k * Finv @ lap
    if noise == "fdt":  # per Cartesian component: T1 zeta + T2 gamma (theory.lattice convention)
        Dn = Finv @ (p.get("T1", 0.0) * zeta * np.eye(N) + p.get("T2", 0.0) * gamma * lap) @ Finv
        Ar, Qr = basis.T @ drift @ basis, basis.T @ Dn @ basis
        cov = solve_continuous_lyapunov(Ar, -Qr)
    else:  # augmented (u, lambda): lambda an OU field of rate 1/tau, per-component covariance C
        nu = 1.0 / p["tau"]
        if noise == "stress":
            C = p["sigma"] ** 2 / (2 * A**2) * lap  # sum over links of the incidence products
        else:
            C = p["f"] ** 2 / 2 * np.eye(N)
        M = N - 1
        Aug = np.zeros((2 * M, 2 * M))
        Aug[:M, :M] = basis.T @ drift @ basis
        Aug[:M, M:] = basis.T @ Finv @ basis
        Aug[M:, M:] = -nu * np.eye(M)
        Q = np.zeros((2 * M, 2 * M))
        Q[M:, M:] = 2 * nu * basis.T @ C @ basis
        cov = solve_continuous_lyapunov(Aug, -Q)[:M, :M]
    return 2 * np.trace(cov) / N  # two Cartesian components


@pytest.mark.parametrize(
    "noise, p",
    [
        ("stress", {"sigma": 0.7, "tau": 3.0, "k": 1.5, "zeta": 0.8}),
        ("stress", {"sigma": 0.7, "tau": 3.0, "k": 1.5, "zeta": 0.8, "gamma": 2.0}),
        ("force", {"f": 0.4, "tau": 2.0, "k": 1.0, "zeta": 1.2, "gamma": 0.5}),
        ("fdt", {"T1": 0.3, "T2": 0.9, "gamma": 1.5, "k": 1.1, "zeta": 0.7}),
    ],
)
def test_lattice_u2_matches_real_space_lyapunov(noise, p):
    n_x, n_y = 6, 4
    exact = theory.lattice_u2(n_x, n_y, A, noise, **p)
    assert exact == pytest.approx(_real_space_u2(n_x, n_y, noise, **p), rel=1e-9)


def test_u2_vs_N_constant_vs_log():
    """Stress: <u^2>(N) converges to lattice_u2_inf; force: slope in log sqrt(N) -> C."""
    p = {"tau": 4.0, "k": 1.0, "zeta": 1.0}
    inf = theory.lattice_u2_inf("stress", sigma=1.0, a=A, **p)
    assert inf == pytest.approx(theory.lattice_u2_inf("stress", n_grid=1024, sigma=1.0, a=A, **p),
                                rel=1e-12)  # fmt: skip
    big = theory.lattice_u2(1000, 1000, A, "stress", sigma=1.0, **p)
    # the lattice sum is the torus average without the q = 0 point: exact up to s(0)/N
    s0 = theory.lattice_spectrum(np.zeros(2), A, "stress", sigma=1.0, **p)
    assert big + s0 / 1e6 == pytest.approx(inf, rel=1e-10)
    u = [theory.lattice_u2(n, n, A, "force", f=1.0, **p) for n in (256, 512)]
    slope = (u[1] - u[0]) / np.log(2.0)  # d<u^2>/d log sqrt(N)
    assert slope == pytest.approx(theory.lattice_log_slope("force", f=1.0, **p), rel=2e-3)
    with pytest.raises(ValueError, match="diverges"):
        theory.lattice_u2_inf("force", f=1.0)


def test_invalid_arguments():
    with pytest.raises(ValueError, match="noise"):
        theory.lattice_spectrum(np.zeros(2), A, "thermal")
    with pytest.raises(ValueError, match="tau"):
        theory.lattice_spectrum(np.zeros(2), A, "stress", sigma=1.0, tau=0.0)
    with pytest.raises(ValueError, match="gamma"):
        theory.lattice_spectrum(np.zeros(2), A, "stress", gamma=-1.0)
    with pytest.raises(ValueError, match="n_y"):
        theory.lattice_u2(4, 5, A, "stress", sigma=1.0)
