"""``analyze_run``: every measurement of SPEC §4 on one run directory, written to DIR/analysis/.

Which frames feed which measurement:

- static averages (S(q), <|u_q|^2>, <u^2>, psi_6, psi_q0, Psi_x, C_x(r)) use the *steady window*,
  the frames with index >= ``steady_fraction * T`` (default the second half of the run),
  evenly subsampled to at most ``max_frames``; C_x(r) uses at most ``correlation_frames`` of
  them (the pair sum is the most expensive step);
- the psi_6(t) time series uses up to ``max_frames`` frames spread over the whole run (it is
  there to judge whether the steady window is steady);
- MSD and F_s use every frame of the steady window (time-origin averages need them all);
- the movie uses up to ``movie_frames`` frames spread over the whole run.

Files (each written atomically: temporary file, then ``os.replace``)::

    analysis/summary.json          scalars: Psi_6, Psi_q0, q0, |q0|, <u^2>, frames used, ...
    analysis/structure.npz         q (M, 2), S (M,), q_radial, S_radial, q0
    analysis/spectrum.npz          q (N-1, 2), u2q, q_radial, u2q_radial, u2
    analysis/order.npz             frames, Psi_6, Psi_q0 (per frame), and psi6, psi_q0, z,
                                   positions of the last static frame
    analysis/correlation.npz       r, C6, Cq0
    analysis/dynamics.npz          lags [frames], t [time], msd, Fs, k
    analysis/timeseries.npz        frames, t, psi6 (|<psi_6>| per frame)
    analysis/*.png, movie.gif      the figures
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from openactive.analysis.correlation import correlation
from openactive.analysis.dynamics import msd, self_intermediate_scattering
from openactive.analysis.order import global_order, hexatic, translational
from openactive.analysis.spectrum import (
    displacement_spectrum,
    displacements,
    mean_u2,
)
from openactive.analysis.structure import first_peak, radial_average, structure_factor
from openactive.errors import SimulationError

#: Valid names for ``what`` (and ``openactive analyze DIR --what ...``).
WHAT: tuple[str, ...] = (
    "structure",
    "spectrum",
    "order",
    "correlation",
    "dynamics",
    "timeseries",
    "movie",
)
#: What ``what=None`` runs: everything but the movie (slow to render at large N).
DEFAULT_WHAT: tuple[str, ...] = tuple(w for w in WHAT if w != "movie")

_PARTICLE_MODELS = ("abp", "pabp")
_VERTEX_MODELS = ("jtvm", "spvm", "vm")


def validate_what(what: list[str] | tuple[str, ...] | str | None) -> list[str]:
    """The requested analyses in canonical order; an unknown name is a ``ValueError``."""
    if what is None:
        return list(DEFAULT_WHAT)
    names = [what] if isinstance(what, str) else list(what)
    if "all" in names:
        return list(WHAT)
    unknown = [w for w in names if w not in WHAT]
    if unknown:
        raise ValueError(
            f"unknown analysis {', '.join(map(repr, unknown))}: choose from "
            f"{', '.join(WHAT)} (or 'all')"
        )
    if not names:
        raise ValueError(f"nothing to analyse: choose one or more of {', '.join(WHAT)}")
    return [w for w in WHAT if w in names]


def analyze_run(
    directory: str | os.PathLike,
    what: list[str] | None = None,
    progress: bool = True,
    *,
    q_max: float = 5.0,
    dq: float = 0.01,
    dr: float | None = None,
    r_max: float | None = None,
    k: float | None = None,
    steady_fraction: float = 0.5,
    max_frames: int = 50,
    correlation_frames: int = 5,
    movie_frames: int = 60,
    figures: bool = True,
) -> dict:
    """Analyse the run in ``directory`` and write ``directory/analysis/`` (see module doc).

    Args:
        directory: a run directory written by ``openactive run``.
        what: names from :data:`WHAT` (default :data:`DEFAULT_WHAT`; ``["all"]`` adds the
            movie). An unknown name is a ``ValueError`` that lists the valid ones.
        progress: show tqdm progress bars over frames (on stderr).
        q_max: largest |q| of S(q) [1/length], default 5.
        dq: shell width of the radial averages [1/length], default 0.01 (SPEC §4).
        dr: bin width of C(r) [length], default a tenth of the mean spacing.
        r_max: range of C(r) [length], default min(Lx, Ly) / 2.
        k: |k| of F_s(k, t) along x [1/length]; default 2 pi / D (SPEC §4) with D = 2 for the
            particle models (or the scene's ``D``), 1 (sqrt(A0)) for vertex models, and the
            lattice spacing otherwise.
        steady_fraction: the steady window starts at this fraction of the frames, default 0.5.
        max_frames: most frames per static average and for the time series, default 50.
        correlation_frames: most frames for C(r), default 5.
        movie_frames: most frames in the movie, default 60.
        figures: write the PNG figures (and the movie if asked), default True.

    Returns:
        The summary (the content of ``summary.json``) plus ``"files"``: the written paths.

    Raises:
        SimulationError: the directory is missing, not a run directory, or corrupt.
        ValueError: an unknown name in ``what`` or an out-of-range option.
    """
    from tqdm.auto import tqdm

    from openactive.trajectory.reader import Trajectory

    names = validate_what(what)
    if not 0.0 <= steady_fraction < 1.0:
        raise ValueError(f"steady_fraction must be in [0, 1), got {steady_fraction!r}")
    for label, value in (
        ("max_frames", max_frames),
        ("correlation_frames", correlation_frames),
        ("movie_frames", movie_frames),
    ):
        if int(value) < 1:
            raise ValueError(f"{label} must be >= 1, got {value!r}")

    directory = Path(directory)
    traj = Trajectory.open(directory)
    pos, box, ref = _checked(traj, directory)
    n_frames, n = pos.shape[:2]
    times = (
        np.asarray(traj.times, dtype=np.float64)
        if traj.times is not None
        else np.arange(n_frames, dtype=np.float64)
    )
    out = directory / "analysis"
    out.mkdir(exist_ok=True)
    files: list[str] = []

    steady = np.arange(min(int(np.floor(steady_fraction * n_frames)), n_frames - 1), n_frames)
    static = _spread(steady, max_frames)
    series = _spread(np.arange(n_frames), max_frames)
    movie_idx = _spread(np.arange(n_frames), movie_frames)
    spacing = float(np.sqrt(box[0] * box[1] / n))
    summary: dict = {
        "directory": str(directory),
        "model": traj.model,
        "N": int(n),
        "n_x": int(traj.n_x),
        "n_y": int(traj.n_y),
        "box": [float(box[0]), float(box[1])],
        "n_frames": int(n_frames),
        "what": names,
        "steady_window": [int(steady[0]), int(steady[-1])],
        "static_frames": static.tolist(),
    }

    need_q0 = any(w in names for w in ("structure", "order", "correlation"))
    need_psi = any(w in names for w in ("order", "correlation", "timeseries", "movie"))

    # --- S(q) and q0 over the static frames ------------------------------------------------
    if need_q0:
        S_sum = None
        for t in tqdm(static, desc="S(q)", unit="frame", disable=not progress):
            q, S = structure_factor(pos[t], box, q_max)
            S_sum = S if S_sum is None else S_sum + S
        S = S_sum / len(static)
        q0 = first_peak(q, S)
        summary["q0"] = q0.tolist()
        summary["q0_abs"] = float(np.hypot(*q0))
        if "structure" in names:
            q_rad, S_rad = radial_average(q, S, dq)
            files.append(
                _savez(
                    out / "structure.npz",
                    q=q,
                    S=S,
                    q_radial=q_rad,
                    S_radial=S_rad,
                    q0=q0,
                    frames=static,
                )
            )
            summary["S_max"] = float(S.max())
            summary["S_small_q"] = float(S_rad[0])
            if figures:
                from openactive.figures import plot_structure_factor, save

                ax = plot_structure_factor(q_rad, S_rad, label=traj.model or None)
                files.append(str(save(ax.figure, out / "structure_factor.png")))

    # --- displacements from the lattice -----------------------------------------------------
    if "spectrum" in names:
        if traj.n_x * traj.n_y != n:
            raise SimulationError(
                f"{str(directory / 'reference.npz')!r}: n_x * n_y = {traj.n_x} * {traj.n_y} != "
                f"N = {n}; the displacement spectrum needs the lattice numbering"
            )
        u = displacements(pos[static], ref)
        qu, u2q = displacement_spectrum(u, traj.n_x, traj.n_y, box=box)
        qu_rad, u2q_rad = radial_average(qu, u2q, dq)
        u2 = mean_u2(u)
        summary["u2"] = u2
        files.append(
            _savez(
                out / "spectrum.npz",
                q=qu,
                u2q=u2q,
                q_radial=qu_rad,
                u2q_radial=u2q_rad,
                u2=np.float64(u2),
                frames=static,
            )
        )
        if figures:
            from openactive.figures import plot_displacement_spectrum, save

            ax = plot_displacement_spectrum(qu, u2q, label=traj.model or None)
            files.append(str(save(ax.figure, out / "displacement_spectrum.png")))

    # --- psi_6, z, psi_q0 per frame ----------------------------------------------------------
    psi_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    if need_psi:
        wanted = set()
        if "order" in names or "correlation" in names:
            wanted.update(static.tolist())
        if "timeseries" in names:
            wanted.update(series.tolist())
        if "movie" in names:
            wanted.update(movie_idx.tolist())
        for t in tqdm(sorted(wanted), desc="psi_6", unit="frame", disable=not progress):
            psi_cache[t] = hexatic(pos[t], box)

    if "order" in names:
        psi6_t = np.array([global_order(psi_cache[t][0]) for t in static])
        psi_q0_frames = [translational(pos[t], q0) for t in static]
        psiq_t = np.array([global_order(p) for p in psi_q0_frames])
        last = int(static[-1])
        psi6_last, z_last = psi_cache[last]
        summary["Psi_6"] = float(psi6_t.mean())
        summary["Psi_q0"] = float(psiq_t.mean())
        summary["defect_fraction"] = float(np.mean(z_last != 6))
        files.append(
            _savez(
                out / "order.npz",
                frames=static,
                Psi_6=psi6_t,
                Psi_q0=psiq_t,
                psi6=psi6_last,
                psi_q0=psi_q0_frames[-1],
                z=z_last,
                positions=pos[last],
            )
        )
        if figures:
            from openactive.figures import plot_snapshots

            plot_snapshots(
                pos[last], box, psi6_last, psi_q0_frames[-1], z_last, path=out / "snapshots.png"
            )
            files.append(str(out / "snapshots.png"))

    if "correlation" in names:
        r_max_ = 0.5 * min(box) if r_max is None else float(r_max)
        dr_ = 0.1 * spacing if dr is None else float(dr)
        frames_c = _spread(static, correlation_frames)
        C_sum = None
        for t in tqdm(frames_c, desc="C(r)", unit="frame", disable=not progress):
            values = np.column_stack([psi_cache[t][0], translational(pos[t], q0)])
            r, C = correlation(pos[t], box, values, r_max_, dr_)
            C_sum = C if C_sum is None else C_sum + C
        C = C_sum / len(frames_c)
        files.append(_savez(out / "correlation.npz", r=r, C6=C[:, 0], Cq0=C[:, 1], frames=frames_c))
        summary["correlation_frames"] = frames_c.tolist()
        if figures:
            from openactive.figures import plot_correlations, save

            ax = plot_correlations(r, {r"$C_6$": C[:, 0], r"$C_{q_0}$": C[:, 1]})
            files.append(str(save(ax.figure, out / "correlations.png")))

    if "dynamics" in names:
        if len(steady) < 2:
            raise ValueError(
                f"dynamics needs at least 2 frames in the steady window, the run has {n_frames} "
                f"frames and steady_fraction={steady_fraction}: lower steady_fraction"
            )
        k_ = _default_k(traj, spacing) if k is None else float(k)
        window = np.ascontiguousarray(pos[steady])
        lags, m = msd(window)
        _, fs = self_intermediate_scattering(window, k_, lags=lags)
        tw = times[steady]
        lag_t = np.array([np.mean(tw[lag:] - tw[:-lag]) for lag in lags])
        files.append(
            _savez(out / "dynamics.npz", lags=lags, t=lag_t, msd=m, Fs=fs, k=np.array([k_, 0.0]))
        )
        summary["k"] = [k_, 0.0]
        summary["msd_final"] = float(m[-1])
        summary["Fs_final"] = float(fs[-1])
        if figures:
            from openactive.figures import plot_dynamics

            plot_dynamics(lag_t, m, fs, path=out / "dynamics.png")
            files.append(str(out / "dynamics.png"))

    if "timeseries" in names:
        ts = np.array([global_order(psi_cache[t][0]) for t in series])
        files.append(_savez(out / "timeseries.npz", frames=series, t=times[series], psi6=ts))
        summary["psi6_timeseries_last"] = float(ts[-1])
        if figures:
            from openactive.figures import plot_order_timeseries, save

            ax = plot_order_timeseries(times[series], ts)
            files.append(str(save(ax.figure, out / "timeseries.png")))

    if "movie" in names and figures:
        from openactive.figures import write_movie

        psi = np.stack([psi_cache[t][0] for t in movie_idx])
        files.append(
            str(write_movie(out / "movie.gif", pos[movie_idx], box, psi, times=times[movie_idx]))
        )

    summary_path = out / "summary.json"
    files.append(str(summary_path))
    summary["files"] = files
    # an analysis of some measurements keeps the scalars an earlier run wrote for the others
    previous = _previous_summary(summary_path)
    merged = {**previous, **summary,
              "files": sorted(set(previous.get("files", [])) | set(files))}
    _write_text(summary_path, json.dumps(merged, indent=2, sort_keys=True) + "\n")
    return merged


def _previous_summary(path: Path) -> dict:
    """The summary an earlier ``analyze`` left in ``path`` (empty if none or unreadable)."""
    try:
        previous = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return previous if isinstance(previous, dict) else {}


def _checked(traj, directory: Path) -> tuple[np.ndarray, tuple[float, float], np.ndarray]:
    pos = np.asarray(traj.positions)
    ref = np.asarray(traj.reference, dtype=np.float64)
    if pos is None or pos.ndim != 3 or pos.shape[2] != 2 or pos.shape[0] == 0:
        raise SimulationError(
            f"{str(directory / 'frames')!r}: positions must be (T, N, 2), got "
            f"{None if pos is None else pos.shape}"
        )
    if ref.shape != pos.shape[1:]:
        raise SimulationError(
            f"{str(directory / 'reference.npz')!r}: r0 has shape {ref.shape} but the frames hold "
            f"{pos.shape[1]} particles"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(pos), axis=(1, 2)))
    if bad.size:
        raise SimulationError(
            f"{str(directory / 'frames')!r}: frame {int(bad[0])} (of {pos.shape[0]}) holds NaN "
            "or inf positions; the run blew up there"
        )
    Lx, Ly = traj.box
    if not (np.isfinite(Lx) and np.isfinite(Ly) and Lx > 0 and Ly > 0):
        raise SimulationError(f"{str(directory / 'reference.npz')!r}: bad box {traj.box!r}")
    return pos.astype(np.float64, copy=False), (float(Lx), float(Ly)), ref


def _spread(indices: np.ndarray, at_most: int) -> np.ndarray:
    """At most ``at_most`` entries of ``indices``, evenly spread, always keeping the last."""
    indices = np.asarray(indices)
    if indices.size <= at_most:
        return indices
    pick = np.unique(np.round(np.linspace(0, indices.size - 1, int(at_most))).astype(int))
    return indices[pick]


def _default_k(traj, spacing: float) -> float:
    model = traj.model.lower()
    scene = traj.scene
    if model in _PARTICLE_MODELS:
        D = scene.get("D", scene.get("particles", {}).get("D", 2.0))
        return float(2.0 * np.pi / float(D))
    if model in _VERTEX_MODELS:
        return float(2.0 * np.pi)
    return float(2.0 * np.pi / (traj.box[0] / max(traj.n_x, 1)))


def _savez(path: Path, **arrays) -> str:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    os.replace(tmp, path)
    return str(path)


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
