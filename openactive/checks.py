"""Argument checks shared by every layer: one wording, one notion of "an integer" and "a number".

Each check returns the value as a plain Python object (NumPy scalars are accepted and
converted) or raises ``error`` (default :class:`ValueError`) with a message that names the
field, shows the value and states the allowed range, e.g.::

    scene key 'dt' = -0.1 is out of range; allowed: 0 < dt (finite)

``label`` is how the field is named in the message (``"scene key 'dt'"``,
``"VertexEngine: dt"``, ...).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np


def integer(label: str, value: Any, low: int | None = None, high: int | None = None, *,
            even: bool = False, error: type[Exception] = ValueError) -> int:
    """``value`` as an int in [low, high] (bools refused; NumPy integers accepted)."""
    rng = _range_text(label, low, high, False, False)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{label} = {value!r} must be an integer" + (f" in {rng}" if rng else ""))
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise error(f"{label} = {value} is out of range; allowed: {rng}")
    if even and value % 2:
        raise error(f"{label} = {value} must be even; use e.g. {value + 1}")
    return value


def real(label: str, value: Any, low: float = -math.inf, high: float = math.inf, *,
         low_open: bool = False, high_open: bool = False,
         error: type[Exception] = ValueError) -> float:
    """``value`` as a finite float in the interval (bools and strings refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{label} = {value!r} must be a number")
    value = float(value)
    bad_low = value <= low if low_open else value < low
    bad_high = value >= high if high_open else value > high
    if not math.isfinite(value) or bad_low or bad_high:
        rng = _range_text(label, low, high, low_open, high_open)
        raise error(f"{label} = {value} is out of range; allowed: {rng or 'any'} (finite)")
    return value


def choice(label: str, value: Any, allowed: Iterable[str], *, fold_case: bool = False,
           error: type[Exception] = ValueError) -> str:
    """``value`` if it is one of ``allowed`` (case-insensitively with ``fold_case``, returning
    the canonical spelling)."""
    allowed = tuple(allowed)
    if isinstance(value, str):
        if value in allowed:
            return value
        if fold_case:
            for a in allowed:
                if a.lower() == value.lower():
                    return a
    raise error(f"{label} = {value!r} is not allowed; choose one of "
                f"{', '.join(repr(a) for a in allowed)}")


def boolean(label: str, value: Any, *, error: type[Exception] = ValueError) -> bool:
    """``value`` if it is True or False (NumPy bools accepted)."""
    if isinstance(value, bool):
        return value
    if type(value).__name__ == "bool_":  # numpy.bool_
        return bool(value)
    raise error(f"{label} = {value!r} must be true or false")


def finite_array(name: str, value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float64 array of ``shape`` with finite entries (else a ValueError that
    says which: the shape, or the first non-finite entry)."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f"{name} must be a {shape} array, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr.reshape(shape[0], -1)).all(axis=1))
    if bad.size:
        raise ValueError(f"{name} of particle {int(bad[0])} is not finite "
                         f"({arr[bad[0]]}); {bad.size} particle(s) affected")
    return arr


def _range_text(label: str, low: float | None, high: float | None, low_open: bool,
                high_open: bool) -> str:
    """E.g. ``0 < dt <= 10`` (empty when unbounded); the name is the quoted part of
    ``label`` or its last word."""
    name = label.split("'")[1] if label.count("'") >= 2 else label.split()[-1]
    has_low = low is not None and not (isinstance(low, float) and math.isinf(low))
    has_high = high is not None and not (isinstance(high, float) and math.isinf(high))
    if not has_low and not has_high:
        return ""
    left = f"{low} {'<' if low_open else '<='} " if has_low else ""
    right = f" {'<' if high_open else '<='} {high}" if has_high else ""
    return f"{left}{name}{right}"
