"""What a step of the kernel route costs, and where the time goes, on each OpenMM platform here.

The kernel route keeps everything inside OpenMM's own kernels (``integrators/``): ABP is one
force evaluation (the repulsion, group 0) and three per-DOF computations a step; pABP needs
three force evaluations, the repulsion at z = 0 and the z-force of group 1 at
z = eps (c + cos theta) and at z = eps (c + sin theta), which are the x and y components of the
pair-wise active force, and seven per-DOF computations (Euler). This script measures, on every
platform given (CPU and, where present, OpenCL, CUDA, HIP), in the same process with interleaved
repeats (medians):

- a full step of ABP, of pABP, and of OpenMM's ``BrownianIntegrator`` (T = 0, the same
  repulsion) on the same platform;
- the pieces: one per-DOF computation, one repulsion evaluation, one active evaluation, each
  from a one-line ``CustomIntegrator`` on the pABP System; the sum that the pABP program should
  cost from them (7 computations + 1 repulsion + 2 active) beside the measured step;
- the single-pass alternative: repulsion and one active component folded into one
  ``CustomManyParticleForce`` (the only OpenMM force that sees z1 - z2 beside r, so the
  repulsion's in-plane force survives), two evaluations a step instead of three.

    python benchmarks/kernel_route.py [--platforms CPU OpenCL] [--sizes 4096 16384] [--repeats 5]

Writes the ``kernel_route`` section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import openmm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402
from particles import baseline_context  # noqa: E402

import openactive  # noqa: E402
from openactive.particles.openmm.engine import platform_properties  # noqa: E402
from openactive.particles.openmm.system import LZ  # noqa: E402

#: per-DOF computations of one Euler step of each kernel-route program (integrators/)
COMPUTATIONS = {"abp": 3, "pabp": 7}


def _scene(model: str, side: int, platform: str) -> openactive.Scene:
    return openactive.Scene(model=model, n_x=side, n_y=side, f=0.05, dt=0.01, route="kernel",
                            platform=platform, seed=1, output_every=10**9,
                            checkpoint_every=10**9)


def _program(lines: list[tuple[str, str]], dt: float, eps: float, c: float
             ) -> openmm.CustomIntegrator:
    integrator = openmm.CustomIntegrator(dt)
    integrator.addGlobalVariable("eps_shift", eps)
    integrator.addGlobalVariable("c_shift", c)
    for name in ("mz", "mxy", "theta", "g", "fx"):
        integrator.addPerDofVariable(name, 0.0)
    for variable, expression in lines:
        integrator.addComputePerDof(variable, expression)
    return integrator


def _context(system: openmm.System, integrator: openmm.CustomIntegrator, platform: str,
             xy: np.ndarray, theta: np.ndarray) -> openmm.Context:
    plat = openmm.Platform.getPlatformByName(platform)
    context = openmm.Context(system, integrator, plat, platform_properties(plat, None))
    n = len(xy)
    context.setPositions(np.column_stack([xy, np.zeros(n)]))
    integrator.setPerDofVariableByName("mz", [openmm.Vec3(0, 0, 1)] * n)
    integrator.setPerDofVariableByName("mxy", [openmm.Vec3(1, 1, 0)] * n)
    integrator.setPerDofVariableByName("theta", [openmm.Vec3(0, 0, t) for t in theta])
    return context


def _folded_system(m, box: tuple[float, float]) -> openmm.System:
    """Repulsion + (f/2eps) beta(r) (z1 - z2)^2 in one CustomManyParticleForce: its z-force is
    f sum beta (s_mu - s_nu) exactly and its in-plane part O(f eps) beside the repulsion."""
    system = openmm.System()
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(box[0], 0, 0), openmm.Vec3(0, box[1], 0),
                                        openmm.Vec3(0, 0, LZ))
    force = openmm.CustomManyParticleForce(
        2, "ck*(D_rep-r)^2*step(D_rep-r) - 0.5*(f_pair/eps_z)*(1-r/Dp)*step(Dp-r)*(z1-z2)^2;"
           " r=distance(p1,p2)")
    for name, value in (("ck", m.pair_energy * m.k), ("D_rep", m.D), ("f_pair", m.f),
                        ("eps_z", 1e-7), ("Dp", m.Dprime)):
        force.addGlobalParameter(name, value)
    force.setPermutationMode(openmm.CustomManyParticleForce.SinglePermutation)
    force.setNonbondedMethod(openmm.CustomManyParticleForce.CutoffPeriodic)
    force.setCutoffDistance(m.Dprime)
    for _ in range(m.n):
        system.addParticle(1.0)
        force.addParticle([])
    system.addForce(force)
    return system


def _timer(step, n: int, min_time: float):
    """A function returning seconds per step, with k steps per timing (k doubled until one
    timing lasts ``min_time``)."""
    k = 1
    while True:
        t0 = time.perf_counter()
        step(k)
        if time.perf_counter() - t0 >= min_time or k >= 1 << 14:
            break
        k *= 2

    def one() -> float:
        t0 = time.perf_counter()
        step(k)
        return (time.perf_counter() - t0) / k
    return one


def measure(platform: str, side: int, repeats: int, min_time: float) -> dict:
    sims = {model: openactive.Simulation(_scene(model, side, platform))
            for model in ("abp", "pabp")}
    engine = sims["pabp"].engine
    m, n = engine.model, engine.n
    xy, theta = engine.positions(), engine.angles()
    dt, eps, c = m.dt, engine.integrator.eps, engine.integrator.offset
    shift = ("x", "x + eps_shift*(c_shift + cos(theta))*mz")
    pieces = {
        "per-DOF computation": [("x", "x*mxy")],
        "repulsion evaluation": [("g", "f0"), ("x", "x*mxy")],
        "active evaluation": [shift, ("fx", "f1"), ("x", "x*mxy")],
    }
    contexts = {}
    for name, lines in pieces.items():
        integrator = _program(lines, dt, eps, c)
        contexts[name] = (_context(engine.system, integrator, platform, xy, theta), integrator)
    folded = _program([("g", "f0"), shift, ("fx", "f0"), ("x", "x*mxy"),
                       ("x", "x + eps_shift*(c_shift + sin(theta))*mz"), ("fx", "f0"),
                       ("x", "x*mxy + dt*g")], dt, 1e-7, c)
    contexts["folded pABP step"] = (_context(_folded_system(m, engine.box), folded, platform,
                                             xy, theta), folded)
    base_ctx, base = baseline_context(sims["abp"], 2, platform) if platform == "CPU" \
        else baseline_context(sims["abp"], 0, platform)
    steppers = {"ABP step": sims["abp"].engine.run, "pABP step": engine.run,
                "BrownianIntegrator step": base.step}
    steppers.update({name: integ.step for name, (_, integ) in contexts.items()})
    for step in steppers.values():  # warm up: kernels compiled, neighbour lists built
        step(3)
    timers = {name: _timer(step, n, min_time) for name, step in steppers.items()}
    samples = {name: [] for name in timers}
    for _ in range(repeats):
        for name, timer in timers.items():
            samples[name].append(timer())
    t = {name: statistics.median(v) for name, v in samples.items()}
    dof = t["per-DOF computation"]
    rep = t["repulsion evaluation"] - 2 * dof
    act = t["active evaluation"] - 3 * dof
    del contexts, base_ctx
    return {"platform": platform, "N": n, "times": t, "rep": rep, "act": act, "dof": dof,
            "predicted_pabp": COMPUTATIONS["pabp"] * dof + rep + 2 * act,
            "predicted_abp": COMPUTATIONS["abp"] * dof + rep}


def markdown(rows: list[dict], wall: float) -> str:
    lines = ["## Kernel route: what a step costs and where it goes "
             "(`benchmarks/kernel_route.py`)", "",
             f"{machine()}; OpenMM {openmm.__version__}; medians of interleaved repeats; "
             f"{wall:.0f} s. OpenCL here is PoCL on the CPU: it runs OpenMM's common GPU kernel "
             "source, so its ratios show the program's structure, not a GPU's speed.", "",
             "| platform | N | ABP step [ms] | pABP step [ms] | pABP / ABP | Brownian [ms] | "
             "pABP / Brownian | ABP / Brownian | folded pABP [ms] | folded / pABP |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        t = r["times"]
        lines.append(
            f"| {r['platform']} | {r['N']} | {1e3 * t['ABP step']:.3f} | "
            f"{1e3 * t['pABP step']:.3f} | {t['pABP step'] / t['ABP step']:.2f} | "
            f"{1e3 * t['BrownianIntegrator step']:.3f} | "
            f"{t['pABP step'] / t['BrownianIntegrator step']:.2f} | "
            f"{t['ABP step'] / t['BrownianIntegrator step']:.2f} | "
            f"{1e3 * t['folded pABP step']:.3f} | "
            f"{t['folded pABP step'] / t['pABP step']:.2f} |")
    lines += ["", "Where a pABP step goes (one-line programs on the same System; an evaluation "
              "is its program's time less its per-DOF computations):", "",
              "| platform | N | per-DOF computation [ms] | repulsion evaluation [ms] | "
              "active evaluation [ms] | active / repulsion | 7 comp. + rep. + 2 act. [ms] | "
              "measured pABP [ms] | 3 comp. + rep. [ms] | measured ABP [ms] |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        t = r["times"]
        lines.append(
            f"| {r['platform']} | {r['N']} | {1e3 * r['dof']:.3f} | {1e3 * r['rep']:.3f} | "
            f"{1e3 * r['act']:.3f} | {r['act'] / r['rep']:.2f} | "
            f"{1e3 * r['predicted_pabp']:.3f} | {1e3 * t['pABP step']:.3f} | "
            f"{1e3 * r['predicted_abp']:.3f} | {1e3 * t['ABP step']:.3f} |")
    gpu = [r for r in rows if r["platform"] != "CPU"]
    if gpu:
        worst = max(gpu, key=lambda r: r["times"]["pABP step"] / r["times"]["ABP step"])
        floor = 1 + 2 * worst["act"] / worst["rep"]
        lines += ["", "Why the target pABP <= 2x ABP holds on the CPU platform but not on the "
                  f"GPU-kind ones ({worst['platform']} N = {worst['N']}: "
                  f"{worst['times']['pABP step'] / worst['times']['ABP step']:.2f}x). OpenMM's "
                  "custom forces return gradients of pair energies, and the pABP force is not "
                  "one: the free z coordinate carries one non-conservative component per force "
                  "evaluation, so the two components of lambda need two evaluations of the "
                  "active pair sum (range D' = 1.5 D), beside the repulsion, which cannot share "
                  "either: in a CustomNonbondedForce the active energy's in-plane force is "
                  "O(f/eps) and swamps it. Where the pair passes dominate (a GPU, or PoCL "
                  "here), a pABP step therefore costs at least 1 + 2 x (active / repulsion) = "
                  f"{floor:.1f} repulsion evaluations, against one for ABP. The only OpenMM force "
                  "that folds the repulsion into an active pass exactly (a CustomManyParticleForce"
                  " that sees z1 - z2 beside r: two evaluations a step, no O(eps^2) error) runs "
                  "slower than the three passes (the 'folded' column), and a CustomGBForce must "
                  "start with a pair-summed value, which is one more pass. What was taken: the "
                  "position update now resets the z-shift and adds lambda in one per-DOF kernel "
                  "(pABP Euler 7 computations instead of 10, ABP 3 instead of 4). On the CPU "
                  "platform ABP's own step is slow (its drive is a vector expression with cos "
                  "and sin per DOF, evaluated serially), so there the ratio is below 2; there "
                  "the numba route is the default, and far faster (`particles` section)."]
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--platforms", nargs="+", default=None,
                   help="OpenMM platforms (default: CPU and every GPU-kind one present)")
    p.add_argument("--sizes", nargs="+", type=int, default=[4096, 16384])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--min-time", type=float, default=0.3)
    p.add_argument("--no-record", action="store_true", help="print only")
    args = p.parse_args()
    present = [openmm.Platform.getPlatform(i).getName()
               for i in range(openmm.Platform.getNumPlatforms())]
    platforms = args.platforms or [n for n in ("CPU", "OpenCL", "CUDA", "HIP") if n in present]
    t0 = time.perf_counter()
    rows = []
    for platform in platforms:
        for n in args.sizes:
            row = measure(platform, int(round(n ** 0.5)), args.repeats, args.min_time)
            t = row["times"]
            print(f"{platform} N={row['N']}: " + ", ".join(
                f"{k} {1e3 * v:.3f} ms" for k, v in t.items()), flush=True)
            rows.append(row)
    text = markdown(rows, time.perf_counter() - t0)
    print(text)
    if not args.no_record:
        write_section("kernel_route", text)


if __name__ == "__main__":
    main()
