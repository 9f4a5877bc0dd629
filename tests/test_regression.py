"""Behaviour frozen: every model's fixed-seed run and its analysis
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

@pytest.mark.parametrize("case", sorted(make_regression.CASES))
def test_case_reproduces_frozen_data(case: str, tmp_path: Path) -> None:
    with np.load(DATA / f"{case}.npz") as frozen:
        expected = {k: frozen[k] for k in frozen.files if k != "__meta__"}
        meta = json.loads(str(frozen["__meta__"]))
    assert meta["scene"] == make_regression.CASES[case], "case changed: regenerate the data"
    got = make_regression.run_case(case, tmp_path)
    assert sorted(got) == sorted(expected), (
        "the set of outputs changed: new outputs go in with make_regression.py --extend")
    make_regression.compare(case, got, expected)
