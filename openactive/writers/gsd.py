"""GSDWriter: the run as a HOOMD-schema GSD trajectory, ``DIR/trajectory.gsd``, for OVITO, freud
and ``gsd.hoomd`` (the format of ``hoomd/write/gsd.py``; layout of the chunks in
:mod:`openactive.trajectory.gsdfile`).

Disk models (and the harmonic lattice): one particle per disk (type ``disk``, or ``site``),
wrapped positions (z = 0) with image flags, the orientation quaternion of theta, the diameter.
Vertex models: the vertices (type ``V``) and the cell centroids (type ``C``) as particles, the
cell edges as bonds of each frame (their topology changes with T1s), so that OVITO draws the
tissue; the cells' vertex lists ride along as ``log/openactive/cells``.

Commit and resume rules (the same as the other outputs, see :mod:`openactive.writers.writer`):

- :meth:`GSDWriter.flush` appends the buffered frames to the file, each frame committed by its
  own GSD flush. The file's first frames go to a temporary file that is renamed into place, so
  the file is either absent or valid. Later frames are appended in place with GSD's own
  crash-safe order (data, fsync, index entries, fsync): a kill -9 at any moment leaves a valid
  file holding every committed frame (and possibly frames of the interrupted flush, the last
  of them perhaps with only some of its chunks indexed, which :func:`read_gsd
  <openactive.trajectory.gsdfile.read_gsd>` and :meth:`GSDWriter.truncate` drop).
- After each flush the writer records the committed frame count and byte size of each segment
  in ``trajectory.gsd.json`` (atomic JSON), before the simulation writes its checkpoint.
- :meth:`GSDWriter.truncate` keeps the first ``segments`` segments: when the file is exactly
  what the last of them left (same size, same frame count), nothing is done; otherwise the
  file is rebuilt in a temporary file by copying the chunks of those frames, then renamed into
  place. A GSD file written frame by frame is a deterministic function of its chunks, whatever
  the segment boundaries, so a resumed run's ``trajectory.gsd`` is byte-identical to an
  uninterrupted run's (also after a Ctrl-C, whose checkpoint adds a segment boundary).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from openactive.atomic import atomic_path, atomic_write_json
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.run_directory import GSD as GSD_NAME
from openactive.run_directory import GSD_INDEX as COMMITS_NAME  # committed segments
from openactive.run_directory import gsd_record
from openactive.tissue import cell_edges
from openactive.trigger import Trigger
from openactive.writers.writer import SegmentWriter

#: HOOMD schema version written (float32 data: schema 1.x, as HOOMD-blue 4 writes).
SCHEMA_VERSION = (1, 4)
#: Diameters [length] drawn for the vertices and the cell centroids of a tissue.
VERTEX_DIAMETER = 0.12
CENTROID_DIAMETER = 0.3

#: The state log's quantities a frame may carry (``log/openactive/<name>``).
LOGGED = ("energy", "Psi_6", "Psi_q0", "u2", "t1_count")

#: Every chunk the writer can write, in the order it writes them within a frame (the rebuild of
#: :meth:`GSDWriter.truncate` copies them in this order, so its bytes equal the original's).
CHUNK_ORDER = (
    "configuration/step",
    "configuration/dimensions",
    "configuration/box",
    "particles/N",
    "particles/types",
    "particles/typeid",
    "particles/diameter",
    "particles/position",
    "particles/orientation",
    "particles/image",
    "bonds/N",
    "bonds/types",
    "bonds/typeid",
    "bonds/group",
    "log/openactive/time",
    *(f"log/openactive/{name}" for name in LOGGED),
    "log/openactive/cells",
    "log/openactive/n_vertices",
    "log/openactive/origin",
    "log/openactive/reference",
    "log/openactive/scene",
    "log/openactive/conventions",
)


def quaternion_from_angle(theta: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(cos(theta/2), 0, 0, sin(theta/2))`` of rotations by ``theta`` about z.

    Args:
        theta: ``(N,) numpy.ndarray`` angles [rad].

    Returns:
        ``(N, 4) numpy.ndarray`` float32, HOOMD's ``(w, x, y, z)`` order.
    """
    half = 0.5 * np.asarray(theta, dtype=np.float64)
    q = np.zeros((half.shape[0], 4), dtype=np.float32)
    q[:, 0] = np.cos(half)
    q[:, 3] = np.sin(half)
    return q


def wrap_with_images(positions: np.ndarray, box: tuple[float, float]) -> tuple[np.ndarray,
                                                                             np.ndarray]:
    """Split unwrapped positions into GSD's wrapped float32 positions and int32 image flags.

    The GSD box is centred on the origin; openactive's runs on ``[0, Lx) x [0, Ly)``, so
    ``r = wrapped + image * L + L / 2`` (the offset ``L / 2`` is ``log/openactive/origin``).
    The wrapped values are in ``[-L/2, L/2)`` after rounding to float32.

    Args:
        positions: ``(N, 2)`` unwrapped positions [length].
        box: ``(Lx, Ly)`` [length].

    Returns:
        ``(position, image)``: ``(N, 3)`` float32 (z = 0) and ``(N, 3)`` int32.
    """
    L = np.asarray(box, dtype=np.float64)
    r = np.asarray(positions, dtype=np.float64) - 0.5 * L
    image = np.floor(r / L + 0.5)
    wrapped = (r - image * L).astype(np.float32)
    half = (0.5 * L).astype(np.float32)
    for d in range(2):  # float32 rounding can land on +L/2, outside HOOMD's [-L/2, L/2)
        over = wrapped[:, d] >= half[d]
        wrapped[over, d] -= np.float32(L[d])
        image[over, d] += 1
    position = np.zeros((r.shape[0], 3), dtype=np.float32)
    position[:, :2] = wrapped
    img = np.zeros((r.shape[0], 3), dtype=np.int32)
    img[:, :2] = image.astype(np.int32)
    return position, img


def json_bytes(obj: dict) -> np.ndarray:
    """``obj`` as JSON in a uint8 array (gsd.hoomd cannot carry a frame-0 string log chunk
    to later frames); read it back with ``json.loads(bytes(array))``."""
    text = json.dumps(obj, sort_keys=True, default=str)
    return np.frombuffer(text.encode(), dtype=np.uint8).copy()


def _types(names: list[str]) -> np.ndarray:
    """HOOMD's encoding of type names: a ``(n, width)`` int8 array of NUL-padded bytes."""
    width = max(len(n) for n in names) + 1
    b = np.array(names, dtype=np.dtype((bytes, width)))
    return b.view(np.int8).reshape(len(names), width)


class GSDWriter(SegmentWriter):
    """Buffers frames and appends them to ``DIR/trajectory.gsd`` on :meth:`flush`.

    Args:
        directory: the run directory (a path, or anything with a ``path`` attribute).
        trigger: when to take a frame (e.g. ``Periodic(output_every)``).
        scene: the resolved scene as a plain dict (stored in frame 0 as JSON,
            ``log/openactive/scene``; its ``model`` and ``D`` choose the particle types and
            diameters).
        reference: ``(N, 2) numpy.ndarray`` the reference sites r_i^0 [length] (stored in
            frame 0, ``log/openactive/reference``, float64).
        conventions: the run's conventions (force prefactor, D_r, route, ...) as a dict,
            stored in frame 0 as JSON (``log/openactive/conventions``); default none.
        log: frame -> scalars (the state log's quantities, :mod:`openactive.state_log`),
            written in every frame as ``log/openactive/<name>`` (float64); default none.

    Example:
        >>> import tempfile, numpy as np
        >>> from openactive.frame import Frame
        >>> from openactive.trigger import Periodic
        >>> d = tempfile.mkdtemp()
        >>> w = GSDWriter(d, Periodic(1), scene={"model": "abp", "D": 2.0},
        ...               reference=np.zeros((2, 2)))
        >>> w.write(Frame(np.array([[0.5, 0.5], [3.5, -0.5]]), np.zeros(2), None, (2.0, 2.0),
        ...               0.0, 0))
        >>> w.flush(0)
        True
        >>> import gsd.hoomd
        >>> with gsd.hoomd.open(f"{d}/trajectory.gsd") as t:
        ...     t[0].particles.position[:, :2].tolist(), t[0].particles.image[:, :2].tolist()
        ([[-0.5, -0.5], [0.5, 0.5]], [[0, 0], [1, -1]])
    """

    def __init__(self, directory: str | os.PathLike, trigger: Trigger, *, scene: dict,
                 reference: np.ndarray, conventions: dict | None = None,
                 log: Callable[[Frame], dict[str, float]] | None = None) -> None:
        super().__init__(Path(getattr(directory, "path", directory)), trigger)
        self.scene = dict(scene)
        self.conventions = dict(conventions or {})
        self.reference = np.array(reference, dtype=np.float64)
        if self.reference.ndim != 2 or self.reference.shape[1] != 2:
            raise ValueError(f"GSDWriter: reference must be (N, 2), got {self.reference.shape}")
        self.model = str(self.scene.get("model", ""))
        self.log = log
        self._shape: tuple | None = None
        self._start = 0

    def __repr__(self) -> str:
        return (f"GSDWriter({str(self.directory)!r}, {self.trigger!r}, "
                f"scene={{'model': {self.model!r}, ...}})")

    @property
    def path(self) -> Path:
        """``DIR/trajectory.gsd``."""
        return self.directory / GSD_NAME

    # ------------------------------------------------------------------ protocol
    def write(self, frame: Frame) -> None:
        """Buffer one frame (converted to its GSD chunks, float32)."""
        self._frames.append(self._chunks(frame))

    def _commit(self, segment: int, frames: list[dict[str, object]]) -> None:
        """Append the buffered frames as segment ``segment`` and record the commit."""
        if self.path.is_file():
            commits = self._read_commits()
            self._start = _frame_count(self.path)
            _append(self.path, frames, new_file=False)
        else:
            commits = []
            self._start = 0
            with atomic_path(self.path) as tmp:
                _append(tmp, frames, new_file=True)
        commits.append({"segment": int(segment), "frames": _frame_count(self.path),
                        "bytes": self.path.stat().st_size})
        self._write_commits(commits)

    def _record(self, segment: int) -> dict:
        """Segment ``segment``'s frames, by content: appending rewrites a GSD file's header
        and index, so its bytes are not stable, its frames' chunks are."""
        return gsd_record(self.directory, self.path, self._start, _frame_count(self.path))

    @staticmethod
    def _step(frame: dict[str, object]) -> int:
        return int(np.asarray(frame["configuration/step"]).ravel()[0])

    def truncate(self, segments: int) -> None:
        """Keep only the frames of the first ``segments`` segments (resume: the file then
        equals, byte for byte, what an uninterrupted run had written by then).

        Raises:
            SimulationError: ``trajectory.gsd`` holds frames but its commit record
                ``trajectory.gsd.json`` is missing or lacks segment ``segments - 1``.
        """
        super().truncate(int(segments))
        record = self.directory / COMMITS_NAME
        if segments == 0 or not self.path.is_file():
            self.path.unlink(missing_ok=True)
            record.unlink(missing_ok=True)
            return
        commits = [c for c in self._read_commits() if c["segment"] < segments]
        if not commits or commits[-1]["segment"] != segments - 1:
            raise SimulationError(
                f"{str(record)!r} is missing or does not record segment {segments - 1}, so the "
                f"committed frames of {str(self.path)!r} are unknown (the checkpoint, of an "
                "older format, lists none); restore the record (from a backup or a copy of "
                "this run directory), or run the scene again into another output directory")
        keep = int(commits[-1]["frames"])
        if not (self.path.stat().st_size == commits[-1]["bytes"]
                and _frame_count(self.path) == keep):
            _rebuild(self.path, keep)
        self._write_commits(commits)

    def rebuild_record(self, ledger: list[dict]) -> bool:
        """Write a missing commit record from a checkpoint's ledger (its GSD entries give each
        segment's frames; ``bytes`` -1 makes :meth:`truncate` rewrite the file from those
        frames, byte for byte what was written); False if there is nothing to rebuild from."""
        record = self.directory / COMMITS_NAME
        entries = [e for e in ledger if e.get("file") == GSD_NAME and "frames" in e]
        if record.is_file() or not entries:
            return False
        self._write_commits([{"segment": int(e["segment"]), "frames": int(e["frames"][1]),
                              "bytes": -1} for e in entries])
        return True

    def _write_commits(self, commits: list[dict]) -> None:
        atomic_write_json(self.directory / COMMITS_NAME, {"format": 1, "segments": commits})

    def __enter__(self) -> GSDWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ frames -> chunks
    def _chunks(self, frame: Frame) -> dict[str, object]:
        """The chunks of one frame (static ones too: :func:`_append_session` keeps them for the
        file's frame 0 only)."""
        box = tuple(float(v) for v in frame.box)
        if frame.vertices is not None:
            if frame.cells is None:
                raise ValueError("GSDWriter: a vertex-model frame needs its cells (Frame.cells)")
            vertices = np.asarray(frame.vertices, dtype=np.float64)
            cells = np.asarray(frame.cells)
            pos_v, img_v = wrap_with_images(vertices, box)
            pos_c, img_c = wrap_with_images(frame.positions, box)
            position = np.concatenate([pos_v, pos_c])
            image = np.concatenate([img_v, img_c])
            n_v, n_c = vertices.shape[0], pos_c.shape[0]
            types = ["V", "C"]
            typeid = np.concatenate([np.zeros(n_v, np.uint32), np.ones(n_c, np.uint32)])
            diameter = np.concatenate([np.full(n_v, VERTEX_DIAMETER, np.float32),
                                       np.full(n_c, CENTROID_DIAMETER, np.float32)])
            edges = cell_edges(cells)
        else:
            position, image = wrap_with_images(frame.positions, box)
            n_v, n_c = 0, position.shape[0]
            disks = frame.angles is not None
            types = ["disk" if disks else "site"]
            typeid = np.zeros(n_c, np.uint32)
            if disks:
                D = float(self.scene.get("D", 2.0))
            else:  # lattice sites: draw them touching
                D = float(np.sqrt(box[0] * box[1] / max(n_c, 1)))
            diameter = np.full(n_c, D, np.float32)
            edges = None
        shape = (position.shape[0], n_v, None if edges is None else edges.shape[0], box)
        if self._shape is None:
            self._shape = shape
        elif shape != self._shape:
            raise ValueError(f"GSDWriter: frame at step {frame.step_count} has (particles, "
                             f"vertices, edges, box) = {shape}, the run started with "
                             f"{self._shape}")
        chunks: dict[str, object] = {
            "configuration/step": np.array([frame.step_count], dtype=np.uint64),
            "configuration/dimensions": np.array([2], dtype=np.uint8),
            "configuration/box": np.array([box[0], box[1], 0, 0, 0, 0], dtype=np.float32),
            "particles/N": np.array([position.shape[0]], dtype=np.uint32),
            "particles/types": _types(types),
            "particles/typeid": typeid,
            "particles/diameter": diameter,
            "particles/position": position,
            "particles/image": image,
            "log/openactive/time": np.array([frame.time], dtype=np.float64),
            "log/openactive/origin": 0.5 * np.asarray(box, dtype=np.float64),
            "log/openactive/reference": self.reference,
            "log/openactive/scene": json_bytes(self.scene),
            "log/openactive/conventions": json_bytes(self.conventions),
        }
        if self.log is not None:  # the state log's quantities, this frame's
            for name, value in self.log(frame).items():
                chunks[f"log/openactive/{name}"] = np.array([value], dtype=np.float64)
        if frame.angles is not None and frame.vertices is None:
            chunks["particles/orientation"] = quaternion_from_angle(frame.angles)
        if edges is not None:
            chunks.update({
                "bonds/N": np.array([edges.shape[0]], dtype=np.uint32),
                "bonds/types": _types(["edge"]),
                "bonds/typeid": np.zeros(edges.shape[0], np.uint32),
                "bonds/group": edges,
                "log/openactive/cells": np.ascontiguousarray(cells, dtype=np.int32),
                "log/openactive/n_vertices": np.array([n_v], dtype=np.uint32),
            })
        return chunks

    def _read_commits(self) -> list[dict]:
        try:
            data = json.loads((self.directory / COMMITS_NAME).read_text())
            return [dict(c) for c in data["segments"]]
        except (OSError, ValueError, KeyError, TypeError):
            return []


#: Chunks written in every frame; the others (box, types, diameters, scene, ...) only in the
#: file's frame 0, from which GSD readers take them for every frame (HOOMD's convention).
PER_FRAME = frozenset({
    "configuration/step", "particles/position", "particles/orientation", "particles/image",
    "bonds/group", "log/openactive/time", "log/openactive/cells",
    *(f"log/openactive/{name}" for name in LOGGED),
})


def _append(path: Path, frames: list[dict[str, object]], new_file: bool) -> None:
    """Create (``new_file``) or open ``path`` and append ``frames``, one GSD flush per frame."""
    import gsd.fl

    from openactive import __version__

    mode = "w" if new_file else "r+"
    with gsd.fl.open(str(path), mode, application=f"openactive {__version__}",
                     schema="hoomd", schema_version=list(SCHEMA_VERSION)) as f:
        for k, chunks in enumerate(frames):
            static = new_file and k == 0
            for name in CHUNK_ORDER:
                if name in chunks and (static or name in PER_FRAME):
                    f.write_chunk(name, chunks[name])
            f.end_frame()
            f.flush()  # frame by frame: the bytes do not depend on the segment boundaries


def _frame_count(path: Path) -> int:
    import gsd.fl

    with gsd.fl.open(str(path), "r") as f:
        return int(f.nframes)


def _rebuild(path: Path, frames: int) -> None:
    """Rewrite ``path`` (atomically) with its first ``frames`` frames: a raw copy of their
    chunks in :data:`CHUNK_ORDER`, the same calls that wrote them."""
    import gsd.fl

    with gsd.fl.open(str(path), "r") as f:
        if f.nframes < frames:
            raise SimulationError(f"{str(path)!r} holds {f.nframes} frames but its commit "
                                  f"record says {frames} were committed: the file is damaged")
        copied = [{name: f.read_chunk(frame=t, name=name) for name in CHUNK_ORDER
                   if f.chunk_exists(frame=t, name=name)} for t in range(frames)]
    with atomic_path(path) as tmp:
        _append(tmp, copied, new_file=True)
