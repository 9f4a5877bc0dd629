"""Atomic file writes, the one helper every layer uses: write a temporary file in the same
folder, fsync, then ``os.replace`` (the pattern of ``openmm/app/internal/safesave.py``). A reader
sees the old file or the new one, never half; an interrupted write leaves at most a
``.NAME.oa-PID-XXXXXXXX.tmp`` file (the writer's process id and a random token in its name)
that :func:`remove_stale_temporaries` clears; no other file is ever taken for one. Files get
the permissions of an ordinary ``open()`` (0666 less the umask), not ``mkstemp``'s 0600."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

TMP_SUFFIX = ".tmp"
#: ``.NAME.oa-PID-TOKEN.tmp``: the temporary files this module makes, and only those.
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.oa-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp$")


def _prefix(path: Path) -> str:
    return f".{path.name}.oa-{os.getpid()}-"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (by any library); on success it is
    fsynced and renamed onto ``path``, on failure removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_prefix(path), suffix=TMP_SUFFIX)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        handle.write(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """UTF-8 text written atomically."""
    atomic_write_bytes(path, text.encode())


def atomic_write_json(path: str | os.PathLike, obj: Any) -> None:
    """JSON (indented, sorted keys) written atomically."""
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


def atomic_save_npz(path: str | os.PathLike, **arrays: Any) -> None:
    """``numpy.savez_compressed`` written atomically."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    atomic_write_bytes(path, buffer.getvalue())


def temporary_target(path: str | os.PathLike) -> str | None:
    """The name of the file a temporary of this module was to become (None: not one of
    ours)."""
    match = _TEMPORARY.match(Path(path).name)
    return match["name"] if match else None


def remove_stale_temporaries(folder: str | os.PathLike,
                             owned: Callable[[str], bool] = lambda name: True) -> list[Path]:
    """Delete the temporary files an interrupted atomic write left in ``folder``: only names
    this module makes (``.NAME.oa-PID-TOKEN.tmp``) of a target NAME that ``owned`` accepts;
    a user's ``notes.tmp`` or ``.keep.tmp`` is never touched. Call it only while holding the
    folder's lock (no other writer is then live). Returns the files removed."""
    folder = Path(folder)
    gone = []
    if folder.is_dir():
        for p in folder.glob(f".*{TMP_SUFFIX}"):
            target = temporary_target(p)
            if target is not None and owned(target) and p.is_file():
                p.unlink()
                gone.append(p)
    return gone
