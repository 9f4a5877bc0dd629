"""The Python half of ``benchmarks/gpu_check.sh``: on one OpenMM platform (CUDA on a GPU machine;
OpenCL on any OpenCL device, a GPU or PoCL on the CPU; ``--platform CPU --quick`` is the dry run
that a CPU-only machine can execute),

1. **precision checks** of the kernel route in each precision (single, mixed, double): the
   interaction and active forces of a shaken 10 x 10 crystal against the direct O(N^2) pair sum
   (``tests/particles/disk_reference.py``) and one Euler step against r + dt (F + lambda)/zeta;
2. **<u^2> check**: pABP at f = 0.01 (Euler, dt = 0.1, tau = 25, mixed precision) against the
   fit-free ``theory.disk_u2`` corrected by the exact O(f^2) time-step error
   (``stability.discrete_u2``), from independent replicas (standard error over them);
3. **throughput** of pABP and ABP (kernel route) at N = 16384, 65536, 262144, 1048576 against
   OpenMM's own ``BrownianIntegrator`` (T = 0, same repulsion, platform default precision) on
   the same device and against the CPU numba route (the CPU default; all cores of the
   same machine), medians of
   interleaved repeats.

Writes ``OUT/gpu_check.md`` and ``OUT/gpu_check.json``; ``--record OUT/gpu_check.json`` copies
the table into the ``gpu`` section of ``benchmarks/RESULTS.md`` (run that here, afterwards).
``--checks-only`` runs 1 and 2 and exits non-zero if one fails: CI runs it on OpenCL (PoCL)
with ``--quick``.

    python benchmarks/gpu_throughput.py --platform CUDA --out "$OUT"
    python benchmarks/gpu_throughput.py --platform OpenCL --quick --checks-only --out /tmp/ocl
    python benchmarks/gpu_throughput.py --platform CPU --quick --out /tmp/gpu-dry
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import openmm

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests" / "particles"))
from _results import machine, write_section  # noqa: E402
from disk_reference import direct_forces  # noqa: E402
from particles import baseline_context  # noqa: E402

import openactive  # noqa: E402
from openactive import stability, theory  # noqa: E402

SIZES = (16384, 65536, 262144, 1048576)
PRECISIONS = ("single", "mixed", "double")
#: relative tolerances of the checks: forces (relative L2 norm) and one step (max error
#: relative to dt max|F + lambda| / zeta). float32 positions of size ~20 round at ~1e-6, which
#: is 1e-4 of a step of 0.01; float32 forces are good to ~1e-6; the z-route adds 6e-7 at
#: eps = 1e-3 (docs/stability.md).
FORCE_TOL = {"single": 1e-5, "mixed": 1e-5, "double": 1e-5, None: 1e-5}
STEP_TOL = {"single": 1e-3, "mixed": 1e-5, "double": 1e-5, None: 1e-3}


def available(platform: str) -> bool:
    names = {openmm.Platform.getPlatform(i).getName()
             for i in range(openmm.Platform.getNumPlatforms())}
    return platform in names


def _scene(model: str, side: int, platform: str, precision: str | None, **kw):
    kw.setdefault("f", 0.3)
    kw.setdefault("dt", 0.01)
    big = kw.pop("every", 10**6)
    route = kw.pop("route", "kernel")
    return openactive.Scene(model=model, n_x=side, n_y=side, platform=platform,
                            precision=precision, route=route, output_every=big,
                            checkpoint_every=big, **kw)


def precision_checks(platform: str, precisions: tuple) -> list[dict]:
    rows = []
    for precision in precisions:
        for model in ("abp", "pabp"):
            sim = openactive.Simulation(_scene(model, 10, platform, precision, seed=3))
            rng = np.random.default_rng(3)
            pos = sim.state().positions + rng.normal(0.0, 0.3, (sim.scene.n, 2))
            theta = rng.uniform(0.0, 2 * np.pi, sim.scene.n)
            sim.set_positions(pos)
            sim.set_angles(theta)
            F_ref, A_ref = direct_forces(pos, theta, sim.state().box, model, 0.3)
            err_F = float(np.linalg.norm(sim.interaction_forces() - F_ref) /
                          np.linalg.norm(F_ref))
            err_A = float(np.linalg.norm(sim.active_forces() - A_ref) / np.linalg.norm(A_ref))
            sim.run(1)
            G = F_ref + A_ref
            expected = pos + sim.scene.dt * G / sim.scene.zeta
            err_step = float(np.abs(sim.state().positions - expected).max()
                             / (sim.scene.dt * np.abs(G).max() / sim.scene.zeta))
            ok = (err_F <= FORCE_TOL[precision] and err_A <= FORCE_TOL[precision]
                  and err_step <= STEP_TOL[precision])
            rows.append({"precision": precision or "default", "model": model,
                         "force_error": err_F, "active_error": err_A, "step_error": err_step,
                         "ok": bool(ok)})
            print(f"check {platform} {precision} {model}: forces {err_F:.1e}, active "
                  f"{err_A:.1e}, one step {err_step:.1e} -> {'ok' if ok else 'FAILED'}",
                  flush=True)
    return rows


def u2_check(platform: str, precision: str | None, quick: bool) -> dict:
    side, R, T = (16, 2, 300.0) if quick else (64, 4, 2000.0)
    f, tau, dt = 0.01, 25.0, 0.1
    resp = theory.DiskLinearResponse(side, side, f, tau, "pabp")
    predicted = stability.discrete_u2(resp, dt, "euler")
    values = []
    for seed in range(1, R + 1):
        sim = openactive.Simulation(_scene("pabp", side, platform, precision, f=f, tau=tau,
                                           dt=dt, seed=seed, every=10))
        ref = sim.state().positions
        sim.run(1000)
        acc = []
        for _ in range(int(T)):
            sim.run(10)
            u = sim.state().positions - ref
            u -= u.mean(axis=0)
            acc.append(np.mean(np.sum(u * u, axis=1)))
        values.append(np.mean(acc) / predicted)
    values = np.asarray(values)
    ratio, sigma = float(values.mean()), float(values.std(ddof=1) / math.sqrt(R))
    ok = abs(ratio - 1) < 4 * sigma + 0.005
    print(f"<u^2> check {platform} {precision}: measured / predicted = {ratio:.4f} +- "
          f"{sigma:.4f} -> {'ok' if ok else 'FAILED'}", flush=True)
    return {"N": side * side, "precision": precision or "default", "ratio": ratio,
            "sigma": sigma, "predicted": predicted, "exact_dt0": resp.u2, "ok": bool(ok)}


def _rate(step, n: int, min_time: float, repeats: int) -> list[float]:
    """Particle-steps/s of ``repeats`` timings, each of k steps with k doubled until one
    timing lasts ``min_time`` seconds."""
    k = 1
    while True:
        t0 = time.perf_counter()
        step(k)
        if time.perf_counter() - t0 >= min_time or k >= 1 << 16:
            break
        k *= 2
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        step(k)
        out.append(n * k / (time.perf_counter() - t0))
    return out


def throughput(platform: str, sizes: tuple, precisions: tuple, min_time: float,
               repeats: int) -> list[dict]:
    rows = []
    for n in sizes:
        side = int(round(math.sqrt(n)))
        for model in ("pabp", "abp"):
            row = {"N": side * side, "model": model}
            f = 0.05 if model == "pabp" else 0.1
            cpu = openactive.Simulation(_scene(model, side, "CPU", None, f=f, route="numba",
                                               seed=1))
            rates = {}
            sims = {p: openactive.Simulation(_scene(model, side, platform, p, f=f, seed=1))
                    for p in precisions}
            base_ctx, base = baseline_context(next(iter(sims.values())), 0, platform) \
                if platform != "CPU" else baseline_context(cpu, 2, "CPU")
            steppers = {f"ours {p or 'default'}": s.engine.run for p, s in sims.items()}
            steppers["OpenMM BrownianIntegrator"] = base.step
            steppers["CPU numba"] = cpu.engine.run
            for step in steppers.values():  # warm up (JIT, kernels, neighbour lists)
                step(2)
            samples = {name: [] for name in steppers}
            for _ in range(repeats):  # interleaved
                for name, step in steppers.items():
                    samples[name] += _rate(step, side * side, min_time, 1)
            for name, vals in samples.items():
                rates[name] = statistics.median(vals)
            row["rates"] = rates
            rows.append(row)
            print(f"N={side * side} {model}: " + ", ".join(
                f"{k} {v:.3e}" for k, v in rates.items()) + " particle-steps/s", flush=True)
            del sims, cpu, base_ctx, base, steppers
    return rows


def markdown(data: dict) -> str:
    lines = [f"## GPU check (`benchmarks/gpu_check.sh`): {data['platform']}", "",
             f"{data['machine']}; device: {data.get('device', '?')}; openactive kernel route; "
             f"OpenMM {openmm.__version__}; {data['wall_s']:.0f} s"
             + (" (dry run: --quick sizes, not results)" if data["quick"] else "") + ".", "",
             "Kernel-route checks against the direct pair sum (relative errors):", "",
             "| precision | model | forces | active forces | one Euler step | ok |",
             "|---|---|---:|---:|---:|---|"]
    for r in data["checks"]:
        lines.append(f"| {r['precision']} | {r['model']} | {r['force_error']:.1e} | "
                     f"{r['active_error']:.1e} | {r['step_error']:.1e} | "
                     f"{'yes' if r['ok'] else 'NO'} |")
    u = data["u2"]
    lines += ["", f"pABP <u^2> (N = {u['N']}, f = 0.01, Euler dt = 0.1, {u['precision']} "
              f"precision): measured / predicted = {u['ratio']:.4f} +- {u['sigma']:.4f} "
              f"(predicted = `theory.disk_u2` x the exact O(f^2) dt error = "
              f"{u['predicted']:.4e}) -> {'ok' if u['ok'] else 'FAILED'}.", "",
              "Throughput [particle-steps/s], median of interleaved repeats; ratios against "
              "OpenMM's BrownianIntegrator on the same device and against the CPU numba "
              "route (all cores):", ""]
    names = list(data["throughput"][0]["rates"]) if data["throughput"] else []
    ours = [n for n in names if n.startswith("ours")]
    lines += ["| N | model | " + " | ".join(names) + " | " +
              " | ".join(f"{o} / Brownian | {o} / CPU numba" for o in ours) + " |",
              "|---:|---|" + "---:|" * (len(names) + 2 * len(ours))]
    for r in data["throughput"]:
        rt = r["rates"]
        lines.append(f"| {r['N']} | {r['model']} | " + " | ".join(f"{rt[n]:.3e}" for n in names)
                     + " | " + " | ".join(
                         f"{rt[o] / rt['OpenMM BrownianIntegrator']:.2f} | "
                         f"{rt[o] / rt['CPU numba']:.1f}" for o in ours) + " |")
    lines += ["", "Targets: pABP at N = 262144 and 1048576 >= 0.5x OpenMM's own "
              "BrownianIntegrator on the same GPU and >= 3e8 particle-steps/s (where "
              "HOOMD-blue's published 2D-comparable pair benchmarks on one A100 lie)."]
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--platform", default="CUDA")
    p.add_argument("--quick", action="store_true", help="dry-run sizes (minutes on a CPU)")
    p.add_argument("--out", default="gpu-check-out")
    p.add_argument("--device", default="", help="a line naming the device (nvidia-smi)")
    p.add_argument("--record", help="write this gpu_check.json into RESULTS.md and exit")
    p.add_argument("--checks-only", action="store_true",
                   help="only the force, step and <u^2> checks (no throughput); exit 1 if one "
                        "fails")
    args = p.parse_args()
    if args.record:
        data = json.loads(Path(args.record).read_text())
        # a GPU's table is the "gpu" section; OpenCL (a GPU or PoCL on the CPU) has its own
        name = "gpu" if data["platform"] in ("CUDA", "HIP") else f"gpu-{data['platform'].lower()}"
        write_section(name, markdown(data))
        return
    if not available(args.platform):
        sys.exit(f"OpenMM platform {args.platform} is not available here (README, GPUs: the "
                 "cuda or hip extra, or an OpenCL driver)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    gpu = args.platform in ("CUDA", "OpenCL", "HIP")
    precisions = PRECISIONS if gpu else (None,)
    data = {"platform": args.platform, "quick": args.quick, "machine": machine(),
            "device": args.device}
    data["checks"] = precision_checks(args.platform, precisions)
    data["u2"] = u2_check(args.platform, "mixed" if gpu else None, args.quick)
    failed = [r for r in data["checks"] if not r["ok"]] + ([] if data["u2"]["ok"] else ["u2"])
    if args.checks_only:
        print(f"kernel-route checks on {args.platform}: {len(data['checks']) + 1 - len(failed)} "
              f"passed, {len(failed)} failed ({time.perf_counter() - t0:.0f} s)")
        sys.exit(1 if failed else 0)
    sizes = (1024, 4096) if args.quick else SIZES
    data["throughput"] = throughput(args.platform, sizes,
                                    ("single", "mixed") if gpu else (None,),
                                    0.05 if args.quick else 0.5, 2 if args.quick else 3)
    data["wall_s"] = time.perf_counter() - t0
    (out / "gpu_check.json").write_text(json.dumps(data, indent=1))
    (out / "gpu_check.md").write_text(markdown(data) + "\n")
    print(markdown(data))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
