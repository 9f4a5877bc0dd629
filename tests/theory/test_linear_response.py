"""Linear response of the disk crystal and the vertex tiling (openactive.theory.linear_response).

References kept here: NumPy energy functions of the disk packing (SPEC §1) and of the periodic
hexagonal tiling (SPEC §2), differentiated by finite differences; direct pair / edge sums of
the active forces; scipy's Lyapunov solver.
"""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from openactive import crystal, theory
from openactive.crystal import lattice_spacing, triangular_lattice
from openactive.theory.linear_response import _CELL, _SUB

# ----------------------------------------------------------------------------- helpers


def _min_image(d, box):
    L = np.asarray(box)
    return d - L * np.round(d / L)


def disk_energy(x, box, D=2.0, k=1.0):
    """SPEC §1: sum over unordered pairs of (k/2)(D - r)^2 Theta(D - r), minimum image."""
    d = _min_image(x[None, :, :] - x[:, None, :], box)
    r = np.hypot(d[..., 0], d[..., 1])
    iu = np.triu_indices(len(x), 1)
    r = r[iu]
    return 0.5 * k * np.sum(np.where(r < D, (D - r) ** 2, 0.0))


def fd_hessian(energy, x0, h=1e-4):
    """Central second differences of a scalar energy, (n, n) for x0 of size n."""
    x0 = x0.ravel().copy()
    n = x0.size
    H = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            val = 0.0
            for si, sj, w in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)):
                x = x0.copy()
                x[i] += si * h
                x[j] += sj * h
                val += w * energy(x)
            H[i, j] = H[j, i] = val / (4 * h * h)
    return H


def fourier_block(H, pos_s, idx_s, pos_t, idx_t, q, N):
    """(1/N) sum_{mu in s, nu in t} e^{-i q.r_mu} H[mu, nu] e^{i q.r_nu}, 2x2 blocks."""
    out = np.zeros((2, 2), dtype=complex)
    ps = np.exp(-1j * pos_s @ q)
    pt = np.exp(1j * pos_t @ q)
    for a in range(2):
        for b in range(2):
            block = H[np.ix_(2 * idx_s + a, 2 * idx_t + b)]
            out[a, b] = ps @ block @ pt / N
    return out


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


# ----------------------------------------------------------------------------- disks


@pytest.mark.parametrize("phi", [1.0, 1.15])
def test_disk_hessian_matches_finite_differences(phi):
    """Analytic D(q) (pre-stress included) vs the FD Hessian of the NumPy pair energy."""
    n_x, n_y = 6, 4
    a = lattice_spacing(phi, 2.0)
    r0, box = triangular_lattice(n_x, n_y, a)
    N = n_x * n_y
    H = fd_hessian(lambda x: disk_energy(x.reshape(-1, 2), box), r0)
    assert np.allclose(H, H.T)
    idx = np.arange(N)
    qs = crystal.lattice_wavevectors(n_x, n_y, a).reshape(-1, 2)
    ref = np.array([fourier_block(H, r0, idx, r0, idx, q, N) for q in qs])
    got = theory.disk_dynamical_matrix(qs, a)
    assert np.allclose(got, ref, atol=1e-6)
    # the pre-stress matters: without the U'/r term the transverse stiffness is wrong
    assert abs(ref[5, 1, 1] - got[5, 1, 1]) < 1e-6
    assert np.max(np.abs(np.imag(ref))) < 1e-6


def test_pabp_kernel_matches_direct_pair_sum():
    """lambda_q of the linearised pABP force (direct NumPy pair sum) = f B(q) n_q."""
    n_x, n_y, f = 6, 4, 0.7
    a = lattice_spacing(1.0, 2.0)
    Dp = 3.0
    r0, box = triangular_lattice(n_x, n_y, a)
    rng = np.random.default_rng(1)
    theta = rng.uniform(0, 2 * np.pi, size=n_x * n_y)
    n = np.column_stack([np.cos(theta), np.sin(theta)])
    lam = np.zeros_like(n)
    for mu in range(len(r0)):
        for nu_ in range(len(r0)):
            if mu == nu_:
                continue
            r = np.linalg.norm(_min_image(r0[nu_] - r0[mu], box))
            if r < Dp:
                lam[mu] += f * (n[mu] - n[nu_]) * (1 - r / Dp)
    assert np.allclose(lam.sum(0), 0.0, atol=1e-12)  # action = reaction
    qs = crystal.lattice_wavevectors(n_x, n_y, a).reshape(-1, 2)
    F = np.exp(-1j * qs @ r0.T)
    assert np.allclose(F @ lam, f * theory.pabp_kernel(qs, a, Dp)[:, None] * (F @ n), atol=1e-10)


def test_disk_response_properties():
    base = theory.DiskLinearResponse(16, 16, 0.01, 25.0, "pabp")
    # f^2 scaling, pair-force prefactor enters squared, D_r is a real parameter
    assert theory.disk_u2(16, 16, 0.02, 25.0, "pabp") == pytest.approx(4 * base.u2, rel=1e-12)
    assert theory.disk_u2(16, 16, 0.01, 25.0, "pabp", prefactor=0.5) == pytest.approx(
        base.u2 / 4, rel=1e-12
    )
    assert theory.disk_u2(16, 16, 0.01, 25.0, "abp", prefactor=0.5) == pytest.approx(
        theory.disk_u2(16, 16, 0.005, 25.0, "abp"), rel=1e-12
    )
    slower = theory.disk_u2(16, 16, 0.01, 25.0, "pabp", D_r=1 / 25.0)
    assert slower < base.u2
    # pABP: <u^2>(N) saturates; at O(f^2) the noise f B(q) n_q ~ q^2 makes <|u_q|^2> ~ q^2 and
    # S(q) ~ q^4 for q xi << 1 (xi ~ sqrt(A K / (zeta D_r)) the active length), S ~ q^2 beyond
    u2 = [theory.disk_u2(n, n, 0.01, 25.0, "pabp") for n in (16, 32, 64)]
    assert abs(u2[2] - u2[1]) < 0.01 * abs(u2[1] - u2[0]) + 1e-3 * u2[2]
    big = theory.DiskLinearResponse(256, 256, 0.01, 1.0, "pabp")
    on_x = (np.abs(big.q[..., 1]) < 1e-12) & (big.q[..., 0] > 0)
    qx, S = big.q[on_x][:, 0], big.structure_factor[on_x]
    order = np.argsort(qx)[:3]
    assert np.allclose(S[order] / qx[order] ** 4, S[order[0]] / qx[order[0]] ** 4, rtol=0.02)
    # ABP: S(q -> 0) > 0 and <u^2> grows by C log(L) with the disk's own C^f
    abp = [theory.DiskLinearResponse(n, n, 0.01, 25.0, "abp") for n in (128, 256)]
    slope = (abp[1].u2 - abp[0].u2) / np.log(2.0)
    assert slope == pytest.approx(abp[0].log_slope(), rel=0.015)  # -> 0.3% at 256 -> 512
    Sa = abp[0].structure_factor.ravel()
    qa = np.linalg.norm(abp[0].q, axis=-1).ravel()
    tiny = (qa > 0) & (qa < 0.08)
    assert np.all(Sa[tiny] > 0.5 * np.max(Sa[tiny]))
    B, mu = abp[0].elastic_moduli()
    assert B > 0 and mu > 0
    assert "DiskLinearResponse(n_x=128" in repr(abp[0])


def test_c_q0_matches_real_space_covariance():
    """C_q0 of the mode sum vs <(q0.(u_i - u_j))^2> built in real space from the same modes."""
    lr = theory.DiskLinearResponse(8, 8, 0.05, 25.0, "abp")
    r, C = lr.c_q0()
    cov = lr.covariance.reshape(-1, 2, 2)  # <u_q u_q^+>/N
    r0, _ = triangular_lattice(8, 8, lr.a)
    q = crystal.lattice_wavevectors(8, 8, lr.a).reshape(-1, 2)
    q0 = lr.bragg_vector
    w = np.real(np.einsum("i,qij,j->q", q0, cov, q0))
    # real-space <(q0.u_i)(q0.u_j)> = (1/N) sum_q w_q e^{i q.(r_i - r_j)}
    G = np.real(np.exp(1j * (r0[:, None, :] - r0[None, :, :]) @ q.T) @ w) / 64
    d = np.linalg.norm(_min_image(r0[:, None, :] - r0[None, :, :], lr.box), axis=-1)
    for shell, c in zip(r[:3], C[:3], strict=True):
        pairs = np.isclose(d, shell)
        var = 2 * G[0, 0] - 2 * G[pairs]
        assert c == pytest.approx(np.mean(np.exp(-var / 2)), rel=1e-10)
    assert np.all(np.diff(C) < 1e-12) or C[-1] < C[0]


def test_disk_arguments_are_checked():
    with pytest.raises(ValueError, match="model"):
        theory.DiskLinearResponse(16, 16, 0.01, 25.0, "vicsek")
    with pytest.raises(ValueError, match="half the box"):
        theory.DiskLinearResponse(2, 2, 0.01, 25.0, "pabp")
    with pytest.raises(ValueError, match="D_r"):
        theory.DiskLinearResponse(16, 16, 0.01, 25.0, "abp", D_r=0.0)


def _simulated_u2(model: str, n: int, tau: float, T: float, dt: float = 0.02, f: float = 0.01,
                  seed: int = 1) -> tuple[float, float]:
    """<u^2> of an OpenMM run (centre of mass removed), sampled every 0.5 time units after a
    burn-in of 10 tau, with the standard error from 20 blocks."""
    import openactive

    sim = openactive.Simulation(openactive.Scene(model=model, n_x=n, n_y=n, f=f, tau=tau,
                                                 dt=dt, seed=seed))
    ref = sim.engine.reference()
    every = int(round(0.5 / dt))
    sim.run(int(round(10 * tau / dt)))
    values = []
    for _ in range(int(T / 0.5)):
        sim.run(every)
        u = sim.state().positions - ref
        u -= u.mean(axis=0)
        values.append((u**2).sum(axis=1).mean())
    values = np.asarray(values)
    blocks = values[: len(values) // 20 * 20].reshape(20, -1).mean(axis=1)
    return float(values.mean()), float(blocks.std(ddof=1) / np.sqrt(20))


@pytest.mark.parametrize("model, n, T", [("pabp", 16, 500.0), ("abp", 8, 2000.0)])
def test_linear_response_vs_particle_simulation(model, n, T):
    """The fit-free prediction vs the nonlinear OpenMM model at f = 0.01, tau = 2 (short version;
    N = 1024 and longer runs in benchmarks/linear_response.py). Measured here: pABP N = 256
    ratio 1.000 +- 0.006, ABP N = 64 ratio 1.013 +- 0.023 (block errors). The issue's 5% bound
    is >= 2 block errors for ABP and ~8 for pABP; the seed is fixed, so the check is
    deterministic."""
    tau = 2.0
    predicted = theory.disk_u2(n, n, 0.01, tau, model=model)
    measured, error = _simulated_u2(model, n, tau, T)
    assert error < 0.025 * predicted  # the run is long enough for a 5% test to mean something
    assert measured == pytest.approx(predicted, rel=0.05)


# ----------------------------------------------------------------------------- vertex tiling


def _polygon_energy(r, s0, A0=1.0, k=1.0):
    """SPEC §2 cell energy of polygon(s) r, (..., n, 2), summed over the leading axes."""
    nxt = np.roll(r, -1, axis=-2)
    area = 0.5 * np.sum(r[..., 0] * nxt[..., 1] - nxt[..., 0] * r[..., 1], axis=-1)
    perim = np.sum(np.linalg.norm(nxt - r, axis=-1), axis=-1)
    return np.sum(k / (2 * A0) * (area - A0) ** 2 + k / 2 * (perim - s0 * np.sqrt(A0)) ** 2)


def _centroid(r):
    nxt = np.roll(r, -1, axis=0)
    c = r[:, 0] * nxt[:, 1] - nxt[:, 0] * r[:, 1]
    return np.sum((r + nxt) * c[:, None], axis=0) / (6 * 0.5 * np.sum(c))


def _tiling(n_x, n_y):
    """Periodic hexagonal tiling: vertex positions (2N, 2) [index 2 cell + sub], cells (N, 6)."""
    lr = theory.VertexLinearResponse(n_x, n_y, 0.0, 1.0)
    a = lr._a
    centres, box = triangular_lattice(n_x, n_y, a)
    hexv = theory.hexagon_vertices()
    verts = np.zeros((2 * len(centres), 2))
    verts[0::2] = centres + hexv[1]  # A = 90 degrees
    verts[1::2] = centres + hexv[0]  # B = 30 degrees
    a1, a2 = np.array([a, 0.0]), np.array([a / 2, a * np.sqrt(3) / 2])
    cells = np.zeros((len(centres), 6), dtype=int)
    for c, R in enumerate(centres):
        for v in range(6):
            target = R + _CELL[v][0] * a1 + _CELL[v][1] * a2
            d = np.linalg.norm(_min_image(centres - target, box), axis=1)
            cells[c, v] = 2 * int(np.argmin(d)) + _SUB[v]
            assert np.isclose(d.min(), 0.0)
            assert np.allclose(_min_image(verts[cells[c, v]] - (R + hexv[v]), box), 0.0)
    return lr, centres, box, verts, cells


def _unwrapped(x, cells, box):
    first = x[cells[:, :1]]
    return first + _min_image(x[cells] - first, box)


@pytest.mark.parametrize("s0", [3.72, 3.5])
def test_cell_hessian_and_centroid_jacobian_match_finite_differences(s0):
    rng = np.random.default_rng(int(s0 * 100))
    r = theory.hexagon_vertices() + 0.05 * rng.normal(size=(6, 2))  # a distorted cell
    H = theory.hexagon_energy_hessian(s0, vertices=r)
    ref = fd_hessian(lambda x: _polygon_energy(x.reshape(6, 2), s0), r, h=1e-4)
    assert np.allclose(H, ref, atol=1e-7)
    J = theory.hexagon_centroid_jacobian(r)
    h = 1e-6
    for i in range(12):
        e = np.zeros(12)
        e[i] = h
        num = (_centroid(r + e.reshape(6, 2)) - _centroid(r - e.reshape(6, 2))) / (2 * h)
        assert np.allclose(J[:, i], num, atol=1e-8)


def test_vertex_dynamical_matrix_matches_finite_differences():
    n_x = n_y = 4
    lr, centres, box, verts, cells = _tiling(n_x, n_y)

    def energy(x):
        return _polygon_energy(_unwrapped(x.reshape(-1, 2), cells, box), 3.72)

    H = fd_hessian(energy, verts, h=1e-4)
    N = n_x * n_y
    idx = [np.arange(0, 2 * N, 2), np.arange(1, 2 * N, 2)]
    for q in crystal.lattice_wavevectors(n_x, n_y, lr._a).reshape(-1, 2)[::3]:
        ref = np.zeros((4, 4), dtype=complex)
        for s in range(2):
            for t in range(2):
                ref[2 * s : 2 * s + 2, 2 * t : 2 * t + 2] = fourier_block(
                    H, verts[idx[s]], idx[s], verts[idx[t]], idx[t], q, N
                )
        assert np.allclose(lr.dynamical_matrix(q), ref, atol=1e-6)


def test_vertex_noise_and_centroid_maps_match_direct_sums():
    n_x, n_y = 4, 4
    lr, centres, box, verts, cells = _tiling(n_x, n_y)
    N = n_x * n_y
    rng = np.random.default_rng(5)
    # jtVM: three edges per cell from A (vertex 1) to the B's at vertices 0, 2 and straight up
    T = rng.normal(size=(N, 3))
    lam = np.zeros_like(verts)
    for c in range(N):
        iA = 2 * c
        for j, d in enumerate(lr._d):
            dist = np.linalg.norm(_min_image(verts[1::2] - (verts[iA] + d), box), axis=1)
            iB = 2 * int(np.argmin(dist)) + 1
            assert np.isclose(dist.min(), 0.0)
            e = d / np.linalg.norm(d)
            lam[iA] += T[c, j] * e
            lam[iB] -= T[c, j] * e
    for q in crystal.lattice_wavevectors(n_x, n_y, lr._a).reshape(-1, 2)[1::5]:
        lam_q = np.concatenate([np.exp(-1j * verts[s::2] @ q) @ lam[s::2] for s in range(2)])
        Tq = np.exp(-1j * verts[0::2] @ q) @ T
        b = []
        for d in lr._d:
            e = d / np.linalg.norm(d)
            b.append(np.concatenate([e, -np.exp(-1j * q @ d) * e]))
        assert np.allclose(lam_q, np.array(b).T @ Tq, atol=1e-10)
        # the covariance of that noise is N f^2 sum_j b_j b_j^+ (f = 1 here)
        lr1 = theory.VertexLinearResponse(n_x, n_y, 1.0, 1.0)
        assert np.allclose(lr1.noise_covariance(q), np.array(b).T @ np.array(b).conj())
    # cell centroids: G(q) maps vertex modes to centroid modes
    U = rng.normal(size=verts.shape)
    h = 1e-6

    def centroids(x):
        return np.array([_centroid(p) for p in _unwrapped(x, cells, box)])

    du_cell = (centroids(verts + h * U) - centroids(verts - h * U)) / (2 * h)
    for q in crystal.lattice_wavevectors(n_x, n_y, lr._a).reshape(-1, 2)[::4]:
        Uq = np.concatenate([np.exp(-1j * verts[s::2] @ q) @ U[s::2] for s in range(2)])
        cell_q = np.exp(-1j * centres @ q) @ du_cell
        assert np.allclose(lr.centroid_map(q) @ Uq, cell_q, atol=1e-7)


def test_vertex_response_properties():
    jt = theory.VertexLinearResponse(12, 12, 1e-4, 5.0, "jtvm")
    B, mu = jt.elastic_moduli()
    assert 1e-3 < mu < 5e-3 and B > 1.0  # barely rigid at s0 = 3.72 (SPEC §2, issue 5)
    evals = np.linalg.eigvalsh(jt.dynamical_matrix(jt._q.reshape(-1, 2)[1:]))
    assert evals.min() > 0
    # jtVM (pair-wise) saturates with N, SPVM (particle-wise) grows
    jt_u2 = [theory.vertex_u2(n, n, 1e-4, 5.0, "jtvm") for n in (12, 24)]
    sp_u2 = [theory.vertex_u2(n, n, 1e-4, 5.0, "spvm") for n in (12, 24)]
    assert jt_u2[1] / jt_u2[0] < 1.02 and sp_u2[1] / sp_u2[0] > 1.2
    assert theory.vertex_u2(12, 12, 2e-4, 5.0, "jtvm") == pytest.approx(4 * jt_u2[0], rel=1e-12)
    # the study's vertex engine: D_r = 1/tau for SPVM
    assert theory.vertex_u2(12, 12, 1e-4, 5.0, "spvm", D_r=0.2) < sp_u2[0]
    with pytest.raises(ValueError, match="model"):
        theory.VertexLinearResponse(4, 4, 1e-4, 5.0, "avm")
    # past s0 = 3.7224 the hexagon is floppy: no linear response
    with pytest.raises(ValueError, match="not stable"):
        theory.vertex_u2(6, 6, 1e-4, 5.0, "jtvm", s0=3.8)


# ----------------------------------------------------------------------------- validate


@pytest.fixture
def validate(request):
    if not request.config.getoption("--validate", default=False):
        pytest.skip("long statistical run: opt in with --validate")


def simulate_disks(n_x, n_y, f, tau, model, *, dt=0.02, t_burn=250.0, t_run=2000.0, R=16,
                   seed=0):  # fmt: skip
    """Reference NumPy integrator of the nonlinear disk model of SPEC §1 (Euler-Maruyama,
    zeta = k = 1, D = 2, D' = 3, phi = 1), R independent replicas from the lattice with
    uniform random angles. The pair list is fixed at the lattice's pairs within D' (valid
    while no particle moves by ~(sqrt(3) a - D')/2 = 0.15, true at f = 0.01).

    Returns:
        ``(R,)`` time-averaged <u^2> of each replica (centre-of-mass drift removed).
    """
    from scipy.sparse import coo_matrix

    D, Dp = 2.0, 3.0
    a = lattice_spacing(1.0, D)
    r0, box = triangular_lattice(n_x, n_y, a)
    N = len(r0)
    L = np.asarray(box)
    d0 = _min_image(r0[None, :, :] - r0[:, None, :], box)
    i, j = np.nonzero(np.triu(np.hypot(d0[..., 0], d0[..., 1]) < Dp, 1))
    P = len(i)
    M = coo_matrix(
        (np.r_[np.ones(P), -np.ones(P)], (np.r_[i, j], np.r_[np.arange(P), np.arange(P)])),
        shape=(N, P),
    ).tocsr()
    rng = np.random.default_rng(seed)
    x = np.broadcast_to(r0, (R, N, 2)).copy()
    theta = rng.uniform(0, 2 * np.pi, size=(R, N))
    n_burn, n_run, every = int(t_burn / dt), int(t_run / dt), int(1.0 / dt)
    acc, count = np.zeros(R), 0
    for step in range(n_burn + n_run):
        d = x[:, j] - x[:, i]
        d -= L * np.round(d / L)
        r = np.hypot(d[..., 0], d[..., 1])
        v = (-np.clip(D - r, 0.0, None) / r)[..., None] * d  # repulsion on i (pair vector)
        n = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        if model == "pabp":
            v += f * (np.clip(1 - r / Dp, 0.0, None))[..., None] * (n[:, i] - n[:, j])
        F = (M @ v.transpose(1, 0, 2).reshape(P, 2 * R)).reshape(N, R, 2).transpose(1, 0, 2)
        if model == "abp":
            F += f * n
        x += dt * F
        theta += np.sqrt(dt / tau) * rng.standard_normal((R, N))
        if step >= n_burn and (step - n_burn) % every == 0:
            u = x - r0
            u -= u.mean(axis=1, keepdims=True)
            acc += np.mean(np.sum(u**2, axis=-1), axis=1)
            count += 1
    return acc / count


@pytest.mark.validate
@pytest.mark.parametrize("model", ["pabp", "abp"])
def test_linear_response_vs_reference_simulation(validate, model):
    """disk_u2 vs the NumPy reference simulation at f = 0.01, N = 256: within 5%.

    The error bar is the standard error over 16 independent replicas (2000 time units each);
    the Euler bias at dt = 0.02 is below 0.3% (checked against dt = 0.01). Measured:
    pABP 0.9996 +- 0.0026, ABP 0.969 +- 0.019 (this seed; 0.988 +- 0.011 over 4000 units)."""
    u2 = simulate_disks(16, 16, 0.01, 25.0, model, seed=11)
    sim, err = u2.mean(), u2.std(ddof=1) / np.sqrt(len(u2))
    pred = theory.disk_u2(16, 16, 0.01, 25.0, model)
    assert abs(sim / pred - 1) < 0.05, (sim, err, pred)
    assert abs(sim - pred) < 4 * err + 0.01 * pred, (sim, err, pred)


def simulate_tiling(n_x, n_y, f, tau, model, *, dt=0.05, t_burn=2000.0, t_run=20000.0, R=8,
                    seed=0):  # fmt: skip
    """Reference NumPy integrator of the vertex model of SPEC §2 with a fixed topology
    (Euler-Maruyama, k = A0 = zeta = 1, s0 = 3.72; no T1 transitions: at f ~ 1e-4 no edge
    comes near the threshold). jtVM tensions are advanced exactly (SPEC §2); SPVM angles
    diffuse with D_r = 1/(2 tau). R independent replicas from the regular tiling.

    Returns:
        ``(R,)`` time-averaged <u^2> of the cell centroids (centre-of-mass drift removed).
    """
    from scipy.sparse import coo_matrix

    lr, centres, box, verts, cells = _tiling(n_x, n_y)
    Nc, Nv = len(cells), len(verts)
    # fixed periodic images: cell polygons as vertex positions plus constant shifts
    shift = _unwrapped(verts, cells, box) - verts[cells]  # (Nc, 6, 2)
    S = coo_matrix((np.ones(6 * Nc), (cells.ravel(), np.arange(6 * Nc))), shape=(Nv, 6 * Nc))
    S = S.tocsr()
    # jtVM edges: A of each cell to its three B neighbours, with their image shifts
    ea, eb, eshift = [], [], []
    for c in range(Nc):
        for d in lr._d:
            target = verts[2 * c] + d
            dist = _min_image(verts[1::2] - target, box)
            b = int(np.argmin(np.linalg.norm(dist, axis=1)))
            ea.append(2 * c)
            eb.append(2 * b + 1)
            eshift.append(target - verts[2 * b + 1])
    ea, eb, eshift = np.array(ea), np.array(eb), np.array(eshift)
    E = len(ea)
    Se = coo_matrix(
        (np.r_[np.ones(E), -np.ones(E)], (np.r_[ea, eb], np.r_[np.arange(E), np.arange(E)])),
        shape=(Nv, E),
    ).tocsr()
    P0 = 3.72
    rng = np.random.default_rng(seed)
    x = np.broadcast_to(verts, (R, Nv, 2)).copy()
    T = f * rng.standard_normal((R, E))
    theta = rng.uniform(0, 2 * np.pi, size=(R, Nv))
    decay, kick = np.exp(-dt / tau), f * np.sqrt(-np.expm1(-2 * dt / tau))

    def centroids(p):
        nxt = np.roll(p, -1, axis=-2)
        c = p[..., 0] * nxt[..., 1] - nxt[..., 0] * p[..., 1]
        return np.sum((p + nxt) * c[..., None], axis=-2) / (3 * np.sum(c, axis=-1))[..., None]

    c0 = centroids(verts[cells] + shift)
    n_burn, n_run, every = int(t_burn / dt), int(t_run / dt), int(5.0 / dt)
    acc, count = np.zeros(R), 0
    for step in range(n_burn + n_run):
        p = x[:, cells] + shift  # (R, Nc, 6, 2)
        nxt, prv = np.roll(p, -1, axis=2), np.roll(p, 1, axis=2)
        area = 0.5 * np.sum(p[..., 0] * nxt[..., 1] - nxt[..., 0] * p[..., 1], axis=-1)
        gA = 0.5 * np.stack([nxt[..., 1] - prv[..., 1], prv[..., 0] - nxt[..., 0]], axis=-1)
        d = nxt - p
        ell = np.linalg.norm(d, axis=-1)
        t = d / ell[..., None]
        perim = np.sum(ell, axis=-1)
        gP = np.roll(t, 1, axis=2) - t
        grad = (area - 1.0)[..., None, None] * gA + (perim - P0)[..., None, None] * gP
        F = -(S @ grad.reshape(R, 6 * Nc, 2).transpose(1, 0, 2).reshape(6 * Nc, 2 * R))
        F = F.reshape(Nv, R, 2).transpose(1, 0, 2)
        if model == "jtvm":
            de = x[:, eb] + eshift - x[:, ea]
            lhat = de / np.linalg.norm(de, axis=-1)[..., None]
            v = T[..., None] * lhat  # force on A; minus on B
            F += (Se @ v.transpose(1, 0, 2).reshape(E, 2 * R)).reshape(Nv, R, 2).transpose(1, 0, 2)
            T = T * decay + kick * rng.standard_normal((R, E))
        else:
            F += f * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
            theta += np.sqrt(dt / tau) * rng.standard_normal((R, Nv))
        x += dt * F
        if step >= n_burn and (step - n_burn) % every == 0:
            u = centroids(x[:, cells] + shift) - c0
            u -= u.mean(axis=1, keepdims=True)
            acc += np.mean(np.sum(u**2, axis=-1), axis=1)
            count += 1
    return acc / count


@pytest.mark.validate
@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_vertex_linear_response_vs_reference_simulation(validate, model):
    """vertex_u2 vs the fixed-topology NumPy vertex simulation at f = 5e-5, 4 x 4 cells
    (slowest mode ~ 400 time units; 8 replicas of 2e4 time units, standard error ~1.3%):
    within 5%. The nonlinear correction is ~ -(f/8e-4)^2 for jtVM (-0.4% here, -2% at 1e-4).
    Measured: jtVM 0.983 +- 0.013, SPVM 1.008 +- 0.029 (f = 1e-4)."""
    u2 = simulate_tiling(4, 4, 5e-5, 5.0, model, seed=3)
    sim, err = u2.mean(), u2.std(ddof=1) / np.sqrt(len(u2))
    pred = theory.vertex_u2(4, 4, 5e-5, 5.0, model)
    assert abs(sim / pred - 1) < 0.05, (sim, err, pred)


def _engine_tiling_u2(model: str, f: float, seed: int, t_run: float, t_burn: float = 2000.0):
    """Time-averaged <u^2> of the cell centroids from the package's own VertexEngine."""
    from openactive.vertex.engine import VertexEngine

    eng = VertexEngine(model=model, n_x=4, n_y=4, f=f, tau=5.0, dt=0.01, seed=seed)
    ref = eng.reference()
    eng.step(int(t_burn / 0.01))
    acc, count = 0.0, 0
    for _ in range(int(t_run)):
        eng.step(100)
        u = eng.centroids() - ref
        u -= u.mean(axis=0)
        acc += float(np.mean(np.sum(u**2, axis=1)))
        count += 1
    return acc / count


@pytest.mark.validate
@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_vertex_linear_response_vs_vertex_engine(validate, model):
    """vertex_u2 vs the package's VertexEngine (T1s on, mean force removed) at f = 5e-5,
    4 x 4 cells, where the tiling is linear (see the test above). The slowest mode relaxes over
    ~420 time units, so one seed of 2e4 time units scatters by ~8%: 16 seeds give a standard
    error of ~1.2% and the 5% bound is ~4 of them. (8 seeds x 1e4 measured SPVM 0.937 +- 0.027;
    16 seeds x 2e4, seeds 100-107 and 200-207: 1.005 +- 0.024 and 0.987 +- 0.021.)"""
    u2 = np.array([_engine_tiling_u2(model, 5e-5, seed, 2e4) for seed in range(16)])
    pred = theory.vertex_u2(4, 4, 5e-5, 5.0, model)
    assert abs(u2.mean() / pred - 1) < 0.05, (u2.mean(), u2.std(ddof=1) / np.sqrt(16), pred)
