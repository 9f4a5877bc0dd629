"""The observables the field measures next, in the solids of the four models (beyond the
study): pABP, ABP, jtVM and SPVM at their headline f, from the ordered start.

    python examples/observables/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model, over the steady window (the runs' second half) and the seeds:

- the number variance sigma^2(R) of points in discs of radius R and its exponent
  (hyperuniform: sigma^2 ~ R, slower than the R^2 of a Poisson-like S(0) > 0; a crystal's
  surface term gives R at the radii a small box holds, so the two part only at large N),
  beside the small-q exponent of S(q) that it must agree with
  (:class:`openactive.analysis.NumberVariance`, :func:`openactive.analysis.small_q_slope`);
- the bulk and shear moduli measured from the polarised displacement spectrum at small q, the
  model's noise given, against the Hessian's (disks: :func:`openactive.study.moduli.
  measured_moduli`; the tissues' centroids are not their vertex modes, so none there);
- the hexatic correlation exponent eta_6 of C_6(r) and its KTHNY reading
  (:func:`openactive.analysis.hexatic_exponent`), and the defect census of the last frame
  (:func:`openactive.analysis.defect_statistics`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study
from openactive.analysis import (
    NumberVariance,
    defect_statistics,
    displacements,
    hexatic_exponent,
    small_q_slope,
)
from openactive.crystal import mean_distance
from openactive.figures._common import plain_log_ticks
from openactive.study.moduli import measured_moduli

HERE = Path(__file__).resolve().parent

MODELS = ("pabp", "abp", "jtvm", "spvm")
DISKS = ("pabp", "abp")
RADII = 12  # window radii, log-spaced from half a mean distance to a quarter of the box
DEFECT_KEYS = ("defect_fraction", "dislocations", "bound_dislocation_pairs",
               "free_disclinations")


def _run_values(run) -> dict:
    """One run's observables over its steady window."""
    traj = run.trajectory()
    pos, box = np.asarray(traj.positions), traj.box
    steady = pos[pos.shape[0] // 2:]
    a = mean_distance(box, pos.shape[1])
    radii = np.geomspace(0.5 * a, 0.24 * min(box), RADII)
    nv = NumberVariance(radii, windows=2000, seed=1)
    for frame in steady:
        nv.compute((box, frame), reset=False)
    structure = run.analysis("structure")
    slope = small_q_slope(structure["q_radial"], structure["S_radial"])
    out = {"radii": radii, "variance": nv.variance,
           **{f"sigma2_{k}": v for k, v in nv.exponent(lo=a).items()},
           "S_exponent": slope["slope"], "S_q_range": slope["q_range"]}
    corr = run.analysis("correlation")
    r, c6 = np.asarray(corr["r"]), np.abs(np.asarray(corr["C6"]))
    keep = np.isfinite(c6) & (c6 > 0)
    out["r"], out["C6"] = r, c6
    out["eta6"] = hexatic_exponent(r[keep], c6[keep], 2 * a, 0.45 * min(box))
    out["defects"] = defect_statistics(pos[-1], box)
    if traj.model in DISKS:
        u = displacements(steady, traj.reference, box)
        out["moduli"] = measured_moduli(u, run.scene, box)
    return out


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Each model's observables, means and errors over its seeds."""
    out: dict = {"models": {}}
    curves: dict = {}
    for model in MODELS:
        runs = parts[model].runs
        values = [_run_values(r) for r in runs]
        curves[model] = values
        m: dict = {"N": int(runs[0].row["N"]), "seeds": len(runs)}
        for key in ("sigma2_exponent", "S_exponent"):
            s = study.over_seeds([v[key] for v in values])
            m[key], m[f"{key}_err"] = s["mean"], s["err"]
        m["sigma2_R_range"] = values[0]["sigma2_R_range"]
        m["S_q_range"] = values[0]["S_q_range"]
        s = study.over_seeds([v["eta6"]["eta_6"] for v in values])
        m["eta6"], m["eta6_err"] = s["mean"], s["err"]
        m["eta6_reading"] = [v["eta6"]["phase"] for v in values]
        m["defects"] = {k: float(np.mean([v["defects"][k] for v in values])) for k in DEFECT_KEYS}
        if model in DISKS:
            for k in ("B", "mu"):
                s = study.over_seeds([v["moduli"][k] for v in values])
                m[k], m[f"{k}_err"] = s["mean"], s["err"]
                m[f"{k}_hessian"] = values[0]["moduli"][f"{k}_hessian"]
            m["moduli_q_max"] = values[0]["moduli"]["q_max"]
        out["models"][model] = m
    out["_arrays"] = {"curves": curves}
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """sigma^2(R) against R with R and R^2 guides; C_6(r) with its eta_6; the disks' moduli
    measured (bars) against the Hessian's (lines)."""
    plt = study.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for k, model in enumerate(MODELS):
        m, first = summary["models"][model], arrays["curves"][model][0]
        R, var = first["radii"], first["variance"]
        axes[0].loglog(R, var / var[0], "o-", ms=3, color=f"C{k}",
                       label=rf"{model} N = {m['N']}: $R^{{{m['sigma2_exponent']:.2f}}}$")
        axes[1].loglog(first["r"], first["C6"], color=f"C{k}", lw=1,
                       label=rf"{model}: $\eta_6$ = {m['eta6']:.3f}")
    R = arrays["curves"][MODELS[0]][0]["radii"]
    for power, ls in ((1, ":"), (2, "--")):
        axes[0].loglog(R, (R / R[0]) ** power, "k", ls=ls, lw=1, label=rf"$\propto R^{power}$")
    axes[0].set_xlabel(r"$R$ [length unit of each model]")
    axes[0].set_ylabel(r"$\sigma^2(R) / \sigma^2(R_{min})$")
    axes[1].set_xlabel(r"$r$ [length unit of each model]")
    axes[1].set_ylabel(r"$|C_6(r)|$")
    width = 0.35
    for j, key in enumerate(("B", "mu")):
        x = np.arange(len(DISKS)) + (j - 0.5) * width
        vals = [summary["models"][d][key] for d in DISKS]
        errs = [summary["models"][d][f"{key}_err"] or 0 for d in DISKS]
        axes[2].bar(x, vals, width, yerr=errs, color=f"C{j}", alpha=0.7,
                    label=f"{key} from the spectrum")
        axes[2].hlines([summary["models"][d][f"{key}_hessian"] for d in DISKS], x - width / 2,
                       x + width / 2, color="k", lw=2, label="Hessian" if j == 0 else None)
    axes[2].set_xticks(np.arange(len(DISKS)), DISKS)
    axes[2].set_ylabel(r"modulus [energy/length$^2$]")
    for ax in axes:
        ax.legend(frameon=False, fontsize=7)
    for ax in axes[:2]:
        plain_log_ticks(ax)
    fig.suptitle(f"observables of the solids ({study.preset_label(summary)}; errors over "
                 "seeds)", fontsize=10)
    return study.save_figure(fig, out, "observables.png")


SCENE = study.SceneDef(name="observables", parts={m: HERE for m in MODELS}, analyze=analyze,
                       draw=draw)

if __name__ == "__main__":
    study.main(SCENE)
