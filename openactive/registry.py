"""The models the toolkit runs, each described once by its family.

A family is the knowledge of a few related models, declared in their own package beside their
engines, as HOOMD keeps a method's ``ParameterDict`` in its class: the disk crystal
(``particles/family.py``: ``abp``, ``pabp``), the vertex tissue (``vertex/family.py``: ``jtvm``,
``spvm``) and the exact harmonic lattice (``lattice/family.py``). A family says which scene keys
its models have and their defaults, which engine class runs each route, its linear stability
bound, its fit-free linear response, its throughput for a sweep's estimate and its length scale
for the analysis. Nothing outside the model packages and :mod:`openactive.theory` tests a model
name: they ask the family (``tests/test_layers.py`` checks it). Adding a model means adding it
to a family, or writing a family and listing it in :data:`FAMILIES`.

The families are imported when first asked for (they import no engine, no OpenMM).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from functools import cache
from typing import Any

from openactive.errors import SceneError
from openactive.keys import COMMON, Parameter

__all__ = ["FAMILIES", "ModelFamily", "all_keys", "family", "key_table", "keys_of",
           "model_key", "models", "models_using"]

#: Where each family lives ("module:object"), in the order of the key table.
FAMILIES = ("openactive.particles.family:DISKS", "openactive.vertex.family:TISSUES",
            "openactive.lattice.family:LATTICE")


class ModelFamily:
    """What the toolkit knows of a family of models; one instance per family, in its package.

    Attributes:
        models: the model names, the first the default model of the family.
        keys: model -> its scene keys beyond :data:`openactive.keys.COMMON`.
        engines: route -> engine class ("module:Class"); route None for a single engine.
        throughput: model -> steps x N per second of one run on one thread (the sweep's cost
            estimate; the machine it was measured on is in the family's module).
        compile_s: seconds Numba takes to compile the family's kernels on a cold cache (the
            first run on a machine; ``benchmarks/startup.py``).
        label: what the models are, for the key table ("disks", "vertex tissue").
        length_unit: the unit of length of the figures' axes ("D/2", "sqrt(A0)", "a").
        initial_state: what the run starts from, for messages ("lattice", "tiling").
        exact: the dynamics are integrated exactly (no time-step bound).
        linear_f_max: the largest applied f where the family's linear response holds (None:
            it has none).
    """

    models: tuple[str, ...] = ()
    keys: Mapping[str, tuple[Parameter, ...]] = {}
    engines: Mapping[str | None, str] = {}
    throughput: Mapping[str, float] = {}
    compile_s: float = 0.0
    label: str = ""
    length_unit: str = "length"
    initial_state: str = "lattice"
    exact: bool = False
    linear_f_max: float | None = None

    def pair_wise(self, model: str) -> bool:
        """Whether the model's active forces act on pairs (sum to zero pair by pair: pABP,
        jtVM) rather than on each particle (ABP, SPVM)."""
        return False

    def route(self, scene: Any) -> str | None:
        """The route of a validated scene of this family (None: the family has one engine)."""
        return None

    def cross_check(self, values: Mapping[str, Any]) -> None:
        """Checks between a scene's keys of this family; raise :class:`SceneError`."""

    def stiffness(self, model: str, n_x: int, n_y: int, **params: Any) -> Any:
        """A linear-response object at f = 0 whose ``dynamical_matrix(q)`` is the Hessian of U
        at the initial state (``params``: the keys :meth:`stiffness_params` gives), or None
        where the state has no stiffness (disks without contacts)."""
        raise NotImplementedError

    def stiffness_params(self, scene: Any) -> dict[str, Any]:
        """The keyword arguments of :meth:`stiffness` from a scene."""
        return {}

    def instability(self) -> str:
        """What happens past the stability bound (the end of the refusal message)."""
        return "the run diverges"

    def linear_response(self, scene: Any) -> Any:
        """The fit-free linear response of a scene (:mod:`openactive.theory`), or None."""
        return None

    def small_q_exponent(self, scene: Mapping[str, Any]) -> int | None:
        """The exponent of S(q) ~ q^x as q -> 0 that the linear theory predicts for the
        solid (science §3): 2 for pair-wise (stress) forcing, hyperuniform; 0 for particle-wise
        (force) forcing, S(0) > 0; None where the family does not say."""
        return None

    def length_scale(self, scene: Mapping[str, Any], box: tuple[float, float],
                     n_x: int) -> float:
        """The model's unit of length for the analysis [length]: F_s is measured at
        k = 2 pi / length_scale (science §4)."""
        return float(box[0]) / max(int(n_x), 1)



@cache
def families() -> tuple[ModelFamily, ...]:
    """Every family, loaded once."""
    out = []
    for target in FAMILIES:
        module, _, name = target.partition(":")
        out.append(getattr(importlib.import_module(module), name))
    return tuple(out)


def models() -> tuple[str, ...]:
    """Every model name, in the key table's order."""
    return tuple(m for fam in families() for m in fam.models)


def family(model: str) -> ModelFamily:
    """The family of ``model`` (a ValueError lists the models)."""
    for fam in families():
        if model in fam.models:
            return fam
    raise ValueError(f"model must be one of {', '.join(models())}, got {model!r}")


@cache
def model_key() -> Parameter:
    """The ``model`` key: a choice of :func:`models`, the first family's first the default."""
    names = models()
    doc = ", ".join(", ".join(f"`{m}`" for m in fam.models) + f" ({fam.label})"
                    for fam in families())
    return Parameter("model", "choice", names[0], doc, choices=names)


@cache
def _keys(model: str) -> dict[str, Parameter]:
    out = {"model": model_key(), **{p.name: p for p in COMMON}}
    out.update({p.name: p for p in family(model).keys[model]})
    return out


def keys_of(model: str) -> dict[str, Parameter]:
    """Every key of ``model`` (``model`` and the common keys first), by name."""
    if model not in models():
        raise SceneError(f"scene key 'model' = {model!r} must be one of "
                         f"{', '.join(models())}")
    return dict(_keys(model))


def models_using(name: str) -> list[str]:
    """The models that have key ``name``."""
    return [m for m in models() if name in _keys(m)]


def all_keys() -> set[str]:
    """Every key of every model."""
    return {name for m in models() for name in _keys(m)}


def key_table() -> str:
    """The README's key table (markdown), assembled from the families' declarations. Where
    models declare a key differently (a default or a range), each variant is listed with its
    models."""
    rows = ["| key | models | default | allowed | meaning |", "|---|---|---|---|---|"]
    seen: set[str] = set()
    names = models()
    for model in names:
        for p in _keys(model).values():
            if p.name in seen:
                continue
            seen.add(p.name)
            users = models_using(p.name)
            who = "all" if len(users) == len(names) else ", ".join(users)
            defaults: dict[str, list[str]] = {}
            ranges: dict[str, list[str]] = {}
            for m in users:
                q = _keys(m)[p.name]
                d = "unset" if q.default is None else "`" + repr(q.default).replace("'", '"') + "`"
                defaults.setdefault(d, []).append(m)
                ranges.setdefault(q.allowed, []).append(m)
            default, allowed = (
                next(iter(v)) if len(v) == 1
                else "; ".join(f"{x} ({', '.join(ms)})" for x, ms in v.items())
                for v in (defaults, ranges))
            rows.append(f"| `{p.name}` | {who} | {default} | {allowed} | {p.doc} |")
    return "\n".join(rows)


def estimated_seconds(model: str, cost: float) -> float:
    """Wall time [s] of a run of ``cost`` = steps x N on one thread, from the family's
    throughput."""
    rate = family(model).throughput.get(model)
    return math.inf if not rate else float(cost) / rate
