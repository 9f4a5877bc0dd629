"""A scene's declaration and its command line (:mod:`openactive.study.scenes`,
:mod:`openactive.study.cli`): the preset of each part, the default output, the summary a scene
with no runs writes, and ``--analyze-only`` stopping at unfinished points before any run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from openactive import study

SWEEP = """[scene]
model = "abp"
n_x = 8
n_y = 8
f = 0.05
dt = 0.02
duration = 20.0
output_every = 100
formats = ["npz"]

[grid]
seed = [1, 2]
"""


def fake(parts: dict | None = None, smoke: dict | None = None) -> study.SceneDef:
    def analyze(parts, preset):
        return {"seen": sorted(parts), "preset_asked": preset, "_arrays": {"x": [1.0]}}

    def draw(summary, arrays, out):
        (Path(out) / "fake.png").write_bytes(b"png")
        return [Path(out) / "fake.png"]

    return study.SceneDef(name="fake", parts=parts or {}, analyze=analyze, draw=draw,
                          smoke=smoke)


def test_part_presets_and_their_labels():
    scene = fake({"a": Path("."), "b": Path(".")})
    assert study.part_presets(scene, "small") == {"a": "small", "b": "small"}
    assert study.part_presets(scene, "smoke", ["b"]) == {"a": "smoke", "b": "paper"}
    with pytest.raises(ValueError, match="--paper c: scene 'fake' has the parts a, b"):
        study.part_presets(scene, "small", ["c"])
    with pytest.raises(ValueError, match="preset 'huge'"):
        study.part_presets(scene, "huge")
    assert study.preset_label({"preset": "paper"}) == "paper preset"
    mixed = {"preset": "mixed", "parts": {"a": {"preset": "small"}, "b": {"preset": "paper"},
                                          "c": {"preset": "paper"}}}
    assert study.preset_label(mixed) == "paper: b, c; small: a"


def test_default_output_is_that_of_the_scene_whose_runs_it_shares():
    scene = fake()
    assert study.default_output(scene, "small") == Path("runs/examples/fake-small")
    scene.shares = "owner"
    assert study.default_output(scene, "paper") == Path("runs/examples/owner-paper")


def test_smoke_overrides_from_the_scene_or_from_the_parts_files(tmp_path):
    (tmp_path / "a_smoke.toml").write_text("[scene]\nduration = 5.0\n")
    from_files = fake({"a": tmp_path, "b": tmp_path})
    assert from_files.smoke_override("a") == {"scene": {"duration": 5.0}}
    assert from_files.smoke_override("b") == {}
    declared = fake({"a": tmp_path}, smoke={"a": {"grid": {"f": [0.1]}}})
    assert declared.smoke_override("a") == {"grid": {"f": [0.1]}}


def test_a_scene_without_runs_writes_its_summary_and_figures(tmp_path):
    summary = study.run_scene(fake(), "small", tmp_path)
    written = json.loads((tmp_path / "fake" / "summary.json").read_text())
    assert written == summary
    assert summary["scene"] == "fake" and summary["preset"] == "small"
    assert summary["command"] == "python examples/fake/run.py --preset small"
    assert summary["seen"] == [] and summary["parts"] == {} and "_arrays" not in summary
    assert summary["figures"] == ["fake.png"] and summary["wall_s"] >= 0


def test_the_command_line_runs_it(tmp_path, capsys):
    summary = study.main(fake(), ["--preset", "small", "-o", str(tmp_path)])
    assert summary["preset_asked"] == "small"
    assert "fake (small)" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        study.main(fake({"a": tmp_path}), ["--paper", "nosuch"])
    assert exc.value.code == 2
    # one spelling: the option is --analyze-only
    with pytest.raises(SystemExit) as exc:
        study.main(fake(), ["--analyse-only"])
    assert exc.value.code == 2


def test_analyze_only_stops_at_unfinished_points_before_any_run(tmp_path, monkeypatch, capsys):
    def no_run(*args, **kwargs):
        raise AssertionError("run_part called: --analyze-only must not run")

    monkeypatch.setattr(study.parts, "run_part", no_run)
    (tmp_path / "a_small.toml").write_text(SWEEP)
    scene = fake({"a": tmp_path})
    with pytest.raises(SystemExit) as exc:
        study.main(scene, ["-o", str(tmp_path / "out"), "--analyze-only"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--analyze-only: scene 'fake' has points that are not finished" in err
    assert "seed=1 (new)" in err and "seed=2 (new)" in err
    assert "paper_queue.sh" not in err
    with pytest.raises(study.UnfinishedRuns, match="paper_queue.sh fake/a$"):
        (tmp_path / "a_paper.toml").write_text(SWEEP)
        study.run_scene(scene, "small", tmp_path / "out", paper=["a"], analyze_only=True)
    assert not (tmp_path / "out").exists()  # nothing written
