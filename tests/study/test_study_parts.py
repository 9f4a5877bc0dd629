"""A scene's parts (:mod:`openactive.study.parts`): selecting runs by grid values (floats to
1e-12), the sweep files of each preset and the smoke override, merged tables, a part's
provenance from its runs' metadata, and the frame times of a sweep's scene."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from openactive import study


def part_of(params: list[dict], **kw) -> study.Part:
    runs = [study.Run(name=str(i), params=p, directory=Path(str(i)), row={"N": 64, **kw})
            for i, p in enumerate(params)]
    return study.Part(name="pabp", sweep_file=Path("pabp_small.toml"), tables={},
                      directory=Path("."), runs=runs)


def test_select_matches_float_grid_values_to_1e_12():
    part = part_of([{"f": 0.1 + 0.2, "seed": 1}, {"f": 0.3, "seed": 2}, {"f": 0.31, "seed": 1},
                    {"n_x": 8, "seed": 1}])
    # 0.1 + 0.2 != 0.3 in binary, but both are the grid value 0.3
    assert [r.name for r in part.select(f=0.3)] == ["0", "1"]
    assert [r.name for r in part.select(f=0.3, seed=2)] == ["1"]
    assert [r.name for r in part.select(f=0.3 * (1 + 1e-9))] == []
    assert [r.name for r in part.select(n_x=8.0)] == ["3"]  # an int grid value, a float asked
    assert part.select(f=0.3, nosuch=1) == []
    assert part.select() == part.runs
    assert part.values("seed") == [1, 2] and part.values("f") == [0.3, 0.30000000000000004,
                                                                  0.31]


def test_provenance_from_the_runs_metadata(make_run):
    meta = {"model": "pabp", "time": 500.0, "dt": 0.02,
            "conventions": {"force_prefactor": 0.5, "D_r": 0.02, "tau": 25.0, "route": "numba"}}
    runs = []
    for seed, n in ((1, 64), (2, 256)):
        run = make_run(f"n={n}_seed={seed}", {}, metadata=meta)
        run.params, run.row = {"seed": seed}, {"N": n, "seconds": 1.5}
        runs.append(run)
    part = study.Part(name="pabp", sweep_file=study.EXAMPLES / "u2_vs_N" / "pabp_small.toml",
                      tables={"scene": {"tau": 25.0}}, directory=Path("."), runs=runs,
                      wall_s=3.0, preset="smoke")
    prov = part.provenance()
    assert prov == {"model": "pabp", "preset": "smoke", "sweep": "examples/u2_vs_N/pabp_small.toml",
                    "N": [64, 256], "duration": 500.0, "dt": 0.02, "seeds": [1, 2],
                    "convention": {"force_prefactor": 0.5, "D_r": 0.02, "tau": 25.0,
                                   "f": prov["convention"]["f"]},
                    "run_seconds": 3.0, "wall_s": 3.0}
    assert prov["convention"]["f"].startswith("the study's")
    assert part.base == {"tau": 25.0}


def test_sweep_files_of_each_preset_and_the_smoke_override(tmp_path):
    assert study.sweep_file(tmp_path, "abp", "paper") == tmp_path / "abp_paper.toml"
    assert study.sweep_file(tmp_path, "abp", "smoke") == tmp_path / "abp_small.toml"
    assert study.smoke_override(tmp_path, "abp") == {}  # no file: no override
    (tmp_path / "abp_smoke.toml").write_text('[scene]\nduration = 300.0\n[grid]\nf = [0.1]\n')
    assert study.smoke_override(tmp_path, "abp") == {"scene": {"duration": 300.0},
                                                     "grid": {"f": [0.1]}}
    (tmp_path / "abp_small.toml").write_text(
        '[scene]\nmodel = "abp"\nduration = 1000.0\ntau = 25.0\n[grid]\nf = [0.1, 0.2]\n')
    tables = study.sweep_tables(tmp_path / "abp_small.toml",
                                study.smoke_override(tmp_path, "abp"))
    assert tables == {"scene": {"model": "abp", "duration": 300.0, "tau": 25.0},
                      "grid": {"f": [0.1]}}


def test_deep_merge_merges_tables_and_copies():
    base = {"scene": {"n_x": 8, "tags": [1]}, "grid": {"f": [0.1]}}
    over = {"scene": {"n_x": 16}, "zip": {"n_x": [8, 16]}, "grid": 3}
    out = study.deep_merge(base, over)
    assert out == {"scene": {"n_x": 16, "tags": [1]}, "grid": 3, "zip": {"n_x": [8, 16]}}
    out["scene"]["tags"].append(2)
    over["zip"]["n_x"].append(32)
    assert base["scene"]["tags"] == [1] and out["zip"]["n_x"] == [8, 16]


def test_frame_times_of_a_sweeps_scene():
    t = study.frame_times({"output_every": 500, "dt": 0.02, "duration": 5000.0})
    assert t.size == 501 and t[0] == 0.0 and t[-1] == pytest.approx(5000.0)
    np.testing.assert_allclose(np.diff(t), 10.0)


@pytest.mark.parametrize("smoke", sorted(study.EXAMPLES.glob("*/*_smoke.toml")),
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_smoke_override_makes_valid_points_of_its_small_preset(smoke):
    from openactive.sweep import SweepSpec

    part = smoke.name.removesuffix("_smoke.toml")
    small = study.sweep_file(smoke.parent, part, "smoke")
    assert small.is_file(), f"{smoke.name} has no {small.name} to merge into"
    override = study.smoke_override(smoke.parent, part)
    base = study.sweep_tables(small)
    assert override and all(k in base for k in override)  # it only shortens the small preset
    _, spec = study.sweep_spec(small, override)
    assert isinstance(spec, SweepSpec)
    points = spec.points()
    assert points and all(p.error is None for p in points)
