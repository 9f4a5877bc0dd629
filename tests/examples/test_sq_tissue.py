"""``examples/sq_tissue/sq_tissue.py`` at its ``small`` preset: jtVM and SPVM on 12 x 12 cells at
f = 1e-4, inside the tiling's linear range (the relative nonlinear correction of <u^2> is
about (f / 8e-4)^2 = 1.6 %, ``theory.VertexLinearResponse``). There the fit-free linear response
must describe the measurement within its statistical (block) errors: S(q) and the longitudinal
spectrum against the stationary prediction (their modes relax in a few time units at this N),
the transverse spectrum against the exact approach from the perfect tiling averaged over the
run's window, on the shells whose modes relax many times in it (the slowest, ~N / (17 mu) =
3800 time units, gives a few samples per seed). The measured correlation time of the
longitudinal modes must match the linear response's, and the blocks must be longer than it.
Nothing is frozen: the references are computed from the theory for the run's own modes.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sq_tissue"
sys.path.insert(0, str(EXAMPLE))

#: allowance for what the block errors do not cover: the nonlinear correction at f = 1e-4
#: (~1.6 %), Euler's time-step error at dt = 0.05 (~0.01 %) and the scatter of 10 block
#: errors themselves (a relative error of ~25 % on each sigma)
SYSTEMATIC = 0.03


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    sq = importlib.import_module("sq_tissue")
    out = tmp_path_factory.mktemp("sq_tissue")
    result = sq.main(["--preset", "small", "-o", str(out), "--figures", str(out)])
    written = json.loads((out / "sq_tissue.json").read_text())
    assert (out / "sq_tissue.png").stat().st_size > 10_000
    return result, written


def test_fields(summary):
    result, written = summary
    assert written["preset"] == "small" and written["dq"] == 0.01
    for model in ("jtvm", "spvm"):
        r = written["models"][model]
        for key in ("N", "f", "tau", "dt", "duration", "burn_in", "seeds", "wall_s",
                    "blocks_per_seed", "block_times", "q", "S", "S_err", "S_linear_response",
                    "uL2", "uL2_err", "uT2", "uT2_err", "uT2_linear_response_window",
                    "relaxation_time_L", "relaxation_time_T", "slowest_relaxation_time",
                    "lr_fraction_reached_L", "conventions", "slope_measured",
                    "slope_linear_response"):
            assert key in r, (model, key)
        assert r["N"] == 144 and r["seeds"] == [1, 2] and r["dt"] == 0.05
        assert r["run_time_reached"] == [pytest.approx(r["duration"])] * 2
        assert len(r["q"]) == len(r["S"]) == len(r["S_err"]) == len(r["S_linear_response"])
        fit = r["slope_measured"]
        assert fit["n_shells"] == written["fit_shells"] and len(fit["q_range"]) == 2
        assert fit["q_range"][0] == pytest.approx(r["q"][0])
    # the study's conventions: SPVM angles with D_r = 1/tau, jtVM tensions of variance f^2
    assert written["models"]["spvm"]["conventions"]["D_r"] == pytest.approx(0.2)
    jtvm = written["models"]["jtvm"]
    assert jtvm["conventions"]["tension_variance"] == pytest.approx(jtvm["f"] ** 2)


def _agree(measured, error, predicted) -> np.ndarray:
    m, e, p = (np.asarray(x, dtype=np.float64) for x in (measured, error, predicted))
    return np.abs(m / p - 1.0) / np.hypot(e / p, SYSTEMATIC)


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_linear_response_at_weak_f(summary, model):
    r = summary[1]["models"][model]
    # every longitudinal mode relaxed long before the burn-in (1/Gamma_L of a few time units)
    assert max(r["relaxation_time_L"]) < 0.1 * r["burn_in"]
    assert all(r["converged_L_by_theory"])
    # transverse shells: only those whose slowest mode relaxes many times in the window
    # (the smallest ones, 1/Gamma_T up to ~N / (17 mu) = 3800, have a few samples per seed)
    window = r["duration"] - r["burn_in"]
    fast = np.asarray(r["relaxation_time_T"]) < window / 10
    assert fast.sum() >= 2
    checks = {
        "S": _agree(r["S"], r["S_err"], r["S_linear_response"]),
        "uL2": _agree(r["uL2"], r["uL2_err"], r["uL2_linear_response"]),
        # the block error misses correlations longer than a block: at least the sampling
        # error of the shell's independent samples (modes x seeds x window / (2 / Gamma_T))
        "uT2": _agree(np.asarray(r["uT2"])[fast],
                      np.maximum(r["uT2_err"], r["uT2_err_sampling"])[fast],
                      np.asarray(r["uT2_linear_response_window"])[fast]),
    }
    for name, z in checks.items():
        # chi^2 per shell near 1; no single shell beyond 4 combined errors
        assert np.mean(z**2) < 3.0, (model, name, z.round(2).tolist())
        assert np.max(z) < 4.0, (model, name, z.round(2).tolist())


@pytest.mark.parametrize("model", ["jtvm", "spvm"])
def test_block_errors_are_honest(summary, model):
    """Blocks several correlation times long (measured from the mode time series), and the
    measured correlation time of the longitudinal modes near the linear response's
    1/Gamma_L + 1/nu (the noise rate)."""
    r = summary[1]["models"][model]
    tau_int = np.asarray(r["uL_correlation_time"])
    predicted = np.asarray(r["uL_correlation_time_linear_response"])
    assert np.all(r["block_length"] > 5 * tau_int)
    assert np.all(np.abs(np.log(tau_int / predicted)) < np.log(1.5)), (tau_int, predicted)
