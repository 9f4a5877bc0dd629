"""science §5 "C_6(r), C_q0(r) vs f": bond-orientational and translational correlations of ABP
and pABP through melting, at the largest N of the preset.

    python examples/c6_cq0_vs_f/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model and f: C_6(r) and C_q0(r) (the runs' ``correlation`` measurement), their tails (the
average over every pair with r in [TAIL r_max, r_max], :func:`openactive.study.correlation_tail`,
over the C(r) frames of every seed, error over frames), Psi_6 and Psi_q0 with errors and the plateau
tests, the fraction of particles that changed site and <u^2> from the nearest
site; per model the melting interval (Psi_6 crossing 1/2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent

MODELS = ("abp", "pabp")
TAIL = 0.5


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model and f: correlation tails, order parameters; melting intervals."""
    out: dict = {"tail_fraction": TAIL, "models": {}}
    arrays: dict = {}

    def point(f: float, runs: list[study.Run]) -> tuple[dict, tuple]:
        corr = runs[0].analysis("correlation")
        order = study.order_point(runs)
        tail = study.correlation_tail(runs, TAIL)
        return ({"C6_tail": tail["C6"][0], "C6_tail_err": tail["C6"][1],
                 "Cq0_tail": tail["Cq0"][0], "Cq0_tail_err": tail["Cq0"][1],
                 "tail_range": tail["r_range"], "tail_frames": tail["n_frames"],
                 **{k: order[k] for k in ("Psi_6", "Psi_6_err", "Psi_q0", "Psi_q0_err",
                                          "steady", "plateau")},
                 **{k: order.get(k) for k in ("hopped_fraction", "hopped_fraction_err",
                                              "u2_nearest_site", "u2_nearest_site_err")}},
                (f, corr["r"], corr["C6"].real, corr["Cq0"].real))

    for model in MODELS:
        points, curves = study.over_f(parts[model], point)
        f = [p["f"] for p in points]
        out["models"][model] = {
            "points": points,
            "melting_interval": study.melting_interval(f, [p["Psi_6"] for p in points]),
            "melting_interval_C6_tail": study.melting_interval(f, [p["C6_tail"]
                                                                   for p in points]),
        }
        arrays[model] = curves
    out["_arrays"] = arrays
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """2 x 2 panels: C_6 and C_q0 (columns) of ABP and pABP (rows), one curve per f."""
    plt = study.pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(9, 7), sharex=True)
    for row, model in enumerate(MODELS):
        curves = arrays[model]
        colours = plt.cm.plasma(np.linspace(0, 0.85, len(curves)))
        for (f, r, c6, cq0), c in zip(curves, colours, strict=True):
            ok6, okq = (c6 > 0) & np.isfinite(c6), (cq0 > 0) & np.isfinite(cq0)
            axes[row, 0].loglog(r[ok6], c6[ok6], color=c, label=f"f = {f:g}")
            axes[row, 1].loglog(r[okq], cq0[okq], color=c, label=f"f = {f:g}")
        N = summary["parts"][model]["N"][0]
        axes[row, 0].set_ylabel(f"{model}, N = {N}")
        axes[row, 0].legend(frameon=False, fontsize=7)
    axes[0, 0].set_title(r"$C_6(r)$", fontsize=10)
    axes[0, 1].set_title(r"$C_{q_0}(r)$", fontsize=10)
    for ax in axes[1]:
        ax.set_xlabel("r")
    from matplotlib.ticker import NullFormatter

    for ax in axes.ravel():
        ax.set_ylim(1e-3, 1.5)
        ax.xaxis.set_minor_formatter(NullFormatter())
    fig.suptitle(f"correlations through melting ({study.preset_label(summary)}; pABP f in the "
                 "study's convention)", fontsize=10)
    return study.save_figure(fig, out, "c6_cq0_vs_f.png")


SCENE = study.SceneDef(
    name="c6_cq0_vs_f",
    parts={model: HERE for model in MODELS},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
