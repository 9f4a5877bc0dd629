"""Accuracy-normalised throughput of ABP, openactive vs LAMMPS.

The figure a researcher needs: N x simulated time per wall second at <= 1 % error of <u^2>,
ABP at f = 0.01 (linear regime), each engine at its best setting.

* The error of <u^2> at a time step is the *predicted* discretisation error of the exact
  discrete linear dynamics, ``stability.discrete_u2`` against ``theory.DiskLinearResponse``
  (dt -> 0), exact at O(f^2) — the same error model as ``benchmarks/accuracy.py``, whose
  measured points test it. openactive: Euler–Maruyama or stochastic Heun with Gaussian angle
  increments (per-step orientation correlation rho = exp(-D_r dt)). LAMMPS: the same Euler map
  for the positions, but ``brownian/sphere`` turns the dipole by atan(w dt) with w dt uniform
  of variance 2 D_r dt, so rho_L = E[cos atan X] = asinh(b)/b, b = sqrt(6 D_r dt); it enters
  the same formula as exp(-nu dt) with nu = -ln(rho_L)/dt.
* The largest dt of a grid (up to the stability limit) with |error| <= 1 % is each scheme's
  best setting; its throughput is measured at that dt (particle-steps/s from the lattice,
  median of interleaved repeats, 2 threads / the faster LAMMPS set-up), times dt.

    nice -n 10 python benchmarks/lammps_accuracy.py [--n-side 64] [--repeats 3]

Writes the ``lammps-accuracy`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_abp  # noqa: E402
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive import stability  # noqa: E402
from openactive.theory import DiskLinearResponse  # noqa: E402

F, TAU, TOLERANCE = 0.01, 25.0, 0.01
#: fractions of the linear stability limit 2 zeta / lambda_max (the same for every scheme here)
FRACTIONS = [0.03, 0.06, 0.15, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.98]


def lammps_rho(D_r: float, dt: float) -> float:
    """Per-step orientation correlation E[cos dtheta] of LAMMPS's projection update with
    uniform noise: dtheta = atan(X), X ~ U(-b, b), b = sqrt(6 D_r dt)."""
    b = math.sqrt(6.0 * D_r * dt)
    return math.asinh(b) / b


def predicted_errors(n_side: int) -> dict[str, dict[float, float]]:
    """{scheme: {dt: relative error of <u^2>}} for openactive euler/heun and LAMMPS."""
    exact = DiskLinearResponse(n_side, n_side, F, TAU, model="abp")
    D_r = exact.D_r
    dt_max = stability.max_stable_dt("abp", n_x=n_side, n_y=n_side)
    out: dict[str, dict[float, float]] = {"euler": {}, "heun": {}, "lammps": {}}
    for dt in (round(x * dt_max, 4) for x in FRACTIONS):
        for scheme in ("euler", "heun"):
            try:
                out[scheme][dt] = stability.discrete_u2(exact, dt, scheme) / exact.u2 - 1.0
            except ValueError:  # unstable at this dt
                pass
        nu = -math.log(lammps_rho(D_r, dt)) / dt
        peer = DiskLinearResponse(n_side, n_side, F, TAU, model="abp", D_r=nu)
        try:
            out["lammps"][dt] = stability.discrete_u2(peer, dt, "euler") / exact.u2 - 1.0
        except ValueError:
            pass
    return out


def best_dt(errors: dict[float, float]) -> float | None:
    ok = [dt for dt, e in errors.items() if abs(e) <= TOLERANCE]
    return max(ok) if ok else None


def our_rate(n_side: int, scheme: str, dt: float, steps: int) -> float:
    sim = openactive.Simulation(openactive.Scene(model="abp", n_x=n_side, n_y=n_side, f=F,
                                                 tau=TAU, dt=dt, integrator=scheme, seed=1,
                                                 threads=2))
    sim.run(max(10, steps // 5))
    t0 = time.perf_counter()
    sim.run(steps)
    return n_side * n_side * steps / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n-side", type=int, default=64)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    n = args.n_side ** 2
    errors = predicted_errors(args.n_side)
    for scheme, e in errors.items():
        print(scheme, {dt: f"{v:+.4f}" for dt, v in e.items()}, flush=True)
    load0 = os.getloadavg()[0]
    steps = max(50, int(1e6 // n))
    start = openactive.Simulation(openactive.Scene(model="abp", n_x=args.n_side,
                                                   n_y=args.n_side, f=F, seed=1)).state()
    have_lammps = lammps_abp.available()
    rows = []
    for scheme in ("euler", "heun", "lammps"):
        dt = best_dt(errors[scheme])
        if dt is None or (scheme == "lammps" and not have_lammps):
            rows.append((scheme, dt, None))
            continue
        rates = []
        for _ in range(args.repeats):
            if scheme == "lammps":
                mode_rates = [lammps_abp.run(start.positions, start.angles, start.box, f=F,
                                             D_r=1 / (2 * TAU), dt=dt, steps=steps, seed=3,
                                             ranks=r, threads=t).rate
                              for r, t in ((2, 1), (1, 2))]
                rates.append(max(mode_rates))
            else:
                rates.append(our_rate(args.n_side, scheme, dt, steps))
        rows.append((scheme, dt, statistics.median(rates)))
        print(scheme, dt, rows[-1][2], flush=True)
    label = {"euler": "openactive, Euler", "heun": "openactive, Heun",
             "lammps": "LAMMPS brownian/sphere"}
    lines = [
        "## ABP: accuracy-normalised throughput, openactive vs LAMMPS",
        "",
        f"`python benchmarks/lammps_accuracy.py --n-side {args.n_side}` on {machine()} "
        f"(shared: 1-min load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the "
        f"end). ABP, N = {n}, f = {F}, tau = {TAU}; error = predicted discretisation error of "
        "<u^2> (exact discrete linear dynamics, `stability.discrete_u2`, vs the dt -> 0 linear "
        "response), LAMMPS with its own orientation update (rho_L = asinh(b)/b, "
        "b = sqrt(6 D_r dt)). Best setting = largest dt of the grid with |error| <= 1 %; "
        f"throughput measured there, median of {args.repeats} (openactive 2 threads; LAMMPS "
        "the faster of 2 ranks and 2 OpenMP threads).",
        "",
        "| engine | dt | error of <u^2> at dt | particle-steps/s | N x time units / s |",
        "|---|---:|---:|---:|---:|",
    ]
    for scheme, dt, rate in rows:
        if dt is None:
            lines.append(f"| {label[scheme]} | – | no dt within 1 % | – | – |")
            continue
        err = errors[scheme][dt]
        r = f"{rate:.3e} | {rate * dt:.3e}" if rate else "– (LAMMPS not installed) | –"
        lines.append(f"| {label[scheme]} | {dt:g} | {err:+.2%} | {r} |")
    dt_max = stability.max_stable_dt("abp", n_x=args.n_side, n_y=args.n_side)
    lines += ["", f"Predicted error of <u^2> per dt (grid: fractions {FRACTIONS} of the linear "
              f"stability limit dt_max = {dt_max:.4f}, the same for Euler and Heun):", ""]
    for scheme, e in errors.items():
        lines.append(f"- {label[scheme]}: " + ", ".join(f"{dt:g}: {v:+.2%}"
                                                       for dt, v in e.items()))
    write_section("lammps-accuracy", "\n".join(lines))


if __name__ == "__main__":
    main()
