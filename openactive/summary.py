"""What a finished run showed: the closing summary of ``openactive run`` / ``resume``.

:func:`run_summary` reads a run directory and measures, over the steady window (the second half
of the frames, at most ``max_frames`` of them):

- Psi_6 and Psi_q0 (science §4), q0 the Bragg peak of the averaged S(q);
- <u^2>, the mean square displacement from the reference lattice (centre-of-mass drift removed);
- the small-q slope of S(q): a least-squares line through ``log S`` against ``log q`` over the
  ``n_shells`` smallest non-empty shells of the radial average (shell width ``dq``), with the
  standard error of the slope from the residuals. Pair-wise (pABP, jtVM) forcing predicts
  S ~ q^2 (hyperuniform), particle-wise (ABP, SPVM) S(0) > 0 (slope 0), science §3.

It writes ``DIR/snapshot.png`` (arg psi_6, arg psi_q0, z_i; tissues as polygons with the
edges new since the previous frame, the T1 sites, in red) and ``DIR/structure_factor.png``
(S(q) with its q^2 guide and the fit), and :func:`format_summary` gives the lines to print.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from openactive.analysis import (
    displacements,
    first_peak,
    global_order,
    hexatic,
    mean_u2,
    radial_average,
    structure_factor,
    translational,
)
from openactive.analysis.statistics import small_q_slope
from openactive.run_directory import RAMP_FIGURE, SNAPSHOT, STATE_LOG, STRUCTURE_FACTOR
from openactive.tissue import cell_sides, new_edges


def run_summary(directory: str | os.PathLike, *, max_frames: int | None = None,
                n_shells: int = 10, dq: float = 0.01, figures: bool = True) -> dict:
    """Measure what the run in ``directory`` showed, and draw it (see the module doc).

    Args:
        directory: a run directory (any model).
        max_frames: most frames of the steady window to average; default the one
            ``analyze`` uses (``pipeline.frames.STATIC_FRAMES``), so both report the same Psi_6.
        n_shells: shells of the small-q fit, default 10.
        dq: shell width of the radial average [1/length], default 0.01 (science §4).
        figures: write ``snapshot.png`` and ``structure_factor.png``, default True.

    Returns:
        A dict: ``model``, ``N``, ``time``, ``frames`` (indices averaged), ``Psi_6``,
        ``Psi_q0``, ``q0``, ``u2`` [length^2], ``S_small_q`` (the fit of
        :func:`small_q_slope`), ``files``.
    """
    from openactive.pipeline import default_q_max
    from openactive.pipeline.frames import STATIC_FRAMES, STEADY_FRACTION, spread, steady_window
    from openactive.trajectory.reader import Trajectory

    directory = Path(directory)
    traj = Trajectory.open(directory)
    pos, box = np.asarray(traj.positions, dtype=np.float64), traj.box
    n_frames, n = pos.shape[:2]
    frames = spread(steady_window(n_frames, STEADY_FRACTION),
                    STATIC_FRAMES if max_frames is None else max_frames)
    q, S = structure_factor(pos[frames], box, q_max=default_q_max(box, traj.n_x))
    q0 = first_peak(q, S)
    q_rad, S_rad = radial_average(q, S, dq)
    fit = small_q_slope(q_rad, S_rad, n_shells)
    psi6_t, psiq_t = [], []
    for t in frames:
        psi6, z = hexatic(pos[t], box)
        psi_q0 = translational(pos[t], q0)
        psi6_t.append(global_order(psi6))
        psiq_t.append(global_order(psi_q0))
    u2 = mean_u2(displacements(pos[frames], traj.reference)) \
        if traj.reference.shape == pos.shape[1:] else None
    out = {
        "directory": str(directory),
        "model": traj.model,
        "N": int(n),
        "time": float(traj.times[-1]),
        "frames": frames.tolist(),
        "n_frames": int(n_frames),
        "Psi_6": float(np.mean(psi6_t)),
        "Psi_q0": float(np.mean(psiq_t)),
        "q0": q0.tolist(),
        "u2": None if u2 is None else float(u2),
        "S_small_q": fit,
        "expected_exponent": _expected_exponent(traj),
        "ramped": sorted(k for k in ("f_ramp", "tau_ramp") if traj.scene.get(k)),
        "files": [],
    }
    if figures:
        from openactive.figures.snapshots import plot_snapshots
        from openactive.figures.summary import plot_structure_factor_fit

        last = int(frames[-1])
        tissue, t1, diameter = None, None, None
        if traj.vertices is not None and traj.cells is not None:
            cells = traj.cells[last]
            tissue = (traj.vertices[last], cells)
            z = cell_sides(cells)
            if last > 0:
                t1 = new_edges(traj.cells[last - 1], cells)
        else:
            diameter = traj.scene.get("D")  # disks are drawn at their size
        snap = directory / SNAPSHOT
        from openactive.pipeline.measurements import figure_labels

        labels = figure_labels(traj, int(n), float(traj.times[-1]))
        plot_snapshots(pos[last], box, psi6, psi_q0, z, path=snap, D=diameter, tissue=tissue,
                       t1_edges=t1, labels=labels)
        sq = directory / STRUCTURE_FACTOR
        plot_structure_factor_fit(q_rad, S_rad, fit, path=sq, label=traj.model or None,
                                  labels=labels)
        out["files"] = [str(snap), str(sq)]
        if out["ramped"] and (directory / STATE_LOG).is_file():
            from openactive.figures.ramp import plot_ramp
            from openactive.trajectory.state_log import read_state_log

            log = read_state_log(directory)
            name = "f" if "f_ramp" in out["ramped"] else "tau"
            plot_ramp(log["time"], log[name], {k: log[k] for k in ("Psi_6", "Psi_q0")},
                      path=directory / RAMP_FIGURE, name=name, labels=labels)
            out["files"].append(str(directory / RAMP_FIGURE))
    return out


#: Slopes within this of a prediction agree with it (or within 2 standard errors, if wider):
#: at the sizes of a single run the small-q shells are not yet in the q -> 0 limit (pABP's
#: crystal gives 2.2-2.3 at N = 1024, ABP's 0-0.3).
SLOPE_MARGIN = 0.5


def _expected_exponent(traj) -> int | None:
    from openactive.registry import family

    try:
        return family(traj.model).small_q_exponent({"model": traj.model, **traj.scene})
    except ValueError:  # a trajectory of no known model
        return None


def verdict(fit: dict, expected: int | None, model: str = "") -> str:
    """What the small-q slope of S(q) says, against the model's prediction (2: pair-wise,
    hyperuniform; 0: particle-wise, S(0) > 0): agreement only where the slope is near one of
    the two and not the other (within ``max(2 sigma, SLOPE_MARGIN)``), else inconclusive."""
    slope, err = fit["slope"], fit["slope_error"]
    lo, hi = fit["q_range"]
    tol = max(2.0 * err, SLOPE_MARGIN)
    near = {x: abs(slope - x) <= tol for x in (0, 2)}
    meaning = {2: "S ~ q^2, hyperuniform", 0: "S(0) > 0, not hyperuniform"}
    kind = {2: "pair-wise", 0: "particle-wise"}
    if near[0] == near[2]:
        return (f"inconclusive: a slope of {slope:.2f} +/- {err:.2f} over q in [{lo:.3g}, "
                f"{hi:.3g}] ({fit['n_shells']} shells) tells S ~ q^2 from S(0) > 0 "
                "apart neither way; a larger N or a longer run narrows it")
    seen = 2 if near[2] else 0
    if expected is None:
        return f"{meaning[seen]} (slope {slope:.2f} +/- {err:.2f})"
    who = f"{model}'s " if model else ""
    if seen == expected:
        return f"{meaning[seen]}, as {who}{kind[expected]} forcing predicts"
    return (f"{meaning[seen]}: not what {who}{kind[expected]} forcing predicts for the solid "
            f"({meaning[expected]}); a melted or not yet steady state?")


def format_summary(summary: dict) -> str:
    """The lines ``openactive run`` prints at the end, from :func:`run_summary`'s dict."""
    fit = summary["S_small_q"]
    slope, err = fit["slope"], fit["slope_error"]
    lo, hi = fit["q_range"]
    said = verdict(fit, summary.get("expected_exponent"), summary.get("model") or "")
    if summary.get("ramped"):
        said = (f"no verdict: {' and '.join(summary['ramped'])} changed the run in time, so "
                "the frames averaged are not one steady state (state.csv follows the order "
                "through the ramp)")
    frames = summary["frames"]
    u2 = "n/a" if summary["u2"] is None else f"{summary['u2']:.4g}"
    lines = [
        f"openactive: {summary['model']} N = {summary['N']}, t = {summary['time']:.6g}; "
        f"averages over {len(frames)} frames ({frames[0]}..{frames[-1]} of "
        f"{summary['n_frames']})",
        f"  Psi_6 = {summary['Psi_6']:.3f}   Psi_q0 = {summary['Psi_q0']:.3f}   "
        f"<u^2> = {u2}",
        f"  small-q S(q) ~ q^({slope:.2f} +/- {err:.2f}) over q in [{lo:.3g}, {hi:.3g}] "
        f"({fit['n_shells']} shells)",
        f"  {said}",
    ]
    if summary.get("files"):
        lines.append("  figures: " + ", ".join(summary["files"]))
    return "\n".join(lines)
