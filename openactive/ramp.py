"""Parameter ramps: f and tau as functions of time over one run (HOOMD's variants), so that a
solid can be melted and frozen again in one run.

A ramp is a list of knots ``[[t_0, v_0], [t_1, v_1], ...]`` (times [time] strictly increasing,
t_0 >= 0) and a shape: ``"linear"`` interpolates between knots, ``"steps"`` holds each knot's
value until the next knot. Before t_0 the value is v_0, after the last knot it stays at the last
value. Scene keys: ``f_ramp``, ``tau_ramp``, ``ramp_shape`` and ``ramp_every``.

What the engine is given: the run is cut into blocks of ``ramp_every`` steps, and during every
step of block b the value is the ramp at the block's start, t_b = b * ramp_every * dt. The
applied value is therefore a function of the step alone, so a run cut into any chunks, or
interrupted and resumed, sees the same values and gives the same trajectory bit for bit. A
knot of a ``"steps"`` ramp that falls inside a block takes effect at the next block start.

f is in the scene's convention (``force_prefactor`` still multiplies it). A ramp of tau moves
D_r = 1/(2 tau) with it (disks, SPVM), so a tau ramp needs ``D_r`` unset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from openactive import checks
from openactive.errors import SceneError

SHAPES = ("linear", "steps")

#: the scene key of each ramp and the key it drives
RAMPED = {"f_ramp": "f", "tau_ramp": "tau"}


def check_knots(label: str, value: Any, low: float, low_open: bool) -> list[list[float]]:
    """``value`` as a list of ``[time, value]`` pairs: times >= 0 strictly increasing, values
    in the driven key's range; a SceneError naming ``label`` otherwise."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)) or not value:
        raise SceneError(f"{label} = {value!r} must be a non-empty list of [time, value] pairs, "
                         "e.g. [[0, 0.1], [1000, 0.13]]")
    out: list[list[float]] = []
    for i, pair in enumerate(value):
        if (isinstance(pair, (str, bytes)) or not isinstance(pair, (list, tuple))
                or len(pair) != 2):
            raise SceneError(f"{label}: knot {i} = {pair!r} must be a [time, value] pair")
        t = checks.real(f"{label}: knot {i} time", pair[0], 0.0, error=SceneError)
        v = checks.real(f"{label}: knot {i} value", pair[1], low, low_open=low_open,
                        error=SceneError)
        if out and not t > out[-1][0]:
            raise SceneError(f"{label}: knot {i} time {t:g} must be later than knot {i - 1}'s "
                             f"{out[-1][0]:g} (times strictly increasing)")
        out.append([t, v])
    return out


@dataclass(frozen=True)
class Ramp:
    """One key's ramp: ``knots`` ((t, v), ...) [time, the key's unit] and ``shape``."""

    knots: tuple[tuple[float, float], ...]
    shape: str = "linear"

    def __call__(self, t: float) -> float:
        """The value at time ``t``."""
        times = [k[0] for k in self.knots]
        values = [k[1] for k in self.knots]
        if self.shape == "linear":
            return float(np.interp(t, times, values))
        i = int(np.searchsorted(times, t, side="right")) - 1
        return float(values[max(i, 0)])

    @property
    def end(self) -> float:
        """The time of the last knot (the value is constant after it) [time]."""
        return self.knots[-1][0]


class Schedule:
    """The ramps of a scene and the values they give each step (module docstring).

    Args:
        ramps: ``{driven key: Ramp}`` (e.g. ``{"f": Ramp(...)}``).
        every: block length in steps (``ramp_every``). dt: the time step [time].
    """

    def __init__(self, ramps: dict[str, Ramp], every: int, dt: float) -> None:
        self.ramps, self.every, self.dt = dict(ramps), int(every), float(dt)

    @classmethod
    def of(cls, scene: Any) -> Schedule | None:
        """The scene's schedule, or None when it has no ramp."""
        keys = scene.keys()
        ramps = {driven: Ramp(tuple(tuple(k) for k in getattr(scene, name)), scene.ramp_shape)
                 for name, driven in RAMPED.items()
                 if name in keys and getattr(scene, name) is not None}
        return cls(ramps, scene.ramp_every, scene.dt) if ramps else None

    def block_start(self, step: int) -> int:
        """The first step of the block holding ``step``."""
        return (int(step) // self.every) * self.every

    def values(self, step: int) -> dict[str, float]:
        """``{key: value}`` applied during step ``step`` (the ramps at its block's start)."""
        t = self.block_start(step) * self.dt
        return {key: ramp(t) for key, ramp in self.ramps.items()}

    def next_change(self, step: int) -> int | None:
        """The next block start after ``step`` at which a value may change (None: never)."""
        nxt = self.block_start(step) + self.every
        end = max(r.end for r in self.ramps.values())
        return nxt if (nxt - self.every) * self.dt <= end else None

    def describe(self) -> dict[str, Any]:
        """The schedule for ``metadata.json``."""
        return {"keys": {k: [list(p) for p in r.knots] for k, r in self.ramps.items()},
                "shape": next(iter(self.ramps.values())).shape, "every_steps": self.every,
                "applied": "the value at each block's start, held for the block"}


def start_value(scene_values: dict[str, Any], name: str) -> float | None:
    """The value of ramp key ``name`` at t = 0 (None when unset)."""
    knots = scene_values.get(name)
    if knots is None:
        return None
    return Ramp(tuple(tuple(k) for k in knots), scene_values.get("ramp_shape", "linear"))(0.0)


def settle_start(values: dict[str, Any], given: set[str]) -> None:
    """Make each ramped key's scene value the ramp's value at t = 0 (``f = f_ramp(0)``); a
    value given explicitly that differs is a SceneError. Also: a tau ramp needs ``D_r``
    unset."""
    for name, driven in RAMPED.items():
        start = start_value(values, name)
        if start is None:
            continue
        if driven in given and not math.isclose(values[driven], start, rel_tol=1e-12):
            raise SceneError(f"scene keys {driven!r} = {values[driven]:g} and {name!r} (value "
                             f"{start:g} at t = 0) disagree; give only {name!r}, or make its "
                             f"first value {values[driven]:g}")
        values[driven] = start
    if values.get("tau_ramp") is not None and values.get("D_r") is not None:
        raise SceneError("scene key 'tau_ramp' needs 'D_r' unset: D_r = 1/(2 tau) follows the "
                         f"ramp (got D_r = {values['D_r']:g})")

