"""Melting and freezing in one run: pABP from the perfect lattice with the study's f ramped up
through melting and back down (scene keys ``f_ramp``, ``ramp_every``; science §5 "order vs f").

    python examples/ramp/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per seed: Psi_6 and Psi_q0 from the state log (every ``log_every`` steps, each row with the f
in force), and where each crosses 1/2 on the way up (``melts_at``) and on the way down
(``freezes_at``, :func:`openactive.study.transitions.ramp_crossings`); the mean over seeds. A
loop (melts_at > freezes_at, or no freezing at all) is what a ramp faster than the solid's
relaxation gives, or a first-order transition's metastable states: the ramp locates the
transition only as well as it is slow, which the two directions bracket.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study
from openactive.figures import Labels, plot_ramp, save
from openactive.registry import family
from openactive.study.transitions import ramp_crossings

HERE = Path(__file__).resolve().parent

THRESHOLD = 0.5
ORDER = ("Psi_6", "Psi_q0")


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Each seed's crossings of Psi_6 and Psi_q0 through 1/2, up and down; their means."""
    part = parts["pabp"]
    seeds, logs = [], []
    for run in sorted(part.runs, key=lambda r: r.params["seed"]):
        log = run.state_log()
        logs.append(log)
        seeds.append({"seed": int(run.params["seed"]),
                      **{k: ramp_crossings(log["f"], log[k], THRESHOLD) for k in ORDER}})
    out: dict = {"threshold": THRESHOLD, "seeds": seeds}
    for k in ORDER:
        for side in ("melts_at", "freezes_at"):
            found = [s[k][side] for s in seeds if s[k][side] is not None]
            out[f"{k}_{side}"] = float(np.mean(found)) if found else None
            out[f"{k}_{side}_seeds"] = len(found)
    out["f_ramp"] = part.runs[0].scene.get("f_ramp")
    out["_arrays"] = {"logs": logs}
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """The first seed's order against f, up and down, and in time; the crossings marked."""
    log = arrays["logs"][0]
    N = summary["parts"]["pabp"]["N"][0]
    knots = r"$\to$".join(f"{v:g}" for _, v in summary["f_ramp"])
    labels = Labels(title=f"pABP N = {N}, the study's f ramped {knots}, t = "
                    f"{log['time'][-1]:g} ({study.preset_label(summary)})",
                    length=family("pabp").length_unit)
    fig = plot_ramp(log["time"], log["f"], {k: log[k] for k in ORDER}, labels=labels)
    left = fig.axes[0]
    left.axhline(THRESHOLD, color="0.6", lw=0.8, ls=":")
    first = summary["seeds"][0]["Psi_6"]
    for side, ls in (("melts_at", "-"), ("freezes_at", "--")):
        if first[side] is not None:
            left.axvline(first[side], color="C3", lw=0.8, ls=ls,
                         label=f"Psi_6 {side.replace('_', ' ')} {first[side]:.4g}")
    left.legend(frameon=False, fontsize="small")
    return [save(fig, Path(out) / "ramp.png")]


SCENE = study.SceneDef(
    name="ramp",
    parts={"pabp": HERE},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
