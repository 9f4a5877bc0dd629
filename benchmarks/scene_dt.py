"""The disk scenes' time step: does Euler at dt = 0.1 measure what dt = 0.02 does,
through melting, for the quantities the scenes report?

The accuracy chart (``accuracy.py``) bounds the Euler error of <u^2> at O(f^2) (+0.04 % at
dt = 0.1) and ``stability.py`` checks the crystal just below melting; neither covers the melting
region and the liquid, where the scenes' Psi_6, MSD and F_s live. Here each pair of runs (dt_f
= 0.02 and dt_c = m dt_f, m = 5) shares one angle history exactly: the angles do not feel the
positions, and the coarse run's noise for a step is the normalised sum of the fine run's m
draws, (z_1 + ... + z_m) / sqrt(m), so theta_c(k dt_c) = theta_f(k m dt_f). The difference of
a quantity between the two runs of a seed is then the time-step error plus the trajectories'
own decorrelation (in the liquid), and its mean over seeds, with the standard error over
seeds, says how large the error is.

Per run (N = 32 x 32 = 1024 from the lattice, tau = 25, Euler, threads = 1): burn-in t_b, then
frames every 10 time units for t_s; Psi_6 (mean over frames), <u^2> (from the lattice sites,
centre of mass removed), MSD at lag 100 and F_s(k = pi) at lag 10 (at lag 100 the liquid's F_s
is at its noise floor ~ 1/sqrt(N)), over the sampled frames (science §4).

    nice -n 10 python benchmarks/scene_dt.py [--quick]

Writes the ``scene-dt`` section of RESULTS.md and ``benchmarks/scene_dt.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive.analysis.dynamics import msd, self_intermediate_scattering  # noqa: E402
from openactive.analysis.order import global_order, hexatic  # noqa: E402
from openactive.analysis.spectrum import displacements, mean_u2  # noqa: E402

RAW = Path(__file__).with_name("scene_dt.json")
#: the scenes' f (the study's convention: pABP force_prefactor = 0.5) across melting
F_VALUES = {"pabp": (0.10, 0.112, 0.12, 0.15, 0.20), "abp": (0.06, 0.10, 0.14, 0.20)}
PREFACTOR = {"pabp": 0.5, "abp": 1.0}
DT_FINE, M = 0.02, 5
FRAME, LAG, FS_LAG = 10.0, 100.0, 10.0  # time units: frames, MSD lag, F_s lag
QUANTITIES = ("psi6", "u2", "msd", "fs")
#: a row is a crystal when Psi_6 at dt = 0.02 is above this (abp f = 0.08, Psi_6 = 0.94 and
#: <u^2> = 0.39, ten times the crystals', is partly melted)
CRYSTAL_PSI6 = 0.95


class SummedNormals:
    """Stands in for the engine's Generator: each draw is the normalised sum of ``m`` draws of
    ``default_rng(seed_key)``, the noise of ``m`` fine steps as one coarse step."""

    def __init__(self, seed_key: tuple[int, int], m: int) -> None:
        self._rng = np.random.default_rng(seed_key)
        self._m = m

    def standard_normal(self, n: int, out: np.ndarray) -> np.ndarray:
        out[:] = 0.0
        for _ in range(self._m):
            out += self._rng.standard_normal(n)
        out /= math.sqrt(self._m)
        return out


def measure(model: str, f: float, dt: float, seed: int, t_burn: float, t_sample: float) -> dict:
    """One run: Psi_6, <u^2>, MSD(LAG) and F_s(pi, LAG) over the sampled frames."""
    scene = openactive.Scene(model=model, n_x=32, n_y=32, f=f, force_prefactor=PREFACTOR[model],
                             tau=25.0, dt=dt, seed=seed, threads=1, route="numba",
                             output_every=int(round(FRAME / dt)))
    sim = openactive.Simulation(scene)
    m = int(round(dt / DT_FINE))
    if m > 1:  # the fine run's noise, step by step (NumbaDiskEngine draws from (seed, 1))
        sim.engine._rng = SummedNormals((seed, 1), m)
    reference = sim.state().positions
    every = scene.output_every
    sim.run(int(round(t_burn / dt)))
    frames, psi = [], []
    for _ in range(int(round(t_sample / FRAME)) + 1):
        state = sim.state()
        frames.append(state.positions)
        psi.append(global_order(hexatic(state.positions, state.box)[0]))
        sim.run(every)
    traj = np.array(frames)
    lag, fs_lag = (np.array([int(round(t / FRAME))]) for t in (LAG, FS_LAG))
    return {"psi6": float(np.mean(psi)), "u2": mean_u2(displacements(traj, reference)),
            "msd": float(msd(traj, lag)[1][0]),
            "fs": float(self_intermediate_scattering(traj, math.pi, fs_lag)[1][0])}


def compare(model: str, f: float, seeds: int, t_burn: float, t_sample: float) -> dict:
    """Paired runs at DT_FINE and M x DT_FINE: means and the paired difference per quantity."""
    runs = {dt: [measure(model, f, dt, s, t_burn, t_sample) for s in range(1, seeds + 1)]
            for dt in (DT_FINE, M * DT_FINE)}
    row: dict = {"model": model, "f": f, "seeds": seeds}
    for q in QUANTITIES:
        fine = np.array([r[q] for r in runs[DT_FINE]])
        coarse = np.array([r[q] for r in runs[M * DT_FINE]])
        d = coarse - fine
        row[q] = {"fine": float(fine.mean()), "coarse": float(coarse.mean()),
                  "diff": float(d.mean()), "diff_err": float(d.std(ddof=1) / math.sqrt(seeds)),
                  "spread": float(fine.std(ddof=1))}
    return row


def report(data: dict) -> None:
    lines = [
        "## Disk scenes: Euler dt = 0.1 against dt = 0.02 through melting "
        "(`benchmarks/scene_dt.py`)", "",
        f"{data['machine']}; shared machine, threads = 1; {data['wall_s'] / 60:.1f} min. "
        f"N = 1024 from the lattice, tau = 25, f in the study's convention (pABP "
        f"force_prefactor = 0.5); burn-in {data['t_burn']:g}, then frames every {FRAME:g} for "
        f"{data['t_sample']:g}; each seed a pair of runs sharing one angle "
        "history exactly (the coarse step's noise is the normalised sum of the fine steps'). "
        "Each cell: mean at dt = 0.02 | paired difference (dt = 0.1 minus dt = 0.02) "
        "+- its standard error over seeds.", "",
        "| model | f | seeds | Psi_6 | <u^2> | MSD(100) | F_s(pi, 10) |",
        "|---|---:|---:|---|---|---|---|"]
    for r in sorted(data["rows"], key=lambda r: (list(F_VALUES).index(r["model"]), r["f"])):
        cells = [f"{r[q]['fine']:.4g} \\| {r[q]['diff']:+.2g} +- {r[q]['diff_err']:.1g}"
                 for q in QUANTITIES]
        lines.append(f"| {r['model']} | {r['f']:g} | {r['seeds']} | " + " | ".join(cells) + " |")
    crystal = [r for r in data["rows"] if r["psi6"]["fine"] > CRYSTAL_PSI6]
    melted = [r for r in data["rows"] if r["psi6"]["fine"] <= CRYSTAL_PSI6]
    rel = max(abs(r[q]["diff"] / r[q]["fine"]) for r in crystal for q in QUANTITIES)
    u2 = max(r["u2"]["diff"] / r["u2"]["fine"] for r in crystal)
    z = [abs(r[q]["diff"]) / r[q]["diff_err"] for r in melted for q in QUANTITIES]
    lines += ["", f"In the crystals (Psi_6 > {CRYSTAL_PSI6}: {len(crystal)} rows) a pair stays "
              "together, so even a tiny bias is resolved: the largest |difference| / value "
              f"is {100 * rel:.2f} %, and <u^2> is at most {100 * u2:+.2f} % high: Euler's O(dt) "
              "bias (at O(f^2) `accuracy.py` predicts +0.04 % for dt = 0.1; these crystals are "
              "near melting, so nonlinear), the same as a shift of f by "
              f"{50 * u2:.2f} % (<u^2> ~ f^2): far below the scenes' f grid (2 % steps at "
              f"melting). At and above melting ({len(melted)} rows) the pairs decorrelate; "
              f"the largest |difference| / its error is {max(z):.1f} over {len(z)} cells "
              f"({sum(v > 2 for v in z)} above 2, {sum(v > 3 for v in z)} above 3)" +
              (": no time-step effect at the seeds' error." if max(z) < 3 else
               ": a difference beyond 3 errors, see the table.")]
    text = "\n".join(lines)
    print(text)
    write_section("scene-dt", text)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="2 seeds, short runs, two f per model")
    p.add_argument("--report", action="store_true", help="only rewrite from scene_dt.json")
    p.add_argument("--points", nargs="*", metavar="MODEL:F",
                   help="run only these points (e.g. pabp:0.12) and replace their rows in "
                        "scene_dt.json")
    p.add_argument("--seeds", type=int, default=None, help="seeds per point (default 6)")
    args = p.parse_args()
    if args.report:
        report(json.loads(RAW.read_text()))
        return
    seeds, t_burn, t_sample = (2, 100.0, 200.0) if args.quick else (6, 500.0, 1000.0)
    seeds = args.seeds or seeds
    if seeds < 2:
        p.error(f"--seeds must be >= 2 (the error is over seeds), got {seeds}")
    points = [(model, f) for model, fs in F_VALUES.items()
              for f in (fs[::2] if args.quick else fs)]
    if args.points:
        try:
            points = [(m, float(f)) for m, f in (pt.split(":") for pt in args.points)]
        except ValueError:
            p.error(f"--points takes MODEL:F, for example pabp:0.12, got {args.points}")
        if any(m not in F_VALUES for m, _ in points):
            p.error(f"--points: MODEL must be one of {sorted(F_VALUES)}")
        if not RAW.exists():
            p.error(f"--points merges into {RAW.name}: run the whole table first")
    t0 = time.perf_counter()
    rows = []
    for model, f in points:
        rows.append(compare(model, f, seeds, t_burn, t_sample))
        r = rows[-1]
        print(f"{model} f={f}: " + ", ".join(
            f"{q} {r[q]['fine']:.4g} d {r[q]['diff']:+.2g}+-{r[q]['diff_err']:.1g}"
            for q in QUANTITIES), flush=True)
    if args.points:
        data = json.loads(RAW.read_text())
        new = {(r["model"], r["f"]): r for r in rows}
        data["rows"] = [new.pop((r["model"], r["f"]), r) for r in data["rows"]] + \
            list(new.values())
        data["wall_s"] += time.perf_counter() - t0
    else:
        data = {"machine": machine(), "quick": args.quick, "seeds": seeds, "t_burn": t_burn,
                "t_sample": t_sample, "rows": rows, "wall_s": time.perf_counter() - t0}
    RAW.write_text(json.dumps(data, indent=1))
    report(data)


if __name__ == "__main__":
    main()
