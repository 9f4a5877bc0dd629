r"""What ABP's fitted C^f and eta are at the study's sizes, against the asymptotic law, from the
fit-free linear response with no simulation (science §3: <u^2> ~ C^f log sqrt(N), C_q0(r) ~
r^(-eta), eta = |q0|^2 C^f / 2; accuracy of science §5 "<u^2> vs N" and "C_q0(r)").

The log law holds only beyond the crossover length xi_par: below it the growth of <u^2> per
log sqrt(N) is smaller. This script gives, for ABP at the paper parameters (f = 0.05, tau = 25,
``u2_vs_N/abp_paper.toml``):

- ``local_slopes``: d<u^2>/d log sqrt(N) between consecutive N, measured (from
  ``examples/results/runs/u2_vs_N.json``, errors from the seeds), predicted stationary
  (``theory.disk_u2``, here also at N = 262144 and 1048576) and predicted over the steady
  window of the runs (``examples/u2_vs_N/finite_time.json``);
- ``asymptote``: the log law's C^f of the disk crystal (``DiskLinearResponse.log_slope``, its
  own moduli and noise time) and eta = |q0|^2 C^f / 2;
- ``c_q0``: at N = 65536, the linear response's C_q0(r) (``DiskLinearResponse.c_q0``, its
  Gaussian form), stationary and over the steady window (``covariance_at`` averaged over the
  window's frames), reduced as ``examples/cq0_r`` reduces the measured one (a power law over
  the same r range, the pair average over the same tail range), beside the measured values of
  ``examples/results/runs/cq0_r.json``.

    python examples/u2_vs_N/growth_rate.py [--results DIR]

Writes ``growth_rate.json`` and ``growth_rate.png`` (here, or in ``--results``), ~20 s.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from openactive import study, theory
from openactive.pipeline import steady_window

HERE = Path(__file__).resolve().parent

#: Sizes past the paper's, where only the linear response goes: the approach to the log law.
EXTRA_SIDES = (512, 1024)


def local_slopes(N: list[int], u2: list[float], err: list[float] | None = None) -> list[dict]:
    """``(u2[k+1] - u2[k]) / (log sqrt N[k+1] - log sqrt N[k])`` between consecutive sizes,
    with the error of independent points if ``err`` is given."""
    out = []
    for k in range(len(N) - 1):
        dx = 0.5 * math.log(N[k + 1] / N[k])
        s = {"N": [N[k], N[k + 1]], "slope": (u2[k + 1] - u2[k]) / dx}
        if err is not None:
            s["slope_err"] = math.hypot(err[k], err[k + 1]) / dx
        out.append(s)
    return out


def c_q0_reduced(lr: theory.DiskLinearResponse, covariance: np.ndarray | None,
                 fit_range: list[float], tail_range: list[float]) -> dict:
    """The power law of the linear response's C_q0(r) over ``fit_range`` (one point per
    shell) and its pair average over ``tail_range`` (shells weighted by their pairs)."""
    r, C, n = lr.c_q0(covariance=covariance, counts=True)
    law = study.power_law(r, C, fit_range[0], fit_range[1] + 1e-9)
    tail = (r >= tail_range[0] - 1e-9) & (r <= tail_range[1] + 1e-9)
    return {"eta": -law["slope"], "fit_range": law["range"], "n_shells": law["n_points"],
            "tail": float(np.sum(C[tail] * n[tail]) / np.sum(n[tail])), "r": r, "C": C}


def analyze() -> tuple[dict, dict]:
    """The JSON (numbers) and the curves of the figure."""
    measured = json.loads((study.RESULTS_RUNS / "u2_vs_N.json").read_text())["models"]["abp"]
    cq0 = json.loads((study.RESULTS_RUNS / "cq0_r.json").read_text())["models"]["abp"]
    window = json.loads((HERE / "finite_time.json").read_text())["models"]["abp"]
    tables = study.sweep_tables(HERE / "abp_paper.toml")
    scene, sides = tables["scene"], tables["zip"]["n_x"]
    N = [int(p["N"]) for p in measured["points"]]
    q0_sq = measured["fit"]["q0_sq"]

    responses = {n: study.linear_response({**scene, "n_x": n, "n_y": n})
                 for n in (*sides, *EXTRA_SIDES)}
    N_all = [lr.N for lr in responses.values()]
    stationary = [lr.u2 for lr in responses.values()]
    slopes = {
        "measured": local_slopes(N, [p["u2"] for p in measured["points"]],
                                 [p["u2_err"] for p in measured["points"]]),
        "stationary": local_slopes(N_all, stationary),
        "window": local_slopes(N, [p["u2_window"] for p in window["points"]]),
    }
    largest = responses[sides[-1]]
    C_asym = largest.log_slope()
    asymptote = {"C_f": C_asym, "eta": q0_sq * C_asym / 2.0,
                 "C_f_at_N256": responses[sides[0]].log_slope()}  # N-independent: a check

    times = study.frame_times(scene)
    frames = times[steady_window(times.size)]
    fit_range, tail_range = cq0["power_law"]["range"], cq0["tail_range"]
    pred = {"stationary": c_q0_reduced(largest, None, fit_range, tail_range),
            "window": c_q0_reduced(largest, largest.covariance_at(frames), fit_range,
                                   tail_range)}
    curves = {"slopes": slopes, "c_q0": {k: (v.pop("r"), v.pop("C")) for k, v in pred.items()}}
    fit = measured["fit"]
    result = {
        "model": "abp", "f": float(scene["f"]), "tau": float(scene["tau"]), "q0_sq": q0_sq,
        "sources": ["examples/results/runs/u2_vs_N.json", "examples/results/runs/cq0_r.json",
                    "examples/u2_vs_N/finite_time.json"],
        "local_slopes": slopes, "asymptote": asymptote,
        "fits": {"C_f_affine": fit["C_f_affine"], "C_f_affine_err": fit["C_f_affine_err"],
                 "eta_affine": fit["eta_affine"], "eta_affine_err": fit["eta_affine_err"],
                 "C_f_one_parameter": fit["C_f"], "eta_one_parameter": fit["eta"],
                 "N_range": fit["N_range"]},
        "c_q0": {"N": largest.N,
                 "measured": {"eta": -cq0["power_law"]["slope"],
                              "eta_err": cq0["power_law"]["slope_error"],
                              "amplitude": cq0["power_law"]["amplitude"],
                              "fit_range": fit_range, "tail": cq0["tail"],
                              "tail_err": cq0["tail_err"], "tail_range": tail_range},
                 **pred},
    }
    return result, curves


def figure(result: dict, curves: dict, out: Path) -> Path:
    """Left: the local growth rate of <u^2> per log sqrt(N), measured and predicted, and the
    asymptote. Right: the predicted C_q0(r) at N = 65536 and the measured power law."""
    plt = study.pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    mid = lambda s: math.sqrt(s["N"][0] * s["N"][1])  # noqa: E731
    m = curves["slopes"]["measured"]
    ax.errorbar([mid(s) for s in m], [s["slope"] for s in m], [s["slope_err"] for s in m],
                fmt="o", color="k", capsize=2, label="measured (4 seeds, t = 5000)")
    st = curves["slopes"]["stationary"]
    ax.semilogx([mid(s) for s in st], [s["slope"] for s in st], "-", color="C0",
                label="linear response, stationary")
    w = curves["slopes"]["window"]
    ax.semilogx([mid(s) for s in w], [s["slope"] for s in w], "s--", color="C1", ms=4,
                label="linear response, steady window")
    a = result["asymptote"]
    ax.axhline(a["C_f"], color="0.5", ls=":", label=rf"asymptote $C^f$ = {a['C_f']:.4f}")
    ax.axhline(result["fits"]["C_f_affine"], color="C3", lw=0.8,
               label=rf"affine fit, $C^f$ = {result['fits']['C_f_affine']:.4f}")
    ax.set_xscale("log")
    ax.set_xlabel("N (geometric mean of the pair)")
    ax.set_ylabel(r"$\Delta\langle u^2\rangle / \Delta\log\sqrt{N}$")
    ax.set_title("ABP f = 0.05: growth of <u²> per log √N", fontsize=10)
    ax.legend(frameon=False, fontsize=7)
    c = result["c_q0"]
    for (name, (r, C)), col in zip(curves["c_q0"].items(), ("C0", "C1"), strict=True):
        bx.loglog(r, C, color=col, lw=0.8,
                  label=f"linear response, {name}: eta = {c[name]['eta']:.3f}")
    lo, hi = c["measured"]["fit_range"]
    rr = np.geomspace(lo, hi, 20)
    bx.loglog(rr, c["measured"]["amplitude"] * rr ** -c["measured"]["eta"], "k--", lw=1,
              label=f"measured, its power-law fit: eta = {c['measured']['eta']:.3f}")
    t_lo, t_hi = c["measured"]["tail_range"]
    bx.errorbar([math.sqrt(t_lo * t_hi)], [c["measured"]["tail"]], [c["measured"]["tail_err"]],
                fmt="o", color="k", capsize=2, label="measured tail (pair average)")
    bx.axvspan(t_lo, t_hi, color="0.93")
    bx.set_xlabel("r")
    bx.set_ylabel(r"$C_{q_0}(r)$")
    bx.set_title(f"C_q0(r), N = {c['N']}", fontsize=10)
    bx.legend(frameon=False, fontsize=7)
    return study.save_figure(fig, out, "growth_rate.png")[0]


def main(argv: list[str] | None = None) -> dict:
    args = study.results_arguments("examples/u2_vs_N/growth_rate.py", __doc__, "growth_rate",
                                HERE, argv)
    result, curves = analyze()
    study.write_json(args.results / "growth_rate.json", result)
    figure(result, curves, args.results)
    for name in ("measured", "stationary", "window"):
        print(f"{name:10s} local slopes: " + ", ".join(
            f"{s['slope']:.4f}" for s in result["local_slopes"][name]))
    a, c = result["asymptote"], result["c_q0"]
    print(f"asymptote C^f = {a['C_f']:.4f}, eta = {a['eta']:.3f}; affine fit C^f = "
          f"{result['fits']['C_f_affine']:.4f}")
    print(f"C_q0 at N = {c['N']}: eta measured {c['measured']['eta']:.3f}, predicted "
          f"{c['stationary']['eta']:.3f} (stationary), {c['window']['eta']:.3f} (window); tail "
          f"{c['measured']['tail']:.3f} vs {c['stationary']['tail']:.3f} / "
          f"{c['window']['tail']:.3f}")
    return result


if __name__ == "__main__":
    main()
