"""Draw docs/architecture.png: the data path of openactive and the engine contract.

    python docs/architecture_figure.py
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

BOXES = [  # (x, y, w, h, title, body)
    (0.2, 6.2, 2.6, 1.1, "Scene", "scene.py, keys.py:\nthe keys of a model, checked"),
    (3.4, 6.2, 3.0, 1.1, "registry.py", "model families: keys, engines per\n"
     "route, stability, linear response"),
    (7.0, 6.9, 3.0, 0.9, "particles/family.py", "abp, pabp: numba_engine.py,\nopenmm/ routes"),
    (7.0, 5.85, 3.0, 0.9, "vertex/family.py", "jtvm, spvm: engine.py,\nobservables.py, kernels"),
    (7.0, 4.8, 3.0, 0.9, "lattice/family.py", "lattice: exact engine.py"),
    (3.4, 4.4, 3.0, 1.2, "Simulation", "simulation.py: engine_class(model,\n"
     "route), run loop, open(), writers"),
    (0.2, 4.4, 2.6, 1.2, "writers/", "frames (npz), dcd, gsd,\ncheckpoint; atomic.py"),
    (0.2, 2.4, 2.6, 1.3, "RunDirectory", "run_directory.py: layout,\nlock, segments, "
     "readers"),
    (3.4, 2.4, 3.0, 1.3, "trajectory/", "reader.py, gsdfile.py:\nTrajectory.open(DIR)"),
    (7.0, 2.4, 3.0, 1.3, "analysis/", "library: S(q), <|u_q|^2>, psi_6,\nC(r), MSD, "
     "statistics"),
    (7.0, 0.6, 3.0, 1.2, "pipeline/ + figures/", "openactive analyze:\nsummary.json, PNGs"),
    (3.4, 0.6, 3.0, 1.2, "study/ + sweep/", "the study's scenes: presets,\nparts, "
     "measurements; Dask"),
    (0.2, 0.6, 2.6, 1.2, "examples/", "one thin script per scene\nof the study"),
    (7.0, 3.85, 3.0, 0.75, "theory/ + stability.py", "linear response, time-step bound"),
    (0.2, -1.0, 9.8, 0.9, "ground floor", "errors.py, checks.py, atomic.py, crystal.py, "
     "units.py (units, physical defaults), frame.py, trigger.py, threads.py, toml.py"),
]
ARROWS = [((2.8, 6.75), (3.4, 6.75)), ((6.4, 6.95), (7.0, 7.35)), ((6.4, 6.75), (7.0, 6.3)),
          ((6.4, 6.55), (7.0, 5.25)), ((4.9, 6.2), (4.9, 5.6)), ((3.4, 5.0), (2.8, 5.0)),
          ((1.5, 4.4), (1.5, 3.7)), ((2.8, 3.05), (3.4, 3.05)), ((6.4, 3.05), (7.0, 3.05)),
          ((8.5, 2.4), (8.5, 1.8)), ((7.0, 1.2), (6.4, 1.2)), ((2.8, 1.2), (3.4, 1.2)),
          ((8.5, 4.6), (8.5, 4.8))]


def main() -> None:
    fig, ax = plt.subplots(figsize=(10.5, 8.4))
    for x, y, w, h, title, body in BOXES:
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc="#eef3fb",
                                    ec="#36598c", lw=1.2))
        ax.text(x + w / 2, y + h - 0.22, title, ha="center", va="top", weight="bold",
                fontsize=10)
        ax.text(x + w / 2, y + h / 2 - 0.2, body, ha="center", va="center", fontsize=8)
    for a, b in ARROWS:
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=14, lw=1.3,
                                     color="#36598c"))
    ax.set_xlim(0, 10.2)
    ax.set_ylim(-1.2, 8.0)
    ax.axis("off")
    ax.set_title("openactive: data flows one way (scene -> engine -> run -> trajectory -> "
                 "analysis -> figures)", fontsize=11)
    fig.tight_layout()
    fig.savefig(Path(__file__).with_name("architecture.png"), dpi=110)


if __name__ == "__main__":
    main()
