"""science §5 "psi_6(t)": |<psi_6>|(t) of pABP at the study's f = 0.11 and 0.112 from the
perfect lattice: is a steady state reached?

    python examples/psi6_t/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per f: the time series (the runs' ``timeseries`` measurement, frames spread over the run) of
|psi_6|, the defect fraction, <u^2> from the lattice sites, the fraction of particles that
changed site and <u^2> from the nearest site; the plateau tests of |psi_6|(t) and <u^2>(t)
over the steady window (its two halves agree within 2 combined block errors), and of <u^2>
from the nearest site over the series' second half; Psi_6 and <u^2> with errors, and
t_plateau, the first time the seed mean is within 3 errors (over seeds, or blocks for one
seed) of the steady window's mean; None when the ordered start itself is within that band
(the seeds too far apart for a plateau time).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent

#: The series of the ``timeseries`` measurement (``openactive.pipeline``) beside |psi_6|: how
#: much of <u^2> is particles that changed site.
SITE_SERIES = ("defect_fraction", "u2", "hopped_fraction", "u2_nearest_site")


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per f: the series (the seed mean, and each seed's), the plateau tests, and when the
    seed mean first comes within 3 errors of the steady window's mean."""
    part = parts["pabp"]
    points, curves = [], []
    for f in part.values("f"):
        runs = part.select(f=f)
        order = study.order_point(runs)
        series = [r.analysis("timeseries") for r in runs]
        t = series[0]["t"]
        if any(not np.array_equal(ts["t"], t) for ts in series):
            raise RuntimeError(f"f = {f}: the seeds' time series are not on one time grid")
        missing = [str(r.directory) for r, ts in zip(runs, series, strict=True)
                   if any(k not in ts for k in SITE_SERIES)]
        if missing:
            raise RuntimeError(f"f = {f}: the timeseries has no {', '.join(SITE_SERIES)} (an "
                               "older analysis): run `openactive analyze DIR --what "
                               f"timeseries` on {', '.join(missing)}")
        per_seed = [ts["psi6"] for ts in series]
        psi6 = np.mean(per_seed, axis=0)  # the seed mean
        sites = {k: [ts[k] for ts in series] for k in SITE_SERIES}
        late = slice(len(t) // 2, None)  # the series' second half, the steady window's time
        site_plateau = [study.plateau_halves(x[late]) for x in sites["u2_nearest_site"]]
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
            **{f"{k}_per_seed": v for k, v in sites.items()},
            "u2_nearest_site_plateau": site_plateau,
            "u2_nearest_site_plateau_over_seeds": study.plateau_seeds(site_plateau),
        })
        curves.append((f, t, per_seed, order["Psi_6"], order["Psi_6_err"], sites))
    return {"points": points, "all_steady": all(p["steady"] for p in points),
            "_arrays": {"curves": curves}}


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """Per f and seed (the first seed solid, the others dashed), against t: |psi_6| with the
    steady window's mean +- error over the seeds; <u^2> from the lattice sites and from the
    nearest site; the fractions of particles that changed site and of defects (z != 6)."""
    plt = study.pyplot()

    fig, axes = plt.subplots(3, 1, figsize=(6, 8), sharex=True)
    for c, (f, t, per_seed, mean, err, sites) in enumerate(arrays["curves"]):
        label = f"f = {f:g}, each seed" if len(per_seed) > 1 else f"f = {f:g}"
        for k in range(len(per_seed)):
            style = {"color": f"C{c}", "lw": 1, "ls": "-" if k == 0 else "--"}
            first = {"label": label} if k == 0 else {}
            axes[0].plot(t, per_seed[k], marker="o" if k == 0 else "s",
                         ms=3 if k == 0 else 2, **style, **first)
            later = slice(1, None)  # t = 0 is the lattice: 0 on a log axis
            axes[1].semilogy(t[later], sites["u2"][k][later], **style)
            axes[1].semilogy(t[later], sites["u2_nearest_site"][k][later], marker=".", ms=3,
                             **style)
            axes[2].semilogy(t[later], np.maximum(sites["hopped_fraction"][k][later], 1e-5),
                             **style)
            axes[2].semilogy(t[later], np.maximum(sites["defect_fraction"][k][later], 1e-5),
                             marker=".", ms=3, **style)
        axes[0].axhspan(mean - err, mean + err, color=f"C{c}", alpha=0.25)
    for ax in axes:
        ax.axvspan(t[len(t) // 2], t[-1], color="0.92", zorder=0)
    axes[0].plot([], [], color="0.8", lw=6, label="steady window")
    axes[0].set_ylabel(r"$|\langle\psi_6\rangle|(t)$")
    axes[0].legend(frameon=False, fontsize=8)
    axes[1].set_ylabel(r"$\langle u^2\rangle$: from the sites (lines), nearest site (dots)",
                       fontsize=8)
    axes[2].set_ylabel("changed site (lines), z != 6 (dots)\n(floor 1e-5 = none)", fontsize=8)
    axes[2].set_xlabel("t")
    N = summary["parts"]["pabp"]["N"][0]
    axes[0].set_title(f"pABP N = {N} from the lattice ({study.preset_label(summary)}; "
                      "study's f)", fontsize=10)
    return study.save_figure(fig, out, "psi6_t.png")


SCENE = study.SceneDef(
    name="psi6_t",
    parts={"pabp": HERE},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
