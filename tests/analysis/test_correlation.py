"""C(r) against the direct O(N^2) pair sum written here (science §4)."""

import numpy as np
import pytest

from openactive.analysis import correlation
from openactive.crystal import triangular_lattice


def direct_C(positions, box, values, r_max, dr):
    """Reference: every ordered pair i != j, minimum image, binned in [k dr, (k+1) dr)."""
    n_bins = int(np.floor(r_max / dr + 1e-9))
    L = np.array(box)
    num = np.zeros(n_bins, dtype=complex)
    cnt = np.zeros(n_bins)
    for i in range(len(positions)):
        d = positions - positions[i]
        d -= L * np.round(d / L)
        r = np.hypot(d[:, 0], d[:, 1])
        k = np.floor(r / dr).astype(int)
        ok = (np.arange(len(positions)) != i) & (k < n_bins)
        np.add.at(num, k[ok], values[i] * np.conj(values[ok]))
        np.add.at(cnt, k[ok], 1.0)
    with np.errstate(invalid="ignore"):
        return (np.arange(n_bins) + 0.5) * dr, num / cnt


def sample(seed=0):
    r, box = triangular_lattice(14, 10, 1.3)
    rng = np.random.default_rng(seed)
    r = r + 0.2 * rng.standard_normal(r.shape)
    values = np.exp(1j * rng.uniform(0, 2 * np.pi, len(r))) * rng.uniform(0.5, 1, len(r))
    return r, box, values


@pytest.mark.parametrize("dr", [0.05, 0.37])
def test_matches_direct_pair_sum(dr):
    r, box, v = sample()
    r_max = 0.5 * min(box)
    rr, C = correlation(r, box, v, r_max, dr)
    rd, Cd = direct_C(r, box, v, r_max, dr)
    np.testing.assert_allclose(rr, rd)
    np.testing.assert_array_equal(np.isnan(C), np.isnan(Cd))
    assert np.nanmax(np.abs(Cd.imag)) < 1e-12  # the ordered sum is real
    # exact pair enumeration: only summation order differs
    np.testing.assert_allclose(C, Cd.real, rtol=1e-10, atol=1e-12, equal_nan=True)


def test_channels_frames_and_periodic_images():
    r, box, v = sample(1)
    r2, _, v2 = sample(2)
    r_max, dr = 4.0, 0.1
    _, C1 = correlation(r, box, v, r_max, dr)
    _, C2 = correlation(r2, box, v2, r_max, dr)
    _, C_both = correlation(np.stack([r, r2]), box, np.stack([v, v2]), r_max, dr)
    # frame average of C, over the frames that have a pair in the bin
    with np.errstate(invalid="ignore"):
        expected = np.where(np.isnan(C1), C2, np.where(np.isnan(C2), C1, 0.5 * (C1 + C2)))
    np.testing.assert_allclose(C_both, expected, equal_nan=True, rtol=1e-12)
    _, Ck = correlation(r, box, np.column_stack([v, v.real, v**2]), r_max, dr)
    np.testing.assert_allclose(Ck[:, 0], C1, equal_nan=True, rtol=1e-12)
    np.testing.assert_allclose(
        Ck[:, 1], correlation(r, box, v.real, r_max, dr)[1], equal_nan=True, rtol=1e-12
    )
    # a shift by box vectors gives the same pairs; float rounding of the wrapped positions may
    # move a pair across a bin edge only if it sits within ~1e-14 of it (none here)
    _, C_shift = correlation(r + np.array([2 * box[0], -box[1]]), box, v, r_max, dr)
    np.testing.assert_allclose(C_shift, C1, equal_nan=True, rtol=1e-10)
    # a constant field is perfectly correlated wherever there are pairs
    _, C_one = correlation(r, box, np.ones(len(r)), r_max, dr)
    assert np.allclose(C_one[np.isfinite(C_one)], 1.0)


def test_large_cells_count_every_pair_once():
    # few cells per side (the offsets wrap onto the same cell): still every pair exactly once
    rng = np.random.default_rng(3)
    box = (6.0, 6.5)
    r = rng.uniform(0, 1, (60, 2)) * box
    v = rng.standard_normal(60) + 1j * rng.standard_normal(60)
    rr, C = correlation(r, box, v, 3.0, 0.5)
    _, Cd = direct_C(r, box, v, 3.0, 0.5)
    np.testing.assert_allclose(C, Cd.real, rtol=1e-10, equal_nan=True)


def test_range_checks():
    r, box, v = sample()
    with pytest.raises(ValueError, match="min"):
        correlation(r, box, v, 0.6 * min(box), 0.1)
    with pytest.raises(ValueError, match="dr"):
        correlation(r, box, v, 1.0, 0.0)
    with pytest.raises(ValueError, match="match"):
        correlation(r, box, v[:-1], 1.0, 0.1)


def test_correlation_object_is_the_mean_of_the_frames():
    from openactive import NotComputedError
    from openactive.analysis import Correlation

    r, box = triangular_lattice(10, 8, 1.0)
    rng = np.random.default_rng(4)
    frames = r + 0.05 * rng.standard_normal((3,) + r.shape)
    values = np.exp(1j * rng.uniform(0, 0.3, (3, len(r))))
    corr = Correlation(r_max=3.0, dr=0.25)
    with pytest.raises(NotComputedError):
        _ = corr.C
    for f, v in zip(frames, values, strict=True):
        corr.compute((box, f), v, reset=False)
    per_frame = [correlation(f, box, v, 3.0, 0.25)[1] for f, v in zip(frames, values,
                                                                        strict=True)]
    np.testing.assert_allclose(corr.C, np.mean(per_frame, axis=0), rtol=1e-13)
    np.testing.assert_allclose(corr.r, (np.arange(12) + 0.5) * 0.25)
    assert repr(corr) == "Correlation(r_max=3.0, dr=0.25)"
    assert corr.compute((box, frames[0]), values[0]).n_frames == 1  # reset by default


def test_pair_counts_and_sums_per_frame():
    """The object keeps each frame's unordered pair counts and sums of Re(v_i v_j*) per bin:
    against the direct ordered sum (ordered = 2 x unordered), and C is their mean ratio."""
    from openactive.analysis import Correlation

    r, box, v = sample(5)
    r2, _, v2 = sample(6)
    r_max, dr = 0.5 * min(box), 0.3
    corr = Correlation(r_max, dr).compute((box, np.stack([r, r2])), np.stack([v, v2]))
    assert corr.pair_counts.shape == corr.pair_sums.shape == (2, int(r_max / dr))
    for t, (p, w) in enumerate(((r, v), (r2, v2))):
        n_bins = corr.pair_counts.shape[1]
        L = np.array(box)
        cnt, num = np.zeros(n_bins), np.zeros(n_bins)
        for i in range(len(p)):
            d = p - p[i]
            d -= L * np.round(d / L)
            k = np.floor(np.hypot(d[:, 0], d[:, 1]) / dr).astype(int)
            ok = (np.arange(len(p)) != i) & (k < n_bins)
            np.add.at(cnt, k[ok], 0.5)
            np.add.at(num, k[ok], 0.5 * (w[i] * np.conj(w[ok])).real)
        np.testing.assert_array_equal(corr.pair_counts[t], cnt)
        np.testing.assert_allclose(corr.pair_sums[t], num, rtol=1e-10, atol=1e-12)
    with np.errstate(invalid="ignore"):
        expected = np.mean(corr.pair_sums / corr.pair_counts, axis=0)
    np.testing.assert_allclose(corr.C, expected, rtol=1e-13, equal_nan=True)
    # two channels: pair_sums grows a trailing axis, the counts are shared
    two = Correlation(r_max, dr).compute((box, r), np.column_stack([v, v**2]))
    assert two.pair_sums.shape == (1, corr.pair_counts.shape[1], 2)
    np.testing.assert_allclose(two.pair_sums[0, :, 0], corr.pair_sums[0], rtol=1e-12)
    with pytest.raises(ValueError, match="channels"):
        two.compute((box, r), v, reset=False)
