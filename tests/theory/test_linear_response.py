"""The linear-response machinery shared by the disk and vertex models
(openactive.theory.linear_response): the Lyapunov solution, checked against scipy's solver and
the exact harmonic lattice, and the lattice description of a response object.
"""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from openactive import crystal, theory

# ----------------------------------------------------------------------------- Lyapunov


def test_stationary_covariance_solves_the_lyapunov_equation():
    rng = np.random.default_rng(3)
    n, nu, zeta = 4, 0.3, 1.7
    X = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    D = X @ X.conj().T + 0.1 * np.eye(n)
    Y = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    C = Y @ Y.conj().T
    # augmented (u, lambda): du = (-D u + lambda)/zeta dt, dlambda = -nu lambda dt + noise
    A = np.zeros((2 * n, 2 * n), dtype=complex)
    A[:n, :n], A[:n, n:], A[n:, n:] = -D / zeta, np.eye(n) / zeta, -nu * np.eye(n)
    Q = np.zeros_like(A)
    Q[n:, n:] = 2 * nu * C
    ref = solve_continuous_lyapunov(A, -Q)[:n, :n]
    assert np.allclose(theory.stationary_covariance(D, C, nu, zeta), ref, rtol=1e-10, atol=1e-12)
    with pytest.raises(ValueError, match="non-positive eigenvalue"):
        theory.stationary_covariance(-D, C, nu, zeta)


def _augmented(D, C, nu, zeta):
    """The linear system (u, lambda) of which <u u^+> is the upper-left block: drift A and the
    noise Q of d lambda = -nu lambda dt + sqrt(2 nu) C^(1/2) dW."""
    n = D.shape[-1]
    A = np.zeros((2 * n, 2 * n), dtype=complex)
    A[:n, :n], A[:n, n:], A[n:, n:] = -D / zeta, np.eye(n) / zeta, -nu * np.eye(n)
    Q = np.zeros_like(A)
    Q[n:, n:] = 2 * nu * C
    return A, Q


@pytest.mark.parametrize("degenerate", [False, True])
def test_transient_covariance_solves_the_lyapunov_differential_equation(degenerate):
    """From u = 0 with the noise stationary, P(t) = P_inf + e^{At} (P(0) - P_inf) e^{A^+ t}
    (P_inf the stationary Lyapunov solution, P(0) = diag(0, C)): an independent route through
    scipy's expm. ``degenerate``: one mode relaxes at exactly the noise rate (Gamma = nu),
    where the closed form takes its limit."""
    from scipy.linalg import expm

    rng = np.random.default_rng(7)
    n, nu, zeta = 3, 0.3, 1.7
    X = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    V = np.linalg.qr(X)[0]
    rates = np.array([nu, 0.05, 2.0]) if degenerate else rng.uniform(0.02, 3.0, n)
    D = V @ np.diag(zeta * rates) @ V.conj().T
    Y = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    C = Y @ Y.conj().T
    A, Q = _augmented(D, C, nu, zeta)
    P_inf = solve_continuous_lyapunov(A, -Q)
    P0 = np.zeros_like(A)
    P0[n:, n:] = C
    for t in (0.0, 1e-3, 0.7, 5.0, 80.0):
        E = expm(A * t)
        ref = (P_inf + E @ (P0 - P_inf) @ E.conj().T)[:n, :n]
        got = theory.transient_covariance(D, C, nu, t, zeta)
        assert np.allclose(got, ref, rtol=1e-9, atol=1e-12 * np.abs(P_inf).max()), t
    # the limits: 0 at t = 0, C t^2 / zeta^2 at small t, the stationary covariance at large t
    assert np.all(theory.transient_covariance(D, C, nu, 0.0, zeta) == 0)
    t = 1e-4
    assert np.allclose(theory.transient_covariance(D, C, nu, t, zeta), C * t**2 / zeta**2,
                       rtol=1e-3)
    assert np.allclose(theory.transient_covariance(D, C, nu, 1e4, zeta),
                       theory.stationary_covariance(D, C, nu, zeta), rtol=1e-12)
    with pytest.raises(ValueError, match="t >= 0"):
        theory.transient_covariance(D, C, nu, -1.0, zeta)
    with pytest.raises(ValueError, match="non-positive eigenvalue"):
        theory.transient_covariance(-D, C, nu, 1.0, zeta)


def test_disk_u2_at_rises_to_the_stationary_value():
    """DiskLinearResponse.u2_at: the mode sum of transient_covariance (rebuilt here mode by
    mode), 0 at t = 0, rising monotonically to u2; slowest_relaxation_time is 1 / the
    smallest mode rate (brute force over the modes)."""
    lr = theory.DiskLinearResponse(6, 4, 0.02, 5.0, "abp")
    q = lr.wavevectors.reshape(-1, 2)[1:]
    D = lr.dynamical_matrix(q)
    C = (0.02**2 / 2) * np.eye(2)
    t = np.array([0.0, 0.5, 3.0, 20.0, 200.0])
    ref = [sum(np.trace(theory.transient_covariance(D[m], C, lr.D_r, x)).real
               for m in range(len(q))) / lr.N for x in t]
    assert np.allclose(lr.u2_at(t), ref, rtol=1e-12, atol=0)
    rise = lr.u2_at(np.geomspace(0.01, 500, 60))
    assert lr.u2_at(0.0) == 0 and np.all(np.diff(rise) >= 0) and rise[-1] > 100 * rise[0]
    assert lr.u2_at(1e5) == pytest.approx(lr.u2, rel=1e-12)
    rates = [np.linalg.eigvalsh(D[m]).min() / lr.zeta for m in range(len(q))]
    assert lr.slowest_relaxation_time() == pytest.approx(1 / min(rates), rel=1e-12)
    with pytest.raises(ValueError, match="t >= 0"):
        lr.u2_at([1.0, -2.0])
    # covariance_at: the same modes' covariance (its trace gives u2_at), a window's mean for
    # several times, the stationary covariance at large t; c_q0 takes it in
    cov = lr.covariance_at(3.0)
    assert np.real(np.trace(cov, axis1=-2, axis2=-1)).mean() == pytest.approx(lr.u2_at(3.0),
                                                                              rel=1e-12)
    two = lr.covariance_at([3.0, 20.0])
    assert np.allclose(two, 0.5 * (cov + lr.covariance_at(20.0)), rtol=1e-12, atol=0)
    assert np.allclose(lr.covariance_at(1e5), lr.covariance, rtol=1e-10, atol=1e-18)
    r, C, n = lr.c_q0(covariance=lr.covariance_at(1e5), counts=True)
    assert np.allclose(C, lr.c_q0()[1], rtol=1e-10) and n.sum() > 0 and n.dtype.kind == "i"
    assert np.all(lr.c_q0(covariance=cov)[1] > C)  # less displaced early: more order
    with pytest.raises(ValueError, match="shape"):
        lr.c_q0(covariance=cov[0])


def test_linear_response_machinery_reproduces_the_harmonic_lattice():
    """D = k Q^2 (zeta + gamma Q^2 absorbed: gamma = 0), C = sigma^2 Q^2/(2 a^2) per component."""
    q = crystal.lattice_wavevectors(8, 6, 1.0).reshape(-1, 2)[1:]
    Q2 = theory.lattice_kernel(q, 1.0)
    k, sigma, tau, zeta = 1.3, 0.7, 4.0, 0.9
    D = k * Q2[:, None, None] * np.eye(2)
    C = (sigma**2 * Q2 / 2)[:, None, None] * np.eye(2)
    cov = theory.stationary_covariance(D, C, 1 / tau, zeta)
    got = np.real(np.trace(cov, axis1=1, axis2=2))
    ref = theory.lattice_spectrum(q, 1.0, "stress", sigma=sigma, tau=tau, k=k, zeta=zeta)
    assert np.allclose(got, ref, rtol=1e-12)



@pytest.mark.parametrize("response, a", [
    (theory.DiskLinearResponse(6, 4, 0.01, 25.0, "abp", phi=1.1),
     crystal.lattice_spacing(1.1, 2.0)),
    (theory.VertexLinearResponse(5, 4, 1e-4, 5.0, "jtvm", A0=1.3), crystal.spacing_from_area(1.3)),
])  # fmt: skip
def test_lattice_of_a_response(response, a):
    """``a`` is the spacing of the cell lattice (disks: from phi and D; hexagons of area A0: the
    triangular lattice of area A0 per site); ``wavevectors`` is the unreduced mode grid of
    crystal.lattice_wavevectors, read-only, and ``q`` its Brillouin-zone reduction."""
    assert response.a == pytest.approx(a, rel=1e-14)
    assert response.box == pytest.approx(crystal.lattice_box(response.n_x, response.n_y, a))
    grid = crystal.lattice_wavevectors(response.n_x, response.n_y, a)
    assert np.allclose(response.wavevectors, grid, rtol=1e-14, atol=0)
    assert response.wavevectors.shape == (response.n_y, response.n_x, 2)
    with pytest.raises(ValueError, match="read-only"):
        response.wavevectors[0, 0, 0] = 1.0
    # every reduced q is its grid q moved by a reciprocal-lattice vector, and no shorter one
    # is (the first Brillouin zone)
    b = crystal.reciprocal_vectors(a)
    q = response.q.reshape(-1, 2)
    n = np.linalg.solve(b.T, (response.wavevectors.reshape(-1, 2) - q).T)
    assert np.allclose(n, np.rint(n), atol=1e-9)
    for G in (i * b[0] + j * b[1] for i in (-1, 0, 1) for j in (-1, 0, 1)):
        assert np.all(np.linalg.norm(q, axis=1) <= np.linalg.norm(q + G, axis=1) + 1e-9)


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_u2_correlation_time_is_that_of_the_modes_simulated_exactly(model):
    """The integrated autocorrelation time of <u^2>(t) from the closed form, against the modes
    themselves simulated exactly (each eigenmode of D(q) with its OU noise: the pair (x, xi)
    advanced by its exact linear map and Gaussian increment, no time-step error) and
    Sokal's estimate of the simulated series, 20 000 samples at tau / 4 apart (~5000 tau):
    its relative standard error is about sqrt(2 (2 M + 1) / n) ~ 6 % for Sokal's window
    M ~ 5 tau_int = 20 samples, so 20 % is 3 sigma."""
    from openactive.analysis.statistics import integrated_autocorrelation_time
    from openactive.theory.disk_response import DiskLinearResponse

    lr = DiskLinearResponse(4, 4, 0.05, 2.0, model)
    tau = lr.u2_correlation_time()
    modes = lr._modes()
    G, c, w, nu = (
        *(np.ravel(x) for x in modes[:3]), modes[3])
    h = tau / 4.0
    # exact map of (x, xi): x' = -G x + xi, xi' = -nu xi + noise, stationary covariance S
    eG, enu = np.exp(-G * h), np.exp(-nu * h)
    b = (enu - eG) / (G - nu)
    S = np.stack([np.stack([c / (G * (G + nu)), c / (G + nu)], -1),
                  np.stack([c / (G + nu), c], -1)], -2)
    M = np.zeros_like(S)
    M[..., 0, 0], M[..., 0, 1], M[..., 1, 1] = eG, b, enu
    Q = S - M @ S @ np.swapaxes(M, -1, -2)
    L = np.linalg.cholesky(Q + 1e-300 * np.eye(2))
    rng = np.random.default_rng(11)
    state = np.einsum("kij,kj->ki", np.linalg.cholesky(S), rng.standard_normal(G.shape + (2,)))
    series = np.empty(20_000)
    for t in range(series.size):
        state = np.einsum("kij,kj->ki", M, state) + np.einsum(
            "kij,kj->ki", L, rng.standard_normal(G.shape + (2,)))
        series[t] = np.sum(w * state[:, 0] ** 2)
    measured = integrated_autocorrelation_time(series) * h
    assert measured == pytest.approx(tau, rel=0.2)


def test_u2_correlation_time_of_abp_grows_with_n_and_of_pabp_does_not():
    """ABP's force noise drives the slow shear waves, whose relaxation time grows as N: the
    <u^2> series' correlation time grows with them; pABP's noise vanishes as q -> 0 and its
    time stays at the noise's own (~1/D_r = 2 tau)."""
    from openactive.theory.disk_response import DiskLinearResponse

    abp = [DiskLinearResponse(n, n, 0.05, 25.0, "abp").u2_correlation_time() for n in (16, 64)]
    pabp = [DiskLinearResponse(n, n, 0.05, 25.0, "pabp").u2_correlation_time()
            for n in (16, 64)]
    assert abp[1] > 3 * abp[0]
    assert pabp[1] == pytest.approx(pabp[0], rel=0.05) and pabp[0] < 50.0


@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_relaxed_fraction_is_the_window_mean_of_the_exact_transient(model):
    """The mean of <u^2>(t) / <u^2> over a window after the lattice start, from the modes'
    closed form, against DiskLinearResponse.u2_at (the full transient covariance, a second
    method): equal to rounding, early (0.71 for ABP) and late (1 - 1e-4)."""
    from openactive.theory.disk_response import DiskLinearResponse

    lr = DiskLinearResponse(16, 16, 0.05, 25.0, model)
    for t0, t1 in ((1.0, 50.0), (100.0, 300.0)):
        t = np.linspace(t0, t1, 201)
        assert lr.relaxed_fraction(t0, t1) == pytest.approx(np.mean(lr.u2_at(t)) / lr.u2,
                                                            rel=1e-9)
    with pytest.raises(ValueError, match="t_start <= t_end"):
        lr.relaxed_fraction(5.0, 1.0)
