"""Beyond the study: is the vertex model hyperuniform (S ~ q^2) at N = 16384 cells?

Runs jtVM (pair-wise junction tensions) and SPVM (particle-wise self-propelled vertices) on
128 x 128 cells at the study's f = 0.02, tau = 5 (SPVM with the study's D_r = 1/tau), measures
the cell-centroid S(q) and the displacement spectrum <|u_q|^2> (split into its longitudinal and
transverse parts) shell by shell with block errors, fits the small-q log slope of S(q), and
draws the fit-free linear response of the hexagonal tiling (its family's, a
``theory.VertexLinearResponse``; :mod:`openactive.study.spectra`) over it, both stationary and
as the exact approach from the perfect tiling (the runs start there) averaged over the same
measurement window.

    python examples/sq_tissue/sq_tissue.py [--preset paper|small] [-o DIR] [--f-scan]
        [--seeds 1,2] [--models jtvm,spvm] [--run-only | --analyze-only] [--figures DIR]

``paper`` (default) is the production run (128 x 128 cells, t = 18000: about 25 min per model
and seed on one core); ``small`` is the same pipeline on 12 x 12 cells at weak f = 2e-5, inside
the tiling's linear range, in about 40 s (``tests/examples/test_sq_tissue.py``). ``--f-scan``
adds the small geometry at f = 2e-5 ... 0.02 (where the linear response stops holding).
Finished runs are skipped and interrupted ones resume from their checkpoints; the analysis
uses the seeds whose runs exist. Writes ``sq_tissue.json`` and ``sq_tissue.png`` into
``--figures`` (default: this directory for ``paper``, ``DIR`` for ``small``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import openactive
from openactive import study
from openactive.analysis import mean_error, small_q_slope
from openactive.run_directory import RunDirectory
from openactive.study.spectra import DQ, block_spectra, shell, shell_correlation_time, tissue_modes

HERE = Path(__file__).resolve().parent

MODELS = ("jtvm", "spvm")
TAU = 5.0
D_R_STUDY = 1.0 / TAU  # the study's vertex engine (science §1): SPVM angles diffuse with 1/tau
PRESETS = {
    # 128 x 128 cells, the study's f; 18000 time units per run (a 2000 burn-in), frames every
    # 25 time units, seeds 1 and 2 (as many as the budget allows: the analysis uses those run),
    # 8 blocks of 2000 per seed (each ~9 relaxation times 1/Gamma_L = 215 of the slowest
    # longitudinal mode, q = 2 pi / Lx).
    "paper": dict(side=128, f=0.02, dt=0.05, duration=18000.0, burn_in=2000.0,
                  output_every=500, checkpoint_every=20000, seeds=(1, 2), blocks=8,
                  q_max=0.6, shells=10),
    # 12 x 12 cells at weak f = 2e-5 (linear regime), two seeds; the test's run.
    "small": dict(side=12, f=2e-5, dt=0.05, duration=10000.0, burn_in=500.0,
                  output_every=40, checkpoint_every=20000, seeds=(1, 2), blocks=5,
                  q_max=1.6, shells=4),
}


def scene(model: str, p: dict, seed: int) -> openactive.Scene:
    extra = {"D_r": D_R_STUDY} if model == "spvm" else {}
    return openactive.Scene(
        model=model, n_x=p["side"], n_y=p["side"], f=p["f"], tau=TAU, dt=p["dt"],
        duration=p["duration"], seed=seed, threads=1, output_every=p["output_every"],
        checkpoint_every=p["checkpoint_every"], formats=["npz"], **extra)


def run_all(p: dict, out: Path, models: tuple[str, ...]) -> None:
    """Run (or resume, or skip when finished) every seed of ``models``, printing wall times."""
    for model in models:
        for seed in p["seeds"]:
            t0 = time.perf_counter()
            with openactive.Simulation.open(out / model / f"seed={seed}",
                                            scene(model, p, seed)) as sim:
                sim.run()
            print(f"{model} seed {seed}: {time.perf_counter() - t0:.0f} s", flush=True)


def _trend(t: np.ndarray, y: np.ndarray) -> list[float]:
    """Least-squares change of ``y`` per 1000 time units and its standard error."""
    x = (t - t.mean()) / 1000.0
    if y.size < 3 or not np.any(x):
        return [float("nan"), float("nan")]
    b = float(np.sum(x * (y - y.mean())) / np.sum(x * x))
    resid = y - y.mean() - b * x
    return [b, float(np.sqrt(np.sum(resid**2) / (y.size - 2) / np.sum(x * x)))]


def s_zero(q: np.ndarray, S: np.ndarray, err: np.ndarray) -> dict:
    """Weighted least squares ``S = S0 + A q^2`` over the fit shells (weights 1/err^2): how
    much of S(q) at the smallest q could be a constant, i.e. an S(0) > 0."""
    X = np.column_stack([np.ones_like(q), q**2])
    w = 1.0 / err**2
    cov = np.linalg.inv(X.T @ (X * w[:, None]))
    coef = cov @ (X.T @ (w * S))
    chi2 = float(np.sum(w * (S - X @ coef) ** 2))
    scale = np.sqrt(max(chi2 / max(q.size - 2, 1), 1.0))  # errors scaled up when chi2/dof > 1
    return {"S0": float(coef[0]), "S0_error": float(np.sqrt(cov[0, 0])),
            "S0_error_chi2_scaled": float(scale * np.sqrt(cov[0, 0])),
            "A": float(coef[1]), "A_error": float(np.sqrt(cov[1, 1])),
            "S0_over_S_qmin": float(coef[0] / S[0]),
            "chi2_per_dof": chi2 / max(q.size - 2, 1),
            "q_range": [float(q.min()), float(q.max())], "n_shells": int(q.size)}


def _number(value) -> float | None:
    return None if value is None else float(value)


def halves(blocks: np.ndarray, early: np.ndarray) -> dict:
    """First vs second half in time of every seed's blocks (``early`` marks the first), per
    shell: both means and their difference in combined errors."""
    a, ea = mean_error(blocks[early])
    b, eb = mean_error(blocks[~early])
    z = (b - a) / np.sqrt(ea**2 + eb**2 + 1e-300)
    return {"first": a, "second": b, "z": z}


def measure(run: Path, p: dict, q_modes: np.ndarray) -> dict:
    """The per-block spectra of one run (:func:`openactive.study.spectra.block_spectra`) and
    what its metadata says (wall time, speed, status, conventions, frame interval)."""
    traj = openactive.Trajectory.open(run)
    try:
        out = block_spectra(traj, p["burn_in"], p["blocks"], p["q_max"], q_modes, p["shells"])
    except ValueError as exc:
        raise SystemExit(f"{run}: {exc}") from None
    meta = traj.metadata
    return {**out, "wall_s": _number(meta.get("wall_time_s")),
            "steps_per_s": _number(meta.get("steps_per_s")), "time": float(traj.times[-1]),
            "status": meta.get("status"), "conventions": meta.get("conventions", {}),
            "frame_interval": float(np.median(np.diff(traj.times)))}


def analyze_model(model: str, p: dict, out: Path) -> dict:
    runs = [out / model / f"seed={s}" for s in p["seeds"]]
    runs = [r for r in runs if RunDirectory(r).has_checkpoint and RunDirectory(r).segments()]
    if not runs:
        raise SystemExit(f"no runs of {model} under {out}")
    side = p["side"]
    lr = study.linear_response(scene(model, p, p["seeds"][0]))  # the tiling's, for its modes
    per = [measure(r, p, lr.q) for r in runs]
    times = per[0]["times"]
    theo = tissue_modes(lr, p["q_max"], times)
    S_blocks = np.concatenate([m["S"] for m in per])
    L_blocks = np.concatenate([m["L"] for m in per])
    T_blocks = np.concatenate([m["T"] for m in per])
    qS, qu = per[0]["q_S"], per[0]["q_u"]
    S_lr, S_lr_run, L_lr, T_lr, L_lr_run, T_lr_run, t_L, tau_num, tau_den = (
        shell(theo["q"], theo[key], p["q_max"])[1]
        for key in ("S", "S_run", "L", "T", "L_run", "T_run", "t_L", "tau_num", "tau_den"))
    _, t_T, n_modes = shell(theo["q"], theo["t_T"], p["q_max"], counts=True)
    k = p["shells"]
    tau_int = np.mean([shell_correlation_time(m["uL_series"], m["series_shell"],
                                              m["frame_interval"]) for m in per], axis=0)
    n = min(len(qS), len(qu))
    if not np.allclose(qS[:n], qu[:n]):
        raise SystemExit("the S(q) shells and the lattice-mode shells differ")
    # independent samples of |u_T|^2 per shell: modes x seeds x window / (2 / Gamma_T), at
    # least one per mode and seed (the block error misses the slow shells' correlations)
    n_eff_T = n_modes[:n] * len(runs) * np.maximum(
        1.0, (p["duration"] - p["burn_in"]) / (2.0 * t_T[:n]))
    S, S_err = mean_error(S_blocks)
    L, L_err = mean_error(L_blocks)
    T, T_err = mean_error(T_blocks)
    fit = small_q_slope(qS, S, p["shells"])
    slopes = [small_q_slope(qS, b, p["shells"])["slope"] for b in S_blocks]
    fit["slope_block_error"] = float(mean_error(slopes)[1])
    fit["slope_blocks"] = slopes
    per_seed = [small_q_slope(qS, m["S"].mean(axis=0), p["shells"])["slope"] for m in per]
    fit["slope_per_seed"] = per_seed
    fit["slope_seed_error"] = float(mean_error(per_seed)[1]) if len(per_seed) > 1 else None
    mids = np.concatenate([[0.5 * (a + b) for a, b in m["block_times"]] for m in per])
    fit["slope_trend_per_1000"] = _trend(mids, np.array(slopes))
    fit_lr = small_q_slope(qS, S_lr, p["shells"])
    intercept = s_zero(qS[: p["shells"]], S[: p["shells"]], S_err[: p["shells"]])
    # converged shells: the linear response's approach from the tiling, averaged over the
    # window, within 2 % of the stationary value; and the measured halves of the window agree
    frac_L, frac_T = L_lr_run / L_lr, T_lr_run / T_lr
    early = np.concatenate([np.arange(len(m["S"])) < len(m["S"]) // 2 for m in per])
    hS, hL, hT = (halves(b, early) for b in (S_blocks, L_blocks, T_blocks))
    for half in ("first", "second"):
        fit[f"slope_{half}_half"] = small_q_slope(qS, hS[half], p["shells"])["slope"]
    # nonlinear stiffening of the shear modes: <|u_T|^2> (set by 1/mu for stress and force
    # noise alike while Gamma_T << nu) over its stationary linear response at the 10 largest-q
    # shells, whose modes relax fastest; the effective 1/Gamma_T is the linear one over it
    stiff = float(np.median(T_lr[:n][-10:] / T[:n][-10:]))
    walls = [m["wall_s"] for m in per]
    return {
        "model": model, "N": side * side, "n_x": side, "n_y": side, "f": p["f"],
        "tau": TAU, "D_r": D_R_STUDY if model == "spvm" else None, "dt": p["dt"],
        "duration": p["duration"], "burn_in": p["burn_in"],
        "seeds": [int(r.name.split("=")[1]) for r in runs],
        "blocks_per_seed": p["blocks"], "block_times": per[0]["block_times"],
        "frame_interval": per[0]["frame_interval"], "frames_per_seed": per[0]["n_frames"],
        "run_time_reached": [m["time"] for m in per], "status": [m["status"] for m in per],
        "wall_s": walls, "steps_per_s": [m["steps_per_s"] for m in per],
        "conventions": per[0]["conventions"],
        "elastic_moduli_B_mu": list(lr.elastic_moduli()),
        "slowest_relaxation_time": float(np.nanmax(theo["t_T"])),
        "slowest_longitudinal_relaxation_time": float(np.nanmax(theo["t_L"])),
        "q": qS[:n].tolist(),
        "S": S[:n].tolist(), "S_err": S_err[:n].tolist(),
        "S_linear_response": S_lr[:n].tolist(),
        "S_linear_response_window": S_lr_run[:n].tolist(),
        "S_ratio": (S[:n] / S_lr[:n]).tolist(),
        "S_ratio_err": (S_err[:n] / S_lr[:n]).tolist(),
        "uL2": L[:n].tolist(), "uL2_err": L_err[:n].tolist(),
        "uT2": T[:n].tolist(), "uT2_err": T_err[:n].tolist(),
        "uL2_linear_response": L_lr[:n].tolist(), "uT2_linear_response": T_lr[:n].tolist(),
        "uL2_linear_response_window": L_lr_run[:n].tolist(),
        "uT2_linear_response_window": T_lr_run[:n].tolist(),
        "uL2_ratio_window": (L[:n] / L_lr_run[:n]).tolist(),
        "uT2_ratio_window": (T[:n] / T_lr_run[:n]).tolist(),
        "relaxation_time_L": t_L[:n].tolist(), "relaxation_time_T": t_T[:n].tolist(),
        "lr_fraction_reached_L": frac_L[:n].tolist(),
        "lr_fraction_reached_T": frac_T[:n].tolist(),
        "converged_L_by_theory": (frac_L[:n] > 0.98).tolist(),
        "converged_T_by_theory": (frac_T[:n] > 0.98).tolist(),
        "shear_stiffening": stiff,
        "relaxation_time_T_effective": (t_T[:n] / stiff).tolist(),
        "converged_T_effective": (t_T[:n] / stiff < 0.5 * p["burn_in"]).tolist(),
        "halves_z_S": hS["z"][:n].tolist(), "halves_z_uL2": hL["z"][:n].tolist(),
        "halves_z_uT2": hT["z"][:n].tolist(),
        "S_first_half": hS["first"][:n].tolist(), "S_second_half": hS["second"][:n].tolist(),
        "S_blocks": S_blocks[:, :n].tolist(),
        "block_mid_times": mids.tolist(),
        "uT2_effective_samples": n_eff_T.tolist(),
        "modes_per_shell": n_modes[:n].tolist(),
        "uT2_err_sampling": (T[:n] / np.sqrt(n_eff_T)).tolist(),
        "uL_correlation_time": tau_int.tolist(),
        "uL_correlation_time_linear_response": (tau_num[:k] / tau_den[:k]).tolist(),
        "uL_correlation_time_acoustic": (t_L[:k] + 1.0 / theo["nu"]).tolist(),
        "block_length": float(np.diff(per[0]["block_times"][0])[0]),
        "slope_measured": fit, "slope_linear_response": fit_lr,
        "S0_fit": intercept,
    }


def figure(results: dict, path: Path, scan: dict | None = None) -> None:
    """(a) S(q) measured (block errors) with the linear response (no fit) and a q^2 guide;
    (b) measured / linear response of S per shell over the first and second half of the
    window (convergence); (c) the same ratio for <|u_L|^2> and <|u_T|^2>, the prediction
    being the exact approach from the tiling averaged over the window; (d) with ``scan``,
    the same ratios against f on 12 x 12 cells (where the linear response stops holding)."""
    plt = study.pyplot()
    from matplotlib.ticker import NullFormatter

    panels = 3 if scan is None else 4
    fig, axes = plt.subplots(1, panels, figsize=(4.7 * panels, 4.2))
    colours = {"jtvm": "C0", "spvm": "C3"}
    ax = axes[0]
    for model, r in results.items():
        q, S, e = (np.array(r[k]) for k in ("q", "S", "S_err"))
        c = colours[model]
        fit = r["slope_measured"]
        ax.errorbar(q, S, e, fmt="o", ms=3, color=c,
                    label=f"{model} measured, slope {fit['slope']:.2f}"
                          rf" $\pm$ {fit['slope_block_error']:.2f}"
                          f" (q {fit['q_range'][0]:.2f}-{fit['q_range'][1]:.2f})")
        ax.loglog(q, r["S_linear_response"], "-", color=c, lw=1,
                  label=f"{model} linear response (no fit)")
    ref = results.get("jtvm", next(iter(results.values())))
    q0 = np.array(ref["q"])
    qq = q0[: 2 * ref["slope_measured"]["n_shells"]]
    ax.loglog(qq, 0.5 * ref["S"][0] * (qq / q0[0]) ** 2, "k:", lw=0.8, label="$q^2$")
    r0 = next(iter(results.values()))
    ax.set_title(f"N = {r0['N']}, f = {r0['f']:g}, tau = {r0['tau']:g}, t = {r0['duration']:g}"
                 f" ({len(r0['seeds'])} seed{'s' if len(r0['seeds']) > 1 else ''})",
                 fontsize="medium")
    ax.set_ylabel("S(q)")
    ax = axes[1]
    for model, r in results.items():
        c = colours[model]
        q, lr = np.array(r["q"]), np.array(r["S_linear_response"])
        ax.errorbar(q, np.array(r["S"]) / lr, np.array(r["S_err"]) / lr, fmt="o", ms=3,
                    color=c, label=f"{model}, whole window")
        ax.plot(q, np.array(r["S_first_half"]) / lr, "v", ms=3, mfc="none", color=c,
                label=f"{model}, first half")
        ax.plot(q, np.array(r["S_second_half"]) / lr, "^", ms=3, mfc="none", color=c,
                label=f"{model}, second half")
    ax.set_ylabel("S measured / linear response")
    ax.set_title("convergence of S(q): halves of the window", fontsize="medium")
    ax = axes[2]
    for model, r in results.items():
        c = colours[model]
        q = np.array(r["q"])
        for key, mk in (("uL2", "s"), ("uT2", "^")):
            lr = np.array(r[key + "_linear_response_window"])
            err = np.array(r[key + "_err"])
            if key == "uT2":
                err = np.maximum(err, r["uT2_err_sampling"])
            ax.errorbar(q, np.array(r[key]) / lr, err / lr, fmt=mk, ms=3,
                        color=c, mfc="none" if key == "uT2" else c,
                        label=f"{model} " + ("$|u_L|^2$" if key == "uL2" else "$|u_T|^2$"))
    ax.set_ylabel("measured / linear response over the window")
    ax.set_title("displacement spectrum, longitudinal and transverse", fontsize="medium")
    for ax in axes[:3]:
        ax.set_xscale("log")
        ax.set_xlabel("q")
    if scan is not None:
        ax = axes[3]
        for model, rows in scan.items():
            c = colours[model]
            f = np.array([row["f"] for row in rows])
            first = np.array([row["S_ratio"][0] for row in rows])
            err = np.array([row["S_ratio_err"][0] for row in rows])
            ax.errorbar(f, first, err, fmt="o-", ms=3, color=c,
                        label=f"{model} S, q = {rows[0]['q'][0]:.2f}")
            ax.plot(f, [row["uT2_ratio_fast_shells"] for row in rows], "^--", ms=3,
                    mfc="none", color=c, label=f"{model} $|u_T|^2$, fast shells")
        ax.set_xscale("log")
        ax.set_xlabel("f")
        ax.set_ylabel("measured / linear response")
        ax.set_title("N = 144: where linear response stops", fontsize="medium")
    for ax in axes:
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.legend(frameon=False, fontsize="x-small")
    for ax in axes[1:]:
        ax.set_yscale("log")
        ax.axhline(1.0, color="k", lw=0.6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


F_SCAN = (2e-5, 1e-4, 4e-4, 2e-3, 0.02)


def f_scan(out: Path, models: tuple[str, ...]) -> dict:
    """Where the linear response stops holding: the small preset's geometry (12 x 12 cells,
    t = 5000, 2 seeds) at each f of F_SCAN; per f, measured / linear response of S and of
    <|u_T|^2> (shells whose modes relax within a tenth of the window) and both slopes."""
    scan = {}
    for model in models:
        rows = []
        for f in F_SCAN:
            p = dict(PRESETS["small"], f=f)
            where = out / "f_scan" / f"f={f:g}"
            run_all(p, where, (model,))
            r = analyze_model(model, p, where)
            k = p["shells"]
            fast = np.asarray(r["relaxation_time_T"]) < (p["duration"] - p["burn_in"]) / 10
            rows.append({
                "f": f, "q": r["q"][:k], "S_ratio": r["S_ratio"][:k],
                "S_ratio_err": r["S_ratio_err"][:k],
                "uT2_ratio_fast_shells": float(np.mean(np.asarray(r["uT2_ratio_window"])[fast])),
                "slope_measured": r["slope_measured"]["slope"],
                "slope_measured_error": r["slope_measured"]["slope_block_error"],
                "slope_linear_response": r["slope_linear_response"]["slope"],
                "wall_s": r["wall_s"]})
        scan[model] = rows
    return scan


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--preset", choices=sorted(PRESETS), default="paper")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--figures", default=None)
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--seeds", default=None, help="comma-separated seeds (default: the preset's)")
    ap.add_argument("--run-only", action="store_true")
    ap.add_argument("--analyze-only", action="store_true")
    ap.add_argument("--f-scan", action="store_true",
                    help="also run the 12 x 12 f scan (where the linear response stops holding)")
    args = ap.parse_args(argv)
    p = dict(PRESETS[args.preset])
    if args.seeds:
        p["seeds"] = tuple(int(x) for x in args.seeds.split(","))
    out = Path(args.output or f"runs/examples/sq_tissue-{args.preset}")
    models = tuple(args.models.split(","))
    if not args.analyze_only:
        run_all(p, out, models)
    if args.run_only:
        return {}
    figures = Path(args.figures) if args.figures else (HERE if args.preset == "paper" else out)
    figures.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    results = {m: analyze_model(m, p, out) for m in models}
    summary = {"preset": args.preset, "analysis_wall_s": time.perf_counter() - t0,
               "dq": DQ, "q_max": p["q_max"], "fit_shells": p["shells"],
               "convention": "study: jtVM tensions as science §2; SPVM D_r = 1/tau",
               "models": results}
    if args.f_scan:
        summary["f_scan"] = f_scan(out, models)
    (figures / "sq_tissue.json").write_text(json.dumps(study.jsonable(summary), indent=1) + "\n")
    figure(results, figures / "sq_tissue.png", summary.get("f_scan"))
    for m, r in results.items():
        print(m, json.dumps({k: r[k] for k in ("slope_measured", "slope_linear_response")}))
    return summary


if __name__ == "__main__":
    main()
