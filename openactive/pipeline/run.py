"""``analyze_run``: read a run directory, choose the frames, run the measurements, write the
summary (the package docstring lists the files)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from openactive import checks
from openactive import run_directory as layout
from openactive.analysis.structure import check_q_max
from openactive.atomic import atomic_write_text
from openactive.crystal import bragg_peak
from openactive.errors import SimulationError
from openactive.pipeline import measurements
from openactive.pipeline.frames import STATIC_FRAMES, STEADY_FRACTION, spread, steady_window

#: Valid names for ``what`` (and ``openactive analyze DIR --what ...``).
WHAT: tuple[str, ...] = (*layout.ANALYSES, "movie")
#: What ``what=None`` runs: everything but the movie (slow to render at large N).
DEFAULT_WHAT: tuple[str, ...] = tuple(w for w in WHAT if w != "movie")
#: Default q_max of S(q), in units of the first Bragg peak 4 pi / (sqrt(3) a) of the reference
#: lattice: wide enough for a strained or fluctuating crystal's peak, below the second Bragg
#: shell (sqrt(3) times the first) so that the grid stays small.
Q_MAX_MARGIN = 1.25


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


def default_q_max(box: tuple[float, float], n_x: int) -> float:
    """:data:`Q_MAX_MARGIN` times the first Bragg peak of the reference lattice [1/length]:
    the lattice spacing is ``a = Lx / n_x`` (:mod:`openactive.crystal`)."""
    return Q_MAX_MARGIN * bragg_peak(float(box[0]) / int(n_x))


@dataclass
class RunData:
    """One run directory, loaded and checked, with the frames each measurement uses."""

    traj: object
    positions: np.ndarray
    box: tuple[float, float]
    reference: np.ndarray
    times: np.ndarray
    out: Path
    steady: np.ndarray
    static: np.ndarray
    series: np.ndarray
    movie: np.ndarray
    figures: bool
    progress: bool
    files: list[Path] = field(default_factory=list)
    q0: np.ndarray | None = None
    psi6: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(self.positions.shape[1])


def analyze_run(
    directory: str | os.PathLike,
    what: list[str] | None = None,
    progress: bool = True,
    *,
    q_max: float | None = None,
    dq: float = 0.01,
    dr: float | None = None,
    r_max: float | None = None,
    k: float | None = None,
    steady_fraction: float = STEADY_FRACTION,
    max_frames: int = STATIC_FRAMES,
    correlation_frames: int = 5,
    movie_frames: int = 60,
    figures: bool = True,
) -> dict:
    """Analyse the run in ``directory`` and write ``directory/analysis/`` (package docstring).

    Args:
        directory: a run directory written by ``openactive run``.
        what: names from :data:`WHAT` (default :data:`DEFAULT_WHAT`; ``["all"]`` adds the
            movie). An unknown name is a ``ValueError`` that lists the valid ones.
        progress: show tqdm progress bars over frames (on stderr).
        q_max: largest |q| of S(q) [1/length]; default :func:`default_q_max` of the run's
            reference lattice (1.25 times its first Bragg peak).
        dq: shell width of the radial averages [1/length], default 0.01 (science §4).
        dr: bin width of C(r) [length], default a tenth of the mean distance sqrt(Lx Ly / N).
        r_max: range of C(r) [length], default min(Lx, Ly) / 2.
        k: |k| of F_s(k, t) along x [1/length]; default 2 pi / D (science §4) with D = 2 for the
            particle models (or the scene's ``D``), 2 pi (sqrt(A0) = 1) for vertex models, and
            2 pi / a (a the lattice spacing) otherwise.
        steady_fraction: the steady window starts at this fraction of the frames, default 0.5.
        max_frames: most frames per static average and for the time series, default 50.
        correlation_frames: most frames for C(r), default 5.
        movie_frames: most frames in the movie, default 60.
        figures: write the PNG figures (and the movie if asked), default True.

    Returns:
        The summary, as written to ``summary.json`` (``"files"``: the written files, relative
        to ``directory``; ``"options"``: the options used; ``"what"``: the measurements it
        holds, this analysis's and those an earlier one left in the file).

    Raises:
        SimulationError: the directory is missing, not a run directory, or corrupt.
        ValueError: an unknown name in ``what`` or an out-of-range option.
    """
    from openactive.trajectory.reader import Trajectory

    names = validate_what(what)
    steady_fraction = checks.real("steady_fraction", steady_fraction, 0.0, 1.0, high_open=True)
    for label, value in (
        ("max_frames", max_frames),
        ("correlation_frames", correlation_frames),
        ("movie_frames", movie_frames),
    ):
        checks.integer(label, value, 1)
    if q_max is not None:
        checks.real("q_max", q_max, 0.0, low_open=True)
    checks.real("dq", dq, 0.0, low_open=True)
    for label, value in (("dr", dr), ("r_max", r_max), ("k", k)):
        if value is not None:
            checks.real(label, value, 0.0, low_open=True)

    directory = Path(directory)
    _vouch(directory)
    traj = Trajectory.open(directory)
    pos, box, ref = _checked(traj, directory)
    q_max_ = default_q_max(box, traj.n_x) if q_max is None else check_q_max(box, float(q_max))
    n_frames = pos.shape[0]
    times = (
        np.asarray(traj.times, dtype=np.float64)
        if traj.times is not None
        else np.arange(n_frames, dtype=np.float64)
    )
    out = directory / layout.ANALYSIS
    out.mkdir(exist_ok=True)
    steady = steady_window(n_frames, steady_fraction)
    run = RunData(
        traj=traj, positions=pos, box=box, reference=ref, times=times, out=out,
        steady=steady, static=spread(steady, max_frames),
        series=spread(np.arange(n_frames), max_frames),
        movie=spread(np.arange(n_frames), movie_frames),
        figures=figures, progress=progress,
    )  # fmt: skip
    summary: dict = {
        "model": traj.model,
        "N": run.n,
        "n_x": int(traj.n_x),
        "n_y": int(traj.n_y),
        "box": [float(box[0]), float(box[1])],
        "n_frames": int(n_frames),
        "what": names,
        "steady_window": [int(steady[0]), int(steady[-1])],
        "static_frames": run.static.tolist(),
        "options": {"q_max": q_max_, "dq": dq, "dr": dr, "r_max": r_max, "k": k,
                    "steady_fraction": steady_fraction, "max_frames": int(max_frames),
                    "correlation_frames": int(correlation_frames)},
    }
    status = traj.metadata.get("status")
    if status is not None:
        summary["run_status"] = status
    steps = {
        "structure": lambda: measurements.structure(run, q_max_, dq,
                                                    write="structure" in names),
        "spectrum": lambda: measurements.spectrum(run, dq),
        "order": lambda: measurements.order(run),
        "correlation": lambda: measurements.correlation(run, r_max, dr, correlation_frames),
        "dynamics": lambda: measurements.dynamics(run, k, steady_fraction),
        "timeseries": lambda: measurements.timeseries(run),
        "movie": lambda: measurements.movie(run) if figures else None,
    }
    wanted = list(names)
    if "structure" not in wanted and any(w in names for w in ("order", "correlation")):
        wanted.insert(0, "structure")  # q0 feeds psi_q0 (written only if asked for)
    skipped: dict[str, str] = {}
    for name in wanted:
        try:
            summary.update(steps[name]() or {})
        except measurements.Skipped as why:
            skipped[name] = str(why)
    summary["skipped"] = skipped

    summary_path = out / layout.ANALYSIS_SUMMARY
    files = [str(p.relative_to(directory)) for p in [*run.files, summary_path]]
    # an analysis of some measurements keeps the scalars an earlier run wrote for the others
    previous = _previous_summary(summary_path)
    previous.pop("directory", None)  # an absolute path: not carried over
    done = [w for w in WHAT if w in set(previous.get("what", [])) | set(names)]
    merged = {**previous, **summary, "what": done,
              "files": sorted(set(previous.get("files", [])) | set(files))}
    atomic_write_text(summary_path, json.dumps(merged, indent=2, sort_keys=True) + "\n")
    return merged


def _vouch(directory: Path) -> None:
    """Before reading a run: every file its checkpoint vouches for is the one it wrote, and
    its reference sites are there (``openactive resume`` rebuilds them exactly)."""
    from openactive.writers.checkpoint import read_ledger

    run = layout.RunDirectory(directory)
    if not run.has_checkpoint:
        return
    run.vouch(read_ledger(run.file(layout.CHECKPOINT)))
    if not run.file(layout.REFERENCE).is_file():
        raise SimulationError(f"{str(directory)!r}: {layout.REFERENCE} (the reference sites) "
                              f"is missing; `openactive resume {directory}` rebuilds it "
                              "exactly from the checkpoint, a finished run too")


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
