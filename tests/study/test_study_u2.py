"""<u^2> against N (:mod:`openactive.study.u2`): the weighted laws of <u^2>(N) against
numpy.polyfit's weighted fit and covariance, and their errors and chi^2 from the errors
given."""

from __future__ import annotations

import math

import numpy as np
import pytest

from openactive import study


def test_u2_law_affine_fit_recovers_the_growth_rate_past_an_offset():
    """On b + C log sqrt(N) with b != 0 the affine fit returns C (and its error agrees with
    numpy.polyfit's weighted covariance), where the one-parameter law through 0 cannot."""
    law = study.u2_law
    N = np.array([36.0, 144, 324, 576, 1296])
    err = np.array([1e-4, 2e-4, 3e-4, 5e-4, 4e-4])
    noise = np.random.default_rng(3).standard_normal(N.size) * err
    u2 = -0.003 + 0.0054 * np.log(np.sqrt(N)) + noise
    fit = law(N, u2, err, 45.6)
    x = np.log(np.sqrt(N))
    (slope, intercept), cov = np.polyfit(x, u2, 1, w=1 / err, cov="unscaled")
    assert fit["C_f_affine"] == pytest.approx(slope, rel=1e-9)
    assert fit["affine_offset"] == pytest.approx(intercept, rel=1e-9)
    assert fit["C_f_affine_err"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-9)  # (slope, b)
    assert fit["eta_affine"] == pytest.approx(45.6 * slope / 2, rel=1e-12)
    # the data are the affine law plus noise of the stated errors: chi^2/dof of order 1
    assert fit["affine_chi2_dof"] < 5 and fit["C_f_chi2_dof"] > 5
    assert abs(fit["C_f_affine"] - 0.0054) < 4 * fit["C_f_affine_err"]
    # two sizes: the line through both, with the covariance of the errors; no chi^2 is left
    two = law(N[[0, -1]], u2[[0, -1]], err[[0, -1]], 45.6)
    (slope, _), cov = np.polyfit(x[[0, -1]], u2[[0, -1]], 1, w=1 / err[[0, -1]], cov="unscaled")
    assert two["C_f_affine"] == pytest.approx(slope, rel=1e-9)
    assert two["C_f_affine_err"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-9)
    assert math.isnan(two["affine_chi2_dof"])


def test_u2_law_constant_and_log_law_errors_are_the_weighted_ones():
    N = np.array([64.0, 256.0, 1024.0])
    err = np.array([1e-3, 2e-3, 4e-3])
    fit = study.u2_law(N, [0.01, 0.011, 0.0105], err, 10.0)
    w = 1 / err**2
    x = np.log(np.sqrt(N))
    assert fit["N_range"] == [64, 1024]
    assert fit["u2_inf"] == pytest.approx(np.sum(w * [0.01, 0.011, 0.0105]) / w.sum())
    assert fit["u2_inf_err"] == pytest.approx(math.sqrt(1 / w.sum()))
    assert fit["C_f_err"] == pytest.approx(math.sqrt(1 / np.sum(w * x * x)))
    assert fit["eta"] == pytest.approx(10.0 * fit["C_f"] / 2)
    assert fit["eta_err"] == pytest.approx(10.0 * fit["C_f_err"] / 2)
    assert fit["preferred"] in ("constant", "log")


def test_u2_convergence_divides_out_the_linear_responses_shortfalls():
    """Sizes made exactly as u2_inf x finite-size factor x relaxed fraction (the linear
    response's, for jtVM's tiling over a window after the tiling start) give u2_inf back at
    chi^2/dof 0 once corrected, while their plain constant is biased low; a size whose
    shortfall exceeds 2 relative errors is not converged."""
    from openactive.study.u2 import u2_convergence
    from openactive.theory.vertex_response import VertexLinearResponse

    scene = {"model": "jtvm", "f": 0.02, "tau": 5.0}
    far = VertexLinearResponse(96, 96, 0.02, 5.0).u2  # 8 x the largest n_x
    points = []
    for n in (6, 12):
        lr = VertexLinearResponse(n, n, 0.02, 5.0)
        u2 = 0.007 * lr.u2 / far * lr.relaxed_fraction(10_000.0, 20_000.0)
        points.append({"N": n * n, "u2": u2, "u2_err": 1e-3 * u2})
    out = u2_convergence(points, scene, (10_000.0, 20_000.0))
    assert out["u2_inf_corrected"] == pytest.approx(0.007, rel=1e-12)
    assert out["u2_inf_corrected_chi2_dof"] == pytest.approx(0.0, abs=1e-12)
    small, large = out["sizes"]
    assert small["shortfall"] > large["shortfall"] > 0
    assert small["converged"] is False  # 4 % short at 36 cells, errors 0.1 %
    assert out["N_inf"] == 96 * 96
