"""Linear response of the disk crystal (openactive.theory.disk_response).

References kept here: a NumPy energy of the disk packing (science §1) differentiated by finite
differences, a direct pair sum of the linearised pABP force, the mode sum rebuilt in real
space, an OpenMM run and (validate tier) a NumPy integrator of the nonlinear disk model.
"""

import numpy as np
import pytest
from _response_references import centred_u2, fd_hessian, fourier_block, mean_and_error
from _response_references import min_image as _min_image

from openactive import crystal, theory
from openactive.crystal import lattice_spacing, triangular_lattice


def disk_energy(x, box, D=2.0, k=1.0):
    """science §1: sum over unordered pairs of (k/2)(D - r)^2 Theta(D - r), minimum image."""
    d = _min_image(x[None, :, :] - x[:, None, :], box)
    r = np.hypot(d[..., 0], d[..., 1])
    iu = np.triu_indices(len(x), 1)
    r = r[iu]
    return 0.5 * k * np.sum(np.where(r < D, (D - r) ** 2, 0.0))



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
    Dprime = 3.0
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
            if r < Dprime:
                lam[mu] += f * (n[mu] - n[nu_]) * (1 - r / Dprime)
    assert np.allclose(lam.sum(0), 0.0, atol=1e-12)  # action = reaction
    qs = crystal.lattice_wavevectors(n_x, n_y, a).reshape(-1, 2)
    F = np.exp(-1j * qs @ r0.T)
    assert np.allclose(F @ lam, f * theory.pabp_kernel(qs, a, Dprime)[:, None] * (F @ n),
                       atol=1e-10)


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
    inner = r < 0.5 * min(lr.box) - 1e-9  # at exactly L/2, +-r are one min-image pair
    assert inner.sum() == r.size - 1 > 3
    n = lr.c_q0(counts=True)[2]
    for shell, c, k in zip(r[inner], C[inner], n[inner], strict=True):  # below half the box
        pairs = np.isclose(d, shell)
        assert pairs.sum() == 64 * k  # each particle has k partners at that distance
        var = 2 * G[0, 0] - 2 * G[pairs]
        assert c == pytest.approx(np.mean(np.exp(-var / 2)), rel=1e-10)
    assert np.all(np.diff(C) < 1e-12) or C[-1] < C[0]


@pytest.mark.parametrize("n_x, n_y", [(12, 8), (9, 14)])
def test_c_q0_of_the_fft_matches_the_direct_mode_sum(n_x, n_y):
    """c_q0 sums the modes by FFT (odd rows with their half-column phase): against the direct
    sum (2/N) sum_q w(q) (1 - cos(i theta_1 + j theta_2)) per lattice separation, averaged
    per shell, on boxes not square, with n_x odd too, and a Bragg vector not on an axis."""
    lr = theory.DiskLinearResponse(n_x, n_y, 0.03, 25.0, "pabp")
    q0 = 4 * np.pi / (np.sqrt(3) * lr.a) * np.array([np.cos(np.pi / 6), np.sin(np.pi / 6)])
    r, C = lr.c_q0(q0)
    w = np.real(np.einsum("i,...ij,j->...", q0, lr.covariance, q0))
    t1, t2 = crystal.mode_phases(n_x, n_y)
    vecs = theory.neighbour_vectors(lr.a, 0.5 * min(lr.box) + 1e-9)
    basis = np.array([[lr.a, 0.0], [lr.a / 2, lr.a * np.sqrt(3) / 2]])
    ij = np.rint(vecs @ np.linalg.inv(basis))
    dist = np.round(np.hypot(vecs[:, 0], vecs[:, 1]), 9)
    for shell, c in zip(r, C, strict=True):
        vals = [np.exp(-np.mean(w * (1 - np.cos(i * t1 + j * t2)))) for i, j in ij[dist == shell]]
        assert c == pytest.approx(np.mean(vals), rel=1e-12)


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
    """The fit-free prediction vs the nonlinear model at f = 0.01, tau = 2 (the README quotes
    these numbers). Measured here: pABP N = 256 ratio 1.000 +- 0.006, ABP N = 64 ratio
    1.013 +- 0.023 (block errors). The 5 % bound is >= 2 block errors for ABP and ~8 for pABP;
    the seed is fixed, so the check is deterministic."""
    tau = 2.0
    predicted = theory.disk_u2(n, n, 0.01, tau, model=model)
    measured, error = _simulated_u2(model, n, tau, T)
    assert error < 0.025 * predicted  # the run is long enough for a 5% test to mean something
    assert measured == pytest.approx(predicted, rel=0.05)



def simulate_disks(n_x, n_y, f, tau, model, *, dt=0.02, t_burn=250.0, t_run=2000.0, R=16,
                   seed=0, series=False):  # fmt: skip
    """Reference NumPy integrator of the nonlinear disk model of science §1 (Euler-Maruyama,
    zeta = k = 1, D = 2, D' = 3, phi = 1), R independent replicas from the lattice with
    uniform random angles. The pair list is fixed at the lattice's pairs within D' (valid
    while no particle moves by ~(sqrt(3) a - D')/2 = 0.15, true at f = 0.01).

    Returns:
        ``(R,)`` time-averaged <u^2> of each replica (centre-of-mass drift removed); with
        ``series``, ``(times, (R, n_samples) <u^2>)`` at every sample instead (one per time
        unit, the first a step after t_burn).
    """
    from scipy.sparse import coo_matrix

    D, Dprime = 2.0, 3.0
    a = lattice_spacing(1.0, D)
    r0, box = triangular_lattice(n_x, n_y, a)
    N = len(r0)
    L = np.asarray(box)
    d0 = _min_image(r0[None, :, :] - r0[:, None, :], box)
    i, j = np.nonzero(np.triu(np.hypot(d0[..., 0], d0[..., 1]) < Dprime, 1))
    P = len(i)
    M = coo_matrix(
        (np.r_[np.ones(P), -np.ones(P)], (np.r_[i, j], np.r_[np.arange(P), np.arange(P)])),
        shape=(N, P),
    ).tocsr()
    rng = np.random.default_rng(seed)
    x = np.broadcast_to(r0, (R, N, 2)).copy()
    theta = rng.uniform(0, 2 * np.pi, size=(R, N))
    n_burn, n_run, every = int(t_burn / dt), int(t_run / dt), int(1.0 / dt)
    acc, count, samples, times = np.zeros(R), 0, [], []
    for step in range(n_burn + n_run):
        d = x[:, j] - x[:, i]
        d -= L * np.round(d / L)
        r = np.hypot(d[..., 0], d[..., 1])
        v = (-np.clip(D - r, 0.0, None) / r)[..., None] * d  # repulsion on i (pair vector)
        n = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        if model == "pabp":
            v += f * (np.clip(1 - r / Dprime, 0.0, None))[..., None] * (n[:, i] - n[:, j])
        F = (M @ v.transpose(1, 0, 2).reshape(P, 2 * R)).reshape(N, R, 2).transpose(1, 0, 2)
        if model == "abp":
            F += f * n
        x += dt * F
        theta += np.sqrt(dt / tau) * rng.standard_normal((R, N))
        if step >= n_burn and (step - n_burn) % every == 0:
            u2 = centred_u2(x - r0)
            acc += u2
            count += 1
            samples.append(u2)
            times.append((step + 1) * dt)
    if series:
        return np.asarray(times), np.stack(samples, axis=1)
    return acc / count


@pytest.mark.validate
@pytest.mark.parametrize("model", ["pabp", "abp"])
def test_linear_response_vs_reference_simulation(model):
    """disk_u2 vs the NumPy reference simulation at f = 0.01, N = 256: within 5%.

    The error bar is the standard error over 16 independent replicas (2000 time units each);
    the Euler bias at dt = 0.02 is below 0.3% (checked against dt = 0.01). Measured:
    pABP 0.9996 +- 0.0026, ABP 0.969 +- 0.019 (this seed; 0.988 +- 0.011 over 4000 units)."""
    sim, err = mean_and_error(simulate_disks(16, 16, 0.01, 25.0, model, seed=11))
    pred = theory.disk_u2(16, 16, 0.01, 25.0, model)
    assert abs(sim / pred - 1) < 0.05, (sim, err, pred)
    assert abs(sim - pred) < 4 * err + 0.01 * pred, (sim, err, pred)


def test_transient_u2_vs_reference_simulation():
    """u2_at(t): <u^2> of crystals started on the lattice with random angles rises as the
    linear response says, against 64 replicas of the NumPy reference integrator (ABP, N = 256,
    f = 0.01, tau = 25: the rise takes ~50 time units, where u2_at goes from 0.06 to 0.9 of
    its stationary value). Tolerance: 4 standard errors over replicas plus 2 % (nonlinearity
    at f = 0.01 ~1 %, Euler at dt = 0.02 < 0.3 %); a stationary prediction misses by > 30 %
    at t <= 10."""
    t, u2 = simulate_disks(16, 16, 0.01, 25.0, "abp", t_burn=0.0, t_run=41.0, R=64, seed=5,
                           series=True)
    lr = theory.DiskLinearResponse(16, 16, 0.01, 25.0, "abp")
    pick = [int(np.argmin(np.abs(t - x))) for x in (2.0, 5.0, 10.0, 20.0, 40.0)]
    pred = lr.u2_at(t[pick])
    mean = u2[:, pick].mean(axis=0)
    err = u2[:, pick].std(axis=0, ddof=1) / np.sqrt(u2.shape[0])
    assert np.all(np.abs(mean - pred) < 4 * err + 0.02 * pred), (t[pick], mean, err, pred)
    assert np.all(pred[:3] < 0.7 * lr.u2)  # the test tells a rise from the stationary value

