"""``examples/u2_vs_N/growth_rate.py``: ABP's growth of <u^2> per log sqrt(N) and C_q0(r) at
N = 65536, measured against the fit-free linear response and its asymptote. Checks that the
committed JSON is what the script writes, the local slopes against the committed u2_vs_N
summary by hand, that the linear response's own local slope reaches the continuum asymptote
(a mode sum against a formula in the moduli), and the C_q0 tail as a pair average.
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
    return run_script("u2_vs_N.growth_rate", tmp_path_factory.mktemp("growth_rate"), "growth_rate")


def test_committed_json_is_what_the_script_writes(written):
    committed = json.loads((EXAMPLES / "u2_vs_N" / "growth_rate.json").read_text())
    # u2_vs_N (or cq0_r) published again: run python examples/u2_vs_N/growth_rate.py
    assert close(written, committed), "stale: python examples/u2_vs_N/growth_rate.py"


def test_local_slopes_and_the_asymptote(written):
    from openactive import theory

    pts = json.loads((EXAMPLES / "results" / "runs" / "u2_vs_N.json").read_text()
                     )["models"]["abp"]["points"]
    for k, s in enumerate(written["local_slopes"]["measured"]):
        a, b = pts[k], pts[k + 1]
        assert s["N"] == [a["N"], b["N"]]
        assert s["slope"] == pytest.approx((b["u2"] - a["u2"]) / math.log(2.0), rel=1e-12)
        assert s["slope_err"] == pytest.approx(math.hypot(a["u2_err"], b["u2_err"])
                                               / math.log(2.0), rel=1e-12)
    st = written["local_slopes"]["stationary"]
    assert [s["N"][1] for s in st] == [1024, 4096, 16384, 65536, 262144, 1048576]
    C = written["asymptote"]["C_f"]
    assert written["asymptote"]["C_f_at_N256"] == pytest.approx(C, rel=1e-9)
    assert written["asymptote"]["eta"] == pytest.approx(written["q0_sq"] * C / 2, rel=1e-12)
    # the mode sum's growth rate reaches the continuum C^f of the crystal's moduli from below
    slopes = np.array([s["slope"] for s in st])
    assert np.all(np.diff(slopes) > 0) and slopes[-1] == pytest.approx(C, rel=0.01)
    lr = theory.DiskLinearResponse(64, 64, 0.05, 25.0, "abp")
    B, mu = lr.elastic_moduli()
    assert C == pytest.approx(0.05**2 / (4 * math.pi * 0.02) * (1 / (B + mu) + 1 / mu),
                              rel=1e-9)


def test_c_q0_tail_is_a_pair_average(written):
    from openactive import theory

    c = written["c_q0"]
    lr = theory.DiskLinearResponse(256, 256, 0.05, 25.0, "abp")
    r, C, n = lr.c_q0(counts=True)
    lo, hi = c["measured"]["tail_range"]
    sel = (r >= lo - 1e-9) & (r <= hi + 1e-9)
    assert c["stationary"]["tail"] == pytest.approx(np.sum(C[sel] * n[sel]) / n[sel].sum(),
                                                    rel=1e-12)
    # the window is earlier than stationary: less displacement, more order at every range
    assert c["window"]["tail"] > c["stationary"]["tail"]
    assert c["window"]["eta"] < c["stationary"]["eta"] < written["asymptote"]["eta"]
