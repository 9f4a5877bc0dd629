"""Accuracy: the fit-free linear-response <u^2> (``openactive.theory.disk_u2``) against the
nonlinear OpenMM disk models at small f, N = 1024 (the long version of the test in
``tests/theory/test_linear_response.py``), for Euler and Heun at two time steps, with the
particle-steps/s each costs — accuracy charted against speed.

    python benchmarks/linear_response_accuracy.py [--T 2500] [--n 32]

Writes the ``linear_response_accuracy`` section of RESULTS.md and ``accuracy_vs_speed.png``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive import theory  # noqa: E402


def measure(model: str, n: int, f: float, tau: float, dt: float, scheme: str, T: float,
            seed: int = 1) -> tuple[float, float, float]:
    """(<u^2>, block standard error, particle-steps/s) of one run."""
    sim = openactive.Simulation(openactive.Scene(model=model, n_x=n, n_y=n, f=f, tau=tau,
                                                 dt=dt, integrator=scheme, seed=seed))
    ref = sim.engine.reference()
    every = max(1, int(round(1.0 / dt)))
    sim.run(int(round(10 * tau / dt)))
    values = []
    t0 = time.perf_counter()
    for _ in range(int(T)):
        sim.run(every)
        u = sim.state().positions - ref
        u -= u.mean(axis=0)
        values.append((u**2).sum(axis=1).mean())
    rate = n * n * every * int(T) / (time.perf_counter() - t0)
    values = np.asarray(values)
    blocks = values[: len(values) // 20 * 20].reshape(20, -1).mean(axis=1)
    return float(values.mean()), float(blocks.std(ddof=1) / np.sqrt(20)), rate


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=32)
    p.add_argument("--T", type=float, default=2500.0, help="measured time per run")
    p.add_argument("--f", type=float, default=0.01)
    p.add_argument("--tau", type=float, default=25.0)
    args = p.parse_args()
    rows = []
    for model in ("pabp", "abp"):
        predicted = theory.disk_u2(args.n, args.n, args.f, args.tau, model=model)
        for scheme, dt in (("euler", 0.02), ("euler", 0.1), ("heun", 0.1)):
            u2, err, rate = measure(model, args.n, args.f, args.tau, dt, scheme, args.T)
            rows.append((model, scheme, dt, predicted, u2, err, u2 / predicted - 1, rate))
            print(f"{model:5s} {scheme:5s} dt={dt:<5} predicted {predicted:.4e} measured "
                  f"{u2:.4e} +- {err:.1e}  deviation {100 * (u2 / predicted - 1):+.2f}%  "
                  f"{rate:.3e} particle-steps/s", flush=True)
    lines = [
        "## Linear response vs simulation (accuracy against speed)",
        "",
        f"`python benchmarks/linear_response_accuracy.py` on {machine()}: N = {args.n**2}, "
        f"f = {args.f}, tau = {args.tau}, burn-in 10 tau, then <u^2> sampled every time unit "
        f"for T = {args.T:g}; error = standard error of 20 blocks. Prediction: "
        "`theory.disk_u2` (Hessian at the lattice + exact stationary covariance, no fit).",
        "",
        "| model | scheme | dt | predicted <u^2> | measured <u^2> | deviation | "
        "particle-steps/s | N x time units/s |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for model, scheme, dt, pred, u2, err, dev, rate in rows:
        lines.append(f"| {model} | {scheme} | {dt} | {pred:.4e} | {u2:.4e} +- {err:.1e} | "
                     f"{100 * dev:+.2f}% +- {100 * err / pred:.2f}% | {rate:.3e} | "
                     f"{rate * dt:.3e} |")
    write_section("linear_response_accuracy", "\n".join(lines))
    _chart(rows, Path(__file__).with_name("accuracy_vs_speed.png"))


def _chart(rows: list, path: Path) -> None:
    from openactive.figures._common import new_figure, save

    fig, axes = new_figure(1, figsize=(5.5, 4.0))
    ax = axes[0]
    for model, marker in (("pabp", "o"), ("abp", "s")):
        for scheme, colour in (("euler", "C0"), ("heun", "C1")):
            pts = [r for r in rows if r[0] == model and r[1] == scheme]
            if pts:
                speed = [r[7] * r[2] for r in pts]  # particle-time-units per second
                ax.errorbar(speed, [100 * abs(r[6]) for r in pts],
                            yerr=[100 * r[5] / r[3] for r in pts], fmt=marker, color=colour,
                            label=f"{model} {scheme}")
                for r, x in zip(pts, speed, strict=True):
                    ax.annotate(f"dt={r[2]}", (x, 100 * abs(r[6])), fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("speed: N x simulated time per wall second")
    ax.set_ylabel(r"|deviation from linear response| of $\langle u^2\rangle$ [%]")
    ax.legend(fontsize=8)
    save(fig, path)


if __name__ == "__main__":
    main()
