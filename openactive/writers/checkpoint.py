"""Checkpoint files: one ``.npz`` with the resolved scene, the engine's exact state (for disk
models OpenMM's own checkpoint, which carries the random-number state) and the number of
trajectory segments already written. Overwritten atomically, so the last good one survives a
crash or a blow-up (pattern of ``openmm/app/checkpointreporter.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import tomli_w

from openactive.atomic import atomic_save_npz
from openactive.errors import SimulationError

FORMAT_VERSION = 1
ENGINE_PREFIX = "engine__"


def write_checkpoint(path: Path, scene_dict: dict, engine_state: dict[str, np.ndarray],
                     segments: int) -> None:
    """Write a checkpoint atomically."""
    arrays = {f"{ENGINE_PREFIX}{key}": value for key, value in engine_state.items()}
    atomic_save_npz(Path(path), format_version=np.int64(FORMAT_VERSION),
                    scene_toml=np.array(tomli_w.dumps(scene_dict)),
                    segments=np.int64(segments), **arrays)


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
    if version != FORMAT_VERSION:
        raise SimulationError(f"checkpoint {str(p)!r} has format {version}; this openactive "
                              f"reads format {FORMAT_VERSION}")
    state = {k[len(ENGINE_PREFIX):]: v for k, v in content.items() if k.startswith(ENGINE_PREFIX)}
    return scene_toml, state, segments
