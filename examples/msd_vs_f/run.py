"""science §5 "MSD vs f": the mean-square displacement of the order-vs-f runs (jtVM N = 108,
pABP), arrested (a plateau at 2 <u^2>) in the solid, diffusive (slope 1) in the liquid.

    python examples/msd_vs_f/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

It runs (or reuses: same sweep files, same default output directory) the runs of
``examples/order_vs_f`` and reads their ``dynamics`` measurement. Per f: MSD(t) (science §4,
centre of mass removed, every origin of the steady window), its long-time slope (a power law
fitted over the last ``LATE`` of the lags, range recorded) and, for solids, MSD(t_max) / (2
<u^2>), which tends to 1 when the particles only rattle about their sites.
"""

from __future__ import annotations

from pathlib import Path

from openactive import study

HERE = Path(__file__).resolve().parent
#: The runs of ``examples/order_vs_f``: its sweep files, smoke overrides and output directory.
ORDER = HERE.parent / "order_vs_f"
MODELS = ("jtvm", "pabp")

#: The long-time slope is fitted over lags in [LATE * t_max, t_max].
LATE = 0.2


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model and f: the long-time MSD slope with its fit range, the arrest ratio."""
    out: dict = {"late_fraction": LATE, "models": {}}
    arrays: dict = {}

    def point(f: float, runs: list[study.Run]) -> tuple[dict, tuple]:
        run = runs[0]
        dyn = run.analysis("dynamics")
        t, msd = dyn["t"], dyn["msd"]
        fit = study.power_law(t, msd, LATE * t.max(), t.max())
        order = study.order_point(runs)
        values = {"slope": fit["slope"], "slope_error": fit["slope_error"],
                  "fit_range": fit["range"], "msd_final": float(msd[-1]),
                  "Fs_final": float(dyn["Fs"][-1]), "Psi_6": order["Psi_6"],
                  "u2": order.get("u2"), "seed": run.params.get("seed")}
        if order["Psi_6"] >= study.SOLID_PSI6 and order.get("u2"):
            values["arrest_ratio"] = float(msd[-1] / (2.0 * order["u2"]))
        return values, (f, t, msd)

    for model in MODELS:
        points, arrays[model] = study.over_f(parts[model], point)
        out["models"][model] = {"points": points}
    out["_arrays"] = arrays
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """MSD(t) per f, log-log, one panel per model, with t and t^0 guides."""
    plt = study.pyplot()
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, model in zip(axes, MODELS, strict=True):
        curves = arrays[model]
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(curves)))
        for (f, t, msd), c in zip(curves, colours, strict=True):
            ax.loglog(t, msd, color=c, label=f"f = {f:g}")
        t = curves[0][1]
        ax.loglog(t, 0.5 * np.max([m[-1] for _, _, m in curves]) * t / t[-1], "k:", lw=0.8,
                  label=r"$\propto t$")
        part = summary["parts"][model]
        ax.set_title(f"{model}, N = {part['N'][0]}", fontsize=10)
        ax.set_xlabel("t")
        ax.legend(frameon=False, fontsize=7, ncol=2)
    axes[0].set_ylabel("MSD(t)")
    fig.suptitle(f"MSD vs f ({study.preset_label(summary)}): plateau in the solid, slope 1 in the "
                 "liquid", fontsize=10)
    return study.save_figure(fig, out, "msd_vs_f.png")


SCENE = study.SceneDef(name="msd_vs_f", parts={model: ORDER for model in MODELS},
                       analyze=analyze, draw=draw, shares="order_vs_f")

if __name__ == "__main__":
    study.main(SCENE)
