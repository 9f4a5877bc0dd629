"""science §5 "<u^2> vs N": pair-wise activity (pABP, jtVM) keeps <u^2> finite as N grows,
particle-wise activity (ABP, SPVM) makes it grow as C^f log sqrt(N).

    python examples/u2_vs_N/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model and N: <u^2> over the steady window with its error (seeds, or blocks of one seed)
and the plateau tests. Per model (:func:`openactive.study.u2_vs_N`):
:func:`openactive.analysis.u2_fit` weighted by 1/err^2 over the N range recorded: the constant
<u^2>_inf, the one-parameter log law C^f log sqrt(N), each with its standard error (weighted
least squares, sqrt(1 / sum w) and sqrt(1 / sum w x^2), x = log sqrt(N)) and its chi^2 per
degree of freedom, eta = |q0|^2 C^f / 2, and which law fits
better; also the affine law b + C^f log sqrt(N) (``C_f_affine``, ``eta_affine``, errors from
the weighted least-squares covariance, chi^2 per K - 2 degrees of freedom), whose C^f is the
growth rate whatever the size-independent offset the one-parameter law forces to zero.
Per point also the fit-free linear response of :mod:`openactive.theory` at the same N, f, tau
and conventions, with the ratio measured / predicted; it is drawn (thin lines) only where it
holds (each family's ``linear_f_max``): the disks, not the tissues at f = 0.02.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import registry, study

HERE = Path(__file__).resolve().parent

MODELS = ("pabp", "jtvm", "abp", "spvm")


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model: <u^2>(N) with errors and plateau tests, the linear response, the fits
    (:func:`openactive.study.u2_vs_N`), and the law expected of its activity."""
    out: dict = {"models": {}}
    for model in MODELS:
        pair_wise = registry.family(model).pair_wise(model)
        out["models"][model] = {**study.u2_vs_N(parts[model]),
                                "expected": "constant" if pair_wise else "log"}
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """<u^2>(N) per model with the fitted constant (pair-wise) or C^f log sqrt(N) law."""
    plt = study.pyplot()

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, group in zip(axes, (("pabp", "abp"), ("jtvm", "spvm")), strict=True):
        for c, model in enumerate(group):
            m = summary["models"][model]
            N = np.array([p["N"] for p in m["points"]], dtype=float)
            ax.errorbar(N, [p["u2"] for p in m["points"]], [p["u2_err"] for p in m["points"]],
                        fmt="o", color=f"C{c}", capsize=2, label=model)
            lr = [p["linear_response"] for p in m["points"]]
            if all(x["in_linear_range"] for x in lr):
                ax.plot(N, [x["u2"] for x in lr], "-", color=f"C{c}", lw=0.8, alpha=0.7,
                        label="linear response (no fit)")
            fit = m["fit"]
            grid = np.geomspace(N.min(), N.max(), 50)
            if m["expected"] == "constant":
                ax.plot(grid, np.full_like(grid, fit["u2_inf"]), "--", color=f"C{c}",
                        label=rf"$\langle u^2\rangle_\infty$ = {fit['u2_inf']:.3g}")
            else:
                ax.plot(grid, fit["C_f"] * np.log(np.sqrt(grid)), "--", color=f"C{c}",
                        label=rf"$C^f \log\sqrt{{N}}$, $C^f$ = {fit['C_f']:.3g}")
                ax.plot(grid, fit["affine_offset"] + fit["C_f_affine"] * np.log(np.sqrt(grid)),
                        ":", color=f"C{c}",
                        label=rf"$b + C^f \log\sqrt{{N}}$, $C^f$ = {fit['C_f_affine']:.3g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N")
        ax.legend(frameon=False, fontsize=8)
    axes[0].set_ylabel(r"$\langle u^2 \rangle$")
    axes[0].set_title("disks, tau = 25 (pABP f = 0.1 study's, ABP f = 0.05)", fontsize=9)
    axes[1].set_title("tissues, f = 0.02, tau = 5", fontsize=9)
    fig.suptitle(f"<u^2> vs N ({study.preset_label(summary)})", fontsize=10)
    return study.save_figure(fig, out, "u2_vs_N.png")


SCENE = study.SceneDef(
    name="u2_vs_N",
    parts={model: HERE for model in MODELS},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
