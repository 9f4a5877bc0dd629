"""``examples/sq_over_f2/small_q_exponent.py`` in a tiny mode: pABP on 16 x 16 disks at the
study's f = 0.1 for t = 400 (a few seconds). Checks the JSON's fields, that its linear-response
curve is ``theory.DiskLinearResponse`` shell-averaged by an obvious loop on the same q, that the
slowest relaxation time and the fits are what they say, and that a second analysis of the same
runs writes the same numbers.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sq_over_f2"
sys.path.insert(0, str(EXAMPLE))

TINY = ["--n-side", "16", "--f", "0.1", "--seeds", "1", "--duration", "400", "--burn-in",
        "100", "--blocks", "4"]


@pytest.fixture(scope="module")
def module():
    return importlib.import_module("small_q_exponent")


@pytest.fixture(scope="module")
def run(module, tmp_path_factory):
    root = tmp_path_factory.mktemp("small_q_exponent")
    results = root / "results"
    module.main([*TINY, "-o", str(root / "sweep"), "--results", str(results)])
    return root, results, json.loads((results / "small_q_exponent_N256_f0.1.json").read_text())


def test_case_names(module):
    assert module.case_name(64, 0.1) == "small_q_exponent.json"
    assert module.case_name(128, 0.1) == "small_q_exponent_N16384_f0.1.json"
    assert module.case_name(64, 0.05) == "small_q_exponent_N4096_f0.05.json"


def test_fields(module, run):
    _, results, c = run
    for key in ("model", "N", "f", "applied_f", "tau", "dt", "route", "duration", "burn_in",
                "seeds", "blocks_per_seed", "wall_s", "q_shells", "S", "S_err",
                "S_linear_response", "ratio_to_linear_response",
                "ratio_to_linear_response_err", "slope_measured", "slope_linear_response",
                "convergence", "xi_par_perp"):
        assert key in c, key
    assert c["N"] == 256 and c["f"] == 0.1 and c["applied_f"] == pytest.approx(0.05)
    assert c["route"] == ["numba"] and c["seeds"] == [1] and c["blocks_per_seed"] == 4
    assert c["duration"] == 400 and c["burn_in"] == 100 and len(c["wall_s"]) == 1
    n = len(c["q_shells"])
    assert n >= 5
    for key in ("S", "S_err", "S_linear_response", "ratio_to_linear_response"):
        assert len(c[key]) == n, key
    assert np.all(np.array(c["S"]) > 0) and np.all(np.array(c["S_err"]) > 0)
    assert np.allclose(c["ratio_to_linear_response"],
                       np.array(c["S"]) / np.array(c["S_linear_response"]), rtol=1e-12)
    conv = c["convergence"]
    assert conv["block_length"] == pytest.approx(75.0)
    assert len(conv["drift_in_errors"]) == 3 and np.all(np.isfinite(conv["drift_in_errors"]))
    cases = json.loads((results / "small_q_exponent_cases.json").read_text())
    assert [r["file"] for r in cases["cases"]] == ["small_q_exponent_N256_f0.1.json"]
    assert (results / "small_q_exponent.png").stat().st_size > 10_000
    assert "| 256 | 0.1 (0.05) |" in module.markdown_table(cases)


def test_linear_response_is_disk_linear_response(run):
    from openactive.theory import DiskLinearResponse

    _, _, c = run
    lr = DiskLinearResponse(16, 16, 0.05, 25.0, "pabp")  # applied f, prefactor 1: the same
    q = np.linalg.norm(lr.q.reshape(-1, 2), axis=-1)
    S = lr.structure_factor.reshape(-1)
    expected = []
    for qc in c["q_shells"]:  # shells |q - qc| < dq / 2, dq = 0.01
        inside = [S[i] for i in range(q.size) if 0 < q[i] and abs(q[i] - qc) < 0.005]
        expected.append(sum(inside) / len(inside))
    assert np.allclose(c["S_linear_response"], expected, rtol=1e-10, atol=0)
    # the slowest relaxation time: 1 / (smallest eigenvalue of D(q)) over the modes
    lam = min(np.linalg.eigvalsh(lr.dynamical_matrix(k)).min() for k in lr.q.reshape(-1, 2)[1:])
    assert c["convergence"]["tau_slow"] == pytest.approx(1.0 / lam, rel=1e-12)


def test_slopes(run):
    _, _, c = run
    for key, S in (("slope_measured", c["S"]), ("slope_linear_response", c["S_linear_response"])):
        fit = c[key]
        k = fit["n_shells"]
        assert k == min(10, len(c["q_shells"]))
        slope = np.polyfit(np.log(c["q_shells"][:k]), np.log(S[:k]), 1)[0]
        assert fit["slope"] == pytest.approx(slope, rel=1e-9)
        assert fit["q_range"] == pytest.approx([c["q_shells"][0], c["q_shells"][k - 1]])
    few = c["slope_few_smallest"]
    for key, S in (("measured", c["S"]), ("linear_response", c["S_linear_response"])):
        assert few[key]["n_shells"] == 5
        slope = np.polyfit(np.log(c["q_shells"][:5]), np.log(S[:5]), 1)[0]
        assert few[key]["slope"] == pytest.approx(slope, rel=1e-9)
    excess = np.array(c["S"]) - np.array(c["S_linear_response"])
    if np.all(excess[:5] > 0):
        slope = np.polyfit(np.log(c["q_shells"][:5]), np.log(excess[:5]), 1)[0]
        assert few["excess"]["slope"] == pytest.approx(slope, rel=1e-9)
    else:
        assert few["excess"] is None
    # below q ~ 1/xi the linear response bends from q^2 towards q^4
    assert 2.0 < c["slope_linear_response"]["slope"] < 4.0


def test_analyze_only_reproduces(module, run):
    root, results, c = run
    again = root / "again"
    module.main([*TINY, "-o", str(root / "sweep"), "--results", str(again), "--analyze-only",
                 "--no-figure"])
    d = json.loads((again / "small_q_exponent_N256_f0.1.json").read_text())
    # the same frames give the same numbers up to the order of the threaded sums of the
    # non-uniform FFT (finufft's spreader with 2 threads): 1e-9 relative, not bit for bit
    def close(a, b) -> bool:
        if isinstance(a, dict):
            return a.keys() == b.keys() and all(close(a[k], b[k]) for k in a)
        if isinstance(a, list):
            return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b, strict=True))
        if isinstance(a, float):
            return a == pytest.approx(b, rel=1e-9, abs=1e-300)
        return a == b

    for key in ("S", "S_err", "S_linear_response", "slope_measured", "convergence"):
        assert close(d[key], c[key]), key


def test_too_few_blocks_is_refused_before_a_run(module, tmp_path):
    with pytest.raises(SystemExit):
        module.main(["--blocks", "2", "--seeds", "1", "-o", str(tmp_path / "sweep"),
                     "--results", str(tmp_path)])
    assert not (tmp_path / "sweep").exists()
