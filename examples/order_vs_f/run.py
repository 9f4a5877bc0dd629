"""science §5 "order vs f": Psi_6 and Psi_q0 of jtVM (N = 108) and pABP against f, dropping
together at melting.

    python examples/order_vs_f/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per f: Psi_6, Psi_q0 and <u^2> over the steady window (the run's second half) with their errors
(over seeds, or block errors of one seed), <u^2> from the nearest site and the fraction of
particles that changed site (:func:`openactive.study.order_point`), the plateau tests of
|psi_6|(t) and <u^2>(t), and the melting interval of each model (where Psi_6 and Psi_q0 cross
1/2).
"""

from __future__ import annotations

from pathlib import Path

from openactive import study

HERE = Path(__file__).resolve().parent

MODELS = ("jtvm", "pabp")
#: Order parameters cross this value at the melting interval.
THRESHOLD = 0.5


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model and f: order parameters with errors, plateau tests; melting intervals."""
    out: dict = {"threshold": THRESHOLD, "models": {}}
    for model in MODELS:
        points, _ = study.over_f(parts[model], lambda f, runs: (study.order_point(runs), None))
        f = [p["f"] for p in points]
        out["models"][model] = {
            "points": points,
            "melting_interval": study.melting_interval(f, [p["Psi_6"] for p in points],
                                                       THRESHOLD),
            "melting_interval_Psi_q0": study.melting_interval(f, [p["Psi_q0"] for p in points],
                                                              THRESHOLD),
            "all_steady": all(p["steady"] for p in points),
        }
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """Two columns, jtVM and pABP, against f: Psi_6 and Psi_q0 with the melting interval
    shaded; <u^2> from the lattice sites and from the nearest site; the fraction of particles
    that changed site (floored at 1e-5 on the log axis: none)."""
    plt = study.pyplot()

    fig, axes = plt.subplots(3, 2, figsize=(9, 8.5), sharex="col",
                             gridspec_kw={"height_ratios": [1.4, 1, 1]})
    for col, model in enumerate(MODELS):
        ax, ax_u2, ax_hop = axes[:, col]
        m = summary["models"][model]
        pts = m["points"]
        f = [p["f"] for p in pts]
        for key, label in (("Psi_6", r"$\Psi_6$"), ("Psi_q0", r"$\Psi_{q_0}$")):
            ax.errorbar(f, [p[key] for p in pts], [p[f"{key}_err"] or 0 for p in pts],
                        marker="o", ms=4, capsize=2, label=label)
        for a in axes[:, col]:
            if m["melting_interval"]:
                a.axvspan(*m["melting_interval"], color="0.85", zorder=0,
                          label=rf"$\Psi_6$ crosses {THRESHOLD}" if a is ax else None)
        for key, label in (("u2", "from the sites"), ("u2_nearest_site", "from the nearest site")):
            ax_u2.errorbar(f, [p[key] for p in pts], [p[f"{key}_err"] or 0 for p in pts],
                           marker="o", ms=4, capsize=2, label=label)
        ax_hop.semilogy(f, [max(p["hopped_fraction"], 1e-5) for p in pts], "o-", ms=4,
                        color="C2")
        ax_u2.set_yscale("log")
        part = summary["parts"][model]
        ax.set_title(f"{model}, N = {part['N'][0]}, t = {part['duration']:g}", fontsize=10)
        ax_hop.set_xlabel("f (study's convention)" if model == "pabp" else "f (tension amplitude)")
        ax.set_ylim(-0.02, 1.05)
        ax.legend(frameon=False, fontsize=8)
        ax_u2.legend(frameon=False, fontsize=8)
    axes[0, 0].set_ylabel("order parameter")
    axes[1, 0].set_ylabel(r"$\langle u^2\rangle$")
    axes[2, 0].set_ylabel("fraction that changed site\n(1e-5: none)")
    fig.suptitle(f"order vs f ({study.preset_label(summary)})", fontsize=10)
    return study.save_figure(fig, out, "order_vs_f.png")


SCENE = study.SceneDef(
    name="order_vs_f",
    parts={model: HERE for model in MODELS},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
