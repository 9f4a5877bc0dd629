"""science §5 "snapshots": pABP at the study's f = 0.1 (solid), 0.112 (coexistence) and 0.15
(liquid), coloured by arg psi_6, arg psi_q0, the coordination z_i and how far each disk has
moved from its own lattice site (in spacings, to its nearest site).

    python examples/snapshots/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per f: Psi_6, Psi_q0 (errors: seeds or blocks), the defect fraction (z_i != 6) and the
fraction of disks nearer another lattice site than their own, of the last static frame, which
the snapshots show.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study

HERE = Path(__file__).resolve().parent


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Per f: order parameters with errors and the defect fraction; the last static frame."""
    part = parts["pabp"]
    points, frames = [], []
    for f in part.values("f"):
        runs = part.select(f=f)
        point = study.order_point(runs)
        order = runs[0].analysis("order")
        moved = site_distance(runs[0], order["positions"])
        points.append({"f": f, "Psi_6": point["Psi_6"], "Psi_6_err": point["Psi_6_err"],
                       "Psi_q0": point["Psi_q0"], "Psi_q0_err": point["Psi_q0_err"],
                       "defect_fraction": point["defect_fraction"], "steady": point["steady"],
                       "plateau": point["plateau"],
                       "site_changed_fraction": float(np.mean(moved > 0))})
        frames.append((f, runs[0].summary["box"], order, moved))
    return {"points": points, "_arrays": {"frames": frames}}


def site_distance(run: study.Run, positions: np.ndarray) -> np.ndarray:
    """|R_i| / a per particle of one frame: how many spacings its nearest lattice site lies from
    its own (0: its own site; :func:`openactive.crystal.nearest_lattice_vector` of its
    displacement, centre-of-mass drift removed)."""
    from openactive.analysis import displacements
    from openactive.crystal import nearest_lattice_vector

    a = float(run.summary["box"][0]) / int(run.summary["n_x"])
    u = displacements(np.asarray(positions, dtype=np.float64), run.trajectory().reference)
    return np.hypot(*nearest_lattice_vector(u, a).T) / a


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """Rows: f; columns: arg psi_6, arg psi_q0, z_i, and how far each disk's nearest site is
    from its own."""
    plt = study.pyplot()

    from openactive.figures.snapshots import plot_coordination, plot_phase, plot_site_changes

    frames = arrays["frames"]
    fig, axes = plt.subplots(len(frames), 4, figsize=(13.5, 3.3 * len(frames)), squeeze=False)
    for row, ((f, box, order, moved), point) in enumerate(zip(frames, summary["points"],
                                                               strict=True)):
        pos = order["positions"]
        plot_phase(pos, box, order["psi6"], ax=axes[row, 0], D=2.0,
                   title=rf"f = {f:g}: arg $\psi_6$ ($\Psi_6$ = {point['Psi_6']:.2f})")
        plot_phase(pos, box, order["psi_q0"], ax=axes[row, 1], D=2.0,
                   title=rf"arg $\psi_{{q_0}}$ ($\Psi_{{q_0}}$ = {point['Psi_q0']:.2f})")
        plot_coordination(pos, box, order["z"], ax=axes[row, 2], D=2.0,
                          title=f"z_i (defects {100 * point['defect_fraction']:.1f} %)")
        plot_site_changes(pos, box, moved, ax=axes[row, 3], D=2.0,
                          title=f"site changed ({100 * point['site_changed_fraction']:.1f} %)")
    part = summary["parts"]["pabp"]
    fig.suptitle(f"pABP snapshots, N = {part['N'][0]}, t = {part['duration']:g} "
                 f"({study.preset_label(summary)}; f in the study's convention)", fontsize=10)
    return study.save_figure(fig, out, "snapshots.png", dpi=90)


SCENE = study.SceneDef(
    name="snapshots",
    parts={"pabp": HERE},
    analyze=analyze,
    draw=draw,
)

if __name__ == "__main__":
    study.main(SCENE)
