"""Scenes shipped with openactive (``default.toml`` is what ``openactive run`` runs)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def default_scene_path() -> Path:
    """Path of the embedded default scene."""
    return Path(str(resources.files(__name__) / "default.toml"))
