"""One function per measurement of science §4 on a loaded run (``pipeline.run.RunData``).

Each takes the run (and its options), computes with :mod:`openactive.analysis`, writes its
``.npz`` and figure into ``run.out`` (appending to ``run.files``), and returns its summary
scalars. Shared intermediate results live on the run: ``run.q0`` (from :func:`structure`) and
``run.psi6`` (psi_6 and z per frame, from :func:`psi6_of`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive.analysis import (
    Correlation,
    DisplacementSpectrum,
    StaticStructureFactor,
    displacements,
    global_order,
    hexatic,
    mean_u2,
    msd,
    self_intermediate_scattering,
    site_change_series,
    translational,
)
from openactive.atomic import atomic_save_npz
from openactive.crystal import mean_distance
from openactive.errors import SimulationError
from openactive.pipeline.frames import spread
from openactive.registry import ModelFamily, family
from openactive.tissue import new_edges


class Skipped(Exception):
    """A measurement the run has too little data for; the message says why and what to
    change. ``analyze_run`` records it under ``"skipped"`` and does the others."""




def _bar(run, frames, desc: str):
    if not run.progress:
        return frames  # (tqdm's import is a tenth of a second of a quiet analysis)
    from tqdm.auto import tqdm

    return tqdm(frames, desc=desc, unit="frame", disable=not run.progress)


def _save(run, name: str, **arrays) -> None:
    path = run.out / name
    atomic_save_npz(path, **arrays)
    run.files.append(path)


def _figure(run, path: Path) -> None:
    run.files.append(path)


def labels(run):
    """The per-run figures' title (model, N, f with its convention, t) and units."""
    t_end = float(run.times[-1]) if len(run.times) else 0.0
    return figure_labels(run.traj, run.n, t_end)


def figure_labels(traj, n: int, t_end: float):
    """:class:`~openactive.figures.Labels` of a run: its model, N, f (and the applied f where
    its force_prefactor is not 1), t, and its family's unit of length."""
    from openactive.figures import Labels

    scene = traj.scene
    try:
        unit = family(traj.model.lower()).length_unit
    except ValueError:
        unit = "length"
    f, prefactor = scene.get("f"), float(scene.get("force_prefactor", 1.0))
    force = "" if f is None else f", f = {float(f):g}" + (
        f" (applied {prefactor * float(f):g})" if prefactor != 1.0 else "")
    if scene.get("f_ramp"):
        force = ", f ramped " + r"$\to$".join(f"{float(v):g}" for _, v in scene["f_ramp"])
    return Labels(title=f"{traj.model or 'run'} N = {n}{force}, t = {t_end:g}", length=unit)


def structure(run, q_max: float, dq: float, write: bool) -> dict:
    """S(q) over the static frames, its Bragg peak q0 (kept on ``run.q0``) and, if ``write``,
    ``structure.npz`` and ``structure_factor.png``."""
    sf = StaticStructureFactor(q_max, dq)
    for t in _bar(run, run.static, "S(q)"):
        sf.compute((run.box, run.positions[t]), reset=False)
    q, S = sf.q, sf.S_q
    run.q0 = sf.q0
    out = {"q0": run.q0.tolist(), "q0_abs": float(np.hypot(*run.q0))}
    if not write:
        return out
    q_rad, S_rad = sf.q_radial, sf.S_radial
    _save(run, "structure.npz", q=q, S=S, q_radial=q_rad, S_radial=S_rad, q0=run.q0,
          frames=run.static)
    out["S_max"] = float(S.max())
    out["S_small_q"] = float(S_rad[0])
    if run.figures:
        from openactive.figures import plot_structure_factor, save

        ax = plot_structure_factor(q_rad, S_rad, label=run.traj.model or None,
                                   labels=labels(run))
        _figure(run, save(ax.figure, run.out / "structure_factor.png"))
    return out


def spectrum(run, dq: float) -> dict:
    """<|u_q|^2> and <u^2> over the static frames: ``spectrum.npz``, its figure."""
    traj = run.traj
    if traj.n_x * traj.n_y != run.n:
        raise SimulationError(
            f"{str(run.out.parent / 'reference.npz')!r}: n_x * n_y = {traj.n_x} * {traj.n_y} "
            f"!= N = {run.n}; the displacement spectrum needs the lattice numbering"
        )
    ds = DisplacementSpectrum(run.reference, traj.n_x, traj.n_y, run.box, dq)
    ds.compute((run.box, run.positions[run.static]))
    qu, u2q = ds.q, ds.u2q
    _save(run, "spectrum.npz", q=qu, u2q=u2q, q_radial=ds.q_radial, u2q_radial=ds.u2q_radial,
          u2=np.float64(ds.u2), frames=run.static)
    if run.figures:
        from openactive.figures import plot_displacement_spectrum, save

        ax = plot_displacement_spectrum(qu, u2q, q_radial=ds.q_radial, u2q_radial=ds.u2q_radial,
                                        labels=labels(run))
        _figure(run, save(ax.figure, run.out / "displacement_spectrum.png"))
    return {"u2": ds.u2}


def psi6_of(run, frames) -> None:
    """psi_6 and z of ``frames`` into ``run.psi6`` (each frame once)."""
    todo = sorted(set(int(t) for t in frames) - set(run.psi6))
    for t in _bar(run, todo, "psi_6"):
        run.psi6[t] = hexatic(run.positions[t], run.box)


def order(run) -> dict:
    """Psi_6, Psi_q0 and the defect fraction over the static frames: ``order.npz``, the
    snapshots of the last static frame."""
    psi6_of(run, run.static)
    pos = run.positions
    psi6_t = np.array([global_order(run.psi6[t][0]) for t in run.static])
    psi_q0_frames = [translational(pos[t], run.q0) for t in run.static]
    psiq_t = np.array([global_order(p) for p in psi_q0_frames])
    last = int(run.static[-1])
    psi6_last, z_last = run.psi6[last]
    _save(run, "order.npz", frames=run.static, Psi_6=psi6_t, Psi_q0=psiq_t, psi6=psi6_last,
          psi_q0=psi_q0_frames[-1], z=z_last, positions=pos[last])
    if run.figures:
        from openactive.figures import plot_snapshots

        tissue, t1 = _tissue(run, last)
        plot_snapshots(pos[last], run.box, psi6_last, psi_q0_frames[-1], z_last,
                       path=run.out / "snapshots.png", tissue=tissue, t1_edges=t1,
                       labels=labels(run))
        _figure(run, run.out / "snapshots.png")
    return {"Psi_6": float(psi6_t.mean()), "Psi_q0": float(psiq_t.mean()),
            "defect_fraction": float(np.mean(z_last != 6))}


def correlation(run, r_max: float | None, dr: float | None, n_frames: int) -> dict:
    """C_6(r) and C_q0(r) over at most ``n_frames`` static frames, with each frame's pair
    counts and sums per bin (``pair_counts (T, n_bins)``, ``pair_sums (T, n_bins, 2)``, C_6
    then C_q0) and the bin width ``dr``: ``correlation.npz``."""

    r_max_ = 0.5 * min(run.box) if r_max is None else float(r_max)
    dr_ = 0.1 * mean_distance(run.box, run.n) if dr is None else float(dr)
    frames = spread(run.static, n_frames)
    psi6_of(run, frames)
    corr = Correlation(r_max_, dr_)
    for t in _bar(run, frames, "C(r)"):
        values = np.column_stack([run.psi6[t][0], translational(run.positions[t], run.q0)])
        corr.compute((run.box, run.positions[t]), values, reset=False)
    r, C = corr.r, corr.C
    # per frame and bin, the pair counts and the sums of Re(psi_i psi_j*) of C_6 and C_q0:
    # the pair average over any range of bins, with its frame-to-frame scatter, needs no
    # second pass over the pairs
    _save(run, "correlation.npz", r=r, C6=C[:, 0], Cq0=C[:, 1], frames=frames, dr=dr_,
          pair_counts=corr.pair_counts, pair_sums=corr.pair_sums)
    if run.figures:
        from openactive.figures import plot_correlations, save

        ax = plot_correlations(r, {r"$C_6$": C[:, 0], r"$C_{q_0}$": C[:, 1]},
                               labels=labels(run))
        _figure(run, save(ax.figure, run.out / "correlations.png"))
    return {"correlation_frames": frames.tolist()}


def dynamics(run, k: float | None, steady_fraction: float) -> dict:
    """MSD(t) and F_s(k, t) over every frame of the steady window: ``dynamics.npz``."""
    if len(run.steady) < 2:
        raise Skipped(
            f"needs at least 2 frames in the steady window; the run has "
            f"{run.positions.shape[0]} frame(s) and steady_fraction = {steady_fraction} leaves "
            f"{len(run.steady)}: lower steady_fraction (--steady-fraction) or run longer"
        )
    k_ = default_k(run.traj) if k is None else float(k)
    window = np.ascontiguousarray(run.positions[run.steady])
    lags, m = msd(window)
    _, fs = self_intermediate_scattering(window, k_, lags=lags)
    tw = run.times[run.steady]
    lag_t = np.array([np.mean(tw[lag:] - tw[:-lag]) for lag in lags])
    _save(run, "dynamics.npz", lags=lags, t=lag_t, msd=m, Fs=fs, k=np.array([k_, 0.0]))
    if run.figures:
        from openactive.figures import plot_dynamics

        u2 = (mean_u2(displacements(run.positions[run.static], run.reference))
              if run.reference.shape == run.positions.shape[1:] else None)
        plot_dynamics(lag_t, m, fs, path=run.out / "dynamics.png", u2=u2, k=k_,
                      labels=labels(run))
        _figure(run, run.out / "dynamics.png")
    return {"k": [k_, 0.0], "msd_final": float(m[-1]), "Fs_final": float(fs[-1])}


def timeseries(run) -> dict:
    """Over frames spread across the run, ``timeseries.npz``: |<psi_6>|(t), the defect
    fraction (z_i != 6), <u^2>(t) from the reference sites (centre-of-mass drift removed), and
    how much of it is particles that changed site: ``hopped_fraction``, the fraction of
    particles nearer another lattice site than their own (u_i past its site's Voronoi cell),
    and ``u2_nearest_site``, <u^2> of the displacements from the nearest site
    (:func:`openactive.analysis.nearest_site_displacements`, spacing Lx / n_x)."""
    psi6_of(run, run.series)
    ts = np.array([global_order(run.psi6[t][0]) for t in run.series])
    defects = np.array([np.mean(run.psi6[t][1] != 6) for t in run.series])
    a = run.box[0] / run.traj.n_x
    sites = site_change_series([run.positions[t] for t in run.series], run.reference, a)
    _save(run, "timeseries.npz", frames=run.series, t=run.times[run.series], psi6=ts,
          defect_fraction=defects, **sites)
    if run.figures:
        from openactive.figures import plot_order_timeseries, save

        ax = plot_order_timeseries(run.times[run.series], ts,
                                   steady_from=float(run.times[run.steady[0]]),
                                   labels=labels(run))
        _figure(run, save(ax.figure, run.out / "timeseries.png"))
    return {"psi6_timeseries_last": float(ts[-1])}


def movie(run) -> None:
    """``movie.gif`` of the movie frames coloured by arg psi_6."""
    from openactive.figures import write_movie

    psi6_of(run, run.movie)
    psi = np.stack([run.psi6[int(t)][0] for t in run.movie])
    traj, frames = run.traj, [int(t) for t in run.movie]
    polygons = {}
    if traj.vertices is not None and traj.cells is not None:
        polygons = {"vertices": traj.vertices[frames], "cells": traj.cells[frames],
                    "t1_edges": [_tissue(run, t)[1] for t in frames]}
    _figure(run, Path(write_movie(run.out / "movie.gif", run.positions[run.movie], run.box, psi,
                                  times=run.times[run.movie], **polygons)))


def _tissue(run, t: int) -> tuple[tuple | None, np.ndarray | None]:
    """``((vertices, cells), T1 edges since the previous frame)`` of frame ``t`` of a tissue,
    ``(None, None)`` for the other models (they are drawn as disks)."""
    traj = run.traj
    if traj.vertices is None or traj.cells is None:
        return None, None
    t1 = new_edges(traj.cells[t - 1], traj.cells[t]) if t > 0 else None
    return (traj.vertices[t], traj.cells[t]), t1


def default_k(traj) -> float:
    """|k| of F_s, 2 pi / the model family's length scale (science §4): 2 pi / D for disks,
    2 pi / sqrt(A0) for tissues, 2 pi / a for the harmonic lattice and for a trajectory of no
    known model (a = Lx / n_x)."""
    try:
        fam = family(traj.model.lower())
    except ValueError:
        fam = ModelFamily()
    return float(2.0 * np.pi / fam.length_scale(traj.scene, traj.box, traj.n_x))
