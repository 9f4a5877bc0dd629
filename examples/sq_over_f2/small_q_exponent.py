r"""Beyond the study: does pABP's S(q) go as q^2 at the smallest q (science §3), or as q^4 like
the linear theory below q ~ 1/xi? Runs the pABP solid (tau = 25) on n x n disks for a few seeds,
long enough for the slowest mode to relax many times, and compares the measured S(q) shell by shell
with the fit-free linear response (``theory.DiskLinearResponse``, no fitted constant) on the
same modes. One case per call, (N, f); every case's JSON goes into the figure. Runs go to
``runs/examples/small_q_exponent/N{N}_f{f}/`` (``-o``); ``--analyze-only`` re-reads them.

    python examples/sq_over_f2/small_q_exponent.py                       # N = 4096, f = 0.1
    python examples/sq_over_f2/small_q_exponent.py --f 0.07                # and 0.05
    python examples/sq_over_f2/small_q_exponent.py --n-side 128 --duration 60000 --burn-in 16000 \
        --blocks 4                                                          # N = 16384
    python examples/sq_over_f2/small_q_exponent.py --n-side 128 --f 0.05 --seeds 1 \
        --duration 48000 --burn-in 16000 --blocks 4
    python examples/sq_over_f2/small_q_exponent.py --figure-only

f is in the study's convention (applied f = 0.5 f, science §1). Writes
``small_q_exponent.json`` (N = 4096, f = 0.1) or ``small_q_exponent_N{N}_f{f}.json``, then
``small_q_exponent_cases.json`` (one row per case, and the excess over the linear response
compared between values of f at equal N) and ``small_q_exponent.png`` from every case's JSON.

Burn-in and blocks are set from the linear response's slowest relaxation time
``tau_slow = zeta / min eigenvalue of D(q)`` (it grows as L^2): by default the burn-in is
12 tau_slow and the run has 5 blocks of 10 tau_slow per seed after it (rounded to 1000). Errors:
the scatter of the block means (independent if a block is several tau_slow). Convergence: the
JSON's ``convergence`` compares the earlier and later halves of every seed's window (S at the
smallest shells, the small-q slope), which drift if a slow mode has not relaxed yet.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import openactive
from openactive import study, theory
from openactive.analysis import mean_error, small_q_slope
from openactive.study.spectra import block_structure_factor, shell

HERE = Path(__file__).resolve().parent

SIDE, F_STUDY, PREFACTOR, TAU, DT = 64, 0.1, 0.5, 25.0, 0.1
SEEDS, BLOCKS, Q_MAX, DQ, SHELLS = (1, 2), 5, 0.75, 0.01, 10
#: Shells compared between the cases: every case's fit also over q <= Q_COMMON (the range of the
#: 10 smallest shells at N = 4096), and its ratio to the linear response at the SMALLEST shells.
Q_COMMON, SMALLEST = 0.185, 3
#: The local exponent at the very smallest q: a fit over the FEW smallest shells.
FEW = 5
BURN_IN_TAU_SLOW, BLOCK_TAU_SLOW = 12.0, 10.0
OUTPUT_EVERY = 500


def case_name(n_side: int, f: float) -> str:
    """The JSON file of a case (the first, N = 4096 and f = 0.1, keeps its historical name)."""
    if n_side == SIDE and f == F_STUDY:
        return "small_q_exponent.json"
    return f"small_q_exponent_N{n_side * n_side}_f{f:g}.json"


def sweep_file(path: Path, n_side: int, f: float, seeds: list[int], duration: float,
               route: str) -> Path:
    """Write the case's sweep file to ``path``: one point per seed, on one thread each."""
    import tomli_w

    scene = {"model": "pabp", "n_x": n_side, "n_y": n_side, "f": f,
             "force_prefactor": PREFACTOR, "tau": TAU, "dt": DT, "duration": duration,
             "output_every": OUTPUT_EVERY, "checkpoint_every": 10000, "threads": 1,
             "route": route, "formats": ["npz"]}
    path.write_text(tomli_w.dumps({"scene": scene, "grid": {"seed": list(seeds)},
                                   "analysis": {"what": ["structure"], "figures": False}}))
    return path


def linear_response(n_side: int, f: float):
    """The fit-free linear response of the case (its family's, :func:`study.linear_response`)."""
    return study.linear_response({"model": "pabp", "n_x": n_side, "n_y": n_side, "f": f,
                                  "force_prefactor": PREFACTOR, "tau": TAU})


def fits(q: np.ndarray, S: np.ndarray) -> dict:
    """The small-q slope over the 10 smallest shells and over q <= Q_COMMON."""
    n_common = int(np.count_nonzero(q <= Q_COMMON))
    out = {"smallest_shells": small_q_slope(q, S, min(SHELLS, q.size)),
           "few_smallest_shells": small_q_slope(q, S, min(FEW, q.size))}
    if n_common >= 3:
        out["q_le_common"] = small_q_slope(q, S, n_common)
    return out


def analyze(out: Path, n_side: int, f: float, seeds: list[int], duration: float,
            burn_in: float, n_blocks: int) -> dict:
    walls, routes, blocks, per_seed = [], [], [], []
    for seed in seeds:
        run = out / "runs" / f"seed={seed}"
        traj = openactive.Trajectory.open(run)
        walls.append(float(traj.metadata["wall_time_s"]))
        routes.append(traj.metadata["conventions"]["route"])
        try:  # S(q) per block of the frames after the burn-in
            qs, mine = block_structure_factor(traj, burn_in, n_blocks, Q_MAX, DQ)
        except ValueError as exc:
            raise SystemExit(f"{run}: {exc}") from None
        blocks += list(mine)
        per_seed.append(mine)
    blocks = np.array(blocks)
    S_mean, S_err = mean_error(blocks)

    lr = linear_response(n_side, f)
    qt, St = shell(lr.q, lr.structure_factor, Q_MAX, DQ)
    n = min(len(qs), len(qt))
    if not np.allclose(qt[:n], qs[:n]):
        raise RuntimeError("the theory's shells must be the run's")
    qs, S_mean, S_err, St, blocks = qs[:n], S_mean[:n], S_err[:n], St[:n], blocks[:, :n]
    ratio, ratio_err = S_mean / St, S_err / St

    # slope errors from the blocks too: the scatter of each block's own fit
    block_slopes = np.array([fits(qs, b)["smallest_shells"]["slope"] for b in blocks])
    measured = fits(qs, S_mean)
    measured["smallest_shells"]["slope_block_error"] = float(
        block_slopes.std(ddof=1) / np.sqrt(len(block_slopes)))
    # convergence: earlier against later half of every seed's steady window
    half = n_blocks // 2
    early = np.concatenate([b[:half, :n] for b in per_seed])
    later = np.concatenate([b[n_blocks - half:, :n] for b in per_seed])
    k = min(SMALLEST, n)
    diff = later.mean(axis=0)[:k] - early.mean(axis=0)[:k]
    # the error of each half's mean from the scatter of all the blocks (a half has as few as
    # 2 blocks, too few to estimate its own; a drift only makes this error larger)
    spread = blocks[:, :k].std(axis=0, ddof=1)
    diff_err = spread * np.sqrt(1.0 / len(early) + 1.0 / len(later))
    ts = lr.slowest_relaxation_time()
    block_length = (duration - burn_in) / n_blocks
    convergence = {
        "tau_slow": ts, "burn_in_over_tau_slow": burn_in / ts,
        "block_length": block_length, "block_over_tau_slow": block_length / ts,
        "halves": f"first {half} against last {half} blocks of each seed; drift in errors of "
                  "the difference from the scatter of all the blocks",
        "ratio_early": (early.mean(axis=0)[:k] / St[:k]).tolist(),
        "ratio_late": (later.mean(axis=0)[:k] / St[:k]).tolist(),
        "drift_in_errors": (diff / diff_err).tolist(),
        "slope_early": fits(qs, early.mean(axis=0))["smallest_shells"]["slope"],
        "slope_late": fits(qs, later.mean(axis=0))["smallest_shells"]["slope"],
        "ratio_per_seed": [(b[:, :k].mean(axis=0) / St[:k]).tolist() for b in per_seed],
    }
    xi = [float(x) for x in theory.correlation_lengths(TAU, 1.0, *lr.elastic_moduli())]
    predicted = fits(qt[:n], St)
    # the excess over the linear response: a power law fitted where it is positive on each of
    # the 10 smallest shells (q^2 if it is the white link stress of O(f^4))
    k = min(SHELLS, n)
    excess = S_mean[:k] - St[:k]
    excess_fit = small_q_slope(qs[:k], excess, k) if np.all(excess > 0) else None
    few = min(FEW, n)
    excess_few = small_q_slope(qs[:few], excess[:few], few) if np.all(excess[:few] > 0) \
        else None
    return {
        "model": "pabp", "N": n_side * n_side, "n_side": n_side, "f": f,
        "applied_f": f * PREFACTOR, "tau": TAU, "dt": DT, "route": sorted(set(routes)),
        "duration": duration, "burn_in": burn_in,
        "seeds": list(seeds), "blocks_per_seed": n_blocks, "convention": "study (prefactor 0.5)",
        "wall_s": walls, "q_shells": qs.tolist(), "S": S_mean.tolist(),
        "S_err": S_err.tolist(), "S_linear_response": St.tolist(),
        "ratio_to_linear_response": ratio.tolist(),
        "ratio_to_linear_response_err": ratio_err.tolist(),
        "slope_measured": measured["smallest_shells"],
        "slope_linear_response": predicted["smallest_shells"],
        "slope_measured_q_le_common": measured.get("q_le_common"),
        "slope_linear_response_q_le_common": predicted.get("q_le_common"),
        "q_common": Q_COMMON,
        "slope_excess": excess_fit,
        "slope_few_smallest": {"measured": measured["few_smallest_shells"],
                               "linear_response": predicted["few_smallest_shells"],
                               "excess": excess_few},
        "excess_in_errors": (excess / S_err[:k]).tolist(),
        "convergence": convergence,
        "xi_par_perp": xi,
    }


def load_cases(results: Path) -> list[dict]:
    cases = []
    for path in sorted(results.glob("small_q_exponent*.json")):
        if path.name == "small_q_exponent_cases.json":
            continue
        case = json.loads(path.read_text())
        case["file"] = path.name
        cases.append(case)
    return sorted(cases, key=lambda c: (c["N"], -c["f"]))


def compare(cases: list[dict]) -> dict:
    """One row per case and, per N and pair of values f < f_ref, the excess over the linear
    response (ratio - 1) at each of the SMALLEST shells at f relative to that at f_ref: an
    O(f^4) term over the O(f^2) linear response gives (f / f_ref)^2, a power p = 2 of f."""
    rows = []
    for c in cases:
        k = min(SMALLEST, len(c["q_shells"]))
        rows.append({
            "file": c["file"], "N": c["N"], "f": c["f"], "applied_f": c["applied_f"],
            "route": c["route"], "dt": c["dt"], "duration": c["duration"],
            "burn_in": c["burn_in"], "seeds": c["seeds"],
            "blocks_per_seed": c["blocks_per_seed"], "wall_s": c["wall_s"],
            "slope_measured": c["slope_measured"],
            "slope_linear_response": c["slope_linear_response"],
            "slope_measured_q_le_common": c.get("slope_measured_q_le_common"),
            "slope_linear_response_q_le_common": c.get("slope_linear_response_q_le_common"),
            "slope_excess": c.get("slope_excess"),
            "slope_few_smallest": c.get("slope_few_smallest"),
            "smallest_q": c["q_shells"][:k],
            "ratio_smallest": c["ratio_to_linear_response"][:k],
            "ratio_smallest_err": c["ratio_to_linear_response_err"][:k],
            "convergence": c.get("convergence"),
        })
    scaling = []
    for N in sorted({r["N"] for r in rows}):
        same = sorted((r for r in rows if r["N"] == N), key=lambda r: -r["f"])
        pairs = [(a, b) for i, a in enumerate(same) for b in same[i + 1:]]
        for ref, r in pairs:
            if r["smallest_q"] != ref["smallest_q"]:
                raise RuntimeError(f"N = {N}: the cases' shells differ")
            x0 = np.array(ref["ratio_smallest"]) - 1.0
            e0 = np.array(ref["ratio_smallest_err"])
            x1 = np.array(r["ratio_smallest"]) - 1.0
            e1 = np.array(r["ratio_smallest_err"])
            rel = x1 / x0
            rel_err = np.abs(rel) * np.hypot(e1 / x1, e0 / x0)
            w = 1.0 / rel_err**2
            mean, mean_err = float(np.sum(w * rel) / np.sum(w)), float(np.sum(w) ** -0.5)
            ratio_f = r["f"] / ref["f"]
            scaling.append({
                "N": N, "f": r["f"], "f_ref": ref["f"], "q": r["smallest_q"],
                "excess": x1.tolist(), "excess_err": e1.tolist(),
                "excess_ref": x0.tolist(), "excess_ref_err": e0.tolist(),
                "excess_over_excess_ref": rel.tolist(),
                "excess_over_excess_ref_err": rel_err.tolist(),
                "excess_over_excess_ref_mean": mean,
                "excess_over_excess_ref_mean_err": mean_err,
                "f_squared_prediction": ratio_f**2,
                "power_of_f": float(np.log(mean) / np.log(ratio_f)) if mean > 0 else None,
                "power_of_f_err": float(mean_err / mean / abs(np.log(ratio_f)))
                if mean > 0 else None,
            })
    return {"smallest_shells": SMALLEST, "cases": rows, "excess_vs_f": scaling}


def markdown_table(table: dict) -> str:
    """The cases of :func:`compare` as the README's Markdown tables: the runs, the exponents
    (least-squares slopes of log S against log q, errors from the residuals), the ratios."""
    def slope(fit: dict | None) -> str:
        if fit is None:
            return "-"
        return f"{fit['slope']:.2f} ± {fit['slope_error']:.2f}"

    def span(fit: dict) -> str:
        return f"{fit['q_range'][0]:.2f}–{fit['q_range'][1]:.2f}"

    def case(r: dict) -> str:
        return f"| {r['N']} | {r['f']:g} ({r['applied_f']:g}) "

    rows = table["cases"]
    runs = ["| N | f (applied) | route, dt | t per seed (burn-in) | seeds × blocks "
            "| tau_slow | block / tau_slow | wall per seed [s] "
            "| drift late − early, smallest shells [errors] | slope early, late |",
            "|" + "---|" * 10]
    for r in rows:
        c = r["convergence"]
        runs.append(case(r) + f"| {', '.join(r['route'])}, {r['dt']:g} | {r['duration']:g} "
                    f"({r['burn_in']:g}) | {len(r['seeds'])} × {r['blocks_per_seed']} "
                    f"| {c['tau_slow']:.0f} | {c['block_over_tau_slow']:.1f} "
                    f"| {', '.join(f'{w:.0f}' for w in r['wall_s'])} "
                    f"| {', '.join(f'{x:+.1f}' for x in c['drift_in_errors'])} "
                    f"| {c['slope_early']:.2f}, {c['slope_late']:.2f} |")
    exps = ["| N | f (applied) | 10 smallest shells, q | measured | linear response "
            "| excess S − S_lin | 5 smallest shells, q | measured | linear response "
            "| excess |", "|" + "---|" * 10]
    for r in rows:
        m, few = r["slope_measured"], r["slope_few_smallest"]
        exps.append(case(r) + f"| {span(m)} | {slope(m)} | {slope(r['slope_linear_response'])} "
                    f"| {slope(r['slope_excess'])} | {span(few['measured'])} "
                    f"| {slope(few['measured'])} | {slope(few['linear_response'])} "
                    f"| {slope(few['excess'])} |")
    k = table["smallest_shells"]
    ratios = [f"| N | f (applied) | q of the {k} smallest shells "
              "| measured / linear response |", "|" + "---|" * 4]
    for r in rows:
        ratios.append(case(r) + f"| {', '.join(f'{x:.2f}' for x in r['smallest_q'])} | "
                      + ", ".join(f"{x:.2f} ± {e:.2f}" for x, e in
                                  zip(r["ratio_smallest"], r["ratio_smallest_err"],
                                      strict=True)) + " |")
    return "\n".join(runs + [""] + exps + [""] + ratios)


def figure(cases: list[dict], results: Path) -> None:
    plt = study.pyplot()
    from matplotlib.ticker import NullFormatter

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for i, c in enumerate(cases):
        color = f"C{i}"
        q, f2 = np.array(c["q_shells"]), c["applied_f"] ** 2
        S, err = np.array(c["S"]) / f2, np.array(c["S_err"]) / f2
        label = f"N = {c['N']}, f = {c['f']:g}"
        ax.errorbar(q, S, err, fmt="o", ms=2.5, color=color, label=label + ", measured")
        ax.loglog(q, np.array(c["S_linear_response"]) / f2, "-", lw=1, color=color, alpha=0.8)
        r = np.array(c["ratio_to_linear_response"])
        re = np.array(c.get("ratio_to_linear_response_err", np.zeros_like(r)))
        bx.errorbar(q, r, re, fmt="o-", ms=2.5, lw=0.6, color=color, label=label)
    qq = np.array([0.02, 0.2])
    for power, style in ((2, ":"), (4, "--")):
        ax.loglog(qq, 3e-4 * (qq / 0.1) ** power, "k" + style, lw=0.8, label=f"$q^{power}$")
    ax.plot([], [], "k-", lw=1, label="linear response (no fit)")
    for a in (ax, bx):
        a.set_xscale("log")
        a.xaxis.set_minor_formatter(NullFormatter())
        a.set_xlabel("q")
    ax.set_ylabel("S(q) / f$^2$ (applied f)")
    ax.set_title("pABP, tau = 25 (f: study's convention)")
    ax.legend(frameon=False, fontsize="x-small")
    bx.axhline(1.0, color="k", lw=0.8)
    bx.set_ylabel("measured / linear response")
    bx.legend(frameon=False, fontsize="x-small")
    fig.tight_layout()
    fig.savefig(results / "small_q_exponent.png", dpi=110)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n-side", type=int, default=SIDE, help="n_x = n_y (N = n_side^2)")
    p.add_argument("--f", type=float, default=F_STUDY, help="f, the study's convention")
    p.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS))
    p.add_argument("--duration", type=float, default=None,
                   help="per seed [time]; default burn-in + 5 blocks of 10 tau_slow")
    p.add_argument("--burn-in", type=float, default=None,
                   help="[time]; default 12 tau_slow (rounded to 1000)")
    p.add_argument("--blocks", type=int, default=BLOCKS, help="blocks per seed")
    p.add_argument("--route", default="numba", help="the disk engine's route (scene key)")
    p.add_argument("-o", "--output", default=None,
                   help="sweep directory; default runs/examples/small_q_exponent/N{N}_f{f}")
    p.add_argument("--results", default=str(HERE),
                   help="where the JSONs and the figure go (default: next to this script)")
    p.add_argument("--figure-only", action="store_true",
                   help="redraw the figure and the cases table from the JSONs; no run")
    p.add_argument("--analyze-only", action="store_true",
                   help="analyze the finished runs in the sweep directory; no run")
    p.add_argument("--no-figure", action="store_true")
    args = p.parse_args(argv)
    if args.blocks < 2 or len(args.seeds) * (args.blocks // 2) < 2:
        p.error(f"--blocks {args.blocks} with {len(args.seeds)} seed(s): the errors and the "
                "convergence check need >= 2 blocks per half-window over all seeds; use "
                "--blocks 4 with one seed, or >= 2 with several")
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    if not args.figure_only:
        lr = linear_response(args.n_side, args.f)
        ts = lr.slowest_relaxation_time()
        burn_in = args.burn_in if args.burn_in is not None else \
            1000.0 * max(1, round(BURN_IN_TAU_SLOW * ts / 1000.0))
        duration = args.duration if args.duration is not None else \
            burn_in + 1000.0 * max(1, round(BLOCKS * BLOCK_TAU_SLOW * ts / 1000.0))
        out = Path(args.output or f"runs/examples/small_q_exponent/"
                   f"N{args.n_side ** 2}_f{args.f:g}")
        out.mkdir(parents=True, exist_ok=True)
        spec = sweep_file(out / "sweep.toml", args.n_side, args.f, args.seeds, duration,
                          args.route)
        if not args.analyze_only:
            # one worker: the seeds run one after the other, each on one thread
            openactive.Sweep(str(spec), str(out / "runs"), workers=1).run()
        summary = analyze(out, args.n_side, args.f, args.seeds, duration, burn_in, args.blocks)
        (results / case_name(args.n_side, args.f)).write_text(json.dumps(summary, indent=2)
                                                              + "\n")
        print(json.dumps({k: summary[k] for k in ("slope_measured", "slope_linear_response",
                                                  "wall_s", "convergence")}, indent=1))
        print("ratio measured / linear response per shell:",
              np.round(summary["ratio_to_linear_response"], 3).tolist())
    cases = load_cases(results)
    table = compare(cases)
    (results / "small_q_exponent_cases.json").write_text(json.dumps(table, indent=2) + "\n")
    print(markdown_table(table))
    for s in table["excess_vs_f"]:
        each = ", ".join(f"{x:.2f} ± {e:.2f}" for x, e in zip(
            s["excess_over_excess_ref"], s["excess_over_excess_ref_err"], strict=True))
        print(f"N = {s['N']}: excess (ratio - 1) at f = {s['f']:g} over that at f = "
              f"{s['f_ref']:g}, smallest shells: {each}; mean "
              f"{s['excess_over_excess_ref_mean']:.2f} ± "
              f"{s['excess_over_excess_ref_mean_err']:.2f}; (f / f_ref)^2 = "
              f"{s['f_squared_prediction']:.2f}; power of f "
              f"{s['power_of_f']:.1f} ± {s['power_of_f_err']:.1f}")
    if not args.no_figure:
        figure(cases, results)


if __name__ == "__main__":
    main()
