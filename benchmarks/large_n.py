"""Large N: per-particle throughput of the numba route at N = 16384 and N = 1048576, with and
without the spatial re-ordering of the disks (scene key ``sort_every``), the memory per disk,
the cost of the default output at N = 1e6, and the analysis of one N = 1e6 frame.

For each model (ABP, pABP), start and N, two engines of the same scene
are made, ``sort_every = 0`` (the disks stay in their start's order, as before the sorter) and
``sort_every`` = the default; each is warmed up (kernels loaded, first list build and first
re-sort), then ``--repeats`` timed runs alternate between the two (interleaved: a noisy machine
slows both alike); the figure is the median particle-steps/s. Default threads (every core).
The figure of merit is the ratio rate(1048576) / rate(16384) per model, start and setting,
measured in the same run. Starts: ``lattice``; ``shuffled``, the lattice with the disks
numbered at random, which is the memory order of the ``disordered`` start (random positions
then relaxed) without its relaxation, which takes minutes at N = 16384 and far longer at
N = 1e6 (``--starts disordered`` runs it).

Memory per disk: the bytes of the engine's arrays and of its Verlet list (capacity, not just
the entries in use), and the growth of the process's resident memory while the engine is made
and warmed up (which includes the start's transients: the relaxation of the disordered start).

Output: a ``Simulation`` with a run directory and the scene's default output (frames every
``output_every`` = 100 steps in npz, dcd and gsd) against the bare engine over the same steps,
interleaved; the difference is what the frames cost.

Analysis of one N = 1e6 frame (pABP, lattice start, after the timed steps): S(q) to the
pipeline's default q_max (``analysis.structure_factor``), psi_6 (``analysis.hexatic``) and
C_6(r) to ``--r-max`` (``analysis.correlation``; its cost grows like N r_max^2).

    python benchmarks/large_n.py [--sizes 128 1024] [--steps 1500 150] [--repeats 3]
        [--models abp pabp] [--starts lattice disordered] [--no-output] [--no-analysis]

``--sizes`` are the sides n_x = n_y (N = side^2); ``--steps`` the steps per timed repeat for
each size. Writes the ``large_n`` section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive import analysis  # noqa: E402
from openactive.particles.family import DISKS  # noqa: E402
from openactive.pipeline.run import default_q_max  # noqa: E402

#: the applied f (force_prefactor 1; ``--f``): a crystal, the Verlet list rebuilt every ~100
#: steps (at f = 0.1 pABP flows and the list is rebuilt every ~6 steps)
F = 0.05
SORT_DEFAULT = next(p.default for p in DISKS.keys["pabp"] if p.name == "sort_every")


def rss_bytes() -> int:
    """Resident memory of this process [bytes] (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    return 0


def engine_bytes(engine) -> int:
    """Bytes of the engine's per-disk arrays and of its Verlet list (allocated capacity)."""
    arrays = [v for v in vars(engine).values() if isinstance(v, np.ndarray)]
    arrays += [v for v in vars(engine.neighbour_list).values() if isinstance(v, np.ndarray)]
    return sum(a.nbytes for a in arrays)


def scene(model: str, side: int, start: str, sort_every: int, **keys) -> openactive.Scene:
    base = dict(model=model, n_x=side, n_y=side, f=F, dt=0.1, seed=1, route="numba",
                initial="lattice" if start == "shuffled" else start, sort_every=sort_every,
                output_every=10**9, checkpoint_every=10**9)
    return openactive.Scene(**{**base, **keys})


def simulation(model: str, side: int, start: str, sort_every: int) -> openactive.Simulation:
    """The run of one setting; ``shuffled``: the lattice start with the disks numbered at
    random (the memory order of a disordered start, without its relaxation)."""
    sim = openactive.Simulation(scene(model, side, start, sort_every))
    if start == "shuffled":
        perm = np.random.default_rng(7).permutation(side * side)
        sim.engine.set_state(positions=sim.engine.positions()[perm],
                             angles=sim.engine.angles()[perm])
    return sim


def throughput(model: str, side: int, start: str, steps: int, repeats: int,
               sort_on: int) -> dict:
    """Median particle-steps/s, unsorted and sorted, interleaved; memory of the sorted one."""
    sims, made = {}, {}
    for sort_every in (0, sort_on):
        gc.collect()
        before = rss_bytes()
        t0 = time.perf_counter()
        sim = simulation(model, side, start, sort_every)
        sim.engine.run(max(20, steps // 10))  # warm up: first build and re-sort
        made[sort_every] = (time.perf_counter() - t0, rss_bytes() - before)
        sims[sort_every] = sim
    n = side * side
    rates: dict[int, list[float]] = {0: [], sort_on: []}
    for _ in range(repeats):
        for sort_every, sim in sims.items():
            t0 = time.perf_counter()
            sim.engine.run(steps)
            rates[sort_every].append(n * steps / (time.perf_counter() - t0))
    eng = sims[sort_on].engine
    same = bool(np.array_equal(sims[0].engine.positions(), eng.positions())
                and np.array_equal(sims[0].engine.angles(), eng.angles()))
    out = {"n": n, "rate": {k: statistics.median(v) for k, v in rates.items()},
           "bytes": engine_bytes(eng) / n, "bytes_unsorted": engine_bytes(sims[0].engine) / n,
           "rss": made[sort_on][1] / n, "make_s": made[sort_on][0],
           "builds": eng.neighbour_list.builds, "sorts": eng.sorts,
           "steps": eng.step_count, "identical": same}
    out["engine"] = eng if n > 100000 and model == "pabp" and start == "lattice" else None
    return out


def output_cost(model: str, side: int, steps: int, repeats: int) -> dict:
    """Wall time of a Simulation with the default output against the bare engine."""
    with tempfile.TemporaryDirectory() as tmp:
        keys = dict(model=model, n_x=side, n_y=side, f=F, dt=0.1, seed=1, route="numba")
        bare = openactive.Simulation(openactive.Scene(**keys, output_every=10**9,
                                                      checkpoint_every=10**9))
        full = openactive.Simulation(openactive.Scene(**keys, steps=10**9),
                                     output=Path(tmp) / "run")
        every = full.scene.output_every
        bare.engine.run(20)
        full.run(every)  # warm up: the writers opened, the first frames written
        times: dict[str, list[float]] = {"bare": [], "output": []}
        for _ in range(repeats):
            t0 = time.perf_counter()
            bare.engine.run(steps)
            times["bare"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            full.run(steps)
            times["output"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        full.checkpoint(Path(tmp) / "checkpoint.npz")
        checkpoint_s = time.perf_counter() - t0
        full.close()
        frames = steps // every
    med = {k: statistics.median(v) for k, v in times.items()}
    return {"every": every, "steps": steps, "frames": frames, **med,
            "checkpoint_s": checkpoint_s, "checkpoint_every": full.scene.checkpoint_every,
            "per_frame": (med["output"] - med["bare"]) / max(frames, 1),
            "formats": ", ".join(full.scene.formats)}


def analysis_times(engine, r_max: float) -> dict:
    """Seconds of S(q), psi_6 and C_6(r) on the engine's current frame."""
    pos, box = engine.positions(), engine.box
    side = int(round(np.sqrt(engine.n)))
    q_max = default_q_max(box, side)
    out = {}
    t0 = time.perf_counter()
    q, _ = analysis.structure_factor(pos, box, q_max)
    out["S(q)"] = (time.perf_counter() - t0, f"q_max = {q_max:.2f}, {len(q)} wavevectors")
    t0 = time.perf_counter()
    psi, _ = analysis.hexatic(pos, box)
    out["psi_6"] = (time.perf_counter() - t0, "Voronoi neighbours")
    t0 = time.perf_counter()
    analysis.correlation(pos, box, psi, r_max, 0.1)
    out["C_6(r)"] = (time.perf_counter() - t0, f"r_max = {r_max:g}, dr = 0.1")
    return out


def main() -> None:
    global F
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs=2, default=[128, 1024])
    ap.add_argument("--sort-every", type=int, default=SORT_DEFAULT)
    ap.add_argument("--f", type=float, default=F)
    ap.add_argument("--steps", type=int, nargs=2, default=[1500, 150])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--models", nargs="+", default=["abp", "pabp"])
    ap.add_argument("--starts", nargs="+", default=["lattice", "shuffled"],
                    choices=["lattice", "shuffled", "disordered"])
    ap.add_argument("--r-max", type=float, default=10.0)
    ap.add_argument("--no-output", action="store_true")
    ap.add_argument("--no-analysis", action="store_true")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    F = args.f
    small, large = args.sizes
    results, big_engine = {}, None
    for model in args.models:
        for start in args.starts:
            for side, steps in zip(args.sizes, args.steps, strict=True):
                r = throughput(model, side, start, steps, args.repeats, args.sort_every)
                big_engine = r.pop("engine") or big_engine
                results[model, start, side] = r
                print(model, start, side * side, {k: f"{v:.3g}" for k, v in r["rate"].items()},
                      f"{r['bytes']:.0f} B/disk, rss {r['rss']:.0f} B/disk, "
                      f"made in {r['make_s']:.1f} s, {r['builds']} builds, {r['sorts']} sorts, "
                      f"identical {r['identical']}", flush=True)
    ana = None
    if big_engine is not None and not args.no_analysis:
        ana = analysis_times(big_engine, args.r_max)
        print(ana, flush=True)
    big_engine = None
    out = None
    if not args.no_output:
        out = output_cost("pabp", large, 200, args.repeats)
        print(out, flush=True)

    n_small, n_large = small * small, large * large
    default = " (the default)" if args.sort_every == SORT_DEFAULT else ""
    lines = [
        "## Large N: re-ordering in space (`benchmarks/large_n.py`)", "",
        f"Machine: {machine()}; loaded (other jobs shared the cores: read the ratios, "
        "measured in one run, not the absolute rates). Numba route, default threads, Euler, "
        f"f = {F:g}, dt = 0.1; medians of {args.repeats} interleaved repeats of "
        f"{args.steps[0]} steps (N = {n_small}) and {args.steps[1]} steps (N = {n_large}) "
        f"after a warm-up. `sort_every = 0`: the disks stay in their start's order; "
        f"`sort_every = {args.sort_every}`{default}: stored in the order of the Verlet "
        "list's cells, re-sorted at list builds. Both give bit-identical trajectories "
        "(checked here: `same`).", "",
        "| model | start | N | sort_every = 0 [particle-steps/s] | sorted | sorted / unsorted "
        "| builds, sorts | bytes/disk (arrays + list) | RSS growth/disk | same |",
        "|---|---|---|---|---|---|---|---|---|---|"]
    for (model, start, _side), r in results.items():
        rate = r["rate"]
        lines.append(
            f"| {model} | {start} | {r['n']} | {rate[0]:.3g} | {rate[args.sort_every]:.3g} | "
            f"{rate[args.sort_every] / rate[0]:.2f} | {r['builds']}, {r['sorts']} in "
            f"{r['steps']} steps | {r['bytes']:.0f} (unsorted {r['bytes_unsorted']:.0f}) | "
            f"{r['rss']:.0f} | {r['identical']} |")
    lines += ["", f"Per-particle throughput at N = {n_large} over N = {n_small} (target >= 0.8):",
              "", "| model | start | sort_every = 0 | sorted |", "|---|---|---|---|"]
    for model in args.models:
        for start in args.starts:
            a, b = results[model, start, small], results[model, start, large]
            lines.append(f"| {model} | {start} | {b['rate'][0] / a['rate'][0]:.2f} | "
                         f"{b['rate'][args.sort_every] / a['rate'][args.sort_every]:.2f} |")
    if out is not None:
        frac = (out["output"] - out["bare"]) / out["output"]
        lines += ["", f"Output at N = {n_large} (pABP, frames every {out['every']} steps in "
                  f"{out['formats']}): {out['steps']} steps take {out['output']:.2f} s with the "
                  f"run directory against {out['bare']:.2f} s bare, {out['per_frame']:.2f} s per "
                  f"frame, {100 * frac:.0f} % of the run. One checkpoint "
                  f"(`Simulation.checkpoint`) takes {out['checkpoint_s']:.2f} s, every "
                  f"{out['checkpoint_every']} steps by default."]
    if ana is not None:
        lines += ["", f"Analysis of one N = {n_large} frame (pABP, lattice start):", "",
                  "| measurement | seconds | |", "|---|---|---|"]
        lines += [f"| {k} | {t:.2f} | {what} |" for k, (t, what) in ana.items()]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section("large_n", text)


if __name__ == "__main__":
    main()
