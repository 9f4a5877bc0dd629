"""A start from a configuration written before (HOOMD's ``create_state_from_gsd``): one frame
of a run directory (its float64 npz frames) or of a GSD file (float32; wrapped positions and
images, orientations as quaternions about z). Scene keys ``initial = "file"``,
``initial_file``, ``initial_frame`` (negative: from the end), declared by
:func:`openactive.keys.initial_keys`.

Disks: :func:`read_configuration` gives ``(positions (N, 2) unwrapped, angles (N,) or None,
box)``; the disk engines start there and take these positions as their reference sites r_i^0,
so u_i and <u^2> are measured from the configuration read.

Tissues (jtVM, SPVM): :func:`read_tissue` gives a :class:`TissueStart`, the frame's vertices
and cells (every frame stores the cells' vertex lists, which T1s change, so any frame can
start a run: the other topology tables are rebuilt from them,
:meth:`openactive.vertex.mesh.Mesh.from_cells`) and its unwrapped cell centroids, which become
the reference sites r_i^0 (so <u^2> starts at 0; the engine recomputes them in float64 from the
vertices, at the periodic images of those read: a run directory's frame gives its centroids
bit for bit). What is not read:

- jtVM edge tensions are drawn fresh from the stationary N(0, f^2) of the scene's f, as a new
  run does (a start from a melted configuration at another f gets tensions of the new f; the
  edges are renumbered by the rebuild anyway).
- SPVM vertex angles are not stored in frames; they are read from the run directory's
  checkpoint where the frame is the checkpoint's state (the last frame of a finished run),
  and otherwise drawn uniformly, as a new run does.
- A GSD file holds the frame's vertices (type ``V``), centroids (type ``C``) and cells
  (``log/openactive/cells``), to float32, and no angles.

A disk frame given to a tissue (or a tissue frame to a disk scene) is refused, naming what
the file holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from openactive import toml
from openactive.errors import SceneError
from openactive.run_directory import (
    CHECKPOINT,
    ENGINE_PREFIX,
    FRAMES,
    REFERENCE,
    SCENE,
    RunDirectory,
)

__all__ = ["TissueStart", "read_configuration", "read_tissue"]


@dataclass(frozen=True)
class TissueStart:
    """A tissue frame read by :func:`read_tissue`.

    Attributes:
        vertices: ``(V, 2)`` float64 vertex positions [length].
        cells: ``(N, W)`` int64 anticlockwise vertex lists, padded with -1.
        centroids: ``(N, 2)`` float64 unwrapped cell centroids [length] as stored (float32
            from a GSD file); the engine recomputes them from the vertices at these images.
        angles: ``(V,)`` SPVM vertex angles [rad], or None where not stored.
        box: ``(Lx, Ly)`` [length].
        step: the step of the frame in its run.
    """

    vertices: np.ndarray
    cells: np.ndarray
    centroids: np.ndarray
    angles: np.ndarray | None
    box: tuple[float, float]
    step: int


def read_configuration(path: str | Path, frame: int = -1
                       ) -> tuple[np.ndarray, np.ndarray | None, tuple[float, float]]:
    """Disks: frame ``frame`` (negative: from the end) of a run directory or a ``.gsd`` file.

    Raises:
        SceneError: the path is neither, the frame does not exist (naming ``initial_file`` /
            ``initial_frame``), or it is a tissue's frame.
    """
    p = _source(path)
    if p.is_dir():
        data, box = _run_frame(p, frame)
        if "cells" in data:
            raise SceneError(f"{_label(p)} holds {_what(p, 'a tissue')} (vertices and "
                             "cells): a disk start reads the frames of a disk run")
        angles = data.get("angles")
        return (np.array(data["positions"], dtype=np.float64),
                None if angles is None else np.array(angles, dtype=np.float64), box)
    snap = _gsd_frame(p, frame)
    L = np.asarray(snap.configuration.box[:2], dtype=np.float64)
    types = list(snap.particles.types or [])
    if len(types) > 1:
        tissue = " (the vertices and cell centroids of a tissue)" if types == ["V", "C"] else ""
        raise SceneError(f"{_label(p)} holds particles of types {types}{tissue}: a disk start "
                         "reads a single-type frame")
    positions = _unwrapped(snap, L)
    q = np.asarray(snap.particles.orientation, dtype=np.float64)
    angles = 2.0 * np.arctan2(q[:, 3], q[:, 0]) if q.size else None
    return positions, angles, (float(L[0]), float(L[1]))


def read_tissue(path: str | Path, frame: int = -1) -> TissueStart:
    """Tissues: frame ``frame`` (negative: from the end) of a jtVM/SPVM run directory or of its
    ``.gsd`` file (what is read and what is drawn afresh: the module docstring).

    Raises:
        SceneError: the path is neither, the frame does not exist, or it holds no tissue
            (naming ``initial_file`` / ``initial_frame`` and what the file holds).
    """
    p = _source(path)
    if p.is_dir():
        data, box = _run_frame(p, frame)
        if "cells" not in data or "vertices" not in data:
            held = "positions" + (" and angles" if "angles" in data else "")
            raise SceneError(f"{_label(p)} holds {_what(p, 'particles')} (frames of {held}, "
                             "no vertices and cells): a tissue starts from a jtvm or spvm run "
                             "directory, or its trajectory.gsd")
        vertices = np.array(data["vertices"], dtype=np.float64)
        cells = np.array(data["cells"], dtype=np.int64)
        centroids = np.array(data["positions"], dtype=np.float64)
        step = int(data["step"])
        return TissueStart(vertices, cells, centroids,
                           _checkpoint_angles(p, step, vertices, cells), box, step)
    snap = _gsd_frame(p, frame)
    L = np.asarray(snap.configuration.box[:2], dtype=np.float64)
    types = list(snap.particles.types or [])
    cells = snap.log.get("openactive/cells")
    if types != ["V", "C"] or cells is None:
        raise SceneError(f"{_label(p)} holds particles of types {types}"
                         f"{'' if cells is None else ' and cells'}, not a tissue (vertices of "
                         "type 'V', centroids of type 'C' and log/openactive/cells, as a jtvm "
                         "or spvm run writes): give a tissue run's directory or trajectory.gsd")
    r = _unwrapped(snap, L)
    typeid = np.asarray(snap.particles.typeid)
    return TissueStart(r[typeid == 0], np.array(cells, dtype=np.int64), r[typeid == 1],
                       None, (float(L[0]), float(L[1])), int(snap.configuration.step))


def _source(path: str | Path) -> Path:
    p = Path(path)
    if p.is_dir() or (p.is_file() and p.suffix == ".gsd"):
        return p
    raise SceneError(f"{_label(path)} is neither a run directory nor a .gsd file")


def _label(path: str | Path) -> str:
    return f"scene key 'initial_file' = {str(path)!r}"


def _what(d: Path, default: str) -> str:
    """``a <model> run`` from the run directory's scene.toml, else ``default``."""
    try:
        model = toml.loads((d / SCENE).read_text()).get("model")
    except (OSError, ValueError):
        model = None
    return f"a {model} run" if isinstance(model, str) else default


def _pick(count: int, frame: int, where: Path) -> int:
    """Frame ``frame`` (negative: from the end) of ``count`` frames, as an index >= 0."""
    if not -count <= frame < count:
        raise SceneError(f"scene key 'initial_frame' = {frame} is out of range; "
                         f"{str(where)!r} holds {count} frames (allowed: {-count} <= "
                         f"initial_frame <= {count - 1})")
    return frame % count


def _run_frame(d: Path, frame: int) -> tuple[dict[str, np.ndarray], tuple[float, float]]:
    """Every array of frame ``frame`` of a run directory's npz frames, and its box."""
    segments = RunDirectory(d).segments(FRAMES)
    if not segments or not (d / REFERENCE).is_file():
        raise SceneError(f"{_label(d)} holds no npz frames (a run directory with 'npz' in its "
                         "formats, or give its trajectory.gsd)")
    counts = []
    for seg in segments:
        with np.load(seg) as data:
            counts.append(int(data["step"].shape[0]))
    k = _pick(sum(counts), frame, d)
    for seg, n in zip(segments, counts, strict=True):
        if k < n:
            with np.load(seg) as data:
                arrays = {name: np.array(data[name][k]) for name in data.files}
            break
        k -= n
    with np.load(d / REFERENCE) as ref:
        box = tuple(float(v) for v in ref["box"])
    return arrays, box


def _gsd_frame(path: Path, frame: int):  # noqa: ANN202 - a gsd.hoomd.Frame
    import gsd.hoomd

    with gsd.hoomd.open(str(path), "r") as frames:
        return frames[_pick(len(frames), frame, path)]


def _unwrapped(snap, L: np.ndarray) -> np.ndarray:  # noqa: ANN001 - a gsd.hoomd.Frame
    """A GSD frame's positions ``(N, 2)`` in float64, unwrapped by their images, in
    openactive's box ``[0, L)`` (the GSD box is centred on the origin)."""
    image = np.asarray(snap.particles.image, dtype=np.float64)[:, :2]
    return np.asarray(snap.particles.position, dtype=np.float64)[:, :2] + image * L + 0.5 * L


def _checkpoint_angles(d: Path, step: int, vertices: np.ndarray,
                       cells: np.ndarray) -> np.ndarray | None:
    """The SPVM vertex angles of the checkpoint of ``d`` where its state is this frame (same
    step, vertices and cells), else None (also where it is missing or unreadable: the angles
    are then drawn afresh)."""
    names = ("theta", "step", "vertices", "cell_vertices")
    try:
        with np.load(d / CHECKPOINT, allow_pickle=False) as data:
            theta, saved, r, c = (np.asarray(data[ENGINE_PREFIX + n]) for n in names)
    except Exception:  # noqa: BLE001 - no checkpoint, or not one of ours: no angles
        return None
    same = (theta.shape == (len(vertices),) and saved.shape == () and int(saved) == step
            and np.array_equal(r, vertices) and np.array_equal(c, cells))
    return np.array(theta, dtype=np.float64) if same else None
