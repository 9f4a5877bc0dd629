"""Benchmark of the vertex-model engine (issue 4): jtVM cell-steps per second.

Runs :class:`openactive.vertex.engine.VertexEngine` (Euler, dt = 0.01, f = 0.05, tau = 5,
T1 checks on every step, mean force removed) at N = 108, 1024 and 16384 cells with the serial
and the threaded kernels, next to a vectorised NumPy implementation of the same step (fixed
hexagonal topology, no T1 checks: a lower bound on its real cost) as the baseline. The NumPy
step is checked against the engine before timing. Target (issue 4): >= 5e6 cell-steps/s at
N = 16384 on 2 cores.

The threads sleep rather than spin while they wait (``OMP_WAIT_POLICY=PASSIVE`` unless set
otherwise): on a shared machine spinning OpenMP threads make a step 10x slower as soon as
another process holds a core, while sleeping ones cost little when the machine is quiet.

Usage::

    python benchmarks/vertex.py            # full run, writes the 'vertex' section of RESULTS.md
    python benchmarks/vertex.py --quick    # fewer repeats, no RESULTS.md
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before numba loads its OpenMP layer

import numba  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, median_time, write_section  # noqa: E402

from openactive.vertex.dynamics import ou_coefficients  # noqa: E402
from openactive.vertex.engine import VertexEngine  # noqa: E402

SIZES = {108: (9, 12), 1024: (32, 32), 16384: (128, 128)}  # N: (n_x, n_y)
PARAMS = dict(model="jtvm", f=0.05, tau=5.0, dt=0.01, s0=3.72, seed=1)


class NumpyVertex:
    """Vectorised NumPy Euler step of jtVM on a fixed topology (the baseline)."""

    def __init__(self, engine: VertexEngine) -> None:
        m = engine.mesh
        self.L = np.asarray(m.box)
        self.cv = m.cell_vertices[:, :6].copy()  # all hexagons (no T1 in the baseline)
        assert np.all(m.cell_sides == 6)
        self.ev = m.edge_vertices.copy()
        self.pos = m.positions.copy()
        self.tension = engine.tensions
        self.decay, self.kick = ou_coefficients(PARAMS["f"], PARAMS["tau"], PARAMS["dt"])
        self.P0 = PARAMS["s0"]
        self.rng = np.random.default_rng(0)

    def mi(self, d: np.ndarray) -> np.ndarray:
        return d - self.L * np.round(d / self.L)

    def forces(self) -> np.ndarray:
        pos, cv = self.pos, self.cv
        nxt = np.roll(cv, -1, axis=1)
        d = self.mi(pos[nxt] - pos[cv])  # (N, 6, 2) edge vectors k -> k+1
        local = np.concatenate([np.zeros_like(d[:, :1]), np.cumsum(d, axis=1)[:, :-1]], 1)
        x, y = local[..., 0], local[..., 1]
        area = 0.5 * np.sum(x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y, axis=1)
        length = np.linalg.norm(d, axis=2)
        perim = length.sum(1)
        gA = (area - 1.0)[:, None]
        gP = (perim - self.P0)[:, None]
        d_next = d  # v -> next
        d_prev = -np.roll(d, 1, axis=1)  # v -> prev
        u_next = d_next / length[..., None]
        u_prev = d_prev / np.roll(length, 1, axis=1)[..., None]
        dA = 0.5 * np.stack([d_next[..., 1] - d_prev[..., 1], d_prev[..., 0] - d_next[..., 0]],
                            axis=-1)
        dP = -(u_next + u_prev)
        contrib = -(gA[..., None] * dA + gP[..., None] * dP)
        F = np.zeros_like(pos)
        np.add.at(F, cv.ravel(), contrib.reshape(-1, 2))
        de = self.mi(pos[self.ev[:, 1]] - pos[self.ev[:, 0]])
        ue = de / np.linalg.norm(de, axis=1)[:, None]
        np.add.at(F, self.ev[:, 0], self.tension[:, None] * ue)
        np.add.at(F, self.ev[:, 1], -self.tension[:, None] * ue)
        return F

    def step(self, n: int) -> None:
        for _ in range(n):
            F = self.forces()
            F -= F.mean(0)
            self.pos = np.mod(self.pos + PARAMS["dt"] * F, self.L)
            self.tension = (self.tension * self.decay
                            + self.kick * self.rng.standard_normal(self.tension.shape))


def check_baseline() -> float:
    """Max difference of one step of the NumPy baseline and the engine (at f = 0.05)."""
    eng = VertexEngine(n_x=6, n_y=6, **PARAMS)
    rng = np.random.default_rng(3)
    eng.set_vertices(eng.vertices() + 0.02 * rng.standard_normal((eng.n_vertices, 2)))
    base = NumpyVertex(eng)
    base.step(1)
    eng.step(1)
    d = base.mi(base.pos - eng.vertices())
    return float(np.abs(d).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats; do not write results")
    args = ap.parse_args()
    repeats = 3 if args.quick else 5
    err = check_baseline()
    assert err < 1e-12, f"NumPy baseline disagrees with the engine by {err}"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows = []
    for N, (n_x, n_y) in SIZES.items():
        base = NumpyVertex(VertexEngine(n_x=n_x, n_y=n_y, **PARAMS))
        nb = max(2, int(2e5 / N))
        base.step(1)
        engines = {}
        for parallel in (False, True):
            eng = VertexEngine(n_x=n_x, n_y=n_y, parallel=parallel, **PARAMS)
            eng.step(10)  # compile / load the cache, warm up
            engines["threads" if parallel else "serial"] = eng
        n = max(20, int(3e6 / N))
        # interleaved repeats, so that a change of machine load hits all three alike
        times: dict[str, list[float]] = {"numpy": [], "serial": [], "threads": []}
        for _ in range(repeats):
            times["numpy"].append(median_time(lambda base=base, nb=nb: base.step(nb), 1) / nb)
            for mode, eng in engines.items():
                times[mode].append(median_time(lambda eng=eng, n=n: eng.step(n), 1) / n)
        t_base = float(np.median(times["numpy"]))
        for mode, eng in engines.items():
            t = float(np.median(times[mode]))
            rows.append((N, mode, 1.0 / t, N / t, t_base / t, eng.t1_count))
            print(f"N = {N:6d} {mode:8s} {1 / t:10.1f} steps/s {N / t:10.3g} cell-steps/s"
                  f"  x{t_base / t:6.1f} vs NumPy  (T1s so far {eng.t1_count})", flush=True)
    md = [
        "## Vertex model (jtVM), `benchmarks/vertex.py`",
        "",
        f"{machine()}; Numba {numba.__version__}, {numba.get_num_threads()} threads "
        f"({numba.threading_layer()} layer); load average at start {load:.2f}; "
        f"{time.strftime('%Y-%m-%d')}.",
        "Euler, dt = 0.01, f = 0.05, tau = 5, T1 checks on every step, mean force removed; "
        f"median of {repeats} interleaved repeats. Baseline: vectorised NumPy step, fixed "
        "topology, no T1 checks "
        f"(agrees with the engine to {err:.1e} after one step).",
        "",
        "| N cells | kernels | steps/s | cell-steps/s | speed-up vs NumPy |",
        "|---:|---|---:|---:|---:|",
    ]
    md += [f"| {N} | {mode} | {sps:.1f} | {cps:.3g} | {ratio:.1f} |"
           for N, mode, sps, cps, ratio, _ in rows]
    load_end = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    md += ["", f"Target: >= 5e6 cell-steps/s at N = 16384 on 2 cores. OMP_WAIT_POLICY="
           f"{os.environ.get('OMP_WAIT_POLICY')}; load average at the end {load_end:.2f} (the "
           "machine is shared with other jobs, so threaded timings are the noisier ones)."]
    print("\n".join(md))
    if not args.quick:
        write_section("vertex", "\n".join(md))


if __name__ == "__main__":
    main()
