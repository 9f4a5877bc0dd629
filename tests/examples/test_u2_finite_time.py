"""``examples/u2_vs_N/finite_time.py``: the linear response's <u^2>(t) from the lattice start,
averaged over the steady window of the u2_vs_N paper runs. Checks that the committed JSON is
what the script writes, and its numbers against a reconstruction by hand: the window's frame
times from the sweep files' numbers (t = 5000, a frame every 10 time units, the second half),
the stationary value, t_99, and the measured values of the committed u2_vs_N summary.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _json_close import close, run_script  # noqa: E402


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    return run_script("u2_vs_N.finite_time", tmp_path_factory.mktemp("finite_time"), "finite_time")


def test_committed_json_is_what_the_script_writes(written):
    committed = json.loads((EXAMPLES / "u2_vs_N" / "finite_time.json").read_text())
    # u2_vs_N (or cq0_r) published again: run python examples/u2_vs_N/finite_time.py
    assert close(written, committed), "stale: python examples/u2_vs_N/finite_time.py"


@pytest.mark.parametrize("model, f, prefactor", [("abp", 0.05, 1.0), ("pabp", 0.1, 0.5)])
def test_numbers_against_a_reconstruction(written, model, f, prefactor):
    from openactive import theory

    measured = json.loads((EXAMPLES / "results" / "runs" / "u2_vs_N.json").read_text())
    by_n = {p["N"]: p for p in measured["models"][model]["points"]}
    case = written["models"][model]
    window = 2500.0 + 10.0 * np.arange(251)  # frames 250..500 of 501, every 10 time units
    assert case["steady_window"] == [2500.0, 5000.0] and case["n_window_frames"] == 251
    assert [p["N"] for p in case["points"]] == [256, 1024, 4096, 16384, 65536]
    for p in case["points"]:
        n = int(round(math.sqrt(p["N"])))
        lr = theory.DiskLinearResponse(n, n, f, 25.0, model, prefactor=prefactor)
        assert p["u2_stationary"] == pytest.approx(
            theory.disk_u2(n, n, f, 25.0, model, prefactor=prefactor), rel=1e-12)
        assert p["u2_window"] == pytest.approx(np.mean(lr.u2_at(window)), rel=1e-12)
        assert p["window_bias"] <= 1e-12  # <u^2>(t) rises from 0: the window mean is low
        assert lr.u2_at(p["t_99"]) == pytest.approx(0.99 * lr.u2, rel=1e-8)
        m = by_n[p["N"]]
        assert p["measured_over_window"] == pytest.approx(m["u2"] / p["u2_window"], rel=1e-12)
        assert p["drift_measured"] == m["plateau_over_seeds"]["u2"]["difference"][0]
    # what the paper runs show: ABP's largest crystal has not relaxed by the window (tau_slow
    # grows as L^2, 5200 at N = 65536), pABP's <u^2> (short-wavelength modes) within t ~ 20
    big = case["points"][-1]
    if model == "abp":
        assert big["tau_slow"] > 5000 and -0.06 < big["window_bias"] < -0.03
        assert all(abs(p["window_bias"]) < 2e-3 for p in case["points"][:-1])
    else:
        assert all(p["t_99"] < 30 and abs(p["window_bias"]) < 1e-6 for p in case["points"])
