"""Build ``examples/results/summary.json`` from the committed scene summaries in
``examples/results/runs/<scene>.json`` (written by ``examples/<scene>/run.py --publish``).

    python examples/results/make_summary.py

Every number is copied from those summaries by the rules below, none typed in; each entry
says where it came from ("sources": scene and part), at which sizes ("N"), for how long
("duration"), with which seeds, in which convention, at what cost ("wall_s": the seconds of
the runs and their analyses, one core each, summed over the parts used) and from which preset
("preset" of the parts used: "small" or "paper", a list where they differ; a scene run with
``--paper PART ...`` has its parts at different presets, and each source says its own).

- ``u2_inf``, ``u2_inf_err`` (pABP, jtVM): the constant of <u^2>(N) once each size's two
  shortfalls from N -> infinity, both from the fit-free linear response, are divided out: the
  finite mode sum's O(1/N) and the steady window's mean after the ordered start
  (``u2_convergence``: per size, and the sizes converged on their own; jtVM's <u^2> grows 4 %
  from N = 36 to 1296 for these reasons, which its constant fit over all sizes, kept as
  ``u2_inf_all_sizes``, misread as scatter at chi^2/dof 40); ``C_f``, ``C_f_err``, ``eta``,
  ``eta_err`` (ABP, SPVM), ``q0_sq``: the weighted fits of <u^2>(N) (scene ``u2_vs_N``), with
  their N range and chi^2 per degree of freedom (above 1: the errors of <u^2> or the law do not
  hold).
  For ABP and SPVM the headline C^f and eta are the growth rate of the affine law
  b + C^f log sqrt(N), the offset b holding the short-wavelength modes (what the study means
  by the growth of <u^2> with log sqrt(N)); the one-parameter law through the origin is kept
  as ``C_f_through_origin``, ``eta_through_origin`` (+ errors, chi^2/dof), which its chi^2
  rejects;
- ``melting_interval``: where Psi_6 crosses 1/2 on the f grid: pABP and jtVM from
  ``order_vs_f``, ABP from ``c6_cq0_vs_f`` (its f grid through ABP melting);
- ``sq_exponent`` (+ ``_err``, ``_q_range``): the small-q exponent of S(q) (``sq_over_f2``),
  pABP at the study's f = 0.1 (solid) and ``sq_exponent_liquid`` at 0.2, ABP at 0.05, with
  ``sq_exponent_linear_response``: the fit-free linear response's over the same shells;

- ``observables`` (each model, once ``examples/observables`` is published): the number
  variance's exponent beside S(q)'s, the moduli from the displacement spectrum beside the
  Hessian's (disks), eta_6 and the defect census of the solid;
- ``beyond_the_study``: the small-q exponent of S(q) of jtVM and SPVM at
  N = 16384 (``examples/sq_tissue``) and of pABP at N = 4096 and 16384 and f = 0.05-0.1, each
  next to the fit-free linear response's exponent over the same shells
  (``examples/sq_over_f2/small_q_exponent.py``), copied from their JSONs;
  ``u2_finite_time`` (ABP, pABP, from ``examples/u2_vs_N/finite_time.py``): per N of the
  u2_vs_N paper runs, the slowest relaxation time, the time <u^2>(t) takes from the lattice
  start to reach 99 % of its stationary value, the bias of the steady window's mean and the
  measured <u^2> over the window's prediction (linear response, no fit), and the affine
  growth rate C^f measured, predicted stationary and predicted over the window;
  ``abp_growth_rate`` (``examples/u2_vs_N/growth_rate.py``): ABP's growth of <u^2> per
  log sqrt(N) between consecutive N, measured and predicted, the asymptotic C^f and eta of
  the crystal, and C_q0's fitted exponent and tail at N = 65536, measured and predicted; and
  ``site_changes`` (pABP, jtVM, from ``order_vs_f``): the smallest f at which particles (cells)
  have moved on to another lattice site, and per f up to the melting interval's upper end the
  fraction that has, <u^2> from the sites and from the nearest site, and whether the latter
  passes its plateau test.

- ``presets``: per scene and part, the preset of its committed summary.

f is in the study's convention (pABP: the applied force is f / 2, science §1).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent
RUNS = HERE / "runs"
OUT = HERE / "summary.json"

#: The particle-wise models' headline fit keys -> the u2_vs_N fit keys they come from: the
#: affine law's growth rate first, the law through the origin kept under its own name.
HEADLINE_FIT = {
    "C_f": "C_f_affine", "C_f_err": "C_f_affine_err", "C_f_chi2_dof": "affine_chi2_dof",
    "eta": "eta_affine", "eta_err": "eta_affine_err",
    "C_f_through_origin": "C_f", "C_f_through_origin_err": "C_f_err",
    "C_f_through_origin_chi2_dof": "C_f_chi2_dof", "eta_through_origin": "eta",
    "eta_through_origin_err": "eta_err",
}

#: The observables of the solids copied from examples/observables (where measured).
OBSERVABLES = ("N", "sigma2_exponent", "sigma2_exponent_err", "sigma2_R_range", "S_exponent",
               "S_exponent_err", "S_q_range", "B", "B_err", "B_hessian", "mu", "mu_err",
               "mu_hessian", "moduli_q_max", "eta6", "eta6_err", "eta6_reading", "defects")

#: model -> the f of its headline numbers (the study's convention).
HEADLINE_F = {"pabp": 0.1, "abp": 0.05, "jtvm": 0.02, "spvm": 0.02}


def load(scene: str) -> dict:
    path = RUNS / f"{scene}.json"
    if not path.is_file():
        sys.exit(f"{path} is missing: run python examples/{scene}/run.py --preset small "
                 "--publish")
    return json.loads(path.read_text())


def point(points: list[dict], f: float) -> dict:
    for p in points:
        if abs(p["f"] - f) <= 1e-12:
            return p
    raise KeyError(f"no point at f = {f} in {[p['f'] for p in points]}")


class Entry:
    """One model's entry, collecting its numbers and their provenance."""

    def __init__(self, model: str) -> None:
        self.model = model
        self.values: dict = {"f": HEADLINE_F[model]}
        self.sources: list[dict] = []

    def use(self, summary: dict, part: str, quantities: list[str]) -> None:
        prov = summary["parts"][part]
        self.sources.append({
            "scene": summary["scene"], "part": part, "sweep": prov["sweep"],
            "preset": prov.get("preset", summary["preset"]), "quantities": quantities,
            "N": prov["N"],
            "duration": prov["duration"], "seeds": prov["seeds"],
            "convention": prov["convention"], "wall_s": prov["run_seconds"],
        })

    def done(self) -> dict:
        presets = sorted({s["preset"] for s in self.sources})
        return {
            **self.values,
            "N": {s["scene"]: s["N"] for s in self.sources},
            "duration": {s["scene"]: s["duration"] for s in self.sources},
            "seeds": {s["scene"]: s["seeds"] for s in self.sources},
            "convention": self.sources[0]["convention"],
            "wall_s": sum(s["wall_s"] for s in self.sources),
            "preset": presets[0] if len(presets) == 1 else presets,
            "sources": self.sources,
        }


def build() -> dict:
    u2 = load("u2_vs_N")
    order = load("order_vs_f")
    c6 = load("c6_cq0_vs_f")
    sq = load("sq_over_f2")
    out: dict = {}
    for model in ("pabp", "abp", "jtvm", "spvm"):
        e = Entry(model)
        fit = u2["models"][model]["fit"]
        keys = (["u2_inf", "u2_inf_err", "u2_inf_chi2_dof"] if model in ("pabp", "jtvm")
                else list(HEADLINE_FIT))
        if model in ("pabp", "jtvm", "abp"):
            keys.append("q0_sq")
        names = {k: HEADLINE_FIT.get(k, k) for k in keys}  # summary key -> fit key
        e.values.update({k: fit[names[k]] for k in keys})
        e.values["u2_fit_N_range"] = fit["N_range"]
        if "linear_response" in fit:  # the same fits of the fit-free prediction
            e.values.update({f"{k}_linear_response": fit["linear_response"][names[k]]
                             for k in keys if names[k] in fit["linear_response"]})
        e.use(u2, model, keys)
        if model in ("pabp", "jtvm"):  # the pair-wise constant, N's shortfalls corrected
            e.values.update(converged_constant(u2, model))
        if model in ("pabp", "jtvm"):
            e.values["melting_interval"] = order["models"][model]["melting_interval"]
            e.use(order, model, ["melting_interval"])
        elif model == "abp":
            e.values["melting_interval"] = c6["models"][model]["melting_interval"]
            e.use(c6, model, ["melting_interval"])
        if model in ("pabp", "abp"):
            pts = sq["models"][model]["points"]
            p = point(pts, HEADLINE_F[model])
            e.values.update(sq_exponent=p["sq_exponent"], sq_exponent_err=p["sq_exponent_err"],
                            sq_exponent_q_range=p["fit_q_range"], sq_phase=p["phase"])
            if "linear_response" in p:  # the fit-free prediction on the same shells
                e.values["sq_exponent_linear_response"] = p["linear_response"]["sq_exponent"]
            names = ["sq_exponent"]
            if model == "pabp":
                liquid = point(pts, 0.2)
                e.values.update(sq_exponent_liquid=liquid["sq_exponent"],
                                sq_exponent_liquid_err=liquid["sq_exponent_err"],
                                sq_exponent_liquid_q_range=liquid["fit_q_range"],
                                sq_liquid_phase=liquid["phase"])
                names.append("sq_exponent_liquid")
            e.use(sq, model, names)
        if (RUNS / "observables.json").is_file():  # the observables of the solids
            obs = load("observables")
            keys = [k for k in OBSERVABLES if k in obs["models"][model]]
            e.values["observables"] = {k: obs["models"][model][k] for k in keys}
            e.use(obs, model, ["observables"])
        out[model] = e.done()
    out["beyond_the_study"] = {**beyond(), "site_changes": site_changes(order)}
    out["presets"] = presets()
    return out


def converged_constant(u2: dict, model: str) -> dict:
    """The headline ``u2_inf`` of a pair-wise model: every size's <u^2> divided by its
    linear response's finite-size factor and the steady window's relaxed fraction (no fit,
    :func:`openactive.study.u2.u2_convergence`), their weighted mean and chi^2/dof; the
    uncorrected constant over all sizes kept as ``u2_inf_all_sizes`` (+ ``_err``,
    ``_chi2_dof``), the per-size shortfalls and the converged sizes' own constant beside it."""
    from openactive import study
    from openactive.study.u2 import u2_convergence

    part = u2["parts"][model]
    scene = dict(study.sweep_tables(EXAMPLES.parent / part["sweep"])["scene"])
    conv = u2_convergence(u2["models"][model]["points"], scene,
                          (part["duration"] / 2.0, part["duration"]))
    fit = u2["models"][model]["fit"]
    return {
        "u2_inf": conv["u2_inf_corrected"], "u2_inf_err": conv["u2_inf_corrected_err"],
        "u2_inf_chi2_dof": conv["u2_inf_corrected_chi2_dof"],
        "u2_inf_all_sizes": fit["u2_inf"], "u2_inf_all_sizes_err": fit["u2_inf_err"],
        "u2_inf_all_sizes_chi2_dof": fit["u2_inf_chi2_dof"],
        "u2_inf_converged_sizes": conv.get("u2_inf"),
        "u2_inf_converged_sizes_err": conv.get("u2_inf_err"),
        "u2_convergence": {"N_converged": conv.get("N_converged", []),
                           "N_inf": conv["N_inf"], "window": conv["window"],
                           "sizes": conv["sizes"],
                           "how": "a size is converged when its linear response's finite-size "
                                  "and finite-window shortfall is within 2 relative errors"},
    }


def presets() -> dict:
    """Scene -> part -> the preset its committed summary used (``"small"`` or ``"paper"``), for
    every ``runs/<scene>.json``: what is at the study's sizes so far."""
    table = {}
    for path in sorted(RUNS.glob("*.json")):
        summary = json.loads(path.read_text())
        table[path.stem] = {part: prov.get("preset", summary["preset"])
                            for part, prov in summary.get("parts", {}).items()}
    return table


def _slope(fit: dict) -> dict:
    """An exponent with its error and fit range, as the scripts wrote it."""
    keys = ("slope", "slope_error", "slope_block_error", "q_range", "n_shells")
    return {k: fit[k] for k in keys if k in fit}


def beyond() -> dict:
    """Beyond the study, from the JSONs its scripts commit: the small-q exponent of S(q) of the
    vertex models at N = 16384 (``examples/sq_tissue/sq_tissue.json``) and of pABP against
    its fit-free linear response at larger N and smaller f
    (``examples/sq_over_f2/small_q_exponent_cases.json``), and the finite-run bias of
    <u^2>(N) (``examples/u2_vs_N/finite_time.json``) and ABP's growth rate against its
    asymptote (``examples/u2_vs_N/growth_rate.json``), each with its source."""
    tissue = json.loads((EXAMPLES / "sq_tissue" / "sq_tissue.json").read_text())
    cases = json.loads((EXAMPLES / "sq_over_f2" / "small_q_exponent_cases.json").read_text())
    vertex = {}
    for model, m in tissue["models"].items():
        vertex[model] = {
            "N": m["N"], "f": m["f"], "tau": m["tau"], "dt": m["dt"], "duration": m["duration"],
            "burn_in": m["burn_in"], "seeds": m["seeds"], "wall_s": m["wall_s"],
            "conventions": m["conventions"],
            "sq_exponent": _slope(m["slope_measured"]),
            "sq_exponent_linear_response": _slope(m["slope_linear_response"]),
            "S0_over_S_qmin": m["S0_fit"]["S0_over_S_qmin"],
            "source": "examples/sq_tissue/sq_tissue.json",
        }
    pabp = []
    for c in cases["cases"]:
        pabp.append({
            "N": c["N"], "f": c["f"], "applied_f": c["applied_f"], "dt": c["dt"],
            "duration": c["duration"], "burn_in": c["burn_in"], "seeds": c["seeds"],
            "wall_s": c["wall_s"], "route": c["route"],
            "sq_exponent": _slope(c["slope_measured"]),
            "sq_exponent_linear_response": _slope(c["slope_linear_response"]),
            "source": f"examples/sq_over_f2/{c['file']}",
        })
    finite = json.loads((EXAMPLES / "u2_vs_N" / "finite_time.json").read_text())
    u2_finite_time = {
        model: {"duration": m["duration"], "steady_window": m["steady_window"],
                "points": [{k: p[k] for k in ("N", "tau_slow", "t_99", "window_bias",
                                              "measured_over_window",
                                              "measured_over_window_err")}
                           for p in m["points"]],
                "C_f_affine": {k: m["fits"][k]["C_f_affine"]
                               for k in ("measured", "stationary", "window")},
                "source": "examples/u2_vs_N/finite_time.json"}
        for model, m in finite["models"].items()}
    growth = json.loads((EXAMPLES / "u2_vs_N" / "growth_rate.json").read_text())
    abp_growth_rate = {
        "f": growth["f"], "asymptote": growth["asymptote"], "fits": growth["fits"],
        "local_slopes": {k: growth["local_slopes"][k] for k in ("measured", "stationary")},
        "c_q0": {k: {x: v[x] for x in ("eta", "tail")} for k, v in growth["c_q0"].items()
                 if isinstance(v, dict)},
        "source": "examples/u2_vs_N/growth_rate.json"}
    return {"vertex_sq_N16384": vertex, "pabp_sq_vs_linear_response": pabp,
            "u2_finite_time": u2_finite_time, "abp_growth_rate": abp_growth_rate,
            "convention": "f in the study's convention (pABP applied f = f/2)"}


def site_changes(order: dict) -> dict:
    """Particles that trade sites in a crystal (``order_vs_f``): per model the onset f (the
    smallest f with a particle nearer another site than its own, averaged over the steady
    window and the seeds; None if none) and, up to the melting interval's upper end, the
    numbers that show it beside the melting."""
    out: dict = {}
    for model in ("pabp", "jtvm"):
        m = order["models"][model]
        hi = m["melting_interval"][1] if m["melting_interval"] else float("inf")
        pts = [p for p in m["points"] if p["f"] <= hi]
        onset = next((p["f"] for p in pts if p["hopped_fraction"] > 0), None)
        out[model] = {
            "onset_f": onset, "melting_interval": m["melting_interval"],
            "points": [{"f": p["f"], "Psi_6": p["Psi_6"],
                        **{k: p[k] for k in ("hopped_fraction", "hopped_fraction_err", "u2",
                                             "u2_err", "u2_nearest_site",
                                             "u2_nearest_site_err")},
                        "u2_nearest_site_steady":
                            p["plateau_over_seeds"]["u2_nearest_site"]["steady"]}
                       for p in pts],
            "source": {"scene": "order_vs_f", "part": model,
                       "preset": order["parts"][model].get("preset", order["preset"]),
                       "N": order["parts"][model]["N"]},
        }
    return out


def main() -> None:
    summary = build()
    OUT.write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
