"""Particle-steps/s of ABP and pABP on the OpenMM CPU platform, each next to OpenMM's own
``BrownianIntegrator`` with the same harmonic repulsion and no active force, in the same process,
and next to LAMMPS's ABP (``benchmarks/lammps_abp.py``) on the same machine, N, dt and phi when
``lammps`` is installed (``pip install 'openactive[peers]'``; else that column is skipped).

The figures of merit are the ratios ours / baseline and ours / LAMMPS (medians over interleaved
repeats), which survive a noisy machine; absolute rates are quoted for this machine and run only.
LAMMPS runs with 2 MPI ranks or with 1 rank x 2 OpenMP threads, whichever is faster at that N
(measured first, printed in the table).

    python benchmarks/particles.py [--sizes 1024 4096 16384 65536] [--repeats 5] [--threads 2]
        [--routes numba fused kernel] [--no-lammps]

On the CPU the targets apply to the route ``route = "auto"`` picks there, ``numba``;
the ``fused`` route (OpenMM with the Numba pair pass behind PythonForce) is measured in the
same run, and the numba row's "vs fused" column is the ratio of the two rows' ratios to the
baseline.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import openmm

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_abp  # noqa: E402
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive.particles.openmm import forces  # noqa: E402
from openactive.particles.openmm.system import LZ  # noqa: E402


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


#: LAMMPS samples run this many times our steps (its rate is the same for both model rows,
#: so it is sampled between every repeat of both and its median over all samples is used).
PEER_STEPS = 3


def lammps_rate(sim: openactive.Simulation, steps: int, ranks: int, threads: int) -> float:
    """LAMMPS's ABP particle-steps/s from this simulation's state (same N, box, dt, f, D_r)."""
    scene, state = sim.scene, sim.state()
    return lammps_abp.run(state.positions, state.angles, state.box,
                          f=scene.force_prefactor * scene.f, D_r=scene.D_r_value, dt=scene.dt,
                          steps=steps, seed=scene.seed + 1, ranks=ranks, threads=threads,
                          D=scene.D, k=scene.k, pair_energy=scene.pair_energy,
                          zeta=scene.zeta).rate


def fastest_lammps(sim: openactive.Simulation, steps: int, cores: int) -> tuple[int, int]:
    """(ranks, threads) of the faster LAMMPS set-up on ``cores`` cores: MPI or OpenMP."""
    modes = [(cores, 1), (1, cores)]
    best = {m: max(lammps_rate(sim, steps, *m) for _ in range(2)) for m in modes}
    return max(modes, key=best.get)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096, 16384, 65536])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--routes", nargs="+", default=["numba", "fused", "kernel"])
    p.add_argument("--platform", default="CPU", help="OpenMM platform (CPU, CUDA, OpenCL)")
    p.add_argument("--no-lammps", action="store_true", help="skip the LAMMPS column")
    args = p.parse_args()
    use_lammps = not args.no_lammps and args.platform == "CPU" and lammps_abp.available()
    lammps_note = (f"LAMMPS {lammps_abp.version()} (PyPI `lammps`)" if use_lammps else
                   "LAMMPS column skipped: `lammps` is not installed (`pip install "
                   "'openactive[peers]'`)" if not args.no_lammps else "LAMMPS column skipped")
    have = {openmm.Platform.getPlatform(i).getName()
            for i in range(openmm.Platform.getNumPlatforms())}
    if args.platform not in have:
        print(f"platform {args.platform} is not available here ({', '.join(sorted(have))}); "
              "nothing to measure")
        return
    rows = []
    load0 = os.getloadavg()[0]
    for n in args.sizes:
        side = int(round(n**0.5))
        steps = max(10, int(2e6 // n))
        lammps_mode = None
        pool: list[float] = []  # LAMMPS's ABP at this N, sampled between all rows' repeats
        first = len(rows)
        for model in ("abp", "pabp"):
            for route in args.routes:
                threads = args.threads if args.platform == "CPU" else None
                scene = openactive.Scene(model=model, n_x=side, n_y=side, f=0.1, dt=0.01,
                                         route=route, threads=threads, seed=1,
                                         platform=args.platform)
                if route == "numba" and args.platform != "CPU":
                    continue
                sim = openactive.Simulation(scene)
                ctx, base = baseline_context(sim, args.threads, args.platform)
                sim.engine.run(steps // 5 + 1)  # warm up: JIT, neighbour lists
                base.step(steps // 5 + 1)
                if use_lammps and lammps_mode is None:
                    lammps_mode = fastest_lammps(sim, PEER_STEPS * steps, args.threads)
                ours, theirs, ratios = [], [], []
                for _ in range(args.repeats):  # interleaved, so drifts in load hit all
                    a = rate(sim.engine.run, n, steps)
                    b = rate(base.step, n, steps)
                    ours.append(a)
                    theirs.append(b)
                    ratios.append(a / b)
                    if use_lammps:
                        pool.append(lammps_rate(sim, PEER_STEPS * steps, *lammps_mode))
                target = 0.6 if model == "abp" else 0.3
                rows.append([n, model, route, statistics.median(ours),
                             statistics.median(theirs), statistics.median(ratios), target,
                             None, None, lammps_mode])
                print(f"N={n:6d} {model:5s} {route:6s} ours {rows[-1][3]:.3e} baseline "
                      f"{rows[-1][4]:.3e} particle-steps/s  ratio {rows[-1][5]:.3f} (target "
                      f">= {target})", flush=True)
                del ctx, base, sim
        if pool:
            peer = statistics.median(pool)
            for row in rows[first:]:
                row[7], row[8] = peer, row[3] / peer
            print(f"N={n:6d} LAMMPS ABP {peer:.3e} particle-steps/s ({lammps_mode[0]} ranks x "
                  f"{lammps_mode[1]} threads, median of {len(pool)}); ours/LAMMPS: "
                  + ", ".join(f"{r[1]} {r[8]:.3f}" for r in rows[first:]), flush=True)
    lines = [
        f"## Particles: ABP / pABP vs OpenMM BrownianIntegrator ({args.platform} platform)",
        "",
        f"`python benchmarks/particles.py --platform {args.platform}` on {machine()}, "
        f"{args.threads} threads, "
        f"median of {args.repeats} interleaved repeats; 1-min load average {load0:.1f} at the "
        f"start, {os.getloadavg()[0]:.1f} at the end (the machine was shared). Baseline: OpenMM "
        "`BrownianIntegrator` (T = 0) with the same harmonic repulsion, no active force, same "
        f"process. Peer: {lammps_note}, ABP (`brownian/sphere` + `propel/self` + "
        "`harmonic/cut`, skin 0.3) from the same lattice and angles, same N, dt = 0.01, f = 0.1, "
        "its own `Loop time`, sampled between every repeat of both rows of that N; its median "
        "over those samples is the column (ours / LAMMPS = our median / its median).",
        "",
        "| N | model | route | ours [particle-steps/s] | baseline [particle-steps/s] | "
        "ratio | target | vs fused | LAMMPS ABP [particle-steps/s] | LAMMPS as | "
        "ours / LAMMPS ABP | target |",
        "|---:|---|---|---:|---:|---:|---|---:|---:|---|---:|---|",
    ]
    default = {"CPU": "numba", "Reference": "fused"}.get(args.platform, "kernel")
    fused_ratio = {(row[0], row[1]): row[5] for row in rows if row[2] == "fused"}
    for n, model, route, a, b, r, t, c, rc, mode in rows:
        versus = (f"{r / fused_ratio[n, model]:.2f}x" if (n, model) in fused_ratio
                  and route != "fused" else "")
        if route == default:  # the route `route = "auto"` picks: the targets apply to it
            verdict = f">= {t} ({'met' if r >= t else 'missed'})"
        else:
            verdict = "not this platform's default route; for reference"
        peer = (f"{c:.3e} | {mode[0]} ranks x {mode[1]} threads | {rc:.3f}" if c is not None
                else "– | – | –")
        pt = 0.6 if model == "abp" else 0.5
        peer_target = (f">= {pt} ({'met' if rc >= pt else 'missed'})"
                       if c is not None and n == 16384 and route == default else "")
        lines.append(f"| {n} | {model} | {route} | {a:.3e} | {b:.3e} | {r:.3f} | {verdict} | "
                     f"{versus} | {peer} | {peer_target} |")
    lines += ["", "`numba` (the default on the CPU): Numba force pass, drift and rotation "
              "kernels and a NumPy Generator, no OpenMM. `fused` (the default on Reference, and "
              "on the CPU before the numba route): one float64 Numba pass behind a "
              "`PythonForce`, stepped by OpenMM's CustomIntegrator. `kernel` (the default on "
              "CUDA/OpenCL): OpenMM's own kernels only; on the CPU it pays for vector functions "
              "and, for pABP, two extra force evaluations per step."]
    write_section("particles" if args.platform == "CPU" else f"particles-{args.platform}",
                  "\n".join(lines))


if __name__ == "__main__":
    main()
