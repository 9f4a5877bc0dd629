"""Sweep throughput: how to split the cores between runs (``openactive sweep``'s default).

    python benchmarks/sweep.py [--repeats 3]

Times the same grid on a LocalCluster of 2 single-threaded workers (2 runs side by side, 1
thread each) and of 1 worker whose runs use 2 threads, interleaved, median of the repeats; and
one run's throughput on one core per model (the cost estimate of ``openactive sweep
--dry-run``, the model families' ``throughput``). Writes the ``sweep`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive import threads  # noqa: E402
from openactive.sweep import Sweep  # noqa: E402

GRIDS = {
    "4 x pabp N=1024, 2000 steps": ({"model": "pabp", "n_x": 32, "n_y": 32, "f": 0.05,
                                     "steps": 2000, "output_every": 200,
                                     "checkpoint_every": 1000}, [1, 2, 3, 4]),
    "2 x pabp N=16384, 300 steps": ({"model": "pabp", "n_x": 128, "n_y": 128, "f": 0.05,
                                     "steps": 300, "output_every": 100,
                                     "checkpoint_every": 300}, [1, 2]),
}
ANALYSIS = {"what": ["structure", "spectrum", "order"], "figures": False}
MODELS = {
    "abp": {"model": "abp", "n_x": 32, "n_y": 32},
    "pabp": {"model": "pabp", "n_x": 32, "n_y": 32},
    "jtvm": {"model": "jtvm", "n_x": 32, "n_y": 32},
    "spvm": {"model": "spvm", "n_x": 32, "n_y": 32},
    "lattice": {"model": "lattice", "n_x": 32, "n_y": 32},
}


def time_grid(client, scene: dict, seeds: list[int], root: Path) -> float:
    out = Path(tempfile.mkdtemp(dir=root))
    spec = {"scene": scene, "grid": {"seed": seeds}, "analysis": ANALYSIS}
    t0 = time.perf_counter()
    result = Sweep(spec, out, scheduler=client, progress=False).run()
    seconds = time.perf_counter() - t0
    assert result.ok, result.failed
    shutil.rmtree(out)
    return seconds


def run_throughputs(repeats: int, steps: int = 2000) -> dict[str, float]:
    """particle-steps/s of one run per model on one thread (no output, after a warm-up),
    median of ``repeats`` interleaved repeats."""
    threads.configure(1)
    sims = {m: openactive.Simulation(openactive.Scene(**k, threads=1, steps=10 * steps))
            for m, k in MODELS.items()}
    for sim in sims.values():
        sim.run(50)
    rates: dict[str, list[float]] = {m: [] for m in sims}
    for _ in range(repeats):
        for m, sim in sims.items():
            t0 = time.perf_counter()
            sim.run(steps)
            rates[m].append(steps * sim.scene.n / (time.perf_counter() - t0))
    threads.configure(None)
    return {m: statistics.median(r) for m, r in rates.items()}


def main() -> None:
    from distributed import Client, LocalCluster

    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    cores = threads.available()
    load0 = os.getloadavg()[0]
    root = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    configs = {f"{cores} workers x 1 thread": cores, f"1 worker x {cores} threads": 1}
    clusters = {name: LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=logging.ERROR)
                for name, w in configs.items()}
    clients = {name: Client(c) for name, c in clusters.items()}
    times: dict[tuple[str, str], list[float]] = {}
    try:
        for client in clients.values():  # warm-up: imports, JIT, first contexts
            time_grid(client, {**GRIDS[next(iter(GRIDS))][0], "steps": 200}, [1, 2], root)
        for _ in range(args.repeats):
            for grid, (scene, seeds) in GRIDS.items():
                for name, client in clients.items():
                    times.setdefault((grid, name), []).append(
                        time_grid(client, scene, seeds, root))
    finally:
        for c in clients.values():
            c.close()
        for c in clusters.values():
            c.close()
        shutil.rmtree(root, ignore_errors=True)
    rates = run_throughputs(args.repeats)
    load1 = os.getloadavg()[0]

    rows = ["| grid | layout | wall [s] (median) | all repeats [s] | vs first layout |",
            "|---|---|---:|---|---:|"]
    names = list(configs)
    for grid in GRIDS:
        base = statistics.median(times[(grid, names[0])])
        for name in names:
            t = times[(grid, name)]
            med = statistics.median(t)
            rows.append(f"| {grid} | {name} | {med:.2f} | {', '.join(f'{x:.2f}' for x in t)} "
                        f"| {med / base:.2f} |")
    rate_rows = ["| model (N = 1024, 1 thread) | particle-steps/s (median) |", "|---|---:|"]
    rate_rows += [f"| {m} | {r:.3g} |" for m, r in rates.items()]
    text = "\n".join([
        "## Sweeps: runs side by side or threads per run (`benchmarks/sweep.py`)",
        "",
        f"{machine()}; {args.repeats} repeats, interleaved; 1-min load average {load0:.2f} at "
        f"the start and {load1:.2f} at the end (the machine was shared with other jobs, so "
        "absolute times are noisy; compare the layouts within a row group). Each grid runs "
        "with its analysis (structure, spectrum, order) on an already started LocalCluster.",
        "",
        *rows,
        "",
        "Ratio: wall time over that of the first layout (> 1: slower). `openactive sweep` uses "
        "the first layout by default: one single-threaded worker process per core, one thread "
        "per run.",
        "",
        "One run's throughput on one thread, the basis of `openactive sweep --dry-run`'s "
        "estimate (the model families' `throughput`, `openactive.registry`):",
        "",
        *rate_rows,
    ])
    print(text)
    write_section("sweep", text)


if __name__ == "__main__":
    main()
