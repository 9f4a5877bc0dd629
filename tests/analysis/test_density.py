"""Number variance in windows against exact cases: uniform random points (a binomial count:
sigma^2 = N p (1 - p), p = pi R^2 / A, exponent 2), a perfect crystal (hyperuniform: sigma^2
grows as the window's perimeter, exponent ~1, far below Poisson), and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from openactive import NotComputedError
from openactive.analysis.density import NumberVariance, number_variance
from openactive.crystal import lattice_spacing, triangular_lattice

RADII = np.array([1.0, 2.0, 3.0, 4.0, 5.0])


def test_uniform_points_have_the_binomial_variance_and_exponent_two() -> None:
    rng = np.random.default_rng(3)
    L, n = 100.0, 20000
    frames = rng.uniform(0.0, L, (20, n, 2))
    nv = NumberVariance(RADII, windows=2000, seed=1).compute(((L, L), frames))
    p = np.pi * RADII**2 / L**2
    exact = n * p * (1 - p)
    np.testing.assert_allclose(nv.mean, n * p, rtol=0.01)
    # relative error of a variance from M ~ 20 frames x A / (pi R^2) independent windows is
    # ~ sqrt(2 / M): 2.8 % at R = 5, 0.6 % at R = 1; 5 of them
    tol = 5 * np.sqrt(2.0 / (20 * L**2 / (np.pi * RADII**2)))
    assert np.all(np.abs(nv.variance / exact - 1) < tol), nv.variance / exact
    np.testing.assert_allclose(nv.poisson, n / L**2 * np.pi * RADII**2, rtol=1e-12)
    fit = nv.exponent()
    assert fit["exponent"] == pytest.approx(2.0, abs=0.05) and fit["n_radii"] == 5


def test_a_crystal_is_hyperuniform() -> None:
    r, box = triangular_lattice(64, 64, lattice_spacing(1.0, 2.0))
    radii = np.linspace(3.0, 25.0, 12)
    R, var = number_variance((box, r), radii, windows=4000, seed=2)
    poisson = 64 * 64 / (box[0] * box[1]) * np.pi * R**2
    assert np.all(var[R > 10] < 0.1 * poisson[R > 10])
    nv = NumberVariance(radii, windows=4000, seed=2).compute((box, r))
    assert nv.exponent()["exponent"] < 1.5  # the perimeter's 1, with the lattice's wiggles


def test_the_estimate_is_reproducible_and_bad_input_is_refused() -> None:
    rng = np.random.default_rng(0)
    frame = ((20.0, 20.0), rng.uniform(0, 20, (400, 2)))
    a = number_variance(frame, [1.0, 2.0], seed=5)[1]
    np.testing.assert_array_equal(a, number_variance(frame, [1.0, 2.0], seed=5)[1])
    with pytest.raises(NotComputedError):
        _ = NumberVariance([1.0]).variance
    for radii in ([], [2.0, 1.0], [-1.0], [np.nan]):
        with pytest.raises(ValueError, match="radii"):
            NumberVariance(radii)
    with pytest.raises(ValueError, match="below half the box"):
        number_variance(frame, [12.0])
    with pytest.raises(ValueError, match="windows"):
        NumberVariance([1.0], windows=1)
