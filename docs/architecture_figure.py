"""Draw docs/architecture.png: the data path of openactive and the engine contract.

    python docs/architecture_figure.py
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

BOXES = [  # (x, y, w, h, title, body)
    (0.2, 5.0, 2.4, 1.1, "Scene", "scene.py + parameters.py\nkeys per model, checked"),
    (3.2, 5.0, 3.0, 1.1, "Engine (contract)", "engine.py: from_scene, run, state,\n"
     "set_state, forces, checkpoint, restore"),
    (6.8, 5.6, 2.6, 0.9, "particles/ + integrators/", "OpenMM disks: abp, pabp"),
    (6.8, 4.5, 2.6, 0.9, "vertex/", "Numba tissues: jtvm, spvm"),
    (6.8, 3.4, 2.6, 0.9, "lattice/", "exact harmonic lattice"),
    (3.2, 3.0, 3.0, 1.2, "Simulation", "simulation.py: run loop, triggers,\n"
     "writers, checkpoints, Ctrl-C, guards"),
    (0.2, 3.0, 2.4, 1.2, "writers/", "frames (npz), dcd, gsd,\ncheckpoint; atomic.py"),
    (0.2, 1.0, 2.4, 1.3, "RunDirectory", "run_directory.py: layout,\nmarker, lock, segments"),
    (3.2, 1.0, 3.0, 1.3, "trajectory/", "reader.py, gsdfile.py:\nTrajectory.open(DIR)"),
    (6.8, 1.0, 2.6, 1.3, "analysis/", "library: S(q), <|u_q|^2>,\npsi_6, C(r), MSD ..."),
    (6.8, -0.8, 2.6, 1.1, "pipeline/ + figures/", "openactive analyze:\nsummary.json, PNGs"),
    (3.2, -0.8, 3.0, 1.1, "crystal.py, checks.py", "ground floor: lattice geometry,\n"
     "argument checks (every layer)"),
]
ARROWS = [((2.6, 5.55), (3.2, 5.55)), ((6.2, 5.55), (6.8, 6.05)), ((6.2, 5.4), (6.8, 4.95)),
          ((6.2, 5.2), (6.8, 3.85)), ((4.7, 5.0), (4.7, 4.2)), ((3.2, 3.6), (2.6, 3.6)),
          ((1.4, 3.0), (1.4, 2.3)), ((2.6, 1.65), (3.2, 1.65)), ((6.2, 1.65), (6.8, 1.65)),
          ((8.1, 1.0), (8.1, 0.3))]


def main() -> None:
    fig, ax = plt.subplots(figsize=(10, 7.2))
    for x, y, w, h, title, body in BOXES:
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc="#eef3fb",
                                    ec="#36598c", lw=1.2))
        ax.text(x + w / 2, y + h - 0.22, title, ha="center", va="top", weight="bold",
                fontsize=10)
        ax.text(x + w / 2, y + h / 2 - 0.2, body, ha="center", va="center", fontsize=8)
    for a, b in ARROWS:
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=14, lw=1.3,
                                     color="#36598c"))
    ax.set_xlim(0, 9.6)
    ax.set_ylim(-1.0, 6.7)
    ax.axis("off")
    ax.set_title("openactive: data flows one way (scene -> engine -> run -> trajectory -> "
                 "analysis -> figures)", fontsize=11)
    fig.tight_layout()
    fig.savefig(Path(__file__).with_name("architecture.png"), dpi=110)


if __name__ == "__main__":
    main()
