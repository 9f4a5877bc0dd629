"""A transition located from both sides, as the study located its transitions: runs from the
ordered lattice and from a disordered (liquid) start at each f, judged by whether the two
starts meet.

At each f the two starts' order parameter (Psi_6 over the steady window, mean and error over
seeds) either agrees, within ``max(sigmas x the combined error, tolerance)``, and the state is
that of both (solid above the threshold, liquid below), or it does not: the ordered start stays
ordered and the disordered one disordered (hysteresis, or coexistence at a first-order
transition), or the runs are too short to tell, which the finite-time linear response of the
crystal decides (its slowest relaxation time against the run). The melting interval the runs
support is ``[lo, hi]``: hi the smallest f from which both starts are liquid (at every larger f
too), lo the largest f below it where the lattice start is solid. Where both starts are solid
at lo the interval is two-sided; where they split there (the disordered start has not ordered:
a polycrystal coarsening slower than the run, or coexistence), the lower end rests on the
lattice start alone, and ``how`` says so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: The two starts agree within this many combined standard errors ...
SIGMAS = 3.0
#: ... or within this absolute difference of Psi_6, if wider (seed-to-seed scatter near the
#: transition is larger than the block errors say).
TOLERANCE = 0.05


def state(mean: float, threshold: float) -> str:
    """``"solid"`` at or above ``threshold``, ``"liquid"`` below."""
    return "solid" if mean >= threshold else "liquid"


def both_starts(f: Sequence[float], ordered: Sequence[Sequence[float]],
                disordered: Sequence[Sequence[float]], threshold: float = 0.5,
                sigmas: float = SIGMAS, tolerance: float = TOLERANCE) -> dict[str, Any]:
    """Per f, whether the ordered and the disordered start meet, and the interval they support.

    Args:
        f: the force amplitudes, increasing.
        ordered, disordered: ``(mean, error)`` of the order parameter at each f from the
            lattice and from the disordered start (error NaN or 0: unknown, the tolerance
            alone decides).
        threshold: solid at or above it, liquid below.
        sigmas, tolerance: the agreement criterion (module docstring).

    Returns:
        ``{"f", "state"}`` (per f: ``"solid"``, ``"liquid"`` or ``"split"``, the two starts
        disagreeing), ``"split"`` (the f where they disagree, with which start is in which
        state), ``"melting_interval"`` (``[lo, hi]``, None where the runs do not bracket
        it), ``"how"`` (how the interval was decided, in words).
    """
    f = [float(x) for x in f]
    if not (len(f) == len(ordered) == len(disordered)) or not f:
        raise ValueError(f"f, ordered and disordered need one entry per f; got {len(f)}, "
                         f"{len(ordered)}, {len(disordered)}")
    if any(b <= a for a, b in zip(f, f[1:], strict=False)):
        raise ValueError(f"f must increase, got {f}")
    states, split = [], []
    for x, (mo, eo), (md, ed) in zip(f, ordered, disordered, strict=True):
        err = math.hypot(*(e if e == e and e is not None else 0.0 for e in (eo, ed)))
        if abs(mo - md) <= max(sigmas * err, tolerance):
            states.append(state(0.5 * (mo + md), threshold))
        else:
            states.append("split")
            split.append({"f": x, "ordered": state(mo, threshold),
                          "disordered": state(md, threshold), "difference": mo - md})
    hi = None
    for k in range(len(f) - 1, -1, -1):  # both liquid from hi on
        if states[k] != "liquid":
            break
        hi = f[k]
    ordered_solid = [x for x, (mo, _) in zip(f, ordered, strict=True)
                     if mo >= threshold and (hi is None or x < hi)]
    lo = max(ordered_solid) if ordered_solid else None
    interval = [lo, hi] if lo is not None and hi is not None else None
    if interval is None:
        how = ("not bracketed: no f where the lattice start is solid below one from which "
               "both starts are liquid")
    else:
        k = f.index(lo)
        window = [s["f"] for s in split if s["f"] <= lo]
        if states[k] == "solid":
            how = f"two-sided: both starts solid at f = {lo:g}, both liquid from f = {hi:g}"
        else:
            how = (f"both starts liquid from f = {hi:g}; below it the lattice start stays "
                   f"solid up to f = {lo:g} while the disordered start has not ordered at "
                   f"f = {', '.join(f'{x:g}' for x in window)} (the lower end rests on the "
                   "lattice start alone)")
        if any(lo < s["f"] < hi for s in split):
            how += ("; between the ends the starts split (hysteresis, or coexistence of a "
                    "first-order transition)")
    return {"f": f, "state": states, "split": split, "melting_interval": interval, "how": how}


def ramp_crossings(value: Sequence[float], order: Sequence[float], threshold: float = 0.5
                   ) -> dict[str, float | None]:
    """Where a ramped run melts and freezes: the ramped parameter at which ``order`` first
    falls below ``threshold`` while ``value`` rises (``melts_at``), and first comes back above
    it while ``value`` falls (``freezes_at``), each linearly interpolated between the two rows
    around the crossing; None where it does not cross on that branch. A loop (melts_at >
    freezes_at) is the hysteresis of a ramp faster than the transition, or of a first-order
    transition's metastable states."""
    x = [float(v) for v in value]
    y = [float(v) for v in order]
    out: dict[str, float | None] = {"melts_at": None, "freezes_at": None}
    for i in range(1, len(x)):
        rising, falling = x[i] > x[i - 1], x[i] < x[i - 1]
        if not (rising or falling) and i + 1 < len(x):  # a hold: the branch of what follows
            rising, falling = x[i + 1] > x[i], x[i + 1] < x[i]
        down = y[i - 1] >= threshold > y[i]
        up = y[i - 1] < threshold <= y[i]
        key = "melts_at" if (rising and down) else "freezes_at" if (falling and up) else None
        if key is not None and out[key] is None:
            w = (threshold - y[i - 1]) / (y[i] - y[i - 1])
            out[key] = x[i - 1] + w * (x[i] - x[i - 1])
    return out


def liquid_start(scene: dict[str, Any], directory: str | Path, run: bool = True) -> Path:
    """A disordered start for the models that have no random one (a tiling): the run of
    ``scene`` (a liquid: its f above melting) in ``directory``, run or resumed to its end
    when ``run`` (finished: left as it is). Its last frame is the start of the runs that give
    it as ``initial_file`` (``initial = "file"``).

    Returns:
        ``directory``, for ``initial_file``.
    """
    directory = Path(directory)
    if run:
        import openactive

        with openactive.Simulation.open(directory, openactive.Scene.from_dict(scene)) as sim:
            sim.run()
    return directory
