"""Where a step of the disk routes goes, at N = 4096, 16384, 65536: the fused
route (OpenMM's CustomIntegrator around a Numba pass) and the numba route (no OpenMM).

For ABP and pABP from the lattice (f = 0.1, dt = 0.01), each part timed on its own in one
process, median of interleaved repeats [ms per step]:

* **step**: ``engine.step`` — everything (OpenMM's CustomIntegrator + the PythonForce callback);
* **force pass**: ``FusedDiskForce`` on the current state, split into *prepare* (wrap, cos/sin,
  cells), *list check* (largest displacement since the build, and the rows to reorder),
  *pairs* (the Verlet-row sums) and *rebuild* (one list build, times the measured builds per
  step of the run);
* **transfer**: the callback fetching the positions from OpenMM's State (a PythonForce that
  fetches them and returns cached zeros, minus one that returns cached zeros only);
* **OpenMM floor**: the same CustomIntegrator program with a zero-cost PythonForce (returns
  cached zeros), and the program with no force at all — the part no force pass can remove;
* **output**: ``Simulation(scene, output=DIR).run`` with frames every 100 steps and a checkpoint
  every 1000, minus the bare steps, per step;
* **before**: with ``--before COMMIT``, that commit's ``FusedDiskForce`` on the same state,
  interleaved with today's, for the speed-up of the force pass (median of the ratios).

The numba route (``NumbaDiskEngine``) is split into *noise* (the Generator's N normals),
*list check* (largest displacement since the build), *pairs* (``_kernels.row_pass``), *drift*
and *rotate* (``integrators/numba_overdamped.py``) and *rebuild* (amortised), with its own
*output* per step, in the ``particles-profile-numba`` section.

Each part's time is the least of its interleaved repeats (on a shared machine, the closest to
the part's own cost); the speed-up is the median of the per-repeat ratios.

    nice -n 10 python benchmarks/profile_particles.py [--sizes 4096 16384 65536] [--threads 2]
        [--before 53779a9~1]

Writes the ``particles-profile`` and ``particles-profile-numba`` sections of RESULTS.md.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import openmm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive.particles import _kernels, _neighbours, numba_engine  # noqa: E402
from openactive.particles.openmm import forces  # noqa: E402
from openactive.particles.openmm.system import fused_system  # noqa: E402
from openactive.units import strip  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


class ZeroForce:
    """A PythonForce computation of zero cost: cached zeros (and optionally the positions)."""

    def __init__(self, n: int, fetch: bool) -> None:
        self.zeros, self.fetch = np.zeros((n, 3)), fetch

    def __call__(self, state: openmm.State) -> tuple[float, np.ndarray]:
        if self.fetch:
            strip(state.getPositions(asNumpy=True))
        return 0.0, self.zeros


def floor_context(engine, computation, threads: int) -> openmm.CustomIntegrator:
    """The engine's own System and program with its PythonForce swapped for ``computation``
    (None: no force at all), in a fresh CPU Context at the engine's positions."""
    system, integrator, _ = fused_system(engine.model)
    for i in reversed(range(system.getNumForces())):
        system.removeForce(i)
    if computation is not None:
        force = openmm.PythonForce(computation)
        force.setUsesPeriodicBoundaryConditions(True)
        system.addForce(force)
    integrator.setRandomNumberSeed(7)
    context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName("CPU"),
                             {"Threads": str(threads)})
    context.setPositions(engine._xyz())
    integrator.set_masks(engine.n)
    integrator._context = context  # keep it alive with the integrator
    return integrator


def before_force(commit: str, fused: forces.FusedDiskForce):
    """``commit``'s FusedDiskForce with ``fused``'s parameters (its module loaded from git;
    commits from before ``forces.py`` was split into ``_kernels``, ``pair_forces`` and
    ``openmm/forces``)."""
    source = subprocess.run(["git", "show", f"{commit}:openactive/particles/forces.py"],
                            cwd=ROOT, capture_output=True, text=True, check=True).stdout
    path = Path(tempfile.mkdtemp(prefix="openactive-before-")) / "forces_before.py"
    path.write_text(source)  # a real file, so that Numba can cache its functions
    spec = importlib.util.spec_from_file_location("forces_before", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.FusedDiskForce(fused.D, fused.k, fused.pair_energy, fused.f_self,
                                 fused.f_pair, fused.Dprime, *fused.box)


def per_call(fn, calls: int) -> float:
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - t0) / calls * 1e3


def profile(n_side: int, model: str, threads: int, repeats: int, before: str | None) -> dict:
    n = n_side * n_side
    steps = max(20, int(1.5e6 // n))
    scene = openactive.Scene(model=model, n_x=n_side, n_y=n_side, f=0.1, dt=0.01,
                             threads=threads, seed=1, route="fused")
    sim = openactive.Simulation(scene)
    engine = sim.engine
    fused = engine._fused
    nl = fused.neighbour_list(n)
    engine.run(steps)  # warm up (JIT, first build), then count the builds of a longer run
    run_steps = 5 * steps
    b0 = nl.builds
    engine.run(run_steps)
    builds_per_step = (nl.builds - b0) / run_steps
    pos = engine._xyz()
    buf = fused._buffers(n)
    parallel = n >= _kernels.PARALLEL_MIN_N
    rc = fused.cutoff()
    Lx, Ly = fused.box
    ncx, ncy = int(Lx / rc), int(Ly / rc)

    def prepare():
        _kernels._prepare[parallel](pos, Lx, Ly, ncx, ncy, buf.x, buf.y, buf.cos, buf.sin,
                                  buf.cx, buf.cy, nl.cell, nl.changed)

    def check():
        _neighbours._kernels["moved", parallel](buf.x, buf.y, nl.x0, nl.y0, Lx, Ly,
                                                0.25 * nl.skin * nl.skin)
        _neighbours.mark_dirty(nl.changed, nl.start, nl.neighbours, nl.dirty)

    def pairs():
        _kernels._pass[parallel](buf.x, buf.y, buf.cos, buf.sin, buf.cx, buf.cy, ncx, ncy,
                               ncx < 3 or ncy < 3, nl.start, nl.neighbours, nl.dirty,
                               nl.order_length, nl.order_index, nl.order_key, nl.order_shift,
                               Lx, Ly, fused.D, fused.k, fused.pair_energy, fused.f_pair,
                               fused.f_self, fused.Dprime, rc, buf.out, buf.energy)

    integrators = {name: floor_context(engine, comp, threads) for name, comp in
                   (("zero", ZeroForce(n, False)), ("fetch", ZeroForce(n, True)),
                    ("none", None))}
    old = before_force(before, fused) if before else None
    parts = {
        "step": lambda: engine.run(steps),
        "force": lambda: [fused._forces(pos, True, True, buf.out) for _ in range(steps)],
        "prepare": lambda: [prepare() for _ in range(steps)],
        "check": lambda: [check() for _ in range(steps)],
        "pairs": lambda: [pairs() for _ in range(steps)],
        "floor": lambda: integrators["zero"].step(steps),
        "fetch": lambda: integrators["fetch"].step(steps),
        "program": lambda: integrators["none"].step(steps),
    }
    if old is not None:
        parts["before"] = lambda: [old._forces(pos, True, True) for _ in range(steps)]
    for fn in parts.values():
        fn()
    times = {k: [] for k in parts}
    for _ in range(repeats):  # interleaved: a load drift hits every part alike
        for k, fn in parts.items():
            times[k].append(per_call(fn, 1) / steps)
    # the least of the repeats: on a shared machine, the cost of the part itself
    out = {k: min(v) for k, v in times.items()}
    if old is not None:
        out["speedup"] = statistics.median(b / a for a, b in zip(times["force"], times["before"],
                                                                 strict=True))
    out["rebuild_once"] = per_call(lambda: nl.build(buf.x, buf.y), 3)
    out["rebuild"] = out["rebuild_once"] * builds_per_step
    out["builds_per_step"] = builds_per_step
    out["transfer"] = out["fetch"] - out["floor"]
    out["entries"] = nl.start[-1] / n
    out["output"] = output_cost(scene, engine)
    return out


def output_cost(scene: openactive.Scene, engine) -> float:
    """ms per step of writing frames every 100 steps and a checkpoint every 1000 (a run into a
    directory, minus the bare steps; least of 2)."""
    totals, bare = [], []
    out_steps = 1000
    for _ in range(2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            openactive.Simulation(scene.replace(output_every=100, checkpoint_every=1000),
                                  output=Path(tmp) / "run").run(out_steps)
            totals.append((time.perf_counter() - t0) * 1e3 / out_steps)
        bare.append(per_call(lambda: engine.run(out_steps), 1) / out_steps)  # noqa: B023
    return min(totals) - min(bare)


def profile_numba(n_side: int, model: str, threads: int, repeats: int) -> dict:
    """The numba route's step split into its kernels (ms per step, least of the repeats)."""
    n = n_side * n_side
    steps = max(20, int(1.5e6 // n))
    scene = openactive.Scene(model=model, n_x=n_side, n_y=n_side, f=0.1, dt=0.01,
                             threads=threads, seed=1, route="numba")
    e = openactive.Simulation(scene).engine
    nl, m, p = e.neighbour_list, e.model, e._parallel
    e.run(steps)
    b0 = nl.builds
    e.run(5 * steps)
    builds_per_step = (nl.builds - b0) / (5 * steps)
    x, y, th, c, sn = (a.copy() for a in (e._xw, e._yw, e._theta, e._cos, e._sin))
    gx, gy, xo, yo = (np.empty(n) for _ in range(4))
    Lx, Ly = e.box
    parts = {
        "step": lambda: e.run(steps),
        "noise": lambda: [e._rng.standard_normal(n, out=e._noise) for _ in range(steps)],
        "check": lambda: [_neighbours._kernels["moved", p](x, y, nl.x0, nl.y0, Lx, Ly,
                                                           0.25 * nl.skin * nl.skin)
                          for _ in range(steps)],
        "pairs": lambda: [_kernels.row_pass[p](x, y, c, sn, nl.start, nl.neighbours, Lx, Ly, m.D,
                                             m.k, m.pair_energy, e._f_pair, e._f_self,
                                             m.Dprime, gx, gy) for _ in range(steps)],
        "drift": lambda: [numba_engine.DRIFT[p](e._x, e._y, gx, gy, 0.0, xo, yo, Lx, Ly,
                                                    x, y) for _ in range(steps)],
        "rotate": lambda: [numba_engine.ROTATE[p](th, e._noise, 0.0, c, sn)
                           for _ in range(steps)],
    }
    for fn in parts.values():
        fn()
    times = {k: [] for k in parts}
    for _ in range(repeats):
        for k, fn in parts.items():
            times[k].append(per_call(fn, 1) / steps)
    out = {k: min(v) for k, v in times.items()}
    out["rebuild"] = per_call(lambda: nl.build(x, y), 3) * builds_per_step
    out["builds_per_step"] = builds_per_step
    out["entries"] = nl.start[-1] / n
    out["overhead"] = out["step"] - sum(out[k] for k in ("noise", "check", "pairs", "drift",
                                                         "rotate", "rebuild"))
    out["output"] = output_cost(scene, e)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[4096, 16384, 65536])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--before", default=None, help="commit whose force pass to compare")
    p.add_argument("--numba-only", action="store_true", help="profile the numba route only")
    args = p.parse_args()
    load0 = os.getloadavg()[0]
    rows, numba_rows = [], []
    for n in args.sizes:
        side = int(round(n**0.5))
        for model in ("abp", "pabp"):
            r = profile_numba(side, model, args.threads, args.repeats)
            numba_rows.append((side * side, model, r))
            print(f"N={side * side} {model} numba: " + ", ".join(
                f"{k} {v:.3f}" for k, v in r.items() if isinstance(v, float)), flush=True)
            if args.numba_only:
                continue
            r = profile(side, model, args.threads, args.repeats, args.before)
            rows.append((side * side, model, r))
            print(f"N={side * side} {model} fused: " + ", ".join(
                f"{k} {v:.3f}" for k, v in r.items() if isinstance(v, float)), flush=True)
    load1 = os.getloadavg()[0]
    before = (f" `before`: the force pass of commit {args.before}, interleaved with today's, on "
              "the same state." if args.before else "")
    lines = [
        "## Particles: where a fused-route step goes",
        "",
        f"`python benchmarks/profile_particles.py` on {machine()}, {args.threads} threads "
        f"(Numba and OpenMM), least of {args.repeats} interleaved repeats, ms per step; ABP and "
        f"pABP from the lattice, f = 0.1, dt = 0.01. The machine was shared (1-min load "
        f"average {load0:.1f} at the start, {load1:.1f} at the end), so the parts are best read "
        "as fractions of their own row; the speed-up is the median of the per-repeat ratios."
        + before,
        "",
        "| N | model | step | force pass | prepare | list check | pairs | rebuild (amortised) "
        "| transfer | OpenMM floor | program alone | output | list entries/disk | builds/step"
        + (" | force pass before | speed-up |" if args.before else " |"),
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        + ("---:|---:|" if args.before else ""),
    ]
    for n, model, r in rows:
        line = (f"| {n} | {model} | {r['step']:.3f} | {r['force']:.3f} | {r['prepare']:.3f} | "
                f"{r['check']:.3f} | {r['pairs']:.3f} | {r['rebuild']:.4f} | "
                f"{r['transfer']:.3f} | {r['floor']:.3f} | {r['program']:.3f} | "
                f"{r['output']:.3f} | {r['entries']:.1f} | {r['builds_per_step']:.4f} |")
        if args.before:
            line += f" {r['before']:.3f} | {r['speedup']:.2f}x |"
        lines.append(line)
    lines += [
        "",
        "*step* = `engine.step`; *force pass* = the fused Numba pass alone (prepare + list check "
        "+ pairs, plus a rebuild when due); *OpenMM floor* = the same CustomIntegrator program "
        "with a PythonForce that returns cached zeros: what is left with a force of zero cost; "
        "*program alone* = that program with no force in the System; *transfer* = fetching the "
        "positions from the State in the callback; *output* = frames every 100 steps and a "
        "checkpoint every 1000, per step. OpenMM's CPU platform runs a CustomIntegrator on its "
        "reference code: each `addComputePerDof` draws a uniform and a Gaussian number for every "
        "degree of freedom (3N per step, serial, whether the expression uses them or not) and "
        "then evaluates the expression; with the force bookkeeping of `calcForcesAndEnergy` "
        "this is the floor, ~80 ns per disk per step, which 2 threads do not shorten.",
    ]
    if rows:
        write_section("particles-profile", "\n".join(lines))
    numba_lines = [
        "## Particles: where a numba-route step goes",
        "",
        f"`python benchmarks/profile_particles.py` on {machine()}, {args.threads} threads, "
        f"least of {args.repeats} interleaved repeats, ms per step; ABP and pABP from the "
        f"lattice, f = 0.1, dt = 0.01 (1-min load average {load0:.1f} at the start, "
        f"{load1:.1f} at the end).",
        "",
        "| N | model | step | noise | list check | pairs | drift | rotate | rebuild (amortised) "
        "| Python overhead | output | list entries/disk | builds/step |",
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n, model, r in numba_rows:
        numba_lines.append(
            f"| {n} | {model} | {r['step']:.3f} | {r['noise']:.3f} | {r['check']:.3f} | "
            f"{r['pairs']:.3f} | {r['drift']:.3f} | {r['rotate']:.3f} | {r['rebuild']:.4f} | "
            f"{r['overhead']:.3f} | {r['output']:.3f} | {r['entries']:.1f} | "
            f"{r['builds_per_step']:.4f} |")
    numba_lines += [
        "",
        "*noise* = one NumPy Generator draw of N standard normals (serial); *pairs* = "
        "`_kernels.row_pass` over the Verlet rows; *drift*, *rotate* = the update kernels "
        "(rotate turns u by a series in the small angle increment instead of calling cos and "
        "sin); *Python overhead* = step minus its parts (the loop and the kernel calls); "
        "*output* as above. No OpenMM floor: the parts are the whole step.",
    ]
    write_section("particles-profile-numba", "\n".join(numba_lines))


if __name__ == "__main__":
    main()
