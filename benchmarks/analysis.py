"""Benchmark of the analysis layer at N = 16384 and 65536, each next to a baseline run in the
same process (the targets for N = 65536 on 2 cores: S(q) to |q| = 5 <= 1 s, C(r) to L/2
<= 5 s, psi_6 with neighbours <= 0.5 s on a crystal and on a liquid, MSD of 1000
frames <= 2 s).

Baselines: the direct O(N M) sum for S(q) and the direct O(N^2) pair sum for C(r) (NumPy,
timed on a subset of wavevectors / rows and scaled linearly: both are exactly linear in that
count), for psi_6 the Qhull triangulation it replaced (``tests/analysis/qhull_reference.py``),
freud (``Voronoi`` + ``Hexatic``; ``CorrelationFunction``) where installed, and a NumPy per-lag
MSD (timed on a few lags, scaled to the same lag count).

Run: ``python benchmarks/analysis.py [--quick]`` (``--quick``: N = 16384 only, for a smoke
test). Prints the table and rewrites the ``analysis`` section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "analysis"))

from _results import machine, median_time, write_section  # noqa: E402

from openactive.analysis import (  # noqa: E402
    correlation,
    hexatic,
    msd,
    reciprocal_grid,
    self_intermediate_scattering,
    structure_factor,
)
from openactive.analysis._fft import n_threads  # noqa: E402
from openactive.crystal import lattice_spacing, triangular_lattice  # noqa: E402

try:
    import freud
except ImportError:  # pragma: no cover
    freud = None

Q_MAX = 5.0
DR = 0.1
N_FRAMES = 1000


def crystal(n_side: int, seed: int = 0) -> tuple[np.ndarray, tuple[float, float]]:
    """A thermalised-looking crystal at phi = 1 (D = 2): lattice + 0.1 Gaussian jitter."""
    r, box = triangular_lattice(n_side, n_side, lattice_spacing(1.0, 2.0))
    rng = np.random.default_rng(seed)
    return r + 0.1 * rng.standard_normal(r.shape), box


def once(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


class StructureFactor:
    """S(q) on the whole grid |q| <= 5: finufft vs the direct sum."""

    name = "S(q), full grid to q = 5"

    def setup(self, n_side):
        self.r, self.box = crystal(n_side)
        self.q, _ = reciprocal_grid(self.box, Q_MAX)
        rng = np.random.default_rng(1)
        self.subset = rng.choice(len(self.q), size=64, replace=False)

    def time_ours(self):
        structure_factor(self.r, self.box, Q_MAX)

    def time_baseline(self):
        """Direct sum on 64 wavevectors; scaled by M / 64."""
        qs = self.q[self.subset]
        t = once(lambda: np.abs(np.exp(-1j * (self.r @ qs.T)).sum(axis=0)) ** 2)
        return t * len(self.q) / len(qs), "direct sum (scaled from 64 q)"

    def accuracy(self):
        q, S = structure_factor(self.r, self.box, Q_MAX)
        qs = q[self.subset]
        ref = np.abs(np.exp(-1j * (self.r @ qs.T)).sum(axis=0)) ** 2 / len(self.r)
        return float(np.max(np.abs(S[self.subset] - ref) / ref))

    def size(self):
        return f"M = {len(self.q)}"


class Correlation:
    """C(r) to min(L)/2 with dr = 0.1: exact cell-list kernel vs direct pairs and freud."""

    name = "C(r), r <= L/2"

    def setup(self, n_side):
        self.r, self.box = crystal(n_side)
        rng = np.random.default_rng(2)
        self.v = np.exp(1j * rng.uniform(0, 2 * np.pi, len(self.r)))
        self.r_max = 0.5 * min(self.box)

    def time_ours(self):
        correlation(self.r, self.box, self.v, self.r_max, DR)

    def time_baseline(self):
        """NumPy minimum-image pair sum over 128 rows (all j), scaled by N / 128."""
        L = np.array(self.box)
        n_bins = int(self.r_max / DR)
        rows = 128

        def direct():
            num = np.zeros(n_bins)
            cnt = np.zeros(n_bins)
            for i in range(rows):
                d = self.r - self.r[i]
                d -= L * np.round(d / L)
                k = (np.hypot(d[:, 0], d[:, 1]) / DR).astype(np.int64)
                ok = k < n_bins
                ok[i] = False
                num += np.bincount(k[ok], (self.v[i] * self.v[ok].conj()).real, n_bins)
                cnt += np.bincount(k[ok], minlength=n_bins)

        return once(direct) * len(self.r) / rows, "direct pairs (scaled from 128 rows)"

    def time_freud(self):
        """freud's CorrelationFunction (neighbour-list based; only at N <= 16384, as it takes
        minutes at 65536)."""
        if freud is None or len(self.r) > 16384:
            return None
        fbox = freud.box.Box(self.box[0], self.box[1], is2D=True)
        pts = np.zeros((len(self.r), 3))
        pts[:, :2] = np.mod(self.r, self.box) - 0.5 * np.array(self.box)
        cf = freud.density.CorrelationFunction(int(self.r_max / DR), self.r_max * 0.999)
        return once(lambda: cf.compute((fbox, pts), self.v))

    def size(self):
        return f"{int(self.r_max / DR)} bins"


class Hexatic:
    """psi_6 and z from the periodic Voronoi neighbours: our Numba Voronoi kernel vs the Qhull
    triangulation it replaced (tests/analysis/qhull_reference.py) and freud."""

    def __init__(self, kind: str = "crystal") -> None:
        self.kind = kind
        self.name = f"psi_6 + neighbours, {kind}"

    def setup(self, n_side):
        self.r, self.box = crystal(n_side)
        if self.kind == "liquid":  # uniformly random points, the hard case for Qhull
            rng = np.random.default_rng(1)
            self.r = rng.uniform(0.0, 1.0, self.r.shape) * np.array(self.box)

    def time_ours(self):
        hexatic(self.r, self.box)

    def time_baseline(self):
        import qhull_reference

        psi, z = hexatic(self.r, self.box)
        psi_ref, z_ref = qhull_reference.hexatic(self.r, self.box)
        self.same = bool(np.array_equal(z, z_ref)) and float(np.abs(psi - psi_ref).max())
        return median_time(lambda: qhull_reference.hexatic(self.r, self.box), 3), \
            "Qhull triangulation (previous)"

    def time_freud(self):
        if freud is None:
            return None
        fbox = freud.box.Box(self.box[0], self.box[1], is2D=True)
        pts = np.zeros((len(self.r), 3))
        pts[:, :2] = np.mod(self.r, self.box) - 0.5 * np.array(self.box)

        def run():
            voro = freud.locality.Voronoi()
            voro.compute((fbox, pts))
            freud.order.Hexatic(k=6).compute((fbox, pts), neighbors=voro.nlist)

        run()
        return median_time(run, 3)

    def size(self):
        return ""


class MSD:
    """MSD (and F_s) of 1000 frames on 40 log-spaced lags: Numba vs NumPy per lag."""

    name = f"MSD, {N_FRAMES} frames"

    def setup(self, n_side):
        r, _ = crystal(n_side)
        rng = np.random.default_rng(3)
        traj = np.empty((N_FRAMES,) + r.shape)
        traj[0] = r
        for t in range(1, N_FRAMES):
            traj[t] = traj[t - 1] + 0.01 * rng.standard_normal(r.shape)
        self.traj = traj

    def time_ours(self):
        self.lags, _ = msd(self.traj)

    def time_baseline(self):
        """NumPy, centre of mass removed, 3 of the lags (chunks of 4096 particles), scaled."""
        com = self.traj.mean(axis=1, keepdims=True)
        sub = self.lags[[0, len(self.lags) // 2, -1]]

        def direct():
            for lag in sub:
                tot = 0.0
                for s in range(0, self.traj.shape[1], 4096):
                    c = self.traj[:, s : s + 4096] - com
                    d = c[lag:] - c[:-lag]
                    tot += float(np.sum(d * d))

        return once(direct) * len(self.lags) / len(sub), "NumPy per lag (scaled from 3)"

    def time_fs(self):
        return once(lambda: self_intermediate_scattering(self.traj, np.pi, lags=self.lags))

    def size(self):
        return f"{len(self.lags)} lags"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 16384 only")
    parser.add_argument("--no-write", action="store_true", help="do not touch RESULTS.md")
    args = parser.parse_args(argv)
    sides = [128] if args.quick else [128, 256]

    # warm up every Numba kernel and FFT plan on a small system
    warm = MSD()
    warm_r, warm_box = crystal(16)
    correlation(warm_r, warm_box, np.ones(len(warm_r)), 5.0, DR)
    msd(np.stack([warm_r, warm_r + 0.1]))
    self_intermediate_scattering(np.stack([warm_r, warm_r + 0.1]), np.pi)
    structure_factor(warm_r, warm_box, Q_MAX)
    del warm

    load_start = os.getloadavg()[0]
    rows = []
    for side in sides:
        N = side * side
        for bench in (StructureFactor(), Correlation(), Hexatic("crystal"), Hexatic("liquid"),
                      MSD()):
            bench.setup(side)
            bench.time_ours()  # warm-up (JIT, plans, caches)
            repeats = 3 if not isinstance(bench, MSD | Correlation) else 2
            ours = median_time(bench.time_ours, repeats)
            base, base_name = bench.time_baseline()
            note = bench.size()
            if isinstance(bench, StructureFactor):
                note += f", max rel. err {bench.accuracy():.1e}"
            if isinstance(bench, Correlation):
                tf = bench.time_freud()
                if tf is not None:
                    note += f"; freud CorrelationFunction {tf:.2f} s ({tf / ours:.1f}x)"
            if isinstance(bench, Hexatic):
                note += ("same z, psi_6 within " f"{bench.same:.1e}" if bench.same is not False
                         else "DIFFERENT neighbours")
                tf = bench.time_freud()
                if tf is not None:
                    note += f"; freud Voronoi + Hexatic {tf:.2f} s ({tf / ours:.1f}x)"
            if isinstance(bench, MSD):
                note += f"; F_s same lags {bench.time_fs():.2f} s"
                del bench.traj
            ratio = f"{base / ours:.1f}x" if base else "-"
            base_s = f"{base:.2f}" if base else "-"
            rows.append(
                f"| {bench.name} | {N} | {ours:.3f} | {base_name} | {base_s} | {ratio} | {note} |"
            )
            print(rows[-1], flush=True)

    table = "\n".join(
        [
            "## Analysis",
            "",
            f"Machine: {machine()}; {n_threads()} threads for FFTW/finufft/Numba; 1-min load "
            f"average {load_start:.1f} at the start and {os.getloadavg()[0]:.1f} at the end "
            "(a load above 0 means other jobs shared the 2 cores, and the times of the "
            "parallel kernels grow with it). Times are medians [s] in one process; ratios = "
            "baseline / ours. Targets at N = 65536: S(q) <= 1 s, C(r) <= 5 s, psi_6 <= 0.5 s "
            "on a crystal and on a liquid, MSD of 1000 frames <= 2 s. psi_6 "
            "runs a Numba half-plane-clipping Voronoi kernel; its baseline is the Qhull "
            "triangulation of a padded periodic copy it replaced (same neighbours).",
            "",
            "| measurement | N | ours [s] | baseline | baseline [s] | speed-up | notes |",
            "|---|---|---|---|---|---|---|",
            *rows,
        ]
    )
    print()
    print(table)
    if not args.no_write:
        write_section("analysis", table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
