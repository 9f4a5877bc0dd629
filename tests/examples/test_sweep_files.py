"""The scenes' sweep files: every one parses and every point is a valid scene (the paper
presets run for hours on this machine, so an error must show here, not at their start), and a
scene's presets differ in size and length, never in the model or its conventions (science §1)."""

from __future__ import annotations

from pathlib import Path

import pytest

from openactive.sweep.spec import SweepSpec

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PRESET_FILES = sorted(EXAMPLES.glob("*/*_small.toml")) + sorted(EXAMPLES.glob("*/*_paper.toml"))
#: the keys of a model and its conventions: the same in a scene part's small and paper preset
CONVENTION_KEYS = ("model", "force_prefactor", "tau", "D_r", "pair_energy", "t1_threshold",
                   "t1_length", "remove_mean_force", "s0", "A0")


def test_there_are_preset_files():
    assert len(PRESET_FILES) >= 20


@pytest.mark.parametrize("path", PRESET_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_point_of_every_preset_is_a_valid_scene(path):
    points = SweepSpec.load(path).points()
    bad = [(p.name, p.error) for p in points if p.error is not None]
    assert not bad, bad
    assert all(p.steps > 0 and p.n > 0 for p in points)


@pytest.mark.parametrize("paper", sorted(EXAMPLES.glob("*/*_paper.toml")),
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_the_paper_and_small_presets_share_the_model_and_its_conventions(paper):
    small = paper.with_name(paper.name.replace("_paper", "_small"))
    if not small.exists():
        pytest.skip(f"{paper.parent.name} has no small preset of this part")
    a, b = (SweepSpec.load(p).points() for p in (small, paper))
    for key in CONVENTION_KEYS:
        assert {repr(p.scene.get(key)) for p in a} == {repr(p.scene.get(key)) for p in b}, key
