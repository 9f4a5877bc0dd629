"""A run's DCD segments as one mdtraj trajectory with the run's times.

Each checkpoint interval is one DCD file (``trajectory/NNNNNN.dcd``), and mdtraj numbers the
frames of every file from 0 again, with no time step (the DCD header carries none it reads).
:func:`load_mdtraj` joins them in order and sets ``time`` to the run's simulated times
[time] (mdtraj labels them ps: one reduced time unit per ps, as OpenMM's), so
``traj.time[k]`` is the time of frame k, as ``openactive.Trajectory`` gives it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from openactive import toml
from openactive.errors import SimulationError
from openactive.run_directory import (
    CHECKPOINT,
    SCENE,
    TOPOLOGY,
    TRAJECTORY,
    RunDirectory,
    quiet_stdout,
)


def load_mdtraj(directory: str | Path) -> Any:
    """``mdtraj.Trajectory`` of every DCD segment of a run, joined, with ``time`` the run's
    simulated time of each frame [time] (frame k at step k x output_every)."""
    import mdtraj

    d = Path(directory)
    segments = RunDirectory(d).segments(TRAJECTORY)
    if not segments:
        raise SimulationError(f"{str(d)!r} holds no DCD segments (its scene's formats "
                              "leave out 'dcd')")
    scene = toml.loads((d / SCENE).read_text())
    with quiet_stdout():
        traj = mdtraj.load([str(p) for p in segments], top=str(d / TOPOLOGY))
    dt, every = float(scene["dt"]), int(scene.get("output_every", 100))
    steps = _steps(d, segments, every)
    if steps is None or steps.size != traj.n_frames:  # no ledger: frames every output_every
        steps = np.arange(traj.n_frames) * every
    traj.time = steps.astype(np.float64) * dt
    return traj


def _steps(d: Path, segments: list[Path], every: int) -> np.ndarray | None:
    """The step of every DCD frame, from the checkpoint's ledger (each segment's first step,
    then one frame per output_every); None without one."""
    from openactive.writers.checkpoint import read_ledger

    run = RunDirectory(d)
    if not run.has_checkpoint:
        return None
    ledger = {e["file"]: e for e in read_ledger(run.file(CHECKPOINT)) or []}
    out = []
    for seg in segments:
        entry = ledger.get(seg.relative_to(d).as_posix())
        if entry is None:
            return None
        first, last = entry["steps"]
        out.append(np.arange(first, last + 1, every))
    return np.concatenate(out)
