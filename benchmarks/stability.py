"""The stability map: where each method stops being trustworthy.

1. **Failure dt** per model, integrator and f: bisection (6 halvings between 0.5 and 1.5 x the
   linear bound ``stability.max_stable_dt``) on 2000-step runs from the lattice, N = 256 disks
   / 108 cells. A run *fails* on a blow-up error, a non-finite state, when its excess
   energy U - U_lattice (mean over the second half) exceeds 5x that of the same seed at
   0.5 dt_max, or when its last steps alternate (lag-1 correlation of the step displacements
   below -0.5): above the bound the disks do not blow up but lock into a bounded period-2
   oscillation of the zone-boundary mode (bonds lose contact), with <u^2> 30-40x too large, so
   the energy and the alternation, not a NaN, are what mark them (in a liquid only the
   alternation does).
2. **Vertex meshes**: jtVM and SPVM, N = 108, 200 time units from the tiling, over dt x
   t1_threshold (t1_length = 1.1 threshold) x f: whether the mesh stays valid (the engine
   stops on an inverted cell or a T1 that would make a 13-sided cell) and how many T1s occur.
3. **z-route eps**: rms error of the kernel route's pABP force against the float64 fused pass,
   eps from 1e-6 to 0.3, CPU platform (mixed precision) and Reference (double).
4. **Disk nonlinearity**: <u^2>(f) / <u^2>_lin(f) for ABP and pABP at N = 256 (Euler dt = 0.1,
   tau = 25) as a *paired* ratio: the angles do not feel the positions, so the same seed gives
   the same angle history at every f, and ``[<u^2>(f)/f^2] / [<u^2>(f_ref)/f_ref^2]`` with
   f_ref = 0.005 cancels the linear part and its statistical noise, leaving the nonlinear
   correction alone (errors: standard error over 8 seeds).

    nice -n 10 python benchmarks/stability.py [--quick]

Writes the ``stability`` section of RESULTS.md, ``benchmarks/stability.json`` and
``docs/stability.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402
from accuracy import eps_sweep  # noqa: E402

import openactive  # noqa: E402
from openactive import stability, theory  # noqa: E402
from openactive.errors import SimulationError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "stability.png"
RAW = Path(__file__).with_name("stability.json")

SHAPES = {"pabp": (16, 16), "abp": (16, 16), "jtvm": (9, 12), "spvm": (9, 12)}
F_VALUES = {"pabp": (0.01, 0.03, 0.05, 0.08), "abp": (0.01, 0.05, 0.1, 0.2),
            "jtvm": (1e-4, 0.01, 0.02, 0.05), "spvm": (1e-4, 0.01, 0.02, 0.05)}
ERRORS = (SimulationError, ZeroDivisionError, FloatingPointError)
PARTS = ("failure", "eps", "mesh", "nonlinear", "melting_dt")


def base_scene(model: str, f: float, dt: float, scheme: str, seed: int = 3,
               **extra) -> openactive.Scene:
    n_x, n_y = SHAPES[model]
    return openactive.Scene(model=model, n_x=n_x, n_y=n_y, f=f, dt=dt, integrator=scheme,
                            seed=seed, threads=1, output_every=50, checkpoint_every=50,
                            allow_unstable_dt=True, **extra)  # the map goes past the bound


def excess_energy(sc: openactive.Scene, steps: int) -> tuple[float, float]:
    """(mean U - U(t=0) over the second half of a run, lag-1 correlation of the last 20 step
    displacements); (inf, -1) on a blow-up."""
    sim = openactive.Simulation(sc)
    u0 = sim.energy()
    values = []
    try:
        for _ in range(steps // 50):
            sim.run(50)
            values.append(sim.energy() - u0)
        frames = [sim.state().positions]
        for _ in range(20):
            sim.run(1)
            frames.append(sim.state().positions)
    except ERRORS:
        return math.inf, -1.0
    late = np.asarray(values[len(values) // 2:])
    d = np.diff(np.asarray(frames), axis=0)
    d -= d.mean(axis=1, keepdims=True)
    lag1 = float(np.sum(d[1:] * d[:-1]) / np.sum(d * d))
    if not (np.all(np.isfinite(late)) and math.isfinite(lag1)):
        return math.inf, -1.0
    return float(late.mean()), lag1


def failure_dt(model: str, f: float, scheme: str, steps: int, halvings: int) -> dict:
    n_x, n_y = SHAPES[model]
    dt_max = stability.max_stable_dt(model, n_x=n_x, n_y=n_y)
    ref, _ = excess_energy(base_scene(model, f, 0.5 * dt_max, scheme), steps)

    def fails(dt):
        e, lag1 = excess_energy(base_scene(model, f, dt, scheme), steps)
        return not (e <= 5 * max(ref, 1e-30)) or lag1 < -0.5

    lo, hi = 0.5, 1.5
    if fails(lo * dt_max):
        return {"model": model, "f": f, "scheme": scheme, "dt_max": dt_max, "ratio_lo": 0.0,
                "ratio_hi": lo, "note": "fails at 0.5 dt_max"}
    if not fails(hi * dt_max):
        return {"model": model, "f": f, "scheme": scheme, "dt_max": dt_max, "ratio_lo": hi,
                "ratio_hi": math.inf, "note": "survives 1.5 dt_max"}
    for _ in range(halvings):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fails(mid * dt_max) else (mid, hi)
    return {"model": model, "f": f, "scheme": scheme, "dt_max": dt_max, "ratio_lo": lo,
            "ratio_hi": hi, "note": ""}


def mesh_map(quick: bool) -> list[dict]:
    rows = []
    dts = (0.01, 0.05, 0.15) if quick else (0.005, 0.01, 0.02, 0.05, 0.1, 0.15)
    thresholds = (0.02,) if quick else (0.005, 0.02, 0.05, 0.1)
    T = 20.0 if quick else 200.0
    for model in ("jtvm", "spvm"):
        for f in ((0.05,) if quick else (0.02, 0.05, 0.1)):
            for thr in thresholds:
                for dt in dts:
                    sc = base_scene(model, f, dt, "euler", t1_threshold=thr,
                                    t1_length=1.1 * thr).replace(
                        output_every=100, checkpoint_every=100)
                    sim = openactive.Simulation(sc)
                    steps = int(round(T / dt))
                    failed, message = None, ""
                    try:
                        sim.run(steps)
                    except ERRORS as exc:
                        failed = sim.state().time
                        message = str(exc).split(". ")[0][:100]
                    t1 = int(getattr(sim.engine, "t1_count", -1))
                    rows.append({"model": model, "f": f, "t1_threshold": thr, "dt": dt,
                                 "failed_at": failed, "message": message, "t1_count": t1,
                                 "T": T})
                    print(f"mesh {model} f={f} thr={thr} dt={dt}: "
                          f"{'FAIL t=' + format(failed, '.3g') if failed is not None else 'ok'}"
                          f" T1s {t1} {message}", flush=True)
    return rows


def nonlinearity(quick: bool) -> list[dict]:
    f_ref = 0.005
    fs = (0.02, 0.05) if quick else (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1)
    R = 2 if quick else 8
    T = 200.0 if quick else 1000.0
    dt, every = 0.1, 10
    rows = []
    for model in ("pabp", "abp"):
        n_x, n_y = SHAPES[model]

        def u2_of(f, seed, model=model):
            sim = openactive.Simulation(base_scene(model, f, dt, "euler", seed).replace(
                output_every=every, checkpoint_every=every * 100))
            ref = sim.state().positions
            sim.run(1000)
            vals = []
            for _ in range(int(T)):
                sim.run(every)
                u = sim.state().positions - ref
                u -= u.mean(axis=0)
                vals.append(np.mean(np.sum(u * u, axis=1)))
            return float(np.mean(vals))

        base = {s: u2_of(f_ref, s) / f_ref**2 for s in range(1, R + 1)}
        lin_ref = theory.disk_u2(n_x, n_y, f_ref, 25.0, model) / f_ref**2
        abs_ref = np.array(list(base.values())) / lin_ref
        rows.append({"model": model, "f": f_ref, "ratio": float(abs_ref.mean()),
                     "sigma": float(abs_ref.std(ddof=1) / math.sqrt(R)), "paired": False})
        for f in fs:
            r = np.array([u2_of(f, s) / f**2 / base[s] for s in range(1, R + 1)])
            rows.append({"model": model, "f": f, "ratio": float(r.mean()),
                         "sigma": float(r.std(ddof=1) / math.sqrt(R)), "paired": True})
            print(f"nonlinear {model} f={f}: <u^2>/<u^2>_lin = {r.mean():.4f} +- "
                  f"{r.std(ddof=1) / math.sqrt(R):.4f} (paired)", flush=True)
    return rows


def dt_near_melting(quick: bool) -> list[dict]:
    """<u^2> and Psi_6 of pABP at f = 0.05 (solid, just below melting) and ABP at f = 0.06
    against dt (Euler, N = 256, 6 seeds): the time-step error where the crystal is nonlinear,
    which the O(f^2) prediction does not cover."""
    from openactive.analysis.order import global_order, hexatic
    from openactive.analysis.spectrum import displacements, mean_u2

    R, T = (2, 100.0) if quick else (6, 1000.0)
    rows = []
    for model, f in (("pabp", 0.05), ("abp", 0.06)):
        for dt in (0.01, 0.1, 0.2):
            every = int(round(1.0 / dt))
            u2s, psis = [], []
            for seed in range(1, R + 1):
                sim = openactive.Simulation(base_scene(model, f, dt, "euler", seed).replace(
                    output_every=every, checkpoint_every=every * 100))
                ref = sim.state().positions
                sim.run(int(round(100 / dt)))
                vals, psi = [], []
                for k in range(int(T)):
                    sim.run(every)
                    pos = sim.state().positions
                    vals.append(mean_u2(displacements(pos, ref)))
                    if k % 20 == 0:
                        psi.append(global_order(hexatic(pos, sim.state().box)[0]))
                u2s.append(np.mean(vals))
                psis.append(np.mean(psi))
            row = {"model": model, "f": f, "dt": dt, "u2": float(np.mean(u2s)),
                   "u2_sigma": float(np.std(u2s, ddof=1) / math.sqrt(R)),
                   "psi6": float(np.mean(psis)),
                   "psi6_sigma": float(np.std(psis, ddof=1) / math.sqrt(R))}
            rows.append(row)
            print(f"near melting {model} f={f} dt={dt}: <u^2> {row['u2']:.4e} +- "
                  f"{row['u2_sigma']:.1e}, Psi6 {row['psi6']:.4f} +- {row['psi6_sigma']:.4f}",
                  flush=True)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--report", action="store_true", help="only rewrite from stability.json")
    p.add_argument("--parts", nargs="*", default=list(PARTS),
                   help="recompute only these parts and merge them into stability.json")
    args = p.parse_args()
    if args.report:
        report(json.loads(RAW.read_text()))
        return
    t0 = time.perf_counter()
    merge = set(args.parts) != set(PARTS) and RAW.exists()
    data = json.loads(RAW.read_text()) if merge else {}
    data.update({"machine": machine(), "quick": args.quick})
    if "failure" in args.parts:
        data["failure"] = []
        steps, halvings = (600, 3) if args.quick else (2000, 6)
        for model in ("pabp", "abp", "jtvm", "spvm"):
            for f in F_VALUES[model][: 2 if args.quick else None]:
                for scheme in stability.SCHEMES:
                    row = failure_dt(model, f, scheme, steps, halvings)
                    data["failure"].append(row)
                    print(f"failure {model} f={f} {scheme}: dt/dt_max in "
                          f"[{row['ratio_lo']:.3f}, {row['ratio_hi']:.3f}] "
                          f"(dt_max {row['dt_max']:.4f}) {row['note']}", flush=True)
    if "eps" in args.parts:
        data["eps"] = eps_sweep(tuple(np.geomspace(1e-6, 0.3, 5 if args.quick else 12)))
    if "mesh" in args.parts:
        data["mesh"] = mesh_map(args.quick)
    if "nonlinear" in args.parts:
        data["nonlinear"] = nonlinearity(args.quick)
    if "melting_dt" in args.parts:
        data["melting_dt"] = dt_near_melting(args.quick)
    data["wall_s"] = data.get("wall_s", 0.0) * merge + time.perf_counter() - t0
    RAW.write_text(json.dumps(data, indent=1))
    report(data)


def _eps_fit(rows: list[dict], platform: str) -> tuple[float, float, float]:
    """(round-off floor, bias coefficient c in c eps^2, crossover eps)."""
    pts = sorted((r["eps"], r["rel_force_error"]) for r in rows if r["platform"] == platform)
    eps = np.array([p[0] for p in pts])
    err = np.array([p[1] for p in pts])
    c = float(np.median(err[-3:] / eps[-3:] ** 2))
    floor = float(err[0])
    return floor, c, math.sqrt(floor / c)


def _fail_time(row: dict) -> str:
    """The simulated time of a mesh failure, from the engine's message (the engine rolls back
    to the start of the failing chunk, so its clock is earlier)."""
    match = re.search(r"\(t = ([0-9.eE+-]+)\)", row["message"])
    return match.group(1) if match else f"{row['failed_at']:.3g}"


def report(data: dict) -> None:
    lines = ["## Stability map (`benchmarks/stability.py`)", "",
             f"{data['machine']}; shared machine, threads = 1; {data['wall_s'] / 60:.1f} min"
             + (" (--quick: smoke-test sizes, not results)" if data["quick"] else "") + ".",
             "", "Failure time step (2000-step runs from the lattice, bisection): dt_fail / "
             "dt_max, dt_max = 2 zeta / lambda_max of the Hessian (`stability.max_stable_dt`).",
             "", "| model | N | f | scheme | dt_max (linear) | dt_fail / dt_max | note |",
             "|---|---:|---:|---|---:|---|---|"]
    for r in data["failure"]:
        n_x, n_y = SHAPES[r["model"]]
        lines.append(f"| {r['model']} | {n_x * n_y} | {r['f']:g} | {r['scheme']} | "
                     f"{r['dt_max']:.4f} | {r['ratio_lo']:.3f} - {r['ratio_hi']:.3f} | "
                     f"{r['note']} |")
    lines += ["", "z-route eps (pABP kernel route force vs the float64 fused pass, rms relative "
              "error):", "", "| eps | CPU (mixed) | Reference (double) |", "|---:|---:|---:|"]
    for eps in sorted({r["eps"] for r in data["eps"]}):
        cells = [f"{r['rel_force_error']:.2e}" for r in data["eps"] if r["eps"] == eps]
        lines.append(f"| {eps:.2g} | {' | '.join(cells)} |")
    for platform in ("CPU", "Reference"):
        floor, c, cross = _eps_fit(data["eps"], platform)
        lines.append(f"\n{platform}: O(eps^2) bias {c:.3f} eps^2, floor {floor:.1e} at the "
                     f"smallest eps; crossover eps* = {cross:.1e}.")
    lines += ["", "Vertex meshes (Euler, 200 time units from the tiling, N = 108): "
              "'ok' or the time of failure; T1 count.", "",
              "| model | f | t1_threshold | " + " | ".join(
                  f"dt {dt:g}" for dt in sorted({r['dt'] for r in data['mesh']})) + " |",
              "|---|---:|---:|" + "---|" * len({r["dt"] for r in data["mesh"]})]
    keys = sorted({(r["model"], r["f"], r["t1_threshold"]) for r in data["mesh"]})
    for model, f, thr in keys:
        cells = []
        for r in sorted((r for r in data["mesh"] if (r["model"], r["f"], r["t1_threshold"])
                         == (model, f, thr)), key=lambda r: r["dt"]):
            state = "ok" if r["failed_at"] is None else f"fails t={_fail_time(r)}"
            cells.append(f"{state}, {r['t1_count']} T1")
        lines.append(f"| {model} | {f:g} | {thr:g} | " + " | ".join(cells) + " |")
    lines += ["", "Disk nonlinearity: <u^2>(f) / <u^2>_lin(f), N = 256, Euler dt = 0.1, "
              "tau = 25 (f_ref row: absolute, against `theory.disk_u2`; other rows: paired "
              "with f_ref, see the script).", "",
              "| model | f | ratio |", "|---|---:|---:|"]
    for r in data["nonlinear"]:
        lines.append(f"| {r['model']} | {r['f']:g}{' (f_ref)' if not r['paired'] else ''} | "
                     f"{r['ratio']:.4f} +- {r['sigma']:.4f} |")
    if "melting_dt" in data:
        lines += ["", "Time-step error near melting (nonlinear regime; Euler, N = 256, 6 seeds, "
                  "100 time units burn-in + 1000 sampled):", "",
                  "| model | f | dt | <u^2> | Psi_6 |", "|---|---:|---:|---:|---:|"]
        for r in data["melting_dt"]:
            lines.append(f"| {r['model']} | {r['f']:g} | {r['dt']:g} | {r['u2']:.4e} +- "
                         f"{r['u2_sigma']:.1e} | {r['psi6']:.4f} +- {r['psi6_sigma']:.4f} |")
    write_section("stability", "\n".join(lines))
    figure(data, FIGURE)
    print("\n".join(lines))


def figure(data: dict, path: Path) -> None:
    from openactive.figures._common import new_figure, save

    fig, axes = new_figure(4, figsize=(16.0, 4.2))
    ax = axes[0]
    colours = {"pabp": "C0", "abp": "C1", "jtvm": "C2", "spvm": "C3"}
    for r in data["failure"]:
        if not math.isfinite(r["ratio_hi"]):
            continue
        mid = 0.5 * (r["ratio_lo"] + r["ratio_hi"])
        fs = F_VALUES[r["model"]]
        x = fs.index(r["f"]) + (0.1 if r["scheme"] == "heun" else -0.1) \
            + 0.02 * list(colours).index(r["model"])
        ax.errorbar(x, mid, yerr=0.5 * (r["ratio_hi"] - r["ratio_lo"]),
                    fmt="o" if r["scheme"] == "euler" else "s", color=colours[r["model"]],
                    ms=4)
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set_xticks(range(4))
    ax.set_xticklabels(["f1", "f2", "f3", "f4"])
    ax.set_xlabel("f index (see table: disks 0.01-0.2, tissues 1e-4-0.05)")
    ax.set_ylabel(r"$dt_{fail}/dt_{max}$")
    ax.set_title("failure dt vs Hessian bound (o Euler, s Heun)", fontsize=9)
    for m, c in colours.items():
        ax.plot([], [], "o", color=c, label=m)
    ax.legend(fontsize=7)
    ax = axes[1]
    for platform, c in (("CPU", "C0"), ("Reference", "C1")):
        pts = sorted((r["eps"], r["rel_force_error"]) for r in data["eps"]
                     if r["platform"] == platform)
        ax.loglog(*zip(*pts, strict=True), "o-", color=c,
                  label=f"{platform} ({'mixed' if platform == 'CPU' else 'double'})")
    ax.set_xlabel("z-shift eps")
    ax.set_ylabel("rms relative error of the pABP force")
    ax.set_title("kernel route: round-off vs O(eps^2) bias", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[2]
    for model, c in (("pabp", "C0"), ("abp", "C1")):
        rows = [r for r in data["nonlinear"] if r["model"] == model and r["paired"]]
        ax.errorbar([r["f"] for r in rows], [max(abs(r["ratio"] - 1), 1e-5) for r in rows],
                    yerr=[r["sigma"] for r in rows], fmt="o-", color=c, label=model, ms=4)
    ax.axhline(0.01, color="grey", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-5, 1e5)
    ax.set_xlabel("f (science §1 convention)")
    ax.set_ylabel(r"$|\langle u^2\rangle / \langle u^2\rangle_{lin} - 1|$ (paired)")
    ax.set_title("disk crystal: where linear response stops (dotted: 1 %)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[3]
    styles = {0.005: "C0", 0.02: "C1", 0.05: "C2", 0.1: "C3"}
    for model, ls in (("jtvm", "-"), ("spvm", "--")):
        for thr, c in styles.items():
            rows = sorted((r for r in data["mesh"] if r["model"] == model and r["f"] == 0.1
                           and r["t1_threshold"] == thr), key=lambda r: r["dt"])
            if not rows:
                continue
            ax.plot([r["dt"] for r in rows], [max(r["t1_count"], 0.5) for r in rows], ls,
                    marker="o", color=c, ms=3,
                    label=f"{model} threshold {thr:g}" if model == "jtvm" or thr == 0.02
                    else None)
            bad = [r for r in rows if r["failed_at"] is not None]
            ax.plot([r["dt"] for r in bad], [max(r["t1_count"], 0.5) for r in bad], "x",
                    color="k", ms=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("dt")
    ax.set_ylabel("T1 count in 200 time units (f = 0.1, N = 108)")
    ax.set_title("vertex: T1s missed (small threshold) or repeated (large); x = invalid mesh",
                 fontsize=8)
    ax.legend(fontsize=6)
    save(fig, path)


if __name__ == "__main__":
    main()
