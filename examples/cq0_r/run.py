"""science §5 "C_q0(r)": translational correlations of the <u^2>-vs-N runs at their largest N:
a constant exp(-|q0|^2 <u^2>_inf / 2) for pair-wise activity (pABP, jtVM; true long-range
order), a power law r^(-eta), eta = |q0|^2 C^f / 2, for particle-wise activity (ABP, SPVM);
the constants come from the fits of <u^2>(N) (``examples/u2_vs_N``), not from C_q0.

    python examples/cq0_r/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

It runs (or reuses: same sweep files and default output directory) the runs of
``examples/u2_vs_N`` and reads their ``correlation`` measurement, and fits <u^2>(N) as that
scene does (:func:`openactive.study.u2_vs_N`). Per model: the tail of C_q0 (the pair average
over r in [TAIL r_max, r_max]) against the long-range prediction (every pair with r in
[TAIL r_max, r_max] weighs once: :func:`openactive.study.correlation_tail`; error over
frames), and a power law fitted to the binned C_q0 over [R_MIN a, r_max] (range recorded)
against eta.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from openactive import registry, study

HERE = Path(__file__).resolve().parent
#: The runs of ``examples/u2_vs_N``: its sweep files, smoke overrides and output directory.
U2_VS_N = HERE.parent / "u2_vs_N"
MODELS = ("pabp", "jtvm", "abp", "spvm")
#: Pair-wise activity: a constant C_q0 tail; the others a power law.

#: The tail of C_q0 is r in [TAIL r_max, r_max]; the power law is fitted from R_MIN spacings.
TAIL = 0.5
R_MIN = 2.0


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model: C_q0 tail vs exp(-|q0|^2 <u^2>_inf / 2), power-law exponent vs eta."""
    fits = {model: study.u2_vs_N(parts[model]) for model in MODELS}
    out: dict = {"tail_fraction": TAIL, "models": {}}
    arrays: dict = {}
    for model in MODELS:
        run = max(parts[model].runs, key=lambda r: int(r.row["N"]))
        corr = run.analysis("correlation")
        r, cq0, c6 = corr["r"], corr["Cq0"].real, corr["C6"].real
        ok = np.isfinite(cq0)
        r, cq0, c6 = r[ok], cq0[ok], c6[ok]
        fit = fits[model]["fit"]
        a = float(np.sqrt(2.0 * np.prod(run.summary["box"]) / (math.sqrt(3.0) * run.row["N"])))
        law = study.power_law(r, cq0, R_MIN * a, r.max())
        tail = study.correlation_tail([run], TAIL)
        m = {
            "N": int(run.row["N"]), "spacing": a, "q0_sq": fit["q0_sq"],
            "tail": tail["Cq0"][0], "tail_err": tail["Cq0"][1], "tail_range": tail["r_range"],
            "tail_frames": tail["n_frames"],
            "power_law": law,
            "u2_fit": {k: fit[k] for k in ("u2_inf", "u2_inf_err", "C_f", "C_f_err", "eta",
                                            "eta_err", "N_range", "preferred")},
        }
        if registry.family(model).pair_wise(model):
            pred = math.exp(-fit["q0_sq"] * fit["u2_inf"] / 2.0)
            m["predicted_tail"] = pred
            m["predicted_tail_err"] = pred * fit["q0_sq"] * fit["u2_inf_err"] / 2.0
        else:
            m["predicted_eta"] = fit["eta"]
            m["predicted_eta_err"] = fit["eta_err"]
            m["predicted_eta_affine"] = fit["eta_affine"]  # from the growth rate alone
            m["predicted_eta_affine_err"] = fit["eta_affine_err"]
        out["models"][model] = m
        arrays[model] = (r, cq0, c6)
    out["_arrays"] = arrays
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """C_q0(r) per model with the prediction from the <u^2>(N) fit (a line, no fit to C)."""
    plt = study.pyplot()
    from matplotlib.ticker import NullFormatter

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, group in zip(axes, (("pabp", "abp"), ("jtvm", "spvm")), strict=True):
        for c, model in enumerate(group):
            r, cq0, _ = arrays[model]
            m = summary["models"][model]
            ax.semilogx(r, cq0, ".", ms=3, color=f"C{c}", label=f"{model}, N = {m['N']}")
            if "predicted_tail" in m:
                ax.axhline(m["predicted_tail"], color=f"C{c}", ls="--", lw=1,
                           label=r"$e^{-|q_0|^2\langle u^2\rangle_\infty/2}$")
            else:
                lo = m["power_law"]["range"][0]
                anchor = float(np.interp(lo, r, cq0))
                rr = r[r >= lo]
                ax.semilogx(rr, anchor * (rr / lo) ** -m["predicted_eta"], "--", color=f"C{c}",
                          lw=1, label=rf"$r^{{-\eta}}$, $\eta = |q_0|^2 C^f/2$ = "
                                      f"{m['predicted_eta']:.3g}")
                if "predicted_eta_affine" in m:  # from the affine law's growth rate
                    ax.semilogx(rr, anchor * (rr / lo) ** -m["predicted_eta_affine"], ":",
                                color=f"C{c}", lw=1, label=rf"$\eta$ (affine $C^f$) = "
                                                          f"{m['predicted_eta_affine']:.3g}")
        ax.set_xlabel("r")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.legend(frameon=False, fontsize=7)
    axes[0].set_ylabel(r"$C_{q_0}(r)$")
    axes[0].set_title("disks", fontsize=9)
    axes[1].set_title("tissues", fontsize=9)
    fig.suptitle(f"C_q0(r) and the <u^2>(N) fits ({study.preset_label(summary)})", fontsize=10)
    return study.save_figure(fig, out, "cq0_r.png")


SCENE = study.SceneDef(name="cq0_r", parts={model: U2_VS_N for model in MODELS},
                       analyze=analyze, draw=draw, shares="u2_vs_N")

if __name__ == "__main__":
    study.main(SCENE)
