"""Linear response of the hexagonal vertex tiling (openactive.theory.vertex_response).

References kept here: NumPy energy functions of the periodic hexagonal tiling (science §2)
differentiated by finite differences, direct edge sums of the active forces, and (validate
tier) a fixed-topology NumPy vertex integrator and the package's own VertexEngine.
"""

import numpy as np
import pytest
from _response_references import centred_u2, fd_hessian, fourier_block, mean_and_error
from _response_references import min_image as _min_image

from openactive import crystal, theory
from openactive.crystal import triangular_lattice
from openactive.theory.vertex_response import _CELL, _SUB


def _polygon_energy(r, s0, A0=1.0, k=1.0):
    """science §2 cell energy of polygon(s) r, (..., n, 2), summed over the leading axes."""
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
    a = lr.a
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
    for q in crystal.lattice_wavevectors(n_x, n_y, lr.a).reshape(-1, 2)[::3]:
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
    for q in crystal.lattice_wavevectors(n_x, n_y, lr.a).reshape(-1, 2)[1::5]:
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
    for q in crystal.lattice_wavevectors(n_x, n_y, lr.a).reshape(-1, 2)[::4]:
        Uq = np.concatenate([np.exp(-1j * verts[s::2] @ q) @ U[s::2] for s in range(2)])
        cell_q = np.exp(-1j * centres @ q) @ du_cell
        assert np.allclose(lr.centroid_map(q) @ Uq, cell_q, atol=1e-7)


def test_vertex_response_properties():
    jt = theory.VertexLinearResponse(12, 12, 1e-4, 5.0, "jtvm")
    B, mu = jt.elastic_moduli()
    assert 1e-3 < mu < 5e-3 and B > 1.0  # barely rigid at s0 = 3.72 (science §2)
    evals = np.linalg.eigvalsh(jt.dynamical_matrix(jt.wavevectors.reshape(-1, 2)[1:]))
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



def simulate_tiling(n_x, n_y, f, tau, model, *, dt=0.05, t_burn=2000.0, t_run=20000.0, R=8,
                    seed=0):  # fmt: skip
    """Reference NumPy integrator of the vertex model of science §2 with a fixed topology
    (Euler-Maruyama, k = A0 = zeta = 1, s0 = 3.72; no T1 transitions: at f ~ 1e-4 no edge
    comes near the threshold). jtVM tensions are advanced exactly (science §2); SPVM angles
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
            acc += centred_u2(centroids(x[:, cells] + shift) - c0)
            count += 1
    return acc / count


@pytest.mark.validate
@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_vertex_linear_response_vs_reference_simulation(model):
    """vertex_u2 vs the fixed-topology NumPy vertex simulation at f = 5e-5, 4 x 4 cells
    (slowest mode ~ 400 time units; 8 replicas of 2e4 time units, standard error ~1.3%):
    within 5%. The nonlinear correction is ~ -(f/8e-4)^2 for jtVM (-0.4% here, -2% at 1e-4).
    Measured: jtVM 0.983 +- 0.013, SPVM 1.008 +- 0.029 (f = 1e-4)."""
    sim, err = mean_and_error(simulate_tiling(4, 4, 5e-5, 5.0, model, seed=3))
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
def test_vertex_linear_response_vs_vertex_engine(model):
    """vertex_u2 vs the package's VertexEngine (T1s on, mean force removed) at f = 5e-5,
    4 x 4 cells, where the tiling is linear (see the test above). The slowest mode relaxes over
    ~420 time units, so one seed of 2e4 time units scatters by ~8%: 16 seeds give a standard
    error of ~1.2% and the 5% bound is ~4 of them. (8 seeds x 1e4 measured SPVM 0.937 +- 0.027;
    16 seeds x 2e4, seeds 100-107 and 200-207: 1.005 +- 0.024 and 0.987 +- 0.021.)"""
    u2 = np.array([_engine_tiling_u2(model, 5e-5, seed, 2e4) for seed in range(16)])
    pred = theory.vertex_u2(4, 4, 5e-5, 5.0, model)
    assert abs(u2.mean() / pred - 1) < 0.05, (u2.mean(), u2.std(ddof=1) / np.sqrt(16), pred)


def test_slowest_relaxation_time_is_the_shear_wave_of_the_longest_wavelength():
    """zeta / min eigenvalue of D(q) over the mode grid tends to the continuum shear wave at
    q_min = 2 pi / L, 4 zeta N / (sqrt(3) (2 pi)^2 mu), with a lattice correction O((q a)^2)
    that falls as 1/N: 2.3 % at 6 x 6, 0.6 % at 12 x 12, 0.14 % at 24 x 24."""
    from openactive.theory.vertex_response import VertexLinearResponse

    errors = []
    for n in (6, 12, 24):
        lr = VertexLinearResponse(n, n, 0.02, 5.0)
        mu = lr.elastic_moduli()[1]
        continuum = 4.0 * n * n / (np.sqrt(3.0) * (2.0 * np.pi) ** 2 * mu)
        errors.append(lr.slowest_relaxation_time() / continuum - 1.0)
    assert all(e > 0 for e in errors)  # the lattice's shear wave is softer than the continuum's
    assert errors[0] < 0.03 and errors[2] < 0.002
    assert errors[1] / errors[2] == pytest.approx(4.0, rel=0.1)  # O(1/N): 4x per doubling
