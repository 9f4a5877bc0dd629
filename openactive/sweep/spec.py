"""The sweep file: a base scene, a grid over scene keys, and its expansion into points.

A sweep file is TOML with these tables (nothing else)::

    scene = "base.toml"          # a scene file (relative to the sweep file), or inline:
    [scene]                      # the base scene's keys (any Scene keys)
    model = "pabp"
    n_x = 16
    n_y = 16
    steps = 2000

    [grid]                       # the Cartesian product of these keys' values
    f = [0.02, 0.05]             # a list of values, or
    tau = {start = 10, stop = 30, step = 10}   # a range: start, start + step, ..., stop
    seed = [1, 2]                # (stop inclusive within 1e-9 step; ints stay ints)

    [zip]                        # optional: keys that vary together (lists of equal length),
    n_x = [16, 32]               # crossed with [grid]; e.g. square lattices for <u^2> vs N
    n_y = [16, 32]

    [analysis]                   # optional: what each run's analysis measures
    what = ["structure", "spectrum", "order"]   # default: the pipeline's default set
    figures = true               # per-run PNGs in RUN/analysis/ (default true)

Every point is the base scene with its grid values; its run directory is named from those
values, ``key=value`` joined by ``_`` in the order of :attr:`SweepSpec.keys`
(``f=0.02_seed=1``), each key's numbers written to one width (``f=0.10``, ``f=0.15``;
``n_x=016``, ``n_x=128``) so that the directories list in numeric order. A directory named
otherwise for the same values (by an older version, or before the grid gained a value that
changed the widths) is renamed to the current name when the sweep next opens it
(:func:`parse_point_name`). Errors in the
file's shape (unknown tables or keys, an empty grid, a value that is not a list or range, a
grid key that is not a key of the sweep's models) raise :class:`SweepError` before any work;
a point whose scene is invalid (a value out of range) becomes a failed point with the
scene's message, and the others run. A finished run (``RUN/sweep.json`` holds its row and
scene) is skipped as long as its scene is unchanged; a changed [analysis] does not redo it
(delete ``RUN/sweep.json`` to analyse it again).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

from openactive import registry, toml
from openactive.errors import SceneError, SweepError
from openactive.scene import Scene

TABLES = ("scene", "grid", "zip", "analysis")
ANALYSIS_KEYS = ("what", "figures")
RANGE_KEYS = ("start", "stop", "step")
#: Most values one range may expand to, and most points one sweep may have (a typo guard).
MAX_VALUES = 10_000
MAX_POINTS = 100_000

@dataclass(frozen=True)
class Point:
    """One point of a sweep: one run.

    Attributes:
        name: its run directory's name, from its grid values.
        params: its grid values (key -> value, in the sweep file's order).
        scene: the full scene keys (base scene with ``params``), or None if invalid.
        error: why the scene is invalid (the SceneError message), or None.
        n: particles / cells / sites (0 if invalid). steps: run length (0 if invalid).
    """

    name: str
    params: dict[str, Any]
    scene: dict[str, Any] | None
    error: str | None = None
    n: int = 0
    steps: int = 0

    @property
    def model(self) -> str | None:
        """The point's model (None if its scene is invalid)."""
        if self.scene is None:
            return None
        return self.scene.get("model", registry.model_key().default)

    @property
    def cost(self) -> int:
        """steps x N, the unit of the cost estimate."""
        return self.steps * self.n

    def estimated_seconds(self) -> float:
        """Wall time of this run on one core [s]: :attr:`cost` / the throughput its model's
        family states (:func:`openactive.registry.estimated_seconds`)."""
        if self.scene is None:
            return 0.0
        return registry.estimated_seconds(self.model, self.cost)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep file (see the module docstring).

    Attributes:
        base: the base scene's keys.
        grid: key -> values, crossed (Cartesian product).
        zipped: key -> values, varied together (all of one length), crossed with ``grid``.
        what: analyses to run on each finished run (None: the pipeline's default).
        figures: write each run's analysis figures.
        source: the sweep file (None when built from a dict).
    """

    base: dict[str, Any]
    grid: dict[str, list[Any]]
    zipped: dict[str, list[Any]] = field(default_factory=dict)
    what: list[str] | None = None
    figures: bool = True
    source: Path | None = None

    @property
    def keys(self) -> list[str]:
        """The varied keys, in the order of run-directory names: [zip] first, then [grid]."""
        return [*self.zipped, *self.grid]

    @classmethod
    def load(cls, path: str | Path) -> SweepSpec:
        """Read and validate a sweep file; every problem is a :class:`SweepError`."""
        p = Path(path)
        try:
            data = toml.loads(p.read_text())
        except FileNotFoundError:
            raise SweepError(f"sweep file {str(p)!r} does not exist") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SweepError(f"sweep file {str(p)!r} cannot be read: {exc}") from None
        except toml.TOMLDecodeError as exc:
            raise SweepError(f"sweep file {str(p)!r} is not valid TOML: {exc}") from None
        try:
            return cls.from_dict(data, base_dir=p.parent, source=p)
        except SweepError as exc:
            raise SweepError(f"{p}: {exc}") from None

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], base_dir: str | Path = ".",
                  source: Path | None = None) -> SweepSpec:
        """Validate the tables of a sweep (the parsed TOML); ``scene = "file"`` is read
        relative to ``base_dir``."""
        if not isinstance(data, Mapping):
            raise SweepError(f"a sweep must be a table, got {type(data).__name__}")
        unknown = sorted(set(data) - set(TABLES))
        if unknown:
            raise SweepError(f"unknown sweep table(s) {unknown}; allowed: {', '.join(TABLES)}")
        base = _base_scene(data.get("scene", {}), Path(base_dir))
        grid = _values_table("grid", data.get("grid", {}))
        zipped = _values_table("zip", data.get("zip", {}))
        if not grid and not zipped:
            raise SweepError("the grid is empty: give [grid] (or [zip]) at least one scene key "
                             "with a list of values, e.g. f = [0.02, 0.05]")
        both = sorted(set(grid) & set(zipped))
        if both:
            raise SweepError(f"key(s) {both} are in both [grid] and [zip]; put each in one")
        lengths = {k: len(v) for k, v in zipped.items()}
        if len(set(lengths.values())) > 1:
            raise SweepError(f"[zip] lists must all have one length (they vary together); got "
                             f"{lengths}")
        _check_keys(base, [*zipped, *grid], grid.get("model", zipped.get("model")))
        what, figures = _analysis(data.get("analysis", {}))
        spec = cls(base=base, grid=grid, zipped=zipped, what=what, figures=figures,
                   source=source)
        count = math.prod(len(v) for v in grid.values()) * (max(lengths.values(), default=1))
        if count > MAX_POINTS:
            raise SweepError(f"the grid has {count} points, more than {MAX_POINTS}; check the "
                             "ranges' steps")
        return spec

    def points(self) -> list[Point]:
        """Every point, in the order [zip] (slowest) then [grid] keys in the file's order."""
        n_zip = len(next(iter(self.zipped.values()))) if self.zipped else 1
        zip_rows = [{k: v[i] for k, v in self.zipped.items()} for i in range(n_zip)]
        formats = {k: sortable_formats(v) for k, v in {**self.zipped, **self.grid}.items()}
        out = []
        for zrow in zip_rows:
            for combo in product(*self.grid.values()):
                params = {**zrow, **dict(zip(self.grid, combo, strict=True))}
                out.append(_point(self.base, params, formats))
        return out


def point_name(params: Mapping[str, Any],
               formats: Mapping[str, Mapping[Any, str]] | None = None) -> str:
    """The run-directory name of a point: ``key=value`` joined by ``_``, each value as
    ``formats[key]`` writes it (:func:`sortable_formats`), else as :func:`_format` does."""
    def text(k: str, v: Any) -> str:
        table = (formats or {}).get(k, {})
        key = _value_key(v)
        return table[key] if key in table else _format(v)

    return "_".join(f"{k}={text(k, v)}" for k, v in params.items())


def _value_key(v: Any) -> tuple:
    return (type(v).__name__, repr(v))


def sortable_formats(values: list[Any]) -> dict[tuple, str]:
    """How each of one key's values is written in directory names so that they sort as
    numbers: all of one width (integers zero-padded, ``016``, ``128``; reals in fixed point to
    the decimals the most precise one needs, ``0.100``, ``0.125``). Values that are not all
    non-negative numbers keep :func:`_format`'s text."""
    numbers = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if len(numbers) != len(values) or any(not math.isfinite(v) or v < 0 for v in numbers):
        return {}
    if all(isinstance(v, int) for v in numbers):
        width = max(len(str(v)) for v in numbers)
        return {_value_key(v): f"{v:0{width}d}" for v in numbers}
    texts = [_fixed(float(v)) for v in numbers]
    decimals = max(1, *(len(t.partition(".")[2]) for t in texts))  # a real keeps its point
    whole = max(len(t.partition(".")[0]) for t in texts)
    width = whole + 1 + decimals
    return {_value_key(v): f"{float(v):0{width}.{decimals}f}" for v in numbers}


def _fixed(x: float) -> str:
    """The shortest fixed-point text of ``x`` that reads back as ``x`` (no exponent)."""
    from decimal import Decimal

    text = format(Decimal(repr(x)), "f")
    return text.rstrip("0").rstrip(".") if "." in text else text


def parse_point_name(name: str, keys: list[str]) -> dict[str, str] | None:
    """``{key: value text}`` of a directory named ``k1=v1_k2=v2...`` for these keys in this
    order (any number format), or None when the name is not of that shape."""
    pattern = "_".join(f"{re.escape(k)}=(.+?)" for k in keys)
    m = re.fullmatch(pattern, name)
    return None if m is None else dict(zip(keys, m.groups(), strict=True))


def same_value(text: str, value: Any) -> bool:
    """Whether a directory name's ``text`` stands for grid value ``value`` (numbers to 1e-12
    relative, whatever their format; other values as :func:`_format` writes them)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            x = float(text)
        except ValueError:
            return False
        return abs(x - float(value)) <= 1e-12 * max(1.0, abs(float(value)))
    return text == _format(value)


# ---------------------------------------------------------------------------------- helpers
def _point(base: dict[str, Any], params: dict[str, Any],
           formats: Mapping[str, Mapping[Any, str]] | None = None) -> Point:
    keys = {**base, **params}
    name = point_name(params, formats)
    try:
        scene = Scene.from_dict(keys)
    except SceneError as exc:
        return Point(name=name, params=params, scene=None, error=str(exc))
    return Point(name=name, params=params, scene=keys, n=scene.n, steps=scene.total_steps)


def _format(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return re.sub(r"[^A-Za-z0-9.+-]", "-", str(value))


def _base_scene(value: Any, base_dir: Path) -> dict[str, Any]:
    if isinstance(value, str):
        path = Path(value) if Path(value).is_absolute() else base_dir / value
        try:
            return Scene.load(path).to_dict()
        except SceneError as exc:
            raise SweepError(f"[scene] = {value!r}: {exc}") from None
    if not isinstance(value, Mapping):
        raise SweepError(f"scene = {value!r} must be a scene file path or a [scene] table")
    try:
        Scene.from_dict(dict(value))
    except SceneError as exc:
        raise SweepError(f"[scene]: {exc}") from None
    return dict(value)


def _values_table(table: str, value: Any) -> dict[str, list[Any]]:
    if not isinstance(value, Mapping):
        raise SweepError(f"[{table}] must be a table of scene keys, got {value!r}")
    return {key: _values(table, key, v) for key, v in value.items()}


def _values(table: str, key: str, value: Any) -> list[Any]:
    label = f"[{table}] key {key!r}"
    if isinstance(value, Mapping):
        values = _range(label, value)
    elif isinstance(value, list):
        values = list(value)
    else:
        raise SweepError(f"{label} = {value!r} must be a list of values (e.g. {key} = "
                         f"[{value!r}]) or a range {{start = ..., stop = ..., step = ...}}")
    if not values:
        raise SweepError(f"{label} is an empty list; give at least one value")
    for v in values:
        if isinstance(v, (list, dict)):
            raise SweepError(f"{label}: value {v!r} must be a single number, string or bool")
    seen = set()
    for v in values:
        token = (type(v).__name__, v)
        if token in seen:
            raise SweepError(f"{label}: value {v!r} appears twice (two points would share a "
                             "run directory)")
        seen.add(token)
    return values


def _range(label: str, table: Mapping[str, Any]) -> list[Any]:
    unknown = sorted(set(table) - set(RANGE_KEYS))
    missing = [k for k in RANGE_KEYS if k not in table]
    if unknown or missing:
        raise SweepError(f"{label}: a range is {{start = ..., stop = ..., step = ...}} (stop "
                         f"inclusive); got keys {sorted(table)}")
    start, stop, step = (table[k] for k in RANGE_KEYS)
    for k, v in zip(RANGE_KEYS, (start, stop, step), strict=True):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SweepError(f"{label}: range {k} = {v!r} must be a finite number")
    if step <= 0 or stop < start:
        raise SweepError(f"{label}: range needs step > 0 and stop >= start; got start = "
                         f"{start}, stop = {stop}, step = {step}")
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > MAX_VALUES:
        raise SweepError(f"{label}: range has {count} values, more than {MAX_VALUES}")
    if all(isinstance(v, int) for v in (start, step)):
        return [start + i * step for i in range(count)]
    # 12 significant digits: 0.1 + 3 * 0.005 is 0.115, not 0.11499999999999999
    return [float(f"{start + i * step:.12g}") for i in range(count)]


def _check_keys(base: dict[str, Any], keys: list[str], model_values: list | None) -> None:
    models = (model_values if model_values is not None
              else [base.get("model", registry.model_key().default)])
    bad_models = [m for m in models if m not in registry.models()]
    if bad_models:
        raise SweepError(f"[grid] key 'model': {bad_models} not allowed; choose from "
                         f"{', '.join(registry.models())}")
    known = set().union(*(registry.keys_of(m) for m in models))
    every = registry.all_keys()
    for key in keys:
        if key in known:
            continue
        if key in every:
            raise SweepError(f"grid key {key!r} is not a key of model(s) {models} (it is used "
                             f"by {', '.join(registry.models_using(key))})")
        close = difflib.get_close_matches(key, sorted(every), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise SweepError(f"grid key {key!r} is not a scene key; {hint}scene keys of {models}: "
                         f"{', '.join(sorted(known))}")


def _analysis(value: Any) -> tuple[list[str] | None, bool]:
    from openactive.pipeline import WHAT

    if not isinstance(value, Mapping):
        raise SweepError(f"[analysis] must be a table, got {value!r}")
    unknown = sorted(set(value) - set(ANALYSIS_KEYS))
    if unknown:
        raise SweepError(f"unknown [analysis] key(s) {unknown}; allowed: "
                         f"{', '.join(ANALYSIS_KEYS)}")
    what = value.get("what")
    if what is not None:
        if not isinstance(what, list) or not what or not all(isinstance(w, str) for w in what):
            raise SweepError(f"[analysis] what = {what!r} must be a non-empty list of names")
        bad = [w for w in what if w not in WHAT and w != "all"]
        if bad:
            raise SweepError(f"[analysis] what: unknown analysis {bad}; choose from "
                             f"{', '.join(WHAT)}")
    figures = value.get("figures", True)
    if not isinstance(figures, bool):
        raise SweepError(f"[analysis] figures = {figures!r} must be true or false")
    return what, figures
