"""Behaviour frozen before the issue-11 redesign: every model's fixed-seed run and its analysis
reproduce ``tests/data/regression`` (see its README for what is compared and how exactly)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data" / "regression"
_spec = importlib.util.spec_from_file_location("make_regression", DATA / "make_regression.py")
make_regression = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_regression)

#: analysis results: finufft's threaded sums and Qhull differ at ~1e-16 from run to run.
ANALYSIS_RTOL, ANALYSIS_ATOL = 1e-9, 1e-12


@pytest.mark.parametrize("case", sorted(make_regression.CASES))
def test_case_reproduces_frozen_data(case: str, tmp_path: Path) -> None:
    with np.load(DATA / f"{case}.npz") as frozen:
        expected = {k: frozen[k] for k in frozen.files if k != "__meta__"}
        meta = json.loads(str(frozen["__meta__"]))
    assert meta["scene"] == make_regression.CASES[case], "case changed: regenerate the data"
    got = make_regression.run_case(case, tmp_path)
    assert sorted(got) == sorted(expected), "the set of outputs changed"
    tolerant = make_regression.TOLERANT.get(case)
    for key, want in expected.items():
        have = got[key]
        assert have.shape == want.shape, key
        if key.startswith("frames/") and tolerant is None:
            np.testing.assert_array_equal(have, want, err_msg=key)
        else:
            rtol = tolerant if tolerant is not None else ANALYSIS_RTOL
            np.testing.assert_allclose(have, want, rtol=rtol, atol=ANALYSIS_ATOL * 1e3
                                       if tolerant else ANALYSIS_ATOL, err_msg=key)
