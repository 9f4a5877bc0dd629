r"""How far the <u^2>-vs-N paper runs of the disks are from steady state, from the fit-free
linear response, with no simulation (accuracy of science §5 "<u^2> vs N").

Every run starts on the lattice (u = 0) with random orientations, and the analysis averages
<u^2> over the frames of the steady window (the second half of the run,
``openactive.pipeline.steady_window``). The linear response gives <u^2>(t) from that start
exactly (``theory.DiskLinearResponse.u2_at``): its slowest modes relax over
``tau_slow = zeta / min eigenvalue of D(q)``, which grows as L^2. Per model (ABP, pABP of
``u2_vs_N/<model>_paper.toml``) and N this script gives:

- ``u2_stationary``: the linear response at t -> infinity (``theory.DiskLinearResponse.u2``);
- ``u2_window``: its mean over the steady window's frame times: what the run measures, on
  average, if the crystal is linear; ``window_bias`` = u2_window / u2_stationary - 1;
- ``t_99``: the time at which <u^2>(t) reaches 99 % of its stationary value, and ``tau_slow``;
- the measured <u^2> of ``examples/results/runs/u2_vs_N.json`` against both, and the drift
  between the window's halves that the plateau test measured against the predicted one
  (``drift_predicted``: a slow mode still relaxing; the rest is fluctuation);
- the fits of scene u2_vs_N (:func:`openactive.study.u2_law`: the constant and the affine
  growth rate C^f) of the stationary and of the window values, at the same N with the
  measured errors as weights.

    python examples/u2_vs_N/finite_time.py [--results DIR]

Writes ``finite_time.json`` and ``finite_time.png`` (here, or in ``--results``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from openactive import study, theory
from openactive.pipeline import steady_window

HERE = Path(__file__).resolve().parent

MODELS = ("abp", "pabp")
#: <u^2>(t) reaches this fraction of its stationary value at t_99.
REACHED = 0.99


def time_to_reach(lr: theory.DiskLinearResponse, fraction: float = REACHED) -> float:
    """The t at which <u^2>(t) = fraction x its stationary value (<u^2>(t) rises monotonically
    from 0: every mode's W_kk(t) has a positive integrand)."""
    target = fraction * lr.u2
    hi = 10.0 * lr.slowest_relaxation_time()
    while lr.u2_at(hi) < target:
        hi *= 4.0
    return float(brentq(lambda t: lr.u2_at(t) - target, 0.0, hi, xtol=1e-6, rtol=1e-10))


def model_case(model: str, measured: dict) -> tuple[dict, list]:
    """The finite-time analysis of one model's paper sweep, and its curves for the figure."""
    tables = study.sweep_tables(HERE / f"{model}_paper.toml")
    scene = tables["scene"]
    times = study.frame_times(scene)
    window = times[steady_window(times.size)]
    by_n = {int(p["N"]): p for p in measured["points"]}
    points, curves = [], []
    for n_x, n_y in zip(tables["zip"]["n_x"], tables["zip"]["n_y"], strict=True):
        lr = study.linear_response({**scene, "n_x": n_x, "n_y": n_y})
        u2_t = lr.u2_at(window)
        stationary, in_window = lr.u2, float(u2_t.mean())
        half = window.size // 2  # the halves of the plateau test (study.plateau_halves)
        m = by_n[lr.N]
        drift = m["plateau_over_seeds"]["u2"]["difference"]
        points.append({
            "N": lr.N, "tau_slow": lr.slowest_relaxation_time(), "t_99": time_to_reach(lr),
            "u2_stationary": stationary, "u2_window": in_window,
            "window_bias": in_window / stationary - 1.0,
            "measured_u2": m["u2"], "measured_u2_err": m["u2_err"],
            "measured_over_stationary": m["u2"] / stationary,
            "measured_over_window": m["u2"] / in_window,
            "measured_over_window_err": m["u2_err"] / in_window,
            # second minus first half of the window: the drift the plateau test looks for
            "drift_predicted": float(u2_t[half:].mean() - u2_t[:half].mean()),
            "drift_measured": drift[0], "drift_measured_err": drift[1],
        })
        t = np.geomspace(0.1 * times[1], 20.0 * times[-1], 90)
        curves.append((lr.N, t, lr.u2_at(t) / stationary))
    N = [p["N"] for p in points]
    err = [p["measured_u2_err"] for p in points]
    q0_sq = measured["fit"]["q0_sq"]
    keys = ("u2_inf", "C_f_affine", "C_f_affine_err", "eta_affine")
    fits = {name: {k: study.u2_law(N, [p[f"u2_{name}"] for p in points], err, q0_sq)[k]
                   for k in keys}
            for name in ("stationary", "window")}
    fits["measured"] = {k: measured["fit"][k] for k in keys}
    return ({"duration": float(scene["duration"]),
             "steady_window": [float(window[0]), float(window[-1])],
             "n_window_frames": int(window.size), "points": points, "fits": fits},
            curves)


def figure(result: dict, curves: dict, out: Path) -> Path:
    """<u^2>(t) / <u^2>_stationary from the lattice start per N (lines), the steady window
    (shaded), and the measured window means over the stationary value (points)."""
    plt = study.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, model in zip(axes, MODELS, strict=True):
        case = result["models"][model]
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(curves[model])))
        lo, hi = case["steady_window"]
        ax.axvspan(lo, hi, color="0.9", label="steady window")
        spread = np.geomspace(0.8, 1.25, len(curves[model]))  # the points side by side
        for (N, t, ratio), p, c, x in zip(curves[model], case["points"], colours, spread,
                                          strict=True):
            ax.semilogx(t, ratio, color=c, label=f"N = {N}: window {p['window_bias']:+.1%}")
            ax.errorbar([x * np.sqrt(lo * hi)], [p["measured_over_stationary"]],
                        yerr=[p["measured_u2_err"] / p["u2_stationary"]], fmt="o", color=c,
                        ms=4, capsize=2)
        ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
        ax.set_xlabel("t since the lattice start")
        ax.set_title(f"{model}: linear response (lines), measured (points)", fontsize=10)
        ax.legend(frameon=False, fontsize=7, loc="lower right")
        ax.set_xlim(t[0], t[-1])
    axes[0].set_ylabel(r"$\langle u^2\rangle(t)\,/\,\langle u^2\rangle_{\infty}$")
    axes[0].set_ylim(0.0, 1.15)
    return study.save_figure(fig, out, "finite_time.png")[0]


def main(argv: list[str] | None = None) -> dict:
    args = study.results_arguments("examples/u2_vs_N/finite_time.py", __doc__, "finite_time",
                                HERE, argv)
    measured = json.loads((study.RESULTS_RUNS / "u2_vs_N.json").read_text())
    result: dict = {"source": "examples/results/runs/u2_vs_N.json", "reached": REACHED,
                    "models": {}}
    curves = {}
    for model in MODELS:
        result["models"][model], curves[model] = model_case(model, measured["models"][model])
    study.write_json(args.results / "finite_time.json", result)
    figure(result, curves, args.results)
    for model in MODELS:
        for p in result["models"][model]["points"]:
            print(f"{model} N = {p['N']:6d}: tau_slow {p['tau_slow']:8.1f}  t_99 {p['t_99']:8.1f}"
                  f"  window bias {p['window_bias']:+.2%}  measured/window "
                  f"{p['measured_over_window']:.3f} ± {p['measured_over_window_err']:.3f}  "
                  f"drift {p['drift_predicted']:+.2e} predicted, {p['drift_measured']:+.2e} ± "
                  f"{p['drift_measured_err']:.1e} measured")
    return result


if __name__ == "__main__":
    main()
