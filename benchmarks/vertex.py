"""Benchmark of the vertex-model engine: serial vs threaded kernels at every N.

Runs :class:`openactive.vertex.engine.VertexEngine` (Euler, dt = 0.01, f = 0.05, tau = 5,
T1 checks on every step, mean force removed) for jtVM and SPVM at N = 108 (the study's size)
... 65536 cells, with the serial and the threaded kernel (the same loop body compiled twice;
bit-identical results), and reports which one the engine picks by itself
(``parallel=None``: threaded from ``PARALLEL_MIN_CELLS`` cells up) and the crossover the
measurement suggests. Baseline: a vectorised NumPy implementation of the jtVM step (fixed
hexagonal topology, no T1 checks: a lower bound on its real cost), checked against the engine
before timing. Target: >= 6e6 cell-steps/s at N = 108 and N = 16384 on 2 cores.

The engine draws the next block's normals (NumPy's PCG64, one stream) on a helper thread while
the kernel runs. OpenMP's wait policy is whatever the environment exports (libgomp's default,
a short spin, if none; the table says which): on a shared machine export
OMP_WAIT_POLICY=PASSIVE, or spinning threads slow a step as soon as another process holds a
core.

Usage::

    python benchmarks/vertex.py            # full run, writes the 'vertex' section of RESULTS.md
    python benchmarks/vertex.py --quick    # fewer repeats and sizes, no RESULTS.md
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, median_time, write_section  # noqa: E402

from openactive.vertex import engine as vertex_engine  # noqa: E402
from openactive.vertex.dynamics import ou_coefficients  # noqa: E402
from openactive.vertex.engine import VertexEngine  # noqa: E402

SIZES = {108: (9, 12), 432: (18, 24), 1728: (36, 48), 6912: (72, 96), 16384: (128, 128),
         65536: (256, 256)}  # N: (n_x, n_y)
PARAMS = dict(model="jtvm", f=0.05, tau=5.0, dt=0.01, s0=3.72, seed=1)
MODELS = ("jtvm", "spvm")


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


def time_sizes(sizes: dict[int, tuple[int, int]], repeats: int) -> list[dict]:
    """Interleaved repeats of the serial and threaded engines (and the NumPy jtVM baseline)
    at each N; medians of the seconds per step."""
    rows = []
    for N, (n_x, n_y) in sizes.items():
        for model in MODELS:
            kw = dict(PARAMS, model=model, n_x=n_x, n_y=n_y)
            engines = {mode: VertexEngine(**kw, parallel=mode == "threaded")
                       for mode in ("serial", "threaded")}
            for eng in engines.values():
                eng.step(10)  # compile / load the cache, warm up
            base = NumpyVertex(VertexEngine(**dict(PARAMS, n_x=n_x, n_y=n_y))) \
                if model == "jtvm" else None
            nb = max(2, int(2e5 / N))
            n = max(20, int(3e6 / N))
            # interleaved repeats, so that a change of machine load hits every column alike
            times: dict[str, list[float]] = {"numpy": [], "serial": [], "threaded": []}
            for _ in range(repeats):
                if base is not None:
                    times["numpy"].append(
                        median_time(lambda base=base, nb=nb: base.step(nb), 1) / nb)
                for mode, eng in engines.items():
                    times[mode].append(median_time(lambda eng=eng, n=n: eng.step(n), 1) / n)
            t = {mode: float(np.median(v)) if v else float("nan") for mode, v in times.items()}
            chosen = "threaded" if VertexEngine(**kw).parallel else "serial"
            row = dict(model=model, N=N, serial=N / t["serial"], threaded=N / t["threaded"],
                       chosen=chosen, numpy=N / t["numpy"],
                       t1=engines["serial"].t1_count)
            rows.append(row)
            print(f"{model} N = {N:6d}: serial {row['serial']:9.3g}  threaded "
                  f"{row['threaded']:9.3g} cell-steps/s  (x{row['threaded'] / row['serial']:.2f}"
                  f"); engine picks {chosen}; T1s {row['t1']}", flush=True)
    return rows


def crossover(rows: list[dict], model: str) -> int | None:
    """The smallest measured N from which the threaded kernel is faster at every larger N."""
    sizes = sorted(r["N"] for r in rows if r["model"] == model)
    faster = {r["N"]: r["threaded"] > r["serial"] for r in rows if r["model"] == model}
    for N in sizes:
        if all(faster[M] for M in sizes if M >= N):
            return N
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats; do not write results")
    args = ap.parse_args()
    repeats = 3 if args.quick else 5
    sizes = {N: s for N, s in SIZES.items() if not (args.quick and N > 16384)}
    err = check_baseline()
    assert err < 1e-12, f"NumPy baseline disagrees with the engine by {err}"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows = time_sizes(sizes, repeats)
    load_end = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    cross = {model: crossover(rows, model) for model in MODELS}
    md = [
        "## Vertex model (jtVM, SPVM): serial vs threaded kernels, `benchmarks/vertex.py`",
        "",
        f"{machine()}; Numba {numba.__version__}, {numba.get_num_threads()} threads "
        f"({numba.threading_layer()} layer), OMP_WAIT_POLICY="
        f"{os.environ.get('OMP_WAIT_POLICY')}; load average {load:.2f} at the start, "
        f"{load_end:.2f} at the end (the machine was shared with other jobs: on 2 cores a load "
        f"above 2 slows the threaded kernel most); {time.strftime('%Y-%m-%d')}.",
        "Euler, dt = 0.01, f = 0.05, tau = 5, T1 checks on every step, mean force removed; "
        f"median of {repeats} interleaved repeats. Cell-steps/s (N x steps per wall second); "
        "'picked' is what the engine uses with `parallel=None` (threaded from "
        f"`PARALLEL_MIN_CELLS` = {vertex_engine.PARALLEL_MIN_CELLS} cells up). Baseline: "
        "vectorised NumPy jtVM step, fixed topology, no T1 checks "
        f"(agrees with the engine to {err:.1e} after one step).",
        "",
        "| model | N cells | serial | threaded | threaded / serial | picked | picked cell-steps/s "
        "| vs NumPy |",
        "|---|---:|---:|---:|---:|---|---:|---:|",
    ]
    for r in rows:
        best = r[r["chosen"]]
        vs = f"{best / r['numpy']:.1f}" if np.isfinite(r["numpy"]) else "-"
        md.append(f"| {r['model']} | {r['N']} | {r['serial']:.3g} | {r['threaded']:.3g} | "
                  f"{r['threaded'] / r['serial']:.2f} | {r['chosen']} | {best:.3g} | {vs} |")
    md += ["", "Measured crossover (smallest N from which the threaded kernel is faster at every "
           "larger N): " + ", ".join(f"{m} {cross[m] if cross[m] else 'none'}" for m in MODELS)
           + ". Target: >= 6e6 cell-steps/s at N = 108 and N = 16384 on 2 cores."]
    print("\n".join(md))
    if not args.quick:
        write_section("vertex", "\n".join(md))


if __name__ == "__main__":
    main()
