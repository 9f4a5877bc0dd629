"""science §5 "theory": <u^2>(N) of the harmonic triangular lattice (science §3) under stress noise
(pair-wise), force noise (particle-wise) and FDT white noise, with and without pair friction:
the exact lattice sums of :func:`openactive.theory.lattice_u2` against exact stationary samples
of :class:`openactive.lattice.LatticeEngine`.

    python examples/theory/run.py --preset small|paper [-o DIR] [--publish]

Lines: the lattice sums for N = 10^2 ... 10^6; dashed: the N -> inf limits,
``lattice_u2_inf`` (stress; fdt with T1 = 0), or the log law C log sqrt(N) with
C = ``lattice_log_slope`` (force; fdt with T1 > 0), anchored at the largest N. Markers: engine
runs (``start="stationary"``, frames dt = 1e6 apart, so independent: the error is the standard
error of the frames) at the preset's sides; each gets its z-score against the exact sum.
Units k = zeta = a = 1, tau = 25. No sweep: every sample is exact, so the scene needs no
time stepping (the presets are the sides and frame counts below).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent

TAU = 25.0
SIDES = np.unique(2 * np.round(np.geomspace(10, 1000, 25) / 2).astype(int))
#: preset -> (engine sides, frames per side as a function of the side)
PRESET_SIDES = {"smoke": [10, 32], "small": [10, 32, 100, 316], "paper": [10, 32, 100, 316, 1000]}


def frames_for(side: int) -> int:
    """Independent frames per engine run: fewer at large N, where one frame averages more."""
    return 40 if side <= 100 else 20 if side <= 316 else 12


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


def measure(noise: str, params: dict, side: int, seed: int) -> tuple[float, float, int]:
    """Mean and standard error of <u^2> over independent exact frames of the engine."""
    from openactive.lattice import LatticeEngine

    frames = frames_for(side)
    eng = LatticeEngine(n_x=side, n_y=side, noise=noise, dt=1e6, seed=seed, start="stationary",
                        **params)  # fmt: skip
    values = []
    for _ in range(frames):
        u = eng.displacements()
        u -= u.mean(axis=0)
        values.append(np.mean(np.sum(u**2, axis=1)))
        eng.step()
    values = np.asarray(values)
    return float(values.mean()), float(values.std(ddof=1) / np.sqrt(frames)), frames


def analyze(parts: dict, preset: str) -> dict:
    """Every curve: the exact sums, the limits, the engine samples with z-scores."""
    from openactive import theory

    sides = PRESET_SIDES[preset]
    curves, arrays = [], []
    for panel, entries in PANELS.items():
        for c, (noise, params, label) in enumerate(entries):
            exact = np.array([theory.lattice_u2(int(s), int(s), 1.0, noise, **params)
                              for s in SIDES])
            slope = theory.lattice_log_slope(noise, **params)
            limit = None if slope > 0 else theory.lattice_u2_inf(noise, **params)
            samples = []
            for s in sides:
                mean, err, frames = measure(noise, params, s, seed=100 * c + s)
                ref = theory.lattice_u2(s, s, 1.0, noise, **params)
                samples.append({"N": s * s, "u2": mean, "u2_err": err, "frames": frames,
                                "exact": ref, "z": (mean - ref) / err})
            curves.append({"panel": panel, "noise": noise, "params": params, "label": label,
                           "log_slope": slope if slope > 0 else None, "u2_inf": limit,
                           "samples": samples})
            arrays.append(exact)
    z = [s["z"] for c in curves for s in c["samples"]]
    return {"curves": curves, "max_abs_z": float(np.max(np.abs(z))), "n_samples": len(z),
            "_arrays": {"N": SIDES.astype(float) ** 2, "exact": arrays}}


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """Three <u^2>(N) panels and the spectra at N = 10^4."""
    plt = study.pyplot()

    from openactive import theory
    from openactive.crystal import brillouin_zone_reduce, lattice_wavevectors

    N = arrays["N"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    panels = list(PANELS)
    colour: dict[str, int] = {}
    for curve, exact in zip(summary["curves"], arrays["exact"], strict=True):
        ax = axes.ravel()[panels.index(curve["panel"])]
        c = colour[curve["panel"]] = colour.get(curve["panel"], -1) + 1
        ax.plot(N, exact, "-", color=f"C{c}", label=curve["label"])
        if curve["log_slope"]:
            ax.plot(N, exact[-1] + curve["log_slope"] * (np.log(np.sqrt(N))
                                                         - np.log(np.sqrt(N[-1]))),
                    "--", color=f"C{c}", lw=0.8)  # fmt: skip
        else:
            ax.axhline(curve["u2_inf"], ls="--", color=f"C{c}", lw=0.8)
        s = curve["samples"]
        ax.errorbar([p["N"] for p in s], [p["u2"] for p in s], [p["u2_err"] for p in s],
                    fmt="o", color=f"C{c}", ms=5, capsize=2)
        ax.set_xscale("log")
        ax.set_xlabel("N")
        ax.set_ylabel(r"$\langle u^2 \rangle$")
        ax.set_title(curve["panel"])
        ax.legend(fontsize=8)
    # spectra at N = 10^4 (the closed forms, drawn)
    ax = axes[1, 1]
    side = 100
    q = brillouin_zone_reduce(lattice_wavevectors(side, side), 1.0).reshape(-1, 2)
    qn = np.linalg.norm(q, axis=1)
    order = np.argsort(qn)[1:]
    for label, noise, params in (
        (r"stress, $\gamma = 0$", "stress", {"sigma": 1.0, "tau": TAU}),
        (r"force, $\gamma = 0$", "force", {"f": 1.0, "tau": TAU}),
        (r"FDT pair only", "fdt", {"T2": 1.0, "gamma": 1.0}),
        (r"FDT particle only", "fdt", {"T1": 1.0}),
    ):
        spectrum = theory.lattice_spectrum(q[order], 1.0, noise, **params)
        ax.loglog(qn[order], spectrum, ".", ms=2, label=label)
    ax.loglog(qn[order], 0.5 / qn[order] ** 2, "k:", lw=0.8, label=r"$\propto q^{-2}$")
    ax.set_xlabel(r"$|q|$ (first Brillouin zone)")
    ax.set_ylabel(r"$\langle |u_q|^2 \rangle / N$")
    ax.set_title(r"spectra, $N = 10^4$")
    ax.legend(fontsize=8)
    fig.suptitle(
        r"Harmonic triangular lattice (science §3), $k = \zeta = a = 1$, $\tau = 25$: "
        "pair-wise noise keeps $\\langle u^2\\rangle$ finite, particle-wise noise makes it grow "
        f"as log N ({study.preset_label(summary)})",
        fontsize=10,
    )
    return study.save_figure(fig, out, "u2_vs_N.png")


SCENE = study.SceneDef(name="theory", parts={}, analyze=analyze, draw=draw)

if __name__ == "__main__":
    study.main(SCENE)
