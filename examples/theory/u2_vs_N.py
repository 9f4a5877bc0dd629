"""<u^2>(N) of the harmonic triangular lattice (SPEC §3): stress vs force vs FDT noise.

Lines: the exact lattice sums of :func:`openactive.theory.lattice_u2` for N = 10^2 ... 10^6.
Markers: :class:`openactive.lattice.LatticeEngine` runs (exact stationary samples, error bars
from the spread of the frames) at N = 10^2, 10^3, 10^4, 10^5, 10^6. Dashed: the N -> inf
limits, ``lattice_u2_inf`` (stress; fdt with T1 = 0) and the log law ``C log sqrt(N)`` with
``C = lattice_log_slope`` (force; fdt with T1 > 0), anchored at N = 10^6.

Run: ``python examples/theory/u2_vs_N.py`` (about a minute on one core); writes
``examples/theory/u2_vs_N.png`` next to this file. Units: k = zeta = 1, a = 1, tau = 25.
"""

from __future__ import annotations

import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from openactive import theory  # noqa: E402
from openactive.lattice import LatticeEngine  # noqa: E402

TAU = 25.0
SIDES = np.unique(2 * np.round(np.geomspace(10, 1000, 25) / 2).astype(int))
ENGINE_SIDES = [10, 32, 100, 316, 1000]

PANELS = {
    "stress noise (pair-wise)": [
        ("stress", {"sigma": 1.0, "tau": TAU}, r"$\gamma = 0$"),
        ("stress", {"sigma": 1.0, "tau": TAU, "gamma": 25.0}, r"$\gamma = 25$"),
    ],
    "force noise (particle-wise)": [
        ("force", {"f": 1.0, "tau": TAU}, r"$\gamma = 0$"),
        ("force", {"f": 1.0, "tau": TAU, "gamma": 25.0}, r"$\gamma = 25$"),
    ],
    "FDT white noise": [
        ("fdt", {"T2": 1.0, "gamma": 1.0}, r"pair only: $T_1 = 0, T_2 = 1, \gamma = 1$"),
        ("fdt", {"T1": 0.1, "T2": 1.0, "gamma": 1.0}, r"$T_1 = 0.1, T_2 = 1, \gamma = 1$"),
        ("fdt", {"T1": 1.0}, r"particle only: $T_1 = 1, \gamma = 0$"),
    ],
}


def measure(noise: str, params: dict, side: int, seed: int) -> tuple[float, float]:
    """Mean and standard error of <u^2> from independent exact frames of the engine."""
    frames = 40 if side <= 100 else 20 if side <= 316 else 12
    eng = LatticeEngine(n_x=side, n_y=side, noise=noise, dt=1e6, seed=seed, start="stationary",
                        **params)  # fmt: skip
    values = []
    for _ in range(frames):
        u = eng.displacements()
        u -= u.mean(axis=0)
        values.append(np.mean(np.sum(u**2, axis=1)))
        eng.step()
    values = np.asarray(values)
    return float(values.mean()), float(values.std(ddof=1) / np.sqrt(frames))


def main() -> None:
    t0 = time.perf_counter()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    N = SIDES.astype(float) ** 2
    for ax, (title, curves) in zip(axes.ravel()[:3], PANELS.items(), strict=True):
        for c, (noise, params, label) in enumerate(curves):
            color = f"C{c}"
            exact = [theory.lattice_u2(int(s), int(s), 1.0, noise, **params) for s in SIDES]
            ax.plot(N, exact, "-", color=color, label=label)
            slope = theory.lattice_log_slope(noise, **params)
            if slope > 0:
                ax.plot(N, exact[-1] + slope * (np.log(np.sqrt(N)) - np.log(np.sqrt(N[-1]))),
                        "--", color=color, lw=0.8)  # fmt: skip
            else:
                ax.axhline(theory.lattice_u2_inf(noise, **params), ls="--", color=color, lw=0.8)
            pts = [measure(noise, params, s, seed=100 * c + s) for s in ENGINE_SIDES]
            ax.errorbar(
                np.asarray(ENGINE_SIDES, float) ** 2, [p[0] for p in pts], [p[1] for p in pts],
                fmt="o", color=color, ms=5, capsize=2,
            )  # fmt: skip
        ax.set_xscale("log")
        ax.set_xlabel("N")
        ax.set_ylabel(r"$\langle u^2 \rangle$")
        ax.set_title(title)
        ax.legend(fontsize=8)
    # spectra at N = 10^4
    ax = axes[1, 1]
    side = 100
    q = theory.brillouin_zone_reduce(theory.lattice_wavevectors(side, side), 1.0).reshape(-1, 2)
    qn = np.linalg.norm(q, axis=1)
    order = np.argsort(qn)[1:]
    for label, noise, params in (
        (r"stress, $\gamma = 0$", "stress", {"sigma": 1.0, "tau": TAU}),
        (r"force, $\gamma = 0$", "force", {"f": 1.0, "tau": TAU}),
        (r"FDT pair only", "fdt", {"T2": 1.0, "gamma": 1.0}),
        (r"FDT particle only", "fdt", {"T1": 1.0}),
    ):
        s = theory.lattice_spectrum(q[order], 1.0, noise, **params)
        ax.loglog(qn[order], s, ".", ms=2, label=label)
    ax.loglog(qn[order], 0.5 / qn[order] ** 2, "k:", lw=0.8, label=r"$\propto q^{-2}$")
    ax.set_xlabel(r"$|q|$ (first Brillouin zone)")
    ax.set_ylabel(r"$\langle |u_q|^2 \rangle / N$")
    ax.set_title(r"spectra, $N = 10^4$")
    ax.legend(fontsize=8)
    fig.suptitle(
        r"Harmonic triangular lattice (SPEC §3), $k = \zeta = a = 1$, $\tau = 25$: "
        "pair-wise noise keeps $\\langle u^2\\rangle$ finite, particle-wise noise makes it grow "
        "as log N",
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(__file__).with_name("u2_vs_N.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
