"""What the scenes write (:mod:`openactive.study.output`): JSON of plain types from NumPy values,
NaN and infinities as null, sorted and newline-terminated; paths relative to the repository."""

from __future__ import annotations

import json
import math

import numpy as np

from openactive import study


def test_jsonable_turns_numpy_values_and_nan_into_json_types():
    value = {1: np.float32(0.5), "a": (np.int64(3), np.bool_(True)),
             "b": np.array([[1.0, np.nan], [np.inf, -2.0]]), "c": [np.float64(-np.inf), None],
             "d": {"e": math.nan, "f": "text", "g": np.arange(3, dtype=np.int32)}}
    out = study.jsonable(value)
    assert out == {"1": 0.5, "a": [3, True], "b": [[1.0, None], [None, -2.0]],
                   "c": [None, None], "d": {"e": None, "f": "text", "g": [0, 1, 2]}}
    assert type(out["a"][0]) is int and type(out["a"][1]) is bool
    assert type(out["1"]) is float and type(out["d"]["g"][0]) is int
    # strict JSON: no NaN or Infinity tokens
    json.dumps(out, allow_nan=False)


def test_json_text_and_write_json(tmp_path):
    text = study.json_text({"b": np.float64(1.5), "a": [np.nan]})
    assert text == '{\n "a": [\n  null\n ],\n "b": 1.5\n}\n'
    study.write_json(tmp_path / "x.json", {"z": np.int16(2)})
    assert json.loads((tmp_path / "x.json").read_text()) == {"z": 2}


def test_relative_paths_name_no_directory_of_this_machine(tmp_path):
    assert study.relative(study.EXAMPLES / "u2_vs_N" / "abp_paper.toml") == \
        "examples/u2_vs_N/abp_paper.toml"
    assert study.relative(tmp_path / "elsewhere" / "abp_small.toml") == "abp_small.toml"
    assert study.RESULTS_RUNS == study.EXAMPLES / "results" / "runs"
    assert (study.RESULTS_RUNS / "u2_vs_N.json").is_file()


def test_save_figure_writes_a_png_and_closes_it(tmp_path):
    plt = study.pyplot()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    [path] = study.save_figure(fig, tmp_path, "line.png", dpi=50)
    assert path == tmp_path / "line.png" and path.read_bytes()[:4] == b"\x89PNG"
    assert not plt.fignum_exists(fig.number)
