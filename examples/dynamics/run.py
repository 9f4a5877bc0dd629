"""science §5 "dynamics": where ABP and pABP melt, seen in their dynamics: F_s(k, t) and MSD(t)
(science §4, k = 2 pi / D along x, centre of mass removed, every origin of the steady window).

    python examples/dynamics/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model and f: the relaxation time tau_alpha (F_s first below 1/e, linear interpolation in
log t; none if F_s stays above it over the window: arrested; where F_s is below 1/e at the
first lag, tau_alpha is none and ``tau_alpha_below`` gives that lag, its upper bound), the
long-time MSD slope (a power law over lags from LATE_PERSISTENCE persistence times 2 tau (the
orientation correlation time, science §1) to the window's end, range recorded), Psi_6, the
fraction of particles that changed site and <u^2> from the nearest site
(:func:`openactive.study.order_point`); per model the dynamical melting interval (largest
arrested f, smallest relaxing f).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent

MODELS = ("abp", "pabp")
#: The MSD slope is fitted from this many persistence times 2 tau on (there a persistent
#: random walk's local slope is at most 1 + 1/4).
LATE_PERSISTENCE = 5.0


def relaxation_time(t: np.ndarray, fs: np.ndarray) -> tuple[float | None, float | None]:
    """tau_alpha, the first t where F_s falls below 1/e (interpolated in log t), and an upper
    bound where it cannot be resolved: ``(tau_alpha, None)``; ``(None, t[0])`` if F_s is
    already below 1/e at the first lag t[0] (tau_alpha < t[0]); ``(None, None)`` if F_s stays
    above 1/e over the window (arrested)."""
    below = np.flatnonzero(fs < math.exp(-1.0))
    if below.size == 0:
        return None, None
    i = int(below[0])
    if i == 0:
        return None, float(t[0])
    x0, x1 = math.log(t[i - 1]), math.log(t[i])
    y0, y1 = fs[i - 1], fs[i]
    return float(math.exp(x0 + (math.exp(-1.0) - y0) * (x1 - x0) / (y1 - y0))), None


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model and f: tau_alpha, MSD slope with range, Psi_6; dynamical melting interval."""
    out: dict = {"late_persistence_times": LATE_PERSISTENCE, "models": {}}
    arrays: dict = {}
    for model in MODELS:
        t_min = LATE_PERSISTENCE * 2.0 * float(parts[model].base.get("tau", 25.0))

        def point(f: float, runs: list[study.Run], t_min: float = t_min) -> tuple[dict, tuple]:
            dyn = runs[0].analysis("dynamics")
            t, msd, fs = dyn["t"], dyn["msd"], dyn["Fs"]
            fit = study.power_law(t, msd, t_min, t.max()) if t.max() >= 2 * t_min else None
            order = study.order_point(runs)
            tau_alpha, below = relaxation_time(t, fs)
            return ({
                "tau_alpha": tau_alpha, "tau_alpha_below": below,
                "arrested": tau_alpha is None and below is None,
                "Fs_final": float(fs[-1]), "t_max": float(t.max()),
                "msd_slope": fit["slope"] if fit else None,
                "msd_slope_err": fit["slope_error"] if fit else None,
                "msd_fit_range": fit["range"] if fit else None,
                "Psi_6": order["Psi_6"], "Psi_6_err": order["Psi_6_err"],
                "steady": order["steady"],
                **{k: order.get(k) for k in ("hopped_fraction", "hopped_fraction_err",
                                             "u2_nearest_site", "u2_nearest_site_err")},
            }, (f, t, msd, fs))

        points, curves = study.over_f(parts[model], point)
        f = [p["f"] for p in points]
        out["models"][model] = {
            "points": points,
            "dynamical_melting_interval": study.melting_interval(
                f, [1.0 if p["arrested"] else 0.0 for p in points]),
            "melting_interval": study.melting_interval(f, [p["Psi_6"] for p in points]),
        }
        arrays[model] = curves
    out["_arrays"] = arrays
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """2 x 2: F_s(k, t) and MSD(t) (columns) of ABP and pABP (rows), one curve per f."""
    plt = study.pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(9, 7), sharex=True)
    for row, model in enumerate(MODELS):
        curves = arrays[model]
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(curves)))
        for (f, t, msd, fs), c in zip(curves, colours, strict=True):
            axes[row, 0].semilogx(t, fs, color=c, label=f"f = {f:g}")
            axes[row, 1].loglog(t, msd, color=c, label=f"f = {f:g}")
        axes[row, 0].axhline(math.exp(-1.0), color="0.6", ls=":", lw=0.8)
        t = curves[0][1]
        axes[row, 1].loglog(t, curves[-1][2][-1] * t / t[-1], "k:", lw=0.8, label=r"$\propto t$")
        N = summary["parts"][model]["N"][0]
        axes[row, 0].set_ylabel(rf"{model}, N = {N}: $F_s(k, t)$")
        axes[row, 1].set_ylabel("MSD(t)")
        axes[row, 0].legend(frameon=False, fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("t")
    fig.suptitle(f"dynamics through melting ({study.preset_label(summary)}; pABP f in the "
                 "study's convention)", fontsize=10)
    return study.save_figure(fig, out, "dynamics.png")


SCENE = study.SceneDef(
    name="dynamics",
    parts={model: HERE for model in MODELS},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
