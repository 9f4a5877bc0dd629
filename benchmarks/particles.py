"""Particle-steps/s of ABP and pABP on the OpenMM CPU platform, each next to OpenMM's own
``BrownianIntegrator`` with the same harmonic repulsion and no active force, in the same process.

The figure of merit is the ratio ours / baseline (median over interleaved repeats), which
survives a noisy machine; absolute rates are quoted for this machine and this run only.

    python benchmarks/particles.py [--sizes 4096 16384 65536] [--repeats 5] [--threads 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import openmm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive.particles import forces  # noqa: E402
from openactive.particles.system import LZ  # noqa: E402


def baseline_context(sim: openactive.Simulation, threads: int,
                     platform: str = "CPU") -> tuple[openmm.Context, object]:
    """OpenMM BrownianIntegrator (T = 0) on the same repulsion and the same lattice."""
    e = sim.engine
    system = openmm.System()
    Lx, Ly = e.box
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(Lx, 0, 0), openmm.Vec3(0, Ly, 0),
                                        openmm.Vec3(0, 0, LZ))
    repulsion = forces.harmonic_repulsion(sim.scene.D, sim.scene.k, sim.scene.pair_energy)
    for _ in range(e.n):
        system.addParticle(1.0)
        repulsion.addParticle([])
    system.addForce(repulsion)
    integrator = openmm.BrownianIntegrator(0.0, 1.0, sim.scene.dt)
    properties = {"Threads": str(threads)} if platform == "CPU" else {}
    context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName(platform),
                             properties)
    pos = e.positions()
    context.setPositions([openmm.Vec3(x, y, 0.0) for x, y in pos])
    return context, integrator


def rate(step, n_particles: int, steps: int) -> float:
    t0 = time.perf_counter()
    step(steps)
    return n_particles * steps / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[4096, 16384, 65536])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--routes", nargs="+", default=["fused", "kernel"])
    p.add_argument("--platform", default="CPU", help="OpenMM platform (CPU, CUDA, OpenCL)")
    args = p.parse_args()
    have = {openmm.Platform.getPlatform(i).getName()
            for i in range(openmm.Platform.getNumPlatforms())}
    if args.platform not in have:
        print(f"platform {args.platform} is not available here ({', '.join(sorted(have))}); "
              "nothing to measure")
        return
    rows = []
    for n in args.sizes:
        side = int(round(n**0.5))
        steps = max(10, int(2e6 // n))
        for model in ("abp", "pabp"):
            for route in args.routes:
                threads = args.threads if args.platform == "CPU" else None
                scene = openactive.Scene(model=model, n_x=side, n_y=side, f=0.1, dt=0.01,
                                         route=route, threads=threads, seed=1,
                                         platform=args.platform)
                sim = openactive.Simulation(scene)
                ctx, base = baseline_context(sim, args.threads, args.platform)
                sim.engine.step(steps // 5 + 1)  # warm up: JIT, neighbour lists
                base.step(steps // 5 + 1)
                ours, theirs, ratios = [], [], []
                for _ in range(args.repeats):  # interleaved, so drifts in load hit both
                    a = rate(sim.engine.step, n, steps)
                    b = rate(base.step, n, steps)
                    ours.append(a)
                    theirs.append(b)
                    ratios.append(a / b)
                target = 0.6 if model == "abp" else 0.3
                row = (n, model, route, statistics.median(ours), statistics.median(theirs),
                       statistics.median(ratios), target)
                rows.append(row)
                print(f"N={n:6d} {model:5s} {route:6s} ours {row[3]:.3e} baseline {row[4]:.3e} "
                      f"particle-steps/s  ratio {row[5]:.3f} (target >= {target})", flush=True)
                del ctx, base, sim
    lines = [
        f"## Particles: ABP / pABP vs OpenMM BrownianIntegrator ({args.platform} platform)",
        "",
        f"`python benchmarks/particles.py --platform {args.platform}` on {machine()}, "
        f"{args.threads} threads, "
        f"median of {args.repeats} interleaved repeats. Baseline: OpenMM `BrownianIntegrator` "
        "(T = 0) with the same harmonic repulsion, no active force, same process.",
        "",
        "| N | model | route | ours [particle-steps/s] | baseline [particle-steps/s] | "
        "ratio | target |",
        "|---:|---|---|---:|---:|---:|---:|",
    ]
    for n, model, route, a, b, r, t in rows:
        default = "fused" if args.platform in ("CPU", "Reference") else "kernel"
        if route == default:  # the route `route = "auto"` picks: the targets apply to it
            verdict = f">= {t} ({'met' if r >= t else 'missed'})"
        else:
            verdict = "not this platform's default route; for reference"
        lines.append(f"| {n} | {model} | {route} | {a:.3e} | {b:.3e} | {r:.3f} | {verdict} |")
    lines += ["", "`fused` (the default on CPU/Reference): one float64 Numba pass behind a "
              "`PythonForce`. `kernel` (the default on CUDA/OpenCL): OpenMM's own kernels only; "
              "on the CPU it pays for vector functions and, for pABP, two extra force "
              "evaluations per step."]
    write_section("particles" if args.platform == "CPU" else f"particles-{args.platform}",
                  "\n".join(lines))


if __name__ == "__main__":
    main()
