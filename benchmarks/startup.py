"""Cold and warm start: what a user waits for before and around the stepping.

    python benchmarks/startup.py [--repeats 3] [--no-write]

Each measurement is a fresh process, as a user meets it, timed from outside (wall seconds):

- ``openactive run`` of a small scene per model (16 x 16 disks or sites, 12 x 12 cells; 500
  steps; the closing summary off), first with an empty Numba cache (``NUMBA_CACHE_DIR`` set to a
  new directory: every kernel compiles) and then again with the cache it filled;
- ``openactive analyze`` (the default measurements and figures) of an N = 1024, 11-frame pABP
  run, cold and warm, and with figures off (``--what structure spectrum order``);
- ``python -c "import openactive.pipeline"`` (import cost);
- one sweep of 3 points of 16 x 16 pABP x 4000 steps on one worker: its wall time per point
  (the cluster's start and the closing tables included) and each point's time in its worker
  beyond the stepping loop (engine build, writes, analysis and figures).

Medians of ``--repeats`` warm repeats (one cold start each: a cold start is a one-off). The
numbers calibrate the sweep's ``--dry-run`` estimate (``openactive.sweep.estimate``). Writes
the ``startup`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import machine, write_section  # noqa: E402

SCENES = {
    "pabp": "model = 'pabp'\nn_x = 16\nn_y = 16\nsteps = 500\n",
    "abp": "model = 'abp'\nn_x = 16\nn_y = 16\nsteps = 500\n",
    "jtvm": "model = 'jtvm'\nn_x = 12\nn_y = 12\nf = 0.02\nsteps = 500\n",
    "spvm": "model = 'spvm'\nn_x = 12\nn_y = 12\nf = 0.02\nsteps = 500\n",
    "lattice": "model = 'lattice'\nn_x = 16\nn_y = 16\nsteps = 500\n",
}
ANALYSIS_SCENE = ("model = 'pabp'\nn_x = 32\nn_y = 32\nsteps = 1000\noutput_every = 100\n"
                  "checkpoint_every = 1000\nformats = ['npz']\n")
SWEEP = """
[scene]
model = "pabp"
n_x = 16
n_y = 16
steps = 4000
[grid]
seed = [1, 2, 3]
"""
BIN = Path(sys.executable).parent


def wall(cmd: list[str], env: dict[str, str]) -> float:
    """Wall seconds of one subprocess (it must succeed)."""
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr[-2000:]}")
    return seconds


def measure(repeats: int, root: Path) -> dict[str, dict[str, float]]:
    cache = root / "numba-cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    openactive = str(BIN / "openactive")
    out: dict[str, dict[str, float]] = {}

    def run(model: str, tag: str) -> float:
        scene = root / f"{model}.toml"
        scene.write_text(SCENES[model])
        return wall([openactive, "run", str(scene), "-o", str(root / f"{model}-{tag}"), "-q",
                     "--no-snapshot"], env)

    for model in SCENES:
        cold = run(model, "cold")
        warm = statistics.median(run(model, f"warm{k}") for k in range(repeats))
        out[f"run {model}"] = {"cold": cold, "warm": warm}
        print(f"run {model:8s} cold {cold:6.1f} s  warm {warm:6.1f} s", flush=True)

    scene = root / "analysis.toml"
    scene.write_text(ANALYSIS_SCENE)
    run_dir = root / "analysis-run"
    wall([openactive, "run", str(scene), "-o", str(run_dir), "-q", "--no-snapshot"], env)
    fresh = root / "numba-cache-analysis"
    cold_env = {**os.environ, "NUMBA_CACHE_DIR": str(fresh)}
    cold = wall([openactive, "analyze", str(run_dir), "-q"], cold_env)
    warm = statistics.median(wall([openactive, "analyze", str(run_dir), "-q"], cold_env)
                             for _ in range(repeats))
    bare = statistics.median(
        wall([openactive, "analyze", str(run_dir), "-q", "--what", "structure", "spectrum",
              "order"], cold_env) for _ in range(repeats))
    out["analyze N=1024, 11 frames"] = {"cold": cold, "warm": warm}
    out["analyze, structure spectrum order only"] = {"warm": bare}
    print(f"analyze cold {cold:.1f} s warm {warm:.1f} s, without the last three {bare:.1f} s",
          flush=True)

    imports = statistics.median(wall([sys.executable, "-c", "import openactive.pipeline"], env)
                                for _ in range(repeats))
    out["import openactive.pipeline"] = {"warm": imports}

    sweep_file = root / "sweep.toml"
    sweep_file.write_text(SWEEP)
    per_point, overhead = [], []
    for k in range(repeats):
        seconds = wall([openactive, "sweep", str(sweep_file), "-o", str(root / f"sweep{k}"),
                        "--workers", "1", "-q"], env)
        per_point.append(seconds / 3)
        overhead += point_overheads(root / f"sweep{k}")
    out["sweep point, 16 x 16 pabp x 4000 steps"] = {"warm": statistics.median(per_point)}
    out["sweep point beyond its stepping (in its worker)"] = {"warm": statistics.median(overhead)}
    print(f"sweep: {statistics.median(per_point):.1f} s per point, of which "
          f"{statistics.median(overhead):.1f} s beyond the stepping", flush=True)
    return out


def point_overheads(sweep_dir: Path) -> list[float]:
    """Per point of a finished sweep, its seconds in the worker (``results.csv``) less its
    stepping loop (``wall_time_s`` of the run's metadata): engine build, the run directory's
    writes, the analysis and its figures."""
    import csv
    import json

    with open(sweep_dir / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [float(row["seconds"])
            - json.loads((sweep_dir / row["name"] / "metadata.json").read_text())["wall_time_s"]
            for row in rows]


def table(results: dict[str, dict[str, float]]) -> str:
    lines = ["| what (a fresh process each) | cold [s] | warm [s] |", "|---|---|---|"]
    for what, t in results.items():
        cold = f"{t['cold']:.1f}" if "cold" in t else "-"
        lines.append(f"| {what} | {cold} | {t['warm']:.1f} |")
    return "\n".join(lines)


def reading(results: dict[str, dict[str, float]]) -> str:
    """What the table says, in the numbers of this run."""
    def extra(key: str) -> float:
        return results[key]["cold"] - results[key]["warm"]

    analysis = "analyze N=1024, 11 frames"
    return (f"A cold cache costs {extra('run jtvm'):.0f} s for the vertex kernels (the first "
            f"tissue run), {extra('run pabp'):.0f} s for the disks' and "
            f"{extra(analysis):.0f} s for the analysis' (once per process that has not "
            "compiled them: a sweep's workers each pay it once); these are the families' "
            "`compile_s` and `ANALYSIS_COMPILE_S` of `openactive.sweep.estimate`, which prices "
            "`--dry-run`. Warm, a small run is ~2 s of process start, imports and engine "
            "build, and the analysis is mostly its figures.")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-write", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        results = measure(args.repeats, Path(tmp))
    text = table(results)
    print(text)
    if not args.no_write:
        write_section("startup", f"## Cold and warm start (`benchmarks/startup.py`)\n\n"
                      f"{machine()}; wall seconds of a fresh process, medians of "
                      f"{args.repeats} warm repeats, one cold start (an empty Numba cache).\n\n"
                      f"{text}\n\n{reading(results)}\n")


if __name__ == "__main__":
    main()
