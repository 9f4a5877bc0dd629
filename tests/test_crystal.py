"""openactive.crystal against independent references: explicit loops, direct sums, exact cases."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from openactive import crystal


def _sites_by_loops(n_x, n_y, a):
    sites = []
    for row in range(n_y):
        for col in range(n_x):
            sites.append(((col + (row % 2) / 2 + 0.25) * a, (row + 0.5) * a * np.sqrt(3) / 2))
    return np.array(sites)


@pytest.mark.parametrize("shape", [(1, 2), (3, 4), (6, 6), (7, 10)])
def test_sites_numbering_and_box(shape):
    n_x, n_y = shape
    a = 1.37
    r, box = crystal.triangular_lattice(n_x, n_y, a)
    np.testing.assert_allclose(r, _sites_by_loops(n_x, n_y, a), rtol=0, atol=1e-14)
    assert box == pytest.approx((n_x * a, n_y * a * np.sqrt(3) / 2), rel=1e-15)
    assert crystal.lattice_box(n_x, n_y, a) == pytest.approx(box, rel=1e-15)


def test_every_site_has_six_neighbours_at_the_spacing():
    n_x, n_y, a = 6, 6, 0.8
    r, box = crystal.triangular_lattice(n_x, n_y, a)
    d = crystal.minimum_image(r[:, None, :] - r[None, :, :], box)
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    assert np.allclose(dist.min(axis=1), a)
    assert np.all(np.sum(np.isclose(dist, a), axis=1) == 6)


def test_minimum_image_is_the_closest_periodic_image():
    rng = np.random.default_rng(3)
    box = (2.5, 1.7)
    d = rng.uniform(-7, 7, size=(200, 2))
    got = crystal.minimum_image(d, box)
    for di, gi in zip(d, got, strict=True):
        images = [di + (i * box[0], j * box[1]) for i in range(-4, 5) for j in range(-4, 5)]
        best = min(images, key=lambda v: np.hypot(*v))
        np.testing.assert_allclose(gi, best, atol=1e-12)


def test_spacings_are_distinct_and_exact():
    # phi = N pi (D/2)^2 / (Lx Ly) on the lattice of spacing lattice_spacing(phi, D)
    for phi, D in [(1.0, 2.0), (0.7, 1.0), (1.9, 2.0)]:
        a = crystal.lattice_spacing(phi, D)
        Lx, Ly = crystal.lattice_box(8, 6, a)
        assert 48 * np.pi * (D / 2) ** 2 / (Lx * Ly) == pytest.approx(phi, rel=1e-14)
        assert crystal.spacing_from_density((Lx, Ly), 48) == pytest.approx(a, rel=1e-14)
        assert crystal.mean_distance((Lx, Ly), 48) == pytest.approx(
            a * (np.sqrt(3) / 2) ** 0.5, rel=1e-14)
    # a hexagon of unit area: a^2 sqrt(3)/2 = 1
    assert crystal.spacing_from_area(1.0) ** 2 * np.sqrt(3) / 2 == pytest.approx(1.0, rel=1e-15)
    assert crystal.mean_distance((4.0, 9.0), 4) == 3.0
    with pytest.raises(ValueError, match="box"):
        crystal.mean_distance((0.0, 1.0), 4)
    with pytest.raises(ValueError, match="integer >= 1"):
        crystal.mean_distance((1.0, 1.0), 0)


def test_reciprocal_vectors_and_bragg_peak():
    a = 1.3
    b = crystal.reciprocal_vectors(a)
    e = crystal.bond_vectors(a)
    np.testing.assert_allclose(b @ e[:2].T, 2 * np.pi * np.eye(2), atol=1e-12)
    np.testing.assert_allclose(np.hypot(*b.T), crystal.bragg_peak(a), rtol=1e-14)
    # the Bragg peak: every site in phase, |sum_j exp(-i q . r_j)|^2 = N^2 (direct sum)
    r, _ = crystal.triangular_lattice(6, 4, a)
    for q in (b[0], b[1], b[0] + b[1]):
        assert abs(np.sum(np.exp(-1j * r @ q))) ** 2 == pytest.approx(24**2, rel=1e-12)
    assert crystal.bragg_peak(1.0) == pytest.approx(7.2551974569, rel=1e-10)
    np.testing.assert_allclose(np.hypot(*e.T), a)


@pytest.mark.parametrize("shape", [(4, 6), (5, 8), (8, 8)])
def test_wavevectors_by_loops_and_distinct_modes(shape):
    n_x, n_y = shape
    a = 1.1
    Lx, Ly = crystal.lattice_box(n_x, n_y, a)
    q = crystal.lattice_wavevectors(n_x, n_y, a)
    assert q.shape == (n_y, n_x, 2)
    for n, m in itertools.product(range(n_y), range(n_x)):
        np.testing.assert_allclose(q[n, m], (2 * np.pi * m / Lx, 2 * np.pi * n / Ly), rtol=1e-15)
    half = crystal.lattice_wavevectors(n_x, n_y, a, half=True)
    np.testing.assert_array_equal(half, q[:, : n_x // 2 + 1])
    # the N vectors are distinct modulo the reciprocal lattice: distinct phase patterns
    r, _ = crystal.triangular_lattice(n_x, n_y, a)
    patterns = {tuple(np.round(np.exp(-1j * r @ v), 8)) for v in q.reshape(-1, 2)}
    assert len(patterns) == n_x * n_y


def _brute_reduce(q, a):
    """Smallest |q + G| over G in a wide window; ties to the smallest qx, then qy."""
    b = crystal.reciprocal_vectors(a)
    cands = [q + i * b[0] + j * b[1] for i in range(-8, 9) for j in range(-8, 9)]
    norm = min(np.hypot(*c) for c in cands)
    tied = [c for c in cands if np.hypot(*c) <= norm + 1e-9]
    return min(tied, key=lambda c: (round(c[0], 9), round(c[1], 9)))


def test_brillouin_zone_reduce_against_brute_force():
    a = 0.9
    rng = np.random.default_rng(1)
    q = rng.uniform(-25, 25, size=(300, 2))
    got = crystal.brillouin_zone_reduce(q, a)
    for qi, gi in zip(q, got, strict=True):
        np.testing.assert_allclose(gi, _brute_reduce(qi, a), atol=1e-9)


@pytest.mark.parametrize("shape", [(6, 6), (4, 6), (8, 4)])
def test_reduced_grid_is_canonical_on_the_zone_boundary(shape):
    n_x, n_y = shape
    a = 1.0
    q = crystal.lattice_wavevectors(n_x, n_y, a, reduce=True).reshape(-1, 2)
    raw = crystal.lattice_wavevectors(n_x, n_y, a).reshape(-1, 2)
    b = crystal.reciprocal_vectors(a)
    for qi, ri in zip(q, raw, strict=True):
        np.testing.assert_allclose(qi, _brute_reduce(ri, a), atol=1e-9)
        # the same answer from another representative of the mode
        np.testing.assert_allclose(crystal.brillouin_zone_reduce(ri + 2 * b[0] - b[1], a), qi,
                                   atol=1e-9)


def test_mode_phases_and_laplacian_symbol():
    n_x, n_y, a = 6, 4, 1.4
    q = crystal.lattice_wavevectors(n_x, n_y, a)
    e = crystal.bond_vectors(a)
    theta1, theta2 = crystal.mode_phases(n_x, n_y)
    np.testing.assert_allclose(theta1, q @ e[0], atol=1e-13)
    np.testing.assert_allclose(theta2, q @ e[1], atol=1e-13)
    Q2 = crystal.lattice_laplacian_symbol(theta1, theta2)
    direct = 2 * sum(1 - np.cos(q @ ea) for ea in e)
    np.testing.assert_allclose(Q2, direct, atol=1e-13)
    # Q^2 ~ (3/2) a^2 |q|^2 at small q; largest value 9 at the zone corner
    small = np.array([1e-4, 2e-4])
    Q2s = crystal.lattice_laplacian_symbol(small @ e[0], small @ e[1])
    assert Q2s == pytest.approx(1.5 * a**2 * small @ small, rel=1e-6)
    K = np.array([4 * np.pi / (3 * a), 0.0])
    assert crystal.lattice_laplacian_symbol(K @ e[0], K @ e[1]) == pytest.approx(9.0)


@pytest.mark.parametrize("shape", [(5, 4), (6, 6)])
def test_lattice_fft_is_the_direct_sum_and_inverts(shape):
    n_x, n_y = shape
    a = 1.2
    r, _ = crystal.triangular_lattice(n_x, n_y, a)
    q = crystal.lattice_wavevectors(n_x, n_y, a).reshape(-1, 2)
    rng = np.random.default_rng(n_x)
    w = rng.standard_normal((3, n_x * n_y))
    direct = np.exp(-1j * q @ (r - r[0]).T) @ w.T  # (N modes, 3)
    got = crystal.lattice_fft(w.reshape(3, n_y, n_x), n_x, n_y)
    np.testing.assert_allclose(got.reshape(3, -1).T, direct, atol=1e-11)
    half = crystal.lattice_fft(w.reshape(3, n_y, n_x), n_x, n_y, half=True)
    np.testing.assert_allclose(half, got[..., : n_x // 2 + 1], atol=1e-11)
    np.testing.assert_allclose(crystal.lattice_ifft(half, n_x, n_y, half=True),
                               w.reshape(3, n_y, n_x), atol=1e-13)
    np.testing.assert_allclose(crystal.lattice_ifft(got, n_x, n_y), w.reshape(3, n_y, n_x),
                               atol=1e-13)
    # the staggered phase is the odd-row half-column shift
    phase = crystal.staggered_phase(n_x, n_y)
    np.testing.assert_allclose(phase[1], np.exp(-1j * np.pi * np.arange(n_x) / n_x))
    np.testing.assert_allclose(phase[0], 1.0)


def test_shape_errors_name_the_rule():
    with pytest.raises(ValueError, match="even n_y"):
        crystal.triangular_lattice(4, 3, 1.0)
    with pytest.raises(ValueError, match="even n_y"):
        crystal.lattice_wavevectors(4, 0)
    with pytest.raises(ValueError, match="site grid"):
        crystal.lattice_fft(np.zeros((4, 5)), 4, 4)


def test_nearest_lattice_vector_against_a_brute_force_search():
    """The nearest of every n_1 e_1 + n_2 e_2 with |n| <= 14 (all within reach of
    |d| <= 6 sqrt(2) a), for random points over many cells, the sites themselves and a point
    half-way between two sites."""
    a = 1.7
    rng = np.random.default_rng(3)
    d = rng.uniform(-6 * a, 6 * a, (2000, 2))
    E = crystal.bond_vectors(a)
    sites = np.array([n1 * E[0] + n2 * E[1] for n1, n2 in itertools.product(range(-14, 15),
                                                                              repeat=2)])
    nearest = sites[np.argmin(((d[:, None] - sites[None]) ** 2).sum(-1), axis=1)]
    got = crystal.nearest_lattice_vector(d, a)
    np.testing.assert_allclose(got, nearest, atol=1e-12)
    assert got.shape == d.shape
    # sites map to themselves, and a stack keeps its shape
    np.testing.assert_allclose(crystal.nearest_lattice_vector(sites[None], a)[0], sites,
                               atol=1e-12)
    # half-way between two sites either is nearest: the distance is what is unique
    mid = 0.5 * (E[0] + E[1])[None]
    assert np.hypot(*(mid - crystal.nearest_lattice_vector(mid, a))[0]) == pytest.approx(a / 2)
