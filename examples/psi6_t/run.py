"""SPEC §5 "psi_6(t)": |<psi_6>|(t) of pABP at the study's f = 0.11 and 0.112 from the
perfect lattice: is a steady state reached?

    python examples/psi6_t/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per f: the time series (``analysis/timeseries.npz``, frames spread over the whole run), the
plateau tests of |psi_6|(t) and <u^2>(t) over the steady window (its two halves agree within
2 combined block errors), Psi_6 and <u^2> with errors, and t_plateau, the first time the seed
mean is within 3 errors (over seeds, or blocks for one seed) of the steady window's mean; None
when the ordered start itself is within that band (the seeds too far apart for a plateau time).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import _scene_runner as sr  # noqa: E402


def analyse(parts: dict[str, sr.Part], preset: str) -> dict:
    """Per f: the series (the seed mean, and each seed's), the plateau tests, and when the
    seed mean first comes within 3 errors of the steady window's mean."""
    part = parts["pabp"]
    points, curves = [], []
    for f in part.values("f"):
        runs = part.select(f=f)
        order = sr.order_point(runs)
        series = [r.npz("timeseries") for r in runs]
        t = series[0]["t"]
        if any(not np.array_equal(ts["t"], t) for ts in series):
            raise RuntimeError(f"f = {f}: the seeds' time series are not on one time grid")
        per_seed = [ts["psi6"] for ts in series]
        psi6 = np.mean(per_seed, axis=0)  # the seed mean
        band = 3.0 * max(order["Psi_6_err"], 1e-12)
        inside = np.flatnonzero(np.abs(psi6 - order["Psi_6"]) <= band)
        points.append({
            "f": f, "t": t, "psi6": psi6, "seeds": [int(r.row["seed"]) for r in runs],
            "psi6_per_seed": per_seed,
            # None when the ordered start itself is inside the band: then the seeds differ too
            # much for a plateau time to mean anything
            "t_plateau": float(t[inside[0]]) if inside.size and inside[0] > 0 else None,
            **{k: order[k] for k in ("Psi_6", "Psi_6_err", "Psi_q0", "Psi_q0_err", "u2",
                                     "u2_err", "plateau", "steady")},
        })
        curves.append((f, t, per_seed, order["Psi_6"], order["Psi_6_err"]))
    return {"points": points, "all_steady": all(p["steady"] for p in points),
            "_arrays": {"curves": curves}}


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """|psi_6|(t) per f and seed with the steady window's mean +- error over the seeds."""
    plt = sr.pyplot()

    fig, ax = plt.subplots(figsize=(6, 3.8))
    for c, (f, t, per_seed, mean, err) in enumerate(arrays["curves"]):
        label = f"f = {f:g}, each seed" if len(per_seed) > 1 else f"f = {f:g}"
        for k, psi6 in enumerate(per_seed):  # the first seed solid, the others dashed
            ax.plot(t, psi6, "o-" if k == 0 else "s--", ms=3 if k == 0 else 2, lw=1,
                    color=f"C{c}", label=label if k == 0 else None)
        ax.axhspan(mean - err, mean + err, color=f"C{c}", alpha=0.25)
    ax.axvspan(t[len(t) // 2], t[-1], color="0.92", zorder=0, label="steady window")
    ax.set_xlabel("t")
    ax.set_ylabel(r"$|\langle\psi_6\rangle|(t)$")
    N = summary["parts"]["pabp"]["N"][0]
    ax.set_title(f"pABP N = {N} from the lattice ({sr.preset_label(summary)}; study's f)",
                 fontsize=10)
    ax.legend(frameon=False, fontsize=8)
    return sr.save_figure(fig, out, "psi6_t.png")


SCENE = sr.SceneDef(
    name="psi6_t",
    parts={"pabp": HERE},
    analyse=analyse,
    draw=draw,
    smoke={"pabp": {"scene": {"n_x": 16, "n_y": 16, "duration": 600.0}}},
)

if __name__ == "__main__":
    sr.main(SCENE)
