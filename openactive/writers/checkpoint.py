"""Checkpoint files: one ``.npz`` with the resolved scene, the engine's exact state (for disk
models OpenMM's own checkpoint, which carries the random-number state), the number of
trajectory segments already written, the run's identity (the SHA-256 of its scene, seed
included) and the ledger of those segments: for each file of every format, the byte range and
SHA-256 written (:meth:`openactive.run_directory.RunDirectory.vouch` checks them).
Overwritten atomically, so the last good one survives a
crash or a blow-up (pattern of ``openmm/app/checkpointreporter.py``)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import tomli_w

from openactive.atomic import atomic_save_npz
from openactive.errors import SimulationError
from openactive.run_directory import ENGINE_PREFIX

FORMAT_VERSION = 2
#: Versions this openactive reads (1: no identity, no ledger).
READABLE = (1, 2)


def write_checkpoint(path: Path, scene_dict: dict, engine_state: dict[str, np.ndarray],
                     segments: int, ledger: list[dict] | None = None) -> None:
    """Write a checkpoint atomically (``ledger``: the records of the segments written)."""
    arrays = {f"{ENGINE_PREFIX}{key}": value for key, value in engine_state.items()}
    scene_toml = tomli_w.dumps(scene_dict)
    atomic_save_npz(Path(path), format_version=np.int64(FORMAT_VERSION),
                    scene_toml=np.array(scene_toml), identity=np.array(identity(scene_toml)),
                    ledger_json=np.array(json.dumps(ledger or [], sort_keys=True)),
                    segments=np.int64(segments), **arrays)


def identity(scene_toml: str) -> str:
    """The run's identity: the SHA-256 of its scene (every key, the seed included)."""
    return hashlib.sha256(scene_toml.encode()).hexdigest()


def read_ledger(path: Path) -> list[dict] | None:
    """The ledger of a checkpoint (None for a format-1 checkpoint, which has none)."""
    try:
        with np.load(Path(path), allow_pickle=False) as data:
            if "ledger_json" not in data.files:
                return None
            return list(json.loads(str(data["ledger_json"])))
    except Exception as exc:  # noqa: BLE001 - any failure to read is corruption
        raise SimulationError(f"checkpoint {str(path)!r} is corrupt or unreadable: "
                              f"{exc}") from exc


def read_checkpoint(path: Path) -> tuple[str, dict[str, np.ndarray], int]:
    """``(scene_toml, engine_state, segments)``; a missing or corrupt file is a SimulationError."""
    p = Path(path)
    if not p.is_file():
        raise SimulationError(f"checkpoint {str(p)!r} does not exist")
    try:
        with np.load(p, allow_pickle=False) as data:
            content = {k: data[k] for k in data.files}
        version = int(content["format_version"])
        scene_toml = str(content["scene_toml"])
        segments = int(content["segments"])
    except Exception as exc:  # noqa: BLE001 - any failure to read is corruption
        raise SimulationError(f"checkpoint {str(p)!r} is corrupt or unreadable: {exc}") from exc
    if version not in READABLE:
        raise SimulationError(f"checkpoint {str(p)!r} has format {version}; this openactive "
                              f"reads formats {', '.join(map(str, READABLE))}")
    state = {k[len(ENGINE_PREFIX):]: v for k, v in content.items() if k.startswith(ENGINE_PREFIX)}
    return scene_toml, state, segments
