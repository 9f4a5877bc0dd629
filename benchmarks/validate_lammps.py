"""Cross-validation of ABP against LAMMPS: the same scene in both engines.

The ABP scene of science §1 (f = 0.05, tau = 25, phi = 1, dt = 0.01; N = 4096 by default) is run
by openactive (fused route) and by LAMMPS (``benchmarks/lammps_abp.py``: ``brownian/sphere`` +
``propel/self`` + ``harmonic/cut``) from the same lattice, for an ensemble of seeds; each seed
starts both engines from the same angles. Both follow the same protocol from t = 0, so every
measurement must agree at equal times whether or not the run has reached its steady state:

* <u^2>: (1/N) sum_i |u_i|^2 (u with the centre of mass removed), averaged over the frames of
  the second half of the run;
* MSD(t) over the second half (CM removed, ``analysis.msd``), at log-spaced lags;
* S(q) shell averages (``analysis.structure_factor`` + ``radial_average``, dq = 0.05) over the
  frames of the second half, for q <= q_max.

Agreement: for every quantity, z = (mean_openactive - mean_LAMMPS) / sqrt(se_o^2 + se_L^2) with
standard errors over the seeds; the script prints max |z| and chi^2 / dof per quantity (points
of MSD(t) and S(q) are correlated, so chi^2 is indicative, max |z| < 4 the criterion). Both
engines' throughput (particle-steps per wall second, same machine, N and dt) is recorded; LAMMPS's
``Loop time`` includes its dumps, ours includes copying the frames out.

    nice -n 10 python benchmarks/validate_lammps.py [--n-side 64] [--seeds 16] [--duration 100]

Writes the ``lammps-validation`` section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lammps_abp  # noqa: E402
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive.analysis import displacements, msd, radial_average, structure_factor  # noqa: E402


def measure(positions: np.ndarray, reference: np.ndarray, box: tuple[float, float],
            lags: np.ndarray, q_max: float, dq: float) -> dict[str, np.ndarray]:
    """<u^2>, MSD at ``lags`` and shell-averaged S(q) of the second half of ``positions``."""
    half = positions[positions.shape[0] // 2:]
    u = displacements(half, reference)
    S_frames = []
    for frame in half:
        q, S = structure_factor(frame, box, q_max)
        qc, Sc = radial_average(q, S, dq)
        S_frames.append(Sc)
    return {"u2": np.array([np.mean(np.sum(u * u, axis=-1))]),
            "msd": msd(half, lags)[1], "S": np.mean(S_frames, axis=0), "q": qc}


def run_openactive(scene: openactive.Scene, frames: int, every: int) -> tuple[np.ndarray, float]:
    """(frames + 1, N, 2) positions every ``every`` steps from t = 0, and the wall time."""
    sim = openactive.Simulation(scene)
    out = [sim.state().positions]
    t0 = time.perf_counter()
    for _ in range(frames):
        sim.run(every)
        out.append(sim.state().positions)
    return np.array(out), time.perf_counter() - t0


def deterministic_check(n_side: int, f: float, dt: float, steps: int = 200) -> float:
    """Largest |r_openactive - r_LAMMPS| after ``steps`` steps with no angle noise (D_r = 0):
    the same Euler map in both, so this is the mapping's check (k, f, dt, box, images)."""
    scene = openactive.Scene(model="abp", n_x=n_side, n_y=n_side, f=f, D_r=0.0, dt=dt, seed=3)
    sim = openactive.Simulation(scene)
    start = sim.state()
    rng = np.random.default_rng(3)
    pos = start.positions + rng.normal(0.0, 0.05, start.positions.shape)  # forces ~ 0.05
    sim.set_positions(pos)
    sim.run(steps)
    peer = lammps_abp.run(pos, start.angles, start.box, f=f, D_r=0.0, dt=dt, steps=steps,
                          seed=5, ranks=1, threads=1, D=scene.D, k=scene.k,
                          pair_energy=scene.pair_energy, zeta=scene.zeta, dump_every=steps)
    return float(np.abs(sim.state().positions - peer.positions[-1]).max())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n-side", type=int, default=64, help="n_x = n_y (N = n_side^2)")
    p.add_argument("--seeds", type=int, default=16)
    p.add_argument("--duration", type=float, default=100.0, help="time units per run")
    p.add_argument("--every", type=float, default=1.0, help="time between frames")
    p.add_argument("--f", type=float, default=0.05)
    p.add_argument("--tau", type=float, default=25.0)
    p.add_argument("--dt", type=float, default=0.01)
    p.add_argument("--threads", type=int, default=2, help="openactive threads")
    p.add_argument("--ranks", type=int, default=1, help="LAMMPS MPI ranks")
    p.add_argument("--lammps-threads", type=int, default=2, help="LAMMPS OpenMP threads")
    p.add_argument("--q-max", type=float, default=4.5)
    p.add_argument("--dq", type=float, default=0.05)
    args = p.parse_args()
    if not lammps_abp.available():
        print("LAMMPS is not installed (pip install 'openactive[peers]'); nothing to compare")
        return
    every = int(round(args.every / args.dt))
    frames = int(round(args.duration / args.dt)) // every
    lags = np.unique(np.geomspace(1, frames // 2 - 1, 20).astype(int))
    load0 = os.getloadavg()[0]
    gap = deterministic_check(args.n_side, args.f, args.dt)
    print(f"deterministic check (D_r = 0, 200 steps): max |r_openactive - r_LAMMPS| = {gap:.2e}",
          flush=True)
    results: dict[str, list] = {"openactive": [], "lammps": []}
    walls = {"openactive": 0.0, "lammps": 0.0}
    steps = frames * every
    t_start = time.perf_counter()
    for seed in range(1, args.seeds + 1):
        scene = openactive.Scene(model="abp", n_x=args.n_side, n_y=args.n_side, f=args.f,
                                 tau=args.tau, dt=args.dt, seed=seed, threads=args.threads)
        start = openactive.Simulation(scene).state()
        reference, box = start.positions, start.box
        ours, wall = run_openactive(scene, frames, every)
        walls["openactive"] += wall
        peer = lammps_abp.run(start.positions, start.angles, box, f=scene.force_prefactor * args.f,
                              D_r=scene.D_r_value, dt=args.dt, steps=steps, seed=1000 + seed,
                              ranks=args.ranks, threads=args.lammps_threads, D=scene.D,
                              k=scene.k, pair_energy=scene.pair_energy, zeta=scene.zeta,
                              dump_every=every)
        walls["lammps"] += peer.loop_time
        assert np.allclose(peer.positions[0], reference, atol=1e-9), "LAMMPS moved the start"
        for name, traj in (("openactive", ours), ("lammps", peer.positions)):
            results[name].append(measure(traj, reference, box, lags, args.q_max, args.dq))
        m = {k: np.mean([r["u2"][0] for r in v]) for k, v in results.items()}
        print(f"seed {seed}: <u^2> openactive {m['openactive']:.5e} LAMMPS {m['lammps']:.5e} "
              f"(running means); walls {walls}", flush=True)
    total = time.perf_counter() - t_start
    n = args.n_side ** 2
    rows = []
    q = results["openactive"][0]["q"]
    for key, label in (("u2", "<u^2>"), ("msd", "MSD(t)"), ("S", "S(q)")):
        a = np.array([r[key] for r in results["openactive"]])
        b = np.array([r[key] for r in results["lammps"]])
        ok = np.isfinite(a).all(axis=0) & np.isfinite(b).all(axis=0)
        ma, mb = a.mean(0)[ok], b.mean(0)[ok]
        sa = a.std(0, ddof=1)[ok] / np.sqrt(len(a))
        sb = b.std(0, ddof=1)[ok] / np.sqrt(len(b))
        z = (ma - mb) / np.sqrt(sa**2 + sb**2)
        worst = int(np.argmax(np.abs(z)))
        where = ""
        if key == "msd":
            where = f" (lag t = {lags[ok][worst] * every * args.dt:g})"
        elif key == "S":
            where = f" (q = {q[ok][worst]:.3f})"
        rows.append((label, len(z), ma[worst], sa[worst], mb[worst], sb[worst],
                     float(np.abs(z).max()), float(np.mean(z**2)), where))
        print(f"{label}: {len(z)} points, max |z| {np.abs(z).max():.2f}{where}, "
              f"chi^2/dof {np.mean(z**2):.2f}", flush=True)
    rate = {k: n * steps * args.seeds / w for k, w in walls.items()}
    lines = [
        "## ABP: openactive vs LAMMPS",
        "",
        f"`python benchmarks/validate_lammps.py --n-side {args.n_side} --seeds {args.seeds} "
        f"--duration {args.duration:g}` on {machine()}; LAMMPS {lammps_abp.version()} (PyPI), "
        f"{args.ranks} rank(s) x {args.lammps_threads} OpenMP thread(s); openactive fused "
        f"route, {args.threads} threads. ABP, N = {n}, phi = 1, f = {args.f}, tau = {args.tau}, "
        f"dt = {args.dt}, {steps} steps ({args.duration:g} time units) from the lattice, "
        f"{args.seeds} seeds (each: the same start and angles in both engines, independent "
        f"noise), frames every {args.every:g}; measured over the second half. Wall time of the "
        f"whole comparison {total / 60:.1f} min (1-min load average {load0:.1f} at the start, "
        f"{os.getloadavg()[0]:.1f} at the end: the 2 cores were shared).",
        "",
        f"Mapping check first: with D_r = 0 (no noise at all) both engines run the same Euler "
        f"map, and after 200 steps from a shaken lattice the positions differ by at most "
        f"{gap:.1e} (rounding; LAMMPS's translational temperature 1e-30 adds ~1e-14 per step).",
        "",
        "| quantity | points | openactive (worst point) | LAMMPS (worst point) | max abs z | "
        "chi^2 / dof |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for label, npts, ma, sa, mb, sb, zmax, chi2, where in rows:
        lines.append(f"| {label}{where} | {npts} | {ma:.5e} +- {sa:.1e} | {mb:.5e} +- {sb:.1e} "
                     f"| {zmax:.2f} | {chi2:.2f} |")
    lines += [
        "",
        "z = difference of the seed means over its standard error; MSD(t) and S(q) points are "
        "correlated, so chi^2 / dof is indicative and max |z| < 4 the criterion "
        f"({'met' if all(r[6] < 4 for r in rows) else 'NOT met'}).",
        "",
        f"Throughput, same machine, N, dt: openactive {rate['openactive']:.3e} "
        f"particle-steps/s, LAMMPS {rate['lammps']:.3e} (ratio "
        f"{rate['openactive'] / rate['lammps']:.2f}); LAMMPS's `Loop time` includes its dumps, "
        "ours the copies of the frames.",
        "",
        "What LAMMPS's `brownian/sphere` does differently: its noise is uniform by default "
        "(`rng uniform`, (U - 1/2) sqrt(24 D_r/dt): the right variance, not Gaussian), and the "
        "angle moves by rotating the dipole, mu <- (mu + w dt z x mu)/|..| (22Jul2025's "
        "projection scheme), an increment atan(w dt) instead of w dt, whose variance is "
        "2 D_r dt (1 - O(D_r dt)), 4e-4 relative here. Over the ~1/(D_r dt) = 5000 steps of a "
        "persistence time both add up to the same Gaussian orientation diffusion; the position "
        "update is Euler-Maruyama with the forces and the dipole of the same step, as ours. The "
        "translational temperature is 1e-30 (it must be > 0). Neither difference shows at this "
        "precision (table above).",
    ]
    write_section("lammps-validation", "\n".join(lines))


if __name__ == "__main__":
    main()
