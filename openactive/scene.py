"""Scene: the parameters of one run, read from TOML or keyword arguments, validated, nothing else.

A scene is a flat TOML table (or keyword arguments of :class:`Scene`). It holds exactly the keys
of its model, declared by its family beside its engines and assembled by
:mod:`openactive.registry` (:func:`~openactive.registry.key_table` documents their defaults,
ranges and units): a key of another model, an unknown key, or a bad value is a
:class:`~openactive.SceneError` naming the key, before any work starts. Assigning a key after
construction is validated the same way.

Conventions (science §1): ``force_prefactor`` multiplies f in the active force (1 = the
formula; the study's pABP engine used 1/2, so its "f = 0.1" is ``f = 0.1, force_prefactor =
0.5``); ``D_r`` is the rotational diffusion coefficient (unset = 1/(2 tau); the study's vertex
engine used 1/tau). Both are written to the run metadata.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import tomli_w

from openactive import keys as scene_keys
from openactive import registry, toml
from openactive.errors import SceneError
from openactive.ramp import Schedule, settle_start
from openactive.units import default_D_r

DEFAULT_STEPS = 1000


class Scene:
    """All parameters of one run (reduced units; keys and ranges: the README's key table,
    :func:`openactive.registry.key_table`).

    Args:
        model: ``"pabp"`` | ``"abp"`` (disks), ``"jtvm"`` | ``"spvm"`` (vertex tissue),
            ``"lattice"`` (exact harmonic lattice); None (default) is the ``model`` key's
            default, ``"pabp"``.
        **keys: any keys of that model; the others take their declared defaults.

    Example:
        >>> s = Scene(model="jtvm", n_x=6, n_y=6, f=0.02)
        >>> s.tau, s.n
        (5.0, 36)
        >>> Scene(model="pabp", s0=3.8)  # doctest: +IGNORE_EXCEPTION_DETAIL
        Traceback (most recent call last):
        openactive.errors.SceneError: scene key 's0' is not a key of model 'pabp' (...)
    """

    __slots__ = ("_values", "_given")

    def __init__(self, model: str | None = None, **keys: Any) -> None:
        model = registry.model_key().check(registry.model_key().default if model is None
                                           else model)
        declared = registry.keys_of(model)
        _refuse_unknown(model, keys, declared)
        values = {name: p.default for name, p in declared.items()}
        values["model"] = model
        for name, value in keys.items():
            values[name] = declared[name].check(value)
        settle_start(values, set(keys))
        _cross_check(values)
        object.__setattr__(self, "_values", values)
        object.__setattr__(self, "_given", {"model", *keys})

    # ------------------------------------------------------------------------------ access
    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        values = object.__getattribute__(self, "_values")
        if name in values:
            return values[name]
        users = registry.models_using(name)
        if users:
            raise AttributeError(f"scene key {name!r} is not a key of model "
                                 f"{values['model']!r} (it is used by {', '.join(users)})")
        raise AttributeError(f"Scene has no attribute {name!r}")

    def __setattr__(self, name: str, value: Any) -> None:
        """Assigning a key validates it (and the keys that depend on it) like the constructor."""
        if name == "model":
            raise SceneError("scene key 'model' cannot be changed; build a new Scene")
        declared = registry.keys_of(self._values["model"])
        _refuse_unknown(self._values["model"], {name: value}, declared)
        values = dict(self._values)
        values[name] = declared[name].check(value)
        settle_start(values, {*self._given, name})
        _cross_check(values)
        object.__setattr__(self, "_values", values)
        self._given.add(name)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scene) and self._values == other._values

    def __hash__(self) -> int:  # pragma: no cover - scenes are mutable
        raise TypeError("Scene is mutable and not hashable")

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items())
        return f"Scene({args})"

    def keys(self) -> tuple[str, ...]:
        """The keys of this scene's model, in declaration order."""
        return tuple(self._values)

    # ------------------------------------------------------------------------------ derived
    @property
    def n(self) -> int:
        """Number of particles / cells / sites, n_x n_y."""
        return self.n_x * self.n_y

    @property
    def D_r_value(self) -> float:
        """D_r with the default 1/(2 tau) filled in [1/time] (disks, SPVM)."""
        D_r = self._values.get("D_r")
        return float(D_r) if D_r is not None else default_D_r(self.tau)

    @property
    def total_steps(self) -> int:
        """Run length in steps (``steps``, or ``duration / dt`` rounded; 1000 if neither)."""
        if self.steps is not None:
            return int(self.steps)
        if self.duration is not None:
            return int(round(self.duration / self.dt))
        return DEFAULT_STEPS

    def conventions(self) -> dict[str, Any]:
        """The conventions this scene runs under (written to metadata.json)."""
        out: dict[str, Any] = {"force_prefactor": self.force_prefactor, "tau": self.tau}
        if "D_r" in self._values:
            out["D_r"] = self.D_r_value
            out["D_r_convention"] = "1/(2 tau)" if self._values["D_r"] is None else "explicit"
        if "pair_energy" in self._values:
            out["pair_energy"] = self.pair_energy
        schedule = Schedule.of(self)
        if schedule is not None:
            out["ramp"] = schedule.describe()
        return out

    # ------------------------------------------------------------------------------ IO
    def to_dict(self) -> dict[str, Any]:
        """The keys given explicitly (model first; what :meth:`save` writes, and what rebuilds
        this scene)."""
        return {k: self._values[k] for k in self._values if k in self._given
                and self._values[k] is not None}

    def resolved(self) -> dict[str, Any]:
        """Every key of the model with its default filled in (what a run directory stores)."""
        out = {k: v for k, v in self._values.items() if v is not None}
        if "D_r" in self._values and self._values.get("tau_ramp") is None:  # else it follows
            out["D_r"] = self.D_r_value
        out["steps"] = self.total_steps
        out.pop("duration", None)
        return out

    def save(self, path: str | Path, resolved: bool = False) -> None:
        """Write the scene as TOML (atomically); ``resolved=True`` writes :meth:`resolved`."""
        from openactive.atomic import atomic_write_bytes

        data = self.resolved() if resolved else self.to_dict()
        atomic_write_bytes(Path(path), tomli_w.dumps(data).encode())

    @classmethod
    def load(cls, path: str | Path) -> Scene:
        """Read a TOML scene; a missing, unreadable, empty or invalid file is a SceneError."""
        p = Path(path)
        try:
            text = p.read_text()
        except FileNotFoundError:
            raise SceneError(f"scene file {str(p)!r} does not exist") from None
        except IsADirectoryError:
            raise SceneError(f"scene file {str(p)!r} is a directory, not a TOML file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SceneError(f"scene file {str(p)!r} cannot be read: {exc}") from None
        try:
            data = toml.loads(text)
        except toml.TOMLDecodeError as exc:
            raise SceneError(f"scene file {str(p)!r} is not valid TOML: {exc}") from None
        if "scene" in data and isinstance(data["scene"], dict) and len(data) == 1:
            data = data["scene"]
        if not data:
            raise SceneError(f"scene file {str(p)!r} is empty; give at least `model = ...` "
                             "(or run `openactive run` with no scene for the embedded default)")
        try:
            return cls.from_dict(data)
        except SceneError as exc:
            raise SceneError(f"{p}: {exc}") from None

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scene:
        """Build a scene from a plain dict (unknown keys are refused by name)."""
        data = dict(data)
        return cls(data.pop("model", None), **data)

    def replace(self, **changes: Any) -> Scene:
        """A copy with some keys changed (validated again). Changing ``model`` keeps only the
        given keys that the new model has."""
        data = self.to_dict()
        if "model" in changes and changes["model"] != self.model:
            keep = registry.keys_of(registry.model_key().check(changes["model"]))
            data = {k: v for k, v in data.items() if k in keep}
        data.update(changes)
        return Scene.from_dict(data)


def _refuse_unknown(model: str, keys: dict[str, Any], declared: dict) -> None:
    for name in keys:
        if name in declared:
            continue
        users = registry.models_using(name)
        if users:
            raise SceneError(f"scene key {name!r} is not a key of model {model!r} (it is used "
                             f"by {', '.join(users)})")
        close = difflib.get_close_matches(name, list(declared), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise SceneError(f"unknown scene key {name!r}{hint} Keys of model {model!r}: "
                         f"{', '.join(sorted(declared))}")


def _cross_check(v: dict[str, Any]) -> None:
    """Checks between keys (each key's own range is checked by its declaration)."""
    if v["n_x"] * v["n_y"] > scene_keys.MAX_SITES:
        raise SceneError(f"scene keys 'n_x' * 'n_y' = {v['n_x'] * v['n_y']} exceeds the "
                         f"largest supported N = {scene_keys.MAX_SITES}")
    if v["steps"] is not None and v["duration"] is not None:
        raise SceneError("scene keys 'steps' and 'duration' are both set; give only one")
    most = int(registry.keys_of(v["model"])["steps"].high)
    if v["duration"] is not None and not v["duration"] / v["dt"] <= most:
        raise SceneError(f"scene key 'duration' = {v['duration']:g} is "
                         f"{v['duration'] / v['dt']:.3g} steps of dt = {v['dt']:g}; allowed: "
                         f"duration / dt <= {most:.0e} (the bound of 'steps')")
    if v["duration"] is not None and round(v["duration"] / v["dt"]) < 1:
        raise SceneError(f"scene key 'duration' = {v['duration']} is shorter than one step "
                         f"(dt = {v['dt']}): the run would take 0 steps")
    if v["checkpoint_every"] % v["output_every"]:
        raise SceneError(f"scene key 'checkpoint_every' = {v['checkpoint_every']} must be a "
                         f"multiple of 'output_every' = {v['output_every']}")
    registry.family(v["model"]).cross_check(v)
