"""Displacements and <|u_q|^2> against the direct O(N M) sum (science §3, §4)."""

import numpy as np
import pytest

from openactive import crystal
from openactive.analysis import (
    displacement_spectrum,
    displacements,
    mean_u2,
    nearest_site_displacements,
)
from openactive.crystal import triangular_lattice


def test_displacements_remove_the_drift():
    r0, box = triangular_lattice(4, 6, 1.3)
    rng = np.random.default_rng(0)
    u_true = 0.1 * rng.standard_normal((3,) + r0.shape)
    u_true -= u_true.mean(axis=1, keepdims=True)
    drift = np.array([[0.5, -0.2]])[:, None, :] * np.arange(3)[:, None, None]
    u = displacements(r0 + u_true + drift, r0)
    np.testing.assert_allclose(u, u_true, atol=1e-14)
    np.testing.assert_allclose(u.sum(axis=1), 0.0, atol=1e-13)
    # wrapped positions with the box: minimum image first
    u_wrapped = displacements(np.mod(r0 + u_true, box), r0, box=box)
    np.testing.assert_allclose(u_wrapped, u_true, atol=1e-13)
    assert mean_u2(u) == pytest.approx(np.mean(np.sum(u_true**2, axis=-1)))


@pytest.mark.parametrize("shape", [(6, 4), (5, 8)])
def test_spectrum_matches_direct_sum(shape):
    n_x, n_y = shape
    a = 1.7
    r0, box = triangular_lattice(n_x, n_y, a)
    rng = np.random.default_rng(n_x)
    u = rng.standard_normal((2,) + r0.shape)
    q, u2q = displacement_spectrum(u, n_x, n_y, box=box)
    assert q.shape == (n_x * n_y - 1, 2)
    # reference: u_q = sum_i exp(-i q . r_i^0) u_i at the returned q, averaged over frames
    phase = np.exp(-1j * (q @ r0.T))  # (M, N)
    ref = np.mean([np.sum(np.abs(phase @ frame) ** 2, axis=1) for frame in u], axis=0)
    np.testing.assert_allclose(u2q, ref, rtol=1e-10)


def test_spectrum_wavevectors_are_the_reduced_lattice_modes():
    n_x, n_y, a = 6, 8, 1.3
    _, box = triangular_lattice(n_x, n_y, a)
    q, _ = displacement_spectrum(np.zeros((n_x * n_y, 2)), n_x, n_y, box=box)
    grid = crystal.lattice_wavevectors(n_x, n_y, a, reduce=True)  # [n, m]
    # flattened with m slowest, q = 0 left out
    np.testing.assert_array_equal(q, np.swapaxes(grid, 0, 1).reshape(-1, 2)[1:])
    # the default box is the unit-spacing lattice
    q1, _ = displacement_spectrum(np.zeros((n_x * n_y, 2)), n_x, n_y)
    np.testing.assert_allclose(q1, q * a, rtol=1e-12, atol=1e-14)
    with pytest.raises(ValueError, match="not the box"):
        displacement_spectrum(np.zeros((n_x * n_y, 2)), n_x, n_y, box=(box[0], 2 * box[1]))


def test_long_wave_mode():
    # a uniform shear-free plane wave u_i = A cos(q.r_i^0) puts all its power at +-q
    n_x, n_y = 8, 8
    r0, box = triangular_lattice(n_x, n_y, 1.0)
    qw = 2 * np.pi * np.array([1.0 / box[0], 0.0])
    u = np.zeros_like(r0)
    u[:, 0] = 0.1 * np.cos(r0 @ qw)
    q, u2q = displacement_spectrum(u, n_x, n_y, box=box)
    top = np.argsort(u2q)[-2:]
    np.testing.assert_allclose(np.sort(np.abs(q[top, 0])), [qw[0], qw[0]], rtol=1e-12)
    assert u2q[top].sum() == pytest.approx(np.sum(np.abs(u) ** 2) * len(r0), rel=1e-10)


def test_shape_checks():
    with pytest.raises(ValueError, match="lattice"):
        displacement_spectrum(np.zeros((10, 2)), 4, 4)
    with pytest.raises(ValueError, match="even"):
        displacement_spectrum(np.zeros((12, 2)), 4, 3)


def test_displacement_spectrum_object_accumulates_frames():
    from openactive import NotComputedError
    from openactive.analysis import DisplacementSpectrum

    n_x, n_y = 6, 4
    r0, box = triangular_lattice(n_x, n_y, 1.4)
    rng = np.random.default_rng(5)
    pos = r0 + 0.1 * rng.standard_normal((4,) + r0.shape)
    ds = DisplacementSpectrum(r0, n_x, n_y, box, dq=0.1)
    with pytest.raises(NotComputedError):
        _ = ds.u2q
    ds.compute((box, pos[:1]))
    ds.compute((box, pos[1:]), reset=False)
    u = displacements(pos, r0)
    q, u2q = displacement_spectrum(u, n_x, n_y, box=box)
    np.testing.assert_allclose(ds.q, q)
    np.testing.assert_allclose(ds.u2q, u2q, rtol=1e-12)
    assert ds.u2 == pytest.approx(mean_u2(u), rel=1e-13)
    assert ds.n_frames == 4
    assert "n_x=6, n_y=4" in repr(ds)
    with pytest.raises(ValueError, match="lattice"):
        DisplacementSpectrum(r0[:-1], n_x, n_y, box)


def test_nearest_site_displacements_undo_moves_by_lattice_vectors():
    """Small displacements, then some particles moved on by random lattice vectors, frame by
    frame in a stack: the nearest-site displacements are the small ones (recentred), and
    ``changed`` marks exactly the moved particles."""
    a = 1.3
    rng = np.random.default_rng(5)
    small = 0.2 * a * rng.uniform(-1, 1, (3, 400, 2))  # |u| < a / 2 (0.28 a at most)
    E = crystal.bond_vectors(a)
    n = rng.integers(-3, 4, (3, 400, 2)) * (rng.random((3, 400, 1)) < 0.3)
    moved = small + n[..., :1] * E[0] + n[..., 1:] * E[1]
    site, changed = nearest_site_displacements(moved, a)
    np.testing.assert_allclose(site, small - small.mean(axis=1, keepdims=True), atol=1e-12)
    np.testing.assert_array_equal(changed, np.any(n != 0, axis=-1))
    assert 0.2 < changed.mean() < 0.35
