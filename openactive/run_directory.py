"""RunDirectory: the one owner of a run directory's layout, ownership, lock and segments.

Layout of ``DIR`` (every file written atomically, see :mod:`openactive.atomic`)::

    DIR/.openactive-run       marker: this directory holds an openactive run (JSON: created,
                              version); written first, so a directory is ours or not
    DIR/.openactive.lock      advisory lock held by the process writing the run (flock)
    DIR/scene.toml            the fully resolved scene
    DIR/metadata.json         versions, platform, conventions, status, timing (updated at
                              every checkpoint)
    DIR/reference.npz         r0 (N, 2) reference sites, box (2,), n_x, n_y
    DIR/checkpoint.npz        the last good checkpoint (scene, exact engine state, segments)
    DIR/frames/NNNNNN.npz     float64 frames, one segment per checkpoint interval
    DIR/trajectory/NNNNNN.dcd the same positions for mdtraj / VMD, with DIR/topology.pdb
    DIR/trajectory.gsd        HOOMD GSD trajectory (OVITO, freud), with
    DIR/trajectory.gsd.json   its committed frame count and size per segment (for resume)
    DIR/snapshot.png          the closing summary's figures: the last frame, and S(q)
    DIR/structure_factor.png
    DIR/analysis/             the measurements of ``openactive analyze``

Segments are numbered from 0; the checkpoint records how many are committed, and resuming
deletes (only) the segment files numbered at or above that count. Nothing else in the
directory is ever deleted or overwritten unless this package wrote it.
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import hashlib
import json
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from openactive._version import __version__
from openactive.atomic import atomic_write_json, remove_stale_temporaries
from openactive.errors import SimulationError

MARKER = ".openactive-run"
LOCK = ".openactive.lock"
SCENE = "scene.toml"
METADATA = "metadata.json"
REFERENCE = "reference.npz"
CHECKPOINT = "checkpoint.npz"
#: The prefix of the engine's arrays (its ``checkpoint()`` dict) in ``checkpoint.npz``.
ENGINE_PREFIX = "engine__"
FRAMES = "frames"
TRAJECTORY = "trajectory"
TOPOLOGY = "topology.pdb"
GSD = "trajectory.gsd"
GSD_INDEX = "trajectory.gsd.json"
SNAPSHOT = "snapshot.png"
STRUCTURE_FACTOR = "structure_factor.png"
RAMP_FIGURE = "ramp.png"
ANALYSIS = "analysis"
STATE_LOG = "state.csv"
ANALYSIS_SUMMARY = "summary.json"
#: The arrays ``openactive analyze`` writes, ``analysis/<name>.npz``.
ANALYSES = ("structure", "spectrum", "order", "correlation", "dynamics", "timeseries")

#: The files a run writes at its top level (a fresh run refuses to overwrite any of them
#: when the directory is not already one of ours).
OWN_FILES = (SCENE, METADATA, REFERENCE, CHECKPOINT, TOPOLOGY, GSD, GSD_INDEX, SNAPSHOT,
             STRUCTURE_FACTOR, STATE_LOG, RAMP_FIGURE)
#: Segment folders and the suffix of their files.
SEGMENT_KINDS = {FRAMES: ".npz", TRAJECTORY: ".dcd"}
_SEGMENT = re.compile(r"^(\d{6})\.(npz|dcd)$")


def digest(path: Path, start: int = 0, end: int | None = None) -> str:
    """SHA-256 (hex) of the bytes ``start`` to ``end`` (default: the end) of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as handle:
        handle.seek(start)
        left = None if end is None else end - start
        while left is None or left > 0:
            block = handle.read(1 << 20 if left is None else min(1 << 20, left))
            if not block:
                break
            h.update(block)
            if left is not None:
                left -= len(block)
    return h.hexdigest()


def file_record(root: Path, path: Path, start: int = 0) -> dict:
    """What a checkpoint records of the bytes ``start``..end of ``path`` (relative to the run
    directory ``root``): ``{"file", "start", "end", "sha256"}``."""
    end = Path(path).stat().st_size
    return {"file": Path(path).relative_to(root).as_posix(), "start": int(start),
            "end": int(end), "sha256": digest(Path(path), start, end)}


def gsd_digest(path: Path, first: int, stop: int) -> str:
    """SHA-256 (hex) of the content of frames ``first``..``stop - 1`` of a GSD file: every
    chunk present in each frame, by sorted name, its name and bytes."""
    import gsd.fl

    h = hashlib.sha256()
    with gsd.fl.open(str(path), "r") as f:
        names = sorted(f.find_matching_chunk_names(""))
        for t in range(first, stop):
            for name in names:
                if f.chunk_exists(frame=t, name=name):
                    h.update(name.encode() + b"\0")
                    h.update(np.ascontiguousarray(f.read_chunk(frame=t, name=name)).tobytes())
    return h.hexdigest()


def gsd_record(root: Path, path: Path, first: int, stop: int) -> dict:
    """What a checkpoint records of frames ``first``..``stop - 1`` of a GSD file (its frames
    by content: appending rewrites the file's header and index)."""
    return {"file": Path(path).relative_to(root).as_posix(), "frames": [int(first), int(stop)],
            "sha256": gsd_digest(Path(path), first, stop)}


def _gsd_frames(path: Path) -> int | None:
    try:
        import gsd.fl

        with gsd.fl.open(str(path), "r") as f:
            return int(f.nframes)
    except Exception:  # noqa: BLE001 - any failure to read is damage
        return None


def _owned_top_level(name: str) -> bool:
    return name in OWN_FILES or name == MARKER


class RunDirectory:
    """A run directory on disk (layout in the module docstring).

    Args:
        path: the directory.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._lock_fd: int | None = None

    def __repr__(self) -> str:
        return f"RunDirectory({str(self.path)!r})"

    def __fspath__(self) -> str:
        return str(self.path)

    # ------------------------------------------------------------------------ paths
    def file(self, name: str) -> Path:
        """``DIR/name``."""
        return self.path / name

    def segment(self, kind: str, index: int) -> Path:
        """The path of segment ``index`` of ``kind`` (``"frames"`` or ``"trajectory"``)."""
        return self.path / kind / f"{index:06d}{SEGMENT_KINDS[kind]}"

    def segments(self, kind: str = FRAMES) -> list[Path]:
        """The segment files of ``kind`` present, in order."""
        folder = self.path / kind
        if not folder.is_dir():
            return []
        return sorted(p for p in folder.iterdir() if _SEGMENT.match(p.name)
                      and p.suffix == SEGMENT_KINDS[kind])

    @property
    def is_run(self) -> bool:
        """The directory holds (the start of) an openactive run."""
        return self.file(MARKER).is_file() or self.file(CHECKPOINT).is_file()

    @property
    def has_checkpoint(self) -> bool:
        return self.file(CHECKPOINT).is_file()

    # ------------------------------------------------------------------------ life cycle
    def create(self) -> None:
        """Make the directory for a fresh run (and lock it).

        Refuses a path that is a file, a directory that already holds a run with a checkpoint
        (resume it instead), and a foreign directory with files of the names a run writes.
        A run start that died before its first checkpoint (marker, no checkpoint) is cleared
        (only the files this package writes) and started again.
        """
        p = self.path
        if p.exists() and not p.is_dir():
            raise SimulationError(f"output {str(p)!r} is a file, not a directory; choose "
                                  "another output directory")
        if p.is_dir():
            if self.has_checkpoint:
                raise SimulationError(
                    f"{str(p)!r} already holds a run; continue it with `openactive resume "
                    f"{p}` or choose another output directory")
            if not self.file(MARKER).is_file():
                clash = [n for n in (*OWN_FILES, FRAMES, TRAJECTORY, ANALYSIS)
                         if (p / n).exists()]
                if clash:
                    raise SimulationError(
                        f"{str(p)!r} already contains {', '.join(clash)}, not written by an "
                        "openactive run; choose another output directory (nothing was "
                        "overwritten)")
        _os_call(p, lambda: p.mkdir(parents=True, exist_ok=True))
        self.lock()
        if self.file(MARKER).is_file() and not self.has_checkpoint:
            self._clear_aborted_start()
        atomic_write_json(self.file(MARKER), {
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(),
            "openactive_version": __version__})

    def _clear_aborted_start(self) -> None:
        """Remove what a start killed before its first checkpoint wrote: its own files, at most
        its first segment of each kind, its temporaries. More segments than that mean a lost
        checkpoint, not an aborted start: refused, nothing deleted."""
        later = self._later_segments()
        if later:
            raise SimulationError(self._lost_checkpoint(later))
        for name in OWN_FILES:
            if self.file(name).is_file():
                self.file(name).unlink()
        self.truncate(0)
        self._remove_temporaries()

    def _remove_temporaries(self) -> None:
        """The run's own interrupted atomic writes (never another file); under the lock."""
        remove_stale_temporaries(self.path, _owned_top_level)
        for kind in SEGMENT_KINDS:
            remove_stale_temporaries(self.path / kind, lambda name: bool(_SEGMENT.match(name)))

    def _later_segments(self) -> list[Path]:
        """Segments past the first of each kind (a start dies before it writes a second)."""
        return [p for kind in SEGMENT_KINDS for p in self.segments(kind) if int(p.name[:6]) > 0]

    def _lost_checkpoint(self, later: list[Path]) -> str:
        return (f"{str(self.path)!r} holds trajectory segments past the first ("
                f"{', '.join(p.name for p in later[:3])}{', ...' if len(later) > 3 else ''}) "
                f"but no {CHECKPOINT}: its checkpoint is lost, so the run cannot be continued "
                f"exactly. Its frames are still readable (`openactive analyze {self.path}`); "
                "to run the scene again, give another output directory (this one is left as "
                "it is)")

    def open_existing(self) -> None:
        """Lock an existing run for resuming (a directory without a checkpoint is refused)."""
        if not self.path.is_dir():
            raise SimulationError(f"{str(self.path)!r} is not a directory")
        if not self.has_checkpoint:
            later = self._later_segments()
            if self.file(MARKER).is_file() and later:
                raise SimulationError(self._lost_checkpoint(later))
            what = ("a run that stopped before its first checkpoint; start it again with "
                    f"`openactive run SCENE -o {self.path}` (it writes over nothing but that "
                    "start)") if self.file(MARKER).is_file() else "no openactive run"
            raise SimulationError(f"{str(self.path)!r} holds no {CHECKPOINT}: {what}")
        self.lock()
        self._remove_temporaries()

    def lock(self, wait: float = 0.0) -> None:
        """Take the exclusive lock of the directory. Another process holding it is an error
        naming the directory, after waiting up to ``wait`` [s] for it to let go (e.g. the
        workers of a sweep killed a moment ago, still exiting)."""
        if self._lock_fd is not None:
            return
        import fcntl

        path = self.file(LOCK)
        fd = _os_call(path, lambda: os.open(path, os.O_RDWR | os.O_CREAT, 0o666))
        deadline = time.monotonic() + wait
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except OSError as exc:
                busy = exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES)
                if busy and time.monotonic() < deadline:
                    time.sleep(0.2)
                    continue
                os.close(fd)
                if busy:
                    raise SimulationError(
                        f"{str(self.path)!r} is in use by another openactive process (run, "
                        "resume or analyze); wait for it to finish") from None
                raise
        self._lock_fd = fd

    def unlock(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing releases the flock
            self._lock_fd = None

    # ------------------------------------------------------------------------ segments
    def truncate(self, count: int) -> list[Path]:
        """Delete the segment files numbered ``count`` and above (only files named like
        segments); returns them."""
        gone = []
        for kind in SEGMENT_KINDS:
            for seg in self.segments(kind):
                if int(seg.name[:6]) >= count:
                    seg.unlink()
                    gone.append(seg)
        return gone

    def validate_segments(self, count: int, n: int, output_every: int,
                          first_step: int = 0) -> None:
        """Check that frames segments 0..count-1 all exist, load, hold N = ``n`` positions
        and continue each other step by step; a bad one is a SimulationError naming it."""
        expected = first_step
        for index in range(count):
            path = self.segment(FRAMES, index)
            if not path.is_file():
                raise SimulationError(f"run directory {str(self.path)!r}: segment "
                                      f"{path.name} is missing (the checkpoint expects "
                                      f"{count} segments)")
            steps, shape = read_segment_header(path)
            expected = check_segment(path, steps, shape, n, output_every, expected)
            dcd = self.segment(TRAJECTORY, index)
            if dcd.is_file():
                _check_dcd(dcd, len(steps), n)

    def write_metadata(self, meta: dict) -> None:
        atomic_write_json(self.file(METADATA), meta)

    def vouch(self, ledger: list[dict] | None, step: int | None = None) -> None:
        """Check every file the checkpoint at ``step`` vouches for (``ledger``: its records
        of each segment of every format written, :func:`file_record`): present, long enough,
        and the same bytes (SHA-256). The first bad file is a :class:`SimulationError` that
        names it and what to do; nothing is changed. None (a checkpoint older than ledgers):
        nothing to check."""
        for entry in ledger or ():
            path = self.path / entry["file"]
            at = "" if step is None else f" at step {step}"
            what = (f"{entry['file']} (segment {entry['segment']}, steps "
                    f"{entry['steps'][0]}-{entry['steps'][1]}, vouched for by the checkpoint"
                    f"{at})")
            if not path.is_file():
                problem = "is missing"
            elif "frames" in entry:  # a GSD file's frames, by content
                first, stop = entry["frames"]
                frames = _gsd_frames(path)
                if frames is None:
                    problem = "is not a readable GSD file (damaged or truncated)"
                elif frames < stop:
                    problem = (f"holds {frames} frames; the checkpoint recorded {stop} "
                               "(truncated)")
                elif gsd_digest(path, first, stop) != entry["sha256"]:
                    problem = (f"holds other frames {first}-{stop - 1} than this run wrote "
                               "(damaged, or copied from another run: their SHA-256 differs "
                               "from the checkpoint's record)")
                else:
                    continue
            elif path.stat().st_size < entry["end"]:
                problem = (f"is truncated ({path.stat().st_size} bytes; the checkpoint "
                           f"recorded {entry['end']})")
            elif digest(path, entry["start"], entry["end"]) != entry["sha256"]:
                problem = ("holds other bytes than this run wrote (damaged, or copied from "
                           "another run: its SHA-256 differs from the checkpoint's record)")
            else:
                continue
            raise SimulationError(
                f"{str(self.path)!r}: {what} {problem}, so the run cannot continue exactly nor "
                "be analysed as this run. Restore that file (from a backup or a copy of this "
                "run directory), or run the scene again into another output directory; "
                "nothing here was changed")

    # ----------------------------------------------------------------- what a run wrote
    def metadata(self) -> dict:
        """``metadata.json``: model, conventions, status, step count, time and wall time."""
        return self._json(self.file(METADATA))

    def analysis_summary(self) -> dict:
        """``analysis/summary.json``: the scalars ``openactive analyze`` computed."""
        return self._json(self.file(ANALYSIS) / ANALYSIS_SUMMARY)

    def analysis(self, name: str) -> dict[str, np.ndarray]:
        """``analysis/<name>.npz`` as a dict of arrays, ``name`` one of :data:`ANALYSES`
        (each the output of that ``openactive analyze --what`` choice)."""
        if name not in ANALYSES:
            raise ValueError(f"analysis {name!r} is not one of {', '.join(ANALYSES)}")
        path = self.file(ANALYSIS) / f"{name}.npz"
        try:
            with np.load(path) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError) as exc:
            raise SimulationError(f"{str(path)!r} cannot be read ({exc}): run `openactive "
                                  f"analyze {self.path} --what {name}` first") from None

    def has_analysis(self, name: str) -> bool:
        """Whether ``analysis/<name>.npz`` exists."""
        return (self.file(ANALYSIS) / f"{name}.npz").is_file()

    @staticmethod
    def _json(path: Path) -> dict:
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise SimulationError(f"{str(path)!r} cannot be read: {exc}") from None


def check_segment(path: Path, steps: np.ndarray, shape: tuple[int, ...], n: int,
                  output_every: int, expected: int) -> int:
    """One frames segment: positions of shape ``(len(steps), n, 2)`` and steps ``expected,
    expected + output_every, ...`` (no frame missing, none out of order; ``output_every`` 0
    skips that check). A bad segment is a SimulationError naming it; returns the step the next
    segment must start at."""
    shape = tuple(shape)
    if len(shape) != 3 or shape[1:] != (n, 2) or shape[0] != len(steps):
        raise SimulationError(f"segment {str(path)!r} holds positions of shape {shape} and "
                              f"{len(steps)} steps; this run has N = {n}")
    if output_every <= 0:
        return expected
    want = expected + output_every * np.arange(len(steps))
    if len(steps) == 0 or not np.array_equal(steps, want):
        raise SimulationError(f"segment {str(path)!r} holds steps {_brief(steps)}; expected "
                              f"{_brief(want)} (a segment is missing, or frames are out of "
                              "order)")
    return int(steps[-1]) + output_every


def read_segment_header(path: Path) -> tuple[np.ndarray, tuple[int, ...]]:
    """``(steps, positions.shape)`` of a frames segment; an unreadable one is a
    SimulationError naming it."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return np.asarray(data["step"]), tuple(data["positions"].shape)
    except Exception as exc:  # noqa: BLE001 - any failure to read is corruption
        raise SimulationError(f"segment {str(path)!r} is corrupt or unreadable "
                              f"({type(exc).__name__}: {exc})") from None


@contextlib.contextmanager
def quiet_stdout():
    """Silence what C code prints on file descriptor 1 (the DCD plugin's "dcdplugin) ..."
    lines on every file it opens), restoring it afterwards."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _check_dcd(path: Path, frames: int, n: int) -> None:
    """A DCD segment must open and hold ``frames`` frames of ``n`` atoms."""
    import mdtraj

    try:
        with quiet_stdout(), mdtraj.formats.DCDTrajectoryFile(str(path), "r") as dcd:
            xyz = dcd.read()[0]
    except Exception as exc:  # noqa: BLE001 - any failure to read is corruption
        raise SimulationError(f"segment {str(path)!r} is corrupt or truncated "
                              f"({type(exc).__name__}: {exc})") from None
    if xyz.shape[:2] != (frames, n):
        raise SimulationError(f"segment {str(path)!r} holds {xyz.shape[0]} frames of "
                              f"{xyz.shape[1]} atoms; its frames segment holds {frames} of {n}")


def _brief(steps: np.ndarray) -> str:
    s = [int(x) for x in steps]
    return str(s) if len(s) <= 4 else f"[{s[0]}, {s[1]}, ..., {s[-1]}] ({len(s)} frames)"


def _os_call(path: Path, fn):  # noqa: ANN001, ANN202 - tiny wrapper
    try:
        return fn()
    except OSError as exc:
        raise SimulationError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
