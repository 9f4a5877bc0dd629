"""SPEC §5 "<u^2> vs N": pair-wise activity (pABP, jtVM) keeps <u^2> finite as N grows,
particle-wise activity (ABP, SPVM) makes it grow as C^f log sqrt(N).

    python examples/u2_vs_N/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model and N: <u^2> over the steady window with its error (seeds, or blocks of one seed)
and the plateau tests. Per model: :func:`openactive.analysis.u2_fit` weighted by 1/err^2 over
the N range recorded: the constant <u^2>_inf, the one-parameter log law C^f log sqrt(N), each
with its standard error (weighted least squares, sqrt(1 / sum w) and sqrt(1 / sum w x^2),
x = log sqrt(N)) and its chi^2 per degree of freedom, eta = |q0|^2 C^f / 2, and which law fits
better; also the affine law b + C^f log sqrt(N) (``C_f_affine``, ``eta_affine``, errors from
the weighted least-squares covariance, chi^2 per K - 2 degrees of freedom), whose C^f is the
growth rate whatever the size-independent offset the one-parameter law forces to zero.
Per point also the fit-free linear response of :mod:`openactive.theory` at the same N, f, tau
and conventions, with the ratio measured / predicted; it is drawn (thin lines) only where it
holds (:data:`sr.LINEAR_F_MAX`): the disks, not the tissues at f = 0.02.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import _scene_runner as sr  # noqa: E402

MODELS = ("pabp", "jtvm", "abp", "spvm")
PAIR_WISE = ("pabp", "jtvm")


#: the fits also made of the linear response's <u^2>(N), in ``fit["linear_response"]``
LR_FIT_KEYS = ("u2_inf", "C_f", "eta", "C_f_affine", "eta_affine", "affine_offset")


def u2_law(N, u2, err, q0_sq: float) -> dict:
    """Both fits of <u^2>(N) with standard errors, chi^2/dof, the range, and eta."""
    from openactive.analysis import u2_fit

    N, u2, err = (np.asarray(v, dtype=np.float64) for v in (N, u2, err))
    fit = u2_fit(N, u2, q0=math.sqrt(q0_sq), sigma=err)
    w = 1.0 / err**2
    x = np.log(np.sqrt(N))
    dof = max(N.size - 1, 1)
    # the affine law b + C log sqrt(N): C is the growth rate whatever the size-independent
    # offset (short-wavelength modes, SPEC §3's "C^f log(L/a)" holds up to a constant)
    design = np.column_stack([np.ones_like(x), x])
    # the weighted covariance (from the errors alone) needs 2 sizes; chi^2/dof needs 3
    cov = np.linalg.inv(design.T @ (w[:, None] * design)) if N.size >= 2 else np.full((2, 2),
                                                                                     np.nan)
    affine_err = float(np.sqrt(cov[1, 1]))
    return {
        "N_range": [int(N.min()), int(N.max())],
        "u2_inf": fit.constant, "u2_inf_err": float(np.sqrt(1.0 / w.sum())),
        "u2_inf_chi2_dof": fit.constant_residual / dof,
        "C_f": fit.C, "C_f_err": float(np.sqrt(1.0 / np.sum(w * x * x))),
        "C_f_chi2_dof": fit.log_residual / dof,
        "slope": fit.slope, "intercept": fit.intercept,
        "eta": fit.eta, "eta_err": q0_sq * float(np.sqrt(1.0 / np.sum(w * x * x))) / 2.0,
        "C_f_affine": fit.slope, "C_f_affine_err": affine_err,
        "affine_offset": fit.intercept,
        "affine_chi2_dof": fit.affine_residual / (N.size - 2) if N.size > 2 else math.nan,
        "eta_affine": q0_sq * fit.slope / 2.0, "eta_affine_err": q0_sq * affine_err / 2.0,
        "q0_sq": q0_sq, "preferred": fit.preferred,
    }


def linear_response(run: sr.Run) -> dict:
    """The fit-free linear-response <u^2> of the run's model at its N, f, tau and conventions
    (:func:`sr.disk_response` / :func:`openactive.theory.vertex_u2`), and whether its applied
    f is inside the linear range (:data:`sr.LINEAR_F_MAX`)."""
    from openactive import theory

    scene = run.trajectory().scene
    model = scene["model"]
    if model in ("abp", "pabp"):
        lr, applied = sr.disk_response(run)
        u2 = lr.u2
    else:
        applied = float(scene["f"]) * sr.force_prefactor(run)
        u2 = theory.vertex_u2(int(scene["n_x"]), int(scene["n_y"]), applied,
                              float(scene["tau"]), model, D_r=scene.get("D_r"))
    return {"u2": float(u2), "applied_f": applied,
            "in_linear_range": bool(applied <= sr.LINEAR_F_MAX[model])}


def analyse(parts: dict[str, sr.Part], preset: str) -> dict:
    """Per model: <u^2>(N) with errors and plateau tests, the linear response, the fits."""
    out: dict = {"models": {}}
    for model in MODELS:
        part = parts[model]
        points = []
        for n_x in part.values("n_x"):
            runs = part.select(n_x=n_x)
            point = {"N": int(runs[0].row["N"]), **sr.order_point(runs)}
            lr = linear_response(runs[0])
            point["linear_response"] = {**lr, "ratio": point["u2"] / lr["u2"]}
            points.append(point)
        N = [p["N"] for p in points]
        q0_sq = points[-1]["q0_sq"]  # the largest N's Bragg peak
        err = [p["u2_err"] for p in points]
        fit = u2_law(N, [p["u2"] for p in points], err, q0_sq)
        if all(p["linear_response"]["in_linear_range"] for p in points):
            # the same fits of the fit-free prediction, at the same N with the same weights:
            # what the measured constant or growth rate should be, crossover and offset included
            pred = u2_law(N, [p["linear_response"]["u2"] for p in points], err, q0_sq)
            fit["linear_response"] = {k: pred[k] for k in LR_FIT_KEYS}
        out["models"][model] = {"points": points, "fit": fit,
                                "all_steady": all(p["steady"] for p in points),
                                "expected": "constant" if model in PAIR_WISE else "log"}
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """<u^2>(N) per model with the fitted constant (pair-wise) or C^f log sqrt(N) law."""
    plt = sr.pyplot()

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
    fig.suptitle(f"<u^2> vs N ({sr.preset_label(summary)})", fontsize=10)
    return sr.save_figure(fig, out, "u2_vs_N.png")


SCENE = sr.SceneDef(
    name="u2_vs_N",
    parts={model: HERE for model in MODELS},
    analyse=analyse,
    draw=draw,
    smoke={
        "pabp": {"scene": {"duration": 500.0}, "zip": {"n_x": [8, 16], "n_y": [8, 16]}},
        "abp": {"scene": {"duration": 500.0}, "zip": {"n_x": [8, 16], "n_y": [8, 16]}},
        "jtvm": {"scene": {"duration": 1000.0}, "zip": {"n_x": [6, 8], "n_y": [6, 8]}},
        "spvm": {"scene": {"duration": 1000.0}, "zip": {"n_x": [6, 8], "n_y": [6, 8]}},
    },
)

if __name__ == "__main__":
    sr.main(SCENE)
