"""Sweep f for one disk model (SPEC §5 "order vs f" / "MSD vs f"), one run directory per value.

    python examples/sweep.py pabp 0.05 0.10 0.11 0.112 0.12 0.15 0.20 --n 64 --duration 2000

f is given in the study's convention: pABP runs use force_prefactor = 0.5 (SPEC §1).
Each run is resumable (``openactive resume DIR``); analyse with ``openactive analyze DIR``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import openactive


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("model", choices=["abp", "pabp"])
    p.add_argument("f", type=float, nargs="+")
    p.add_argument("--n", type=int, default=64, help="n_x = n_y (default 64)")
    p.add_argument("--duration", type=float, default=2000.0)
    p.add_argument("--out", default="runs")
    args = p.parse_args()
    for f in args.f:
        scene = openactive.Scene(model=args.model, n_x=args.n, n_y=args.n, f=f,
                                 force_prefactor=0.5 if args.model == "pabp" else 1.0,
                                 tau=25.0, dt=0.02, duration=args.duration, seed=1,
                                 output_every=500, checkpoint_every=5000)
        out = Path(args.out) / f"{args.model}_N{scene.n}_f{f:.3f}"
        if (out / "checkpoint.npz").exists():
            sim = openactive.Simulation.resume(out, progress=True)
        else:
            sim = openactive.Simulation(scene, output=out, progress=True)
        sim.run()


if __name__ == "__main__":
    main()
