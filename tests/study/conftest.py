"""A synthetic finished run for the tests of :mod:`openactive.study`: a directory holding only
what ``openactive analyze`` would have written (its summary and measurement arrays), laid out
by :mod:`openactive.run_directory`'s names, so no simulation is needed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from openactive import run_directory as layout
from openactive.study import Run


def write_run(path: Path, summary: dict, metadata: dict | None = None,
              **arrays: dict[str, np.ndarray]) -> Run:
    """A :class:`~openactive.study.Run` at ``path`` with the analysis ``summary`` and the
    measurement arrays ``arrays`` (name -> dict of arrays)."""
    analysis = path / layout.ANALYSIS
    analysis.mkdir(parents=True)
    (analysis / layout.ANALYSIS_SUMMARY).write_text(json.dumps(summary))
    for name, data in arrays.items():
        np.savez(analysis / f"{name}.npz", **data)
    if metadata is not None:
        (path / layout.METADATA).write_text(json.dumps(metadata))
    return Run(name=path.name, params={}, directory=path, row={})


@pytest.fixture
def make_run(tmp_path):
    """``make_run(name, summary, metadata=None, **arrays)`` -> a synthetic Run."""
    def make(name: str, summary: dict, metadata: dict | None = None, **arrays) -> Run:
        return write_run(tmp_path / name, summary, metadata, **arrays)
    return make
