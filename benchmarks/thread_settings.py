"""Thread settings on free and on contended cores: what a user meets on a shared machine.

Each configuration runs in its own interpreter (the wait policy and Numba's threading layer
are fixed when the first parallel region starts): pABP at N = 16384 on the numba route (the CPU
default), Euler, steps timed after a warm-up, particle-steps/s. Two conditions, interleaved:
free cores, and as many other busy processes as cores (started and stopped here). Medians of
``--repeats`` repeats.

    python benchmarks/thread_settings.py [--side 128] [--steps 1500] [--repeats 3]

Writes the ``threading`` section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

#: name -> (environment additions, scene threads: None = unset, "cores" = every core); the
#: library default is what a user gets with nothing set. The others are the alternatives the
#: choice was made among, among them every core with GNU OpenMP's spinning wait.
CONFIGS: dict[str, tuple[dict[str, str], int | str | None]] = {
    "library default (adaptive wait policy)": ({}, None),
    "all cores, spinning waits": ({"OPENACTIVE_WAIT_POLICY": "default"}, "cores"),
    "all cores, OMP_WAIT_POLICY=PASSIVE": ({"OMP_WAIT_POLICY": "PASSIVE"}, "cores"),
    "all cores, GOMP_SPINCOUNT=100000": ({"GOMP_SPINCOUNT": "100000"}, "cores"),
    "all cores, workqueue layer": ({"NUMBA_THREADING_LAYER": "workqueue"}, "cores"),
    "one thread": ({}, 1),
}

PROBE = r"""
import json, sys, time
import openactive
side, steps, threads = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
threads = None if threads == "None" else int(threads)
scene = openactive.Scene(model="pabp", n_x=side, n_y=side, f=0.05, force_prefactor=1.0, dt=0.1,
                         seed=1, threads=threads, output_every=10**9, checkpoint_every=10**9)
sim = openactive.Simulation(scene)
sim.engine.run(50)  # warm up: compiled kernels loaded, neighbour list built
t0 = time.perf_counter()
sim.engine.run(steps)
wall = time.perf_counter() - t0
import numba, os
policy = openactive.threads.wait_policy.get("OMP_WAIT_POLICY")
print(json.dumps({"rate": side * side * steps / wall, "layer": numba.threading_layer(),
                  "threads": openactive.threads.current(),
                  "policy": os.environ.get("OMP_WAIT_POLICY") or policy,
                  "spin": os.environ.get("GOMP_SPINCOUNT")}))
"""


def probe(env_extra: dict[str, str], threads: int | str | None, side: int, steps: int) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "NUMBA_THREADING_LAYER",
                        "OPENACTIVE_WAIT_POLICY")}
    env.update(env_extra)
    if threads == "cores":
        threads = len(os.sched_getaffinity(0))
    out = subprocess.run([sys.executable, "-c", PROBE, str(side), str(steps), str(threads)],
                         env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


class Load:
    """``n`` busy processes (pure Python loops), stopped on exit."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.procs: list[subprocess.Popen] = []

    def __enter__(self) -> Load:
        self.procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                      for _ in range(self.n)]
        time.sleep(0.5)
        return self

    def __exit__(self, *exc) -> None:
        for p in self.procs:
            p.kill()
        for p in self.procs:
            p.wait()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--side", type=int, default=128)
    p.add_argument("--steps", type=int, default=1500)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-record", action="store_true")
    args = p.parse_args()
    cores = len(os.sched_getaffinity(0))
    t_start = time.perf_counter()
    for env, threads in CONFIGS.values():  # compile and cache every kernel first
        probe(env, threads, 16, 10)
    rates: dict[tuple[str, str], list[float]] = {}
    info: dict[str, dict] = {}
    threads_seen: dict[tuple[str, str], str] = {}
    order = list(CONFIGS)
    shuffle = random.Random(1)
    for _ in range(args.repeats):
        for condition in ("free", "contended"):
            load = Load(cores if condition == "contended" else 0)
            with load:
                shuffle.shuffle(order)  # no configuration always runs first after a load change
                for name in order:
                    env, threads = CONFIGS[name]
                    r = probe(env, threads, args.side, args.steps)
                    rates.setdefault((name, condition), []).append(r["rate"])
                    info[name] = r
                    threads_seen[(name, condition)] = f"{r['threads']} {r['policy'] or 'default'}"
                    print(f"{condition:9s} {name:36s} {r['rate']:.3e} ({r['threads']} "
                          f"threads, {r['layer']}, "
                          f"policy {r['policy']}, spin {r['spin']})", flush=True)
    med = {key: statistics.median(v) for key, v in rates.items()}
    best_alt = max(med[("one thread", "contended")],
                   med[("all cores, OMP_WAIT_POLICY=PASSIVE", "contended")])
    spinning = "all cores, spinning waits"
    lines = [
        "## Thread settings on free and contended cores (`benchmarks/thread_settings.py`)", "",
        f"{machine()}; pABP, N = {args.side ** 2}, numba route, Euler; each configuration in "
        f"its own interpreter; contended = {cores} other busy processes (as many as cores); "
        f"medians of {args.repeats} repeats, interleaved in a shuffled order; "
        f"{time.perf_counter() - t_start:.0f} s. The first two rows are the same "
        "configuration on free cores: their ratio shows this machine's noise.",
        "", "| configuration | layer | threads and wait policy: free / contended | "
        "free [particle-steps/s] | contended | free / spinning | "
        "contended / best of (one thread, PASSIVE) |",
        "|---|---|---|---:|---:|---:|---:|"]
    for name in CONFIGS:
        r = info[name]
        lines.append(
            f"| {name} | {r['layer']}{', spin ' + r['spin'] if r['spin'] else ''} | "
            f"{threads_seen[(name, 'free')]} / {threads_seen[(name, 'contended')]} | "
            f"{med[(name, 'free')]:.3e} | "
            f"{med[(name, 'contended')]:.3e} | "
            f"{med[(name, 'free')] / med[(spinning, 'free')]:.2f} | "
            f"{med[(name, 'contended')] / best_alt:.2f} |")
    text = "\n".join(lines)
    print(text)
    if not args.no_record:
        write_section("threading", text)


if __name__ == "__main__":
    main()
