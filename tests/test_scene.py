"""Scenes per model and their input checks: every key's range, keys of
other models, unknown keys, NumPy scalars, assignment, files."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import openactive
from openactive import SceneError, registry
from openactive.keys import Parameter
from openactive.scene import Scene

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize("model", registry.models())
def test_a_scene_holds_and_writes_only_its_models_keys(model: str, tmp_path: Path) -> None:
    scene = Scene(model=model)
    assert set(scene.keys()) == set(registry.keys_of(model))
    scene.save(tmp_path / "s.toml", resolved=True)
    written = openactive.Scene.load(tmp_path / "s.toml")
    assert set(written.resolved()) <= set(registry.keys_of(model))
    assert written.resolved() == scene.resolved()


@pytest.mark.parametrize(("model", "key", "owner"), [
    ("pabp", "s0", "jtvm"), ("pabp", "sigma", "lattice"), ("jtvm", "route", "abp"),
    ("lattice", "integrator", "abp"), ("lattice", "t1_threshold", "jtvm"),
    ("spvm", "platform", "abp"), ("abp", "dprime_ratio", "pabp"), ("jtvm", "D_r", "spvm"),
])
def test_a_key_of_another_model_is_refused_naming_its_model(model, key, owner) -> None:
    value = registry.keys_of(owner)[key].default
    value = 1.0 if value is None else value
    with pytest.raises(SceneError, match=rf"'{key}' is not a key of model '{model}'.*{owner}"):
        Scene(model=model, **{key: value})
    with pytest.raises(AttributeError, match=rf"'{key}' is not a key of model '{model}'"):
        getattr(Scene(model=model), key)


def test_unknown_keys_are_scene_errors_with_a_suggestion() -> None:
    with pytest.raises(SceneError, match=r"unknown scene key 'tua'; did you mean 'tau'"):
        Scene(tua=25)
    with pytest.raises(SceneError, match="'model' = 'vm' is not allowed"):
        Scene(model="vm")


def test_numpy_scalars_are_accepted_as_plain_values() -> None:
    s = Scene(n_x=np.int64(16), n_y=np.int32(8), f=np.float32(0.25), dt=np.float64(0.02),
              steps=np.int64(100))
    assert (s.n_x, s.n_y, s.steps) == (16, 8, 100) and type(s.n_x) is int
    assert s.f == pytest.approx(0.25) and type(s.f) is float


def test_assignment_is_validated_like_the_constructor() -> None:
    s = Scene(steps=400, output_every=100, checkpoint_every=200)
    s.dt = 0.02
    assert s.dt == 0.02
    with pytest.raises(SceneError, match="'dt' = 'abc' must be a number"):
        s.dt = "abc"
    with pytest.raises(SceneError, match="must be a multiple of 'output_every'"):
        s.output_every = 300
    with pytest.raises(SceneError, match="not a key of model 'pabp'"):
        s.s0 = 3.8
    assert s.dt == 0.02 and s.output_every == 100  # a refused assignment changes nothing


def test_runs_of_zero_steps_are_refused() -> None:
    with pytest.raises(SceneError, match="shorter than one step"):
        Scene(duration=0.001, dt=0.01)
    with pytest.raises(SceneError, match="'steps' = 0 is out of range"):
        Scene(steps=0)


def test_scene_files(tmp_path: Path) -> None:
    (tmp_path / "empty.toml").write_text("# nothing\n")
    with pytest.raises(SceneError, match="is empty"):
        Scene.load(tmp_path / "empty.toml")
    with pytest.raises(SceneError, match="is a directory"):
        Scene.load(tmp_path)
    (tmp_path / "bad.toml").write_text("model = 'jtvm'\nroute = 'fused'\n")
    with pytest.raises(SceneError, match=r"bad\.toml: scene key 'route' is not a key of model"):
        Scene.load(tmp_path / "bad.toml")
    (tmp_path / "table.toml").write_text("[scene]\nmodel = 'lattice'\nsigma = 0.5\n")
    assert Scene.load(tmp_path / "table.toml") == Scene(model="lattice", sigma=0.5)


def test_readme_key_table_is_the_declared_one() -> None:
    text = README.read_text()
    start, end = "<!-- key-table:start -->", "<!-- key-table:end -->"
    assert start in text and end in text, "README lacks the generated key table"
    table = text.split(start, 1)[1].split(end, 1)[0].strip()
    assert table == registry.key_table(), (
        "README key table is stale: paste openactive.registry.key_table()")


# --------------------------------------------------------------------- property test
def _outside(p: Parameter) -> st.SearchStrategy:
    """Values that key ``p`` must refuse."""
    bad: list[st.SearchStrategy] = [st.sampled_from(["x", [], {}] if p.kind != "text"
                                                    else [[], {}, "", "  ", 3])]
    if p.kind in ("int", "real"):
        bad.append(st.sampled_from([math.nan, math.inf, -math.inf, True]))
        if p.low is not None:
            below = p.low if p.low_open else p.low - (1 if p.kind == "int" else 1e-9)
            bad.append(st.floats(max_value=below, allow_nan=False, allow_infinity=False,
                                 min_value=-1e12).map(int if p.kind == "int" else float)
                       .filter(lambda v, lo=p.low, op=p.low_open: v <= lo if op else v < lo))
        if p.high is not None:
            bad.append(st.floats(min_value=p.high + 1, max_value=p.high * 4 + 10)
                       .map(int if p.kind == "int" else float))
        if p.kind == "int":
            bad.append(st.just(2.5))
            if p.even:
                bad.append(st.sampled_from([5, 7, 33]))
    elif p.kind == "choice":
        bad.append(st.text(min_size=1, max_size=8).filter(
            lambda v, c=p.choices: v not in c and v.lower() not in {x.lower() for x in c}))
    elif p.kind == "bool":
        bad.append(st.sampled_from([0, 1, "true", None]))
    elif p.kind == "formats":
        bad.append(st.sampled_from([[], "gsd", ["xyz"], ["gsd", "gsd"]]))
    return st.one_of(bad)


_CASES = [(m, p) for m in registry.models() for p in registry.keys_of(m).values()
          if p.name != "model"]


@pytest.mark.parametrize(("model", "p"), _CASES, ids=[f"{m}-{p.name}" for m, p in _CASES])
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_every_value_outside_its_range_is_a_scene_error_naming_the_key(model, p, data) -> None:
    value = data.draw(_outside(p))
    if value is None and p.default is None:
        return  # None means "unset" for these keys
    with pytest.raises(SceneError, match=re.escape(f"'{p.name}'")):
        Scene(model=model, **{p.name: value})
