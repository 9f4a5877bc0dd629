"""A start from a configuration written before (HOOMD's ``create_state_from_gsd``): the
positions and angles of one frame of a run directory (its float64 npz frames) or of a GSD file
(float32; wrapped positions and images, orientations as quaternions about z).

:func:`read_configuration` gives ``(positions (N, 2) unwrapped, angles (N,) or None, box)``;
the disk engines start there (scene keys ``initial = "file"``, ``initial_file``,
``initial_frame``) and take these positions as their reference sites r_i^0, so u_i and <u^2>
are measured from the configuration read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive.errors import SceneError
from openactive.run_directory import FRAMES, REFERENCE, RunDirectory

__all__ = ["read_configuration"]


def read_configuration(path: str | Path, frame: int = -1
                       ) -> tuple[np.ndarray, np.ndarray | None, tuple[float, float]]:
    """Frame ``frame`` (negative: from the end) of a run directory or a ``.gsd`` file.

    Raises:
        SceneError: the path is neither, or the frame does not exist (naming
            ``initial_file`` / ``initial_frame``).
    """
    p = Path(path)
    if p.is_dir():
        return _from_run(p, frame)
    if p.is_file() and p.suffix == ".gsd":
        return _from_gsd(p, frame)
    raise SceneError(f"scene key 'initial_file' = {str(path)!r} is neither a run directory nor "
                     "a .gsd file")


def _pick(count: int, frame: int, where: Path) -> int:
    if not -count <= frame < count:
        raise SceneError(f"scene key 'initial_frame' = {frame} is out of range; "
                         f"{str(where)!r} holds {count} frames (allowed: {-count} <= "
                         f"initial_frame <= {count - 1})")
    return frame % count


def _from_run(d: Path, frame: int) -> tuple[np.ndarray, np.ndarray | None, tuple[float, float]]:
    segments = RunDirectory(d).segments(FRAMES)
    if not segments or not (d / REFERENCE).is_file():
        raise SceneError(f"scene key 'initial_file' = {str(d)!r} holds no npz frames (a run "
                         "directory with 'npz' in its formats, or give its trajectory.gsd)")
    counts = []
    for seg in segments:
        with np.load(seg) as data:
            counts.append(int(data["step"].shape[0]))
    k = _pick(sum(counts), frame, d)
    for seg, n in zip(segments, counts, strict=True):
        if k < n:
            with np.load(seg) as data:
                angles = data["angles"][k] if "angles" in data.files else None
                positions = np.array(data["positions"][k], dtype=np.float64)
            break
        k -= n
    with np.load(d / REFERENCE) as ref:
        box = tuple(float(v) for v in ref["box"])
    return positions, None if angles is None else np.array(angles, dtype=np.float64), box


def _from_gsd(path: Path, frame: int) -> tuple[np.ndarray, np.ndarray | None,
                                               tuple[float, float]]:
    import gsd.hoomd

    with gsd.hoomd.open(str(path), "r") as frames:
        snap = frames[_pick(len(frames), frame, path)]
        L = np.asarray(snap.configuration.box[:2], dtype=np.float64)
        types = list(snap.particles.types or [])
        if len(types) > 1:
            raise SceneError(f"scene key 'initial_file' = {str(path)!r} holds particles of "
                             f"types {types}: a disk start reads a single-type frame")
        image = np.asarray(snap.particles.image, dtype=np.float64)[:, :2]
        positions = (np.asarray(snap.particles.position, dtype=np.float64)[:, :2]
                     + image * L + 0.5 * L)  # the GSD box is centred on the origin
        q = np.asarray(snap.particles.orientation, dtype=np.float64)
        angles = 2.0 * np.arctan2(q[:, 3], q[:, 0]) if q.size else None
    return positions, angles, (float(L[0]), float(L[1]))
