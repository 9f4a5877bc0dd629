"""S(q), radial average and first peak against direct sums written here (science §4)."""

import numpy as np
import pytest

from openactive.analysis import first_peak, radial_average, reciprocal_grid, structure_factor
from openactive.crystal import triangular_lattice


def direct_S(positions, q):
    """Reference: the O(N M) sum |sum_j exp(-i q.r_j)|^2 / N, one wavevector at a time."""
    out = np.empty(len(q))
    for k, qk in enumerate(q):
        out[k] = np.abs(np.exp(-1j * positions @ qk).sum()) ** 2 / len(positions)
    return out


def jittered_lattice(n_x, n_y, a, amp, seed):
    r, box = triangular_lattice(n_x, n_y, a)
    rng = np.random.default_rng(seed)
    return r + amp * rng.standard_normal(r.shape), box


def test_grid_is_every_wavevector_up_to_q_max():
    box, q_max = (7.3, 5.1), 4.0
    q, index = reciprocal_grid(box, q_max)
    expected = [
        (m, n)
        for m in range(-10, 11)
        for n in range(-10, 11)
        if 0 < np.hypot(2 * np.pi * m / box[0], 2 * np.pi * n / box[1]) <= q_max
    ]
    assert sorted(map(tuple, index.tolist())) == sorted(expected)
    np.testing.assert_allclose(q, 2 * np.pi * index / np.array(box))


@pytest.mark.parametrize("kind", ["random", "lattice"])
def test_matches_direct_sum(kind):
    rng = np.random.default_rng(1)
    if kind == "random":
        box = (13.0, 9.0)
        r = rng.uniform(0, 1, (400, 2)) * box
    else:  # near-hyperuniform: many small S values, the hard case for relative accuracy
        r, box = jittered_lattice(12, 14, 1.9, 0.05, 2)
    q, S = structure_factor(r, box, 6.0)
    ref = direct_S(r, q)
    # finufft eps = 1e-12 (relative l2 of the transform) gives |dF| ~ 1e-12 sqrt(N M), so the
    # relative error of S = |F|^2/N is ~ 2e-12 sqrt(M) |F_rms| / |F| << 1e-6 even for the
    # smallest S here (>= 1e-5); 1e-6 is the contract of the analysis layer.
    assert S.min() > 0
    np.testing.assert_allclose(S, ref, rtol=1e-6, atol=0)


def test_periodic_images_and_frame_average():
    r, box = jittered_lattice(8, 8, 1.0, 0.1, 3)
    q, S = structure_factor(r, box, 8.0)
    shifted = r + np.array([3 * box[0], -2 * box[1]])
    _, S_shift = structure_factor(shifted, box, 8.0)
    # identical up to the NUFFT tolerance (positions are folded into the box first)
    np.testing.assert_allclose(S_shift, S, rtol=1e-8, atol=1e-12)
    r2, _ = jittered_lattice(8, 8, 1.0, 0.1, 4)
    _, S2 = structure_factor(r2, box, 8.0)
    _, S_avg = structure_factor(np.stack([r, r2]), box, 8.0)
    np.testing.assert_allclose(S_avg, 0.5 * (S + S2), rtol=1e-10)


def test_radial_average_against_loop():
    rng = np.random.default_rng(5)
    q = rng.uniform(-1, 1, (300, 2))
    values = rng.uniform(0, 1, 300)
    dq = 0.05
    centres, mean = radial_average(q, values, dq)
    qn = np.hypot(q[:, 0], q[:, 1])
    for c, m in zip(centres, mean, strict=True):
        inside = np.abs(qn - c) < dq / 2
        assert inside.any()
        assert m == pytest.approx(values[inside].mean(), rel=1e-12)
    assert np.all(np.diff(centres) > 0)


def test_first_peak_of_perfect_lattice():
    a = 1.9
    r, box = triangular_lattice(12, 12, a)
    q, S = structure_factor(r, box, 5.0)
    q0 = first_peak(q, S)
    # first reciprocal shell of a lattice with a bond along x: |q0| = 4 pi / (a sqrt 3), at
    # +-30, +-90, +-150 degrees; the tie-break picks +30 degrees
    assert np.hypot(*q0) == pytest.approx(4 * np.pi / (a * np.sqrt(3)), rel=1e-12)
    assert np.degrees(np.arctan2(q0[1], q0[0])) == pytest.approx(30.0, abs=1e-9)
    assert S.max() == pytest.approx(len(r), rel=1e-9)


def test_bad_arguments():
    r = np.zeros((4, 2))
    with pytest.raises(ValueError, match="q_max"):
        structure_factor(r, (1.0, 1.0), -1.0)
    with pytest.raises(ValueError, match="shape"):
        structure_factor(np.zeros((4, 3)), (1.0, 1.0), 5.0)
    with pytest.raises(ValueError, match="NaN"):
        structure_factor(np.full((4, 2), np.nan), (1.0, 1.0), 5.0)
    with pytest.raises(ValueError, match="dq"):
        radial_average(np.ones((3, 2)), np.ones(3), 0.0)


def test_static_structure_factor_accumulates_like_the_function():
    from openactive import NotComputedError
    from openactive.analysis import StaticStructureFactor

    r, box = triangular_lattice(8, 6, 1.3)
    rng = np.random.default_rng(2)
    frames = r + 0.1 * rng.standard_normal((3,) + r.shape)
    sf = StaticStructureFactor(q_max=6.0, dq=0.05)
    with pytest.raises(NotComputedError, match="compute"):
        _ = sf.S_q
    sf.compute((box, frames[0]))
    for f in frames[1:]:
        sf.compute((box, f), reset=False)
    q, S = structure_factor(frames, box, 6.0)
    np.testing.assert_allclose(sf.q, q)
    np.testing.assert_allclose(sf.S_q, S, rtol=1e-12)
    assert sf.n_frames == 3
    np.testing.assert_allclose(sf.S_radial, radial_average(q, S, 0.05)[1], rtol=1e-12)
    np.testing.assert_array_equal(sf.q0, first_peak(q, S))
    # reset starts again; a stack in one call equals the frames one by one
    sf.compute((box, frames))
    np.testing.assert_allclose(sf.S_q, S, rtol=1e-12)
    again = eval(repr(sf), {"StaticStructureFactor": StaticStructureFactor})
    assert (again.q_max, again.dq, again.eps) == (6.0, 0.05, 1e-12)
    with pytest.raises(ValueError, match="q_max"):
        StaticStructureFactor(q_max=-1.0)


def test_radial_average_counts():
    rng = np.random.default_rng(6)
    q = rng.uniform(-1, 1, (300, 2))
    values = rng.uniform(0, 1, 300) + 1j * rng.uniform(0, 1, 300)
    dq = 0.05
    centres, mean = radial_average(q, values, dq)
    c2, m2, n = radial_average(q, values, dq, counts=True)
    np.testing.assert_array_equal(c2, centres)
    np.testing.assert_array_equal(m2, mean)
    qn = np.hypot(q[:, 0], q[:, 1])
    expected = [np.count_nonzero(np.abs(qn - c) < dq / 2) for c in centres]
    np.testing.assert_array_equal(n, expected)
    assert n.dtype == np.int64 and n.sum() == len(q) and np.all(n >= 1)
