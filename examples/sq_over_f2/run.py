"""science §5 "S(q)/f^2": S(0) > 0 for particle-wise ABP, S ~ q^2 (hyperuniform) for pair-wise
pABP, in its solid and in its liquid.

    python examples/sq_over_f2/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per run: the radial S(q) (its ``structure`` measurement, shells dq = 0.01, science §4), divided by
the applied f^2 (f times force_prefactor, so that both models share one scale), and its
small-q exponent: :func:`openactive.analysis.small_q_slope` over the N_SHELLS smallest shells
(fit range and slope error from the residuals recorded), with Psi_6 saying solid or liquid.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent

MODELS = ("pabp", "abp")
N_SHELLS = 10


def linear_response(run: study.Run, q_radial: np.ndarray) -> tuple[dict, tuple]:
    """The fit-free linear response's S(q) (:func:`openactive.study.linear_response`) on the
    run's shells: its small-q exponent over the same :data:`N_SHELLS`, the slowest relaxation
    time of the crystal's modes tau_slow = zeta / min_q eigenvalue(D(q)) against the run's
    steady window (its second half), the applied f and whether it is inside the linear range;
    and its ``(q, S)`` shells inside the Brillouin zone (for the figure)."""
    from openactive.analysis import radial_average, small_q_slope

    scene = run.scene
    lr, applied = study.linear_response(scene), study.applied_f(scene)
    dq = float(run.summary["options"]["dq"])  # the shells of the run's own analysis
    q = lr.q.reshape(-1, 2)
    S = lr.structure_factor.reshape(-1)
    size = np.linalg.norm(q, axis=-1)
    keep = (size > 0) & (size <= float(np.max(q_radial)) + dq)
    qs, Ss = radial_average(q[keep], S[keep], dq)
    n = N_SHELLS  # the fit's shells (the theory's q stop at the Brillouin zone's edge)
    if len(qs) < n or len(q_radial) < n or not np.allclose(qs[:n], q_radial[:n]):
        raise RuntimeError(f"{run.directory.name}: the linear response's shells are not the run's")
    fit = small_q_slope(qs[:n], Ss[:n], N_SHELLS)
    tau_slow = lr.slowest_relaxation_time()
    duration = float(run.metadata.get("time", 0.0))
    return ({"applied_f": applied, "sq_exponent": fit["slope"], "fit_q_range": fit["q_range"],
             "in_linear_range": study.in_linear_range(scene),
             "tau_slow": tau_slow, "steady_window_over_tau_slow": 0.5 * duration / tau_slow},
            (qs, Ss))


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per model and f: the small-q exponent of S(q) with its range, the phase."""
    from openactive.analysis import small_q_slope

    out: dict = {"n_shells": N_SHELLS, "models": {}}
    arrays: dict = {}

    def point(f: float, runs: list[study.Run]) -> tuple[dict, tuple]:
        structures = [r.analysis("structure") for r in runs]
        lr, (q_lr, S_lr) = linear_response(runs[0], structures[0]["q_radial"])
        fits = [small_q_slope(s["q_radial"], s["S_radial"], N_SHELLS) for s in structures]
        slopes = [fit["slope"] for fit in fits]
        spread = study.over_seeds(slopes) if len(runs) > 1 else None
        order = study.order_point(runs)
        applied = lr.pop("applied_f")  # force_prefactor * f, as the theory applied it
        return ({
            "applied_f": applied,
            "sq_exponent": sum(slopes) / len(slopes),
            "sq_exponent_err": spread["err"] if spread else fits[0]["slope_error"],
            "sq_exponent_error": spread["error"] if spread else
            "standard error of the least-squares slope (residuals, shells independent)",
            "fit_q_range": fits[0]["q_range"], "fit_shells": fits[0]["n_shells"],
            "phase": "solid" if order["Psi_6"] >= study.SOLID_PSI6 else "liquid",
            "Psi_6": order["Psi_6"], "Psi_6_err": order["Psi_6_err"],
            "steady": order["steady"], "linear_response": lr,
        }, (f, applied, structures[0]["q_radial"], structures[0]["S_radial"], q_lr, S_lr))

    for model in MODELS:
        points, curves = study.over_f(parts[model], point)
        out["models"][model] = {"points": points}
        arrays[model] = curves
    out["_arrays"] = arrays
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """S(q)/f^2 of every run on log-log axes with q^2 and q^0 guides, and the fit-free linear
    response (thin line) of the solids inside its range."""
    plt = study.pyplot()

    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    c = 0
    for model in MODELS:
        N = summary["parts"][model]["N"][0]
        for (f, applied, q, S, q_lr, S_lr), p in zip(
                arrays[model], summary["models"][model]["points"], strict=True):
            ok = (q > 0) & (S > 0)
            ax.loglog(q[ok], S[ok] / applied**2, ".", ms=3, color=f"C{c}",
                      label=f"{model} N = {N} f = {f:g} ({p['phase']}): "
                            rf"$q^{{{p['sq_exponent']:.2f} \pm {p['sq_exponent_err']:.2f}}}$")
            lr = p["linear_response"]
            if p["phase"] == "solid" and lr["in_linear_range"]:
                ax.loglog(q_lr, S_lr / applied**2, "-", lw=0.8, color=f"C{c}",
                          label=rf"linear response (no fit): $q^{{{lr['sq_exponent']:.2f}}}$")
            c += 1
    q = np.geomspace(0.15, 1.0, 10)
    ax.loglog(q, 30 * q**2, "k--", lw=0.8, label=r"$q^2$")
    ax.loglog(q, np.full_like(q, 3.0), "k:", lw=0.8, label=r"$q^0$")
    ax.set_xlabel("q")
    ax.set_ylabel(r"$S(q) / f^2$ (applied f)")
    ax.set_xlim(right=3.0)
    ax.legend(frameon=False, fontsize=7)
    ax.set_title(f"S(q)/f^2 ({study.preset_label(summary)})", fontsize=10)
    return study.save_figure(fig, out, "sq_over_f2.png")


SCENE = study.SceneDef(
    name="sq_over_f2",
    parts={model: HERE for model in MODELS},
    analyze=analyze,
    draw=draw,
    smoke={},  # the small preset: shorter runs leave the small-q exponent too uncertain
)

if __name__ == "__main__":
    study.main(SCENE)
