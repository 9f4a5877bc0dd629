"""Exact one-step transitions of a lattice mode (openactive/lattice/exact_update.py), against
the matrix exponential of Van Loan's construction and the closed form of the white-noise case.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from openactive.lattice.exact_update import ou_driven_update, white_update


def _van_loan(rate, nu, h):
    """Transition matrix and noise covariance (per s^2) of dx=(-rate x+y)dt, y OU, by expm."""
    Am = np.array([[-rate, 1.0], [0.0, -nu]])
    G = np.array([[0.0, 0.0], [0.0, 2 * nu]])
    M = np.zeros((4, 4))
    M[:2, :2], M[:2, 2:], M[2:, 2:] = -Am, G, Am.T
    E = expm(M * h)
    return expm(Am * h), E[2:, 2:].T @ E[:2, 2:]


@pytest.mark.parametrize(
    "rate, nu, h",
    [(1.0, 0.04, 0.01), (0.04, 0.04, 0.01), (0.0401, 0.04, 1.0), (1e-5, 0.04, 0.01),
     (0.0, 0.04, 3.0), (12.0, 0.04, 0.01), (12.0, 0.04, 10.0), (3.0, 2.9, 0.5),
     (0.5, 0.04, 1e-4), (0.0399, 0.04, 50.0), (0.05, 0.04, 0.2)],
)  # fmt: skip
def test_ou_update_matches_van_loan(rate, nu, h):
    """Covers both the direct and the series branch, degenerate rates and rate = 0."""
    c = ou_driven_update(np.array([rate]), nu, h)
    T, Q = _van_loan(rate, nu, h)
    assert c["ex"][0] == pytest.approx(T[0, 0], rel=1e-13)
    assert c["phi"][0] == pytest.approx(T[0, 1], rel=1e-12)
    assert c["ey"][0] == pytest.approx(T[1, 1], rel=1e-13)
    for key, ref in (("qxx", Q[0, 0]), ("qxy", Q[0, 1]), ("qyy", Q[1, 1])):
        assert c[key][0] == pytest.approx(ref, rel=1e-10)


def test_white_update_is_exact():
    rate = np.array([0.0, 1e-9, 0.3, 50.0])
    c = white_update(rate, 0.7)
    assert np.allclose(
        c["q"], np.where(rate > 0, -np.expm1(-1.4 * rate) / (2 * rate + 1e-300), 0.7)
    )
