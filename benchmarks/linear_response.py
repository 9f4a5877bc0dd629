"""Benchmark: the exact Fourier-space LatticeEngine vs a real-space Euler-Maruyama baseline.

Both simulate the harmonic triangular lattice of science §3 under OU force noise (k = zeta = 1,
tau = 25). The baseline integrates ``du/dt = -k L u + y`` with a sparse graph Laplacian L and
an OU field y, at dt = 0.05 (stability needs dt < 2 / (9 k) and accuracy ~10x less); the
engine advances each mode exactly, so one engine step of the output interval (dt = 1 here)
replaces 1 / 0.05 = 20 baseline steps. Reported: median wall time per unit of simulated time
and the ratio baseline / engine, per N. Writes the ``linear_response`` section of RESULTS.md.

Run: ``python benchmarks/linear_response.py [--quick]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix, diags

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, median_time, write_section  # noqa: E402

from openactive.crystal import triangular_lattice  # noqa: E402
from openactive.lattice import LatticeEngine  # noqa: E402

TAU, OUT_DT, EULER_DT = 25.0, 1.0, 0.05


def laplacian(n: int):
    """Sparse graph Laplacian (6 neighbours) of the n x n triangular lattice."""
    r0, box = triangular_lattice(n, n, 1.0)
    col, row = np.arange(n * n) % n, np.arange(n * n) // n
    odd = row % 2
    nb = [
        (row, (col + 1) % n),
        ((row + 1) % n, (col + odd) % n),
        ((row + 1) % n, (col + odd - 1) % n),
    ]
    i = np.concatenate([row * n + col] * 3)
    j = np.concatenate([r * n + c for r, c in nb])
    A = coo_matrix((np.ones(i.size), (i, j)), shape=(n * n, n * n)).tocsr()
    A = A + A.T
    return diags(np.asarray(A.sum(axis=1)).ravel()) - A


class EulerBaseline:
    """Real-space Euler-Maruyama of du/dt = -L u + y, y OU (rate 1/tau, variance f^2/2)."""

    def __init__(self, n: int, seed: int) -> None:
        self.L = laplacian(n)
        self.rng = np.random.default_rng(seed)
        self.u = np.zeros((n * n, 2))
        self.y = np.sqrt(0.5) * self.rng.standard_normal((n * n, 2))
        self.a = np.exp(-EULER_DT / TAU)
        self.b = np.sqrt(0.5 * (1 - self.a**2))

    def advance(self, t: float) -> None:
        for _ in range(int(round(t / EULER_DT))):
            self.u += EULER_DT * (self.y - self.L @ self.u)
            self.y = self.a * self.y + self.b * self.rng.standard_normal(self.y.shape)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N up to 10^5 and 3 repeats")
    args = parser.parse_args()
    sides = [100, 316] if args.quick else [100, 316, 1000]
    repeats = 3 if args.quick else 5
    rows = []
    for n in sides:
        eng = LatticeEngine(n_x=n, n_y=n, noise="force", f=1.0, tau=TAU, dt=OUT_DT, seed=1)
        base = EulerBaseline(n, seed=1)
        eng.step(1)
        base.advance(EULER_DT)  # warm up

        def run_engine(eng=eng):
            eng.step(1)
            eng.positions()

        t_eng = median_time(run_engine, repeats)
        t_base = median_time(lambda base=base: base.advance(OUT_DT), repeats)
        rows.append((n * n, t_eng, t_base, t_base / t_eng))
        print(f"N = {n * n:>8d}: engine {t_eng:.4f} s, Euler {t_base:.4f} s per time unit, "
              f"ratio {t_base / t_eng:.1f}")  # fmt: skip
    table = [
        "## LatticeEngine (exact, Fourier) vs real-space Euler-Maruyama",
        "",
        f"Force noise, tau = {TAU}, per unit of simulated time (engine dt = {OUT_DT}, "
        f"Euler dt = {EULER_DT}); median of {repeats}. {machine()}.",
        "",
        "| N | engine [s] | Euler [s] | Euler / engine |",
        "|---:|---:|---:|---:|",
        *[f"| {N} | {te:.4f} | {tb:.4f} | {r:.1f} |" for N, te, tb, r in rows],
    ]
    write_section("linear_response", "\n".join(table))


if __name__ == "__main__":
    main()
