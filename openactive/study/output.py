"""Where the study's scenes live and how their results are written (science §5).

The scenes are the directories of ``examples/`` in a source checkout (:data:`EXAMPLES`), the
committed summaries ``examples/results/runs/<scene>.json`` (:data:`RESULTS_RUNS`). Results are
JSON made of plain types (:func:`jsonable`, :func:`write_json`) and PNG figures drawn to files
(:func:`pyplot`, :func:`save_figure`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: The repository's ``examples/``: one directory per scene, its sweep files and figures.
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: The committed scene summaries, ``<scene>.json`` (what ``--publish`` writes).
RESULTS_RUNS = EXAMPLES / "results" / "runs"


def relative(path: str | Path) -> str:
    """``path`` relative to the repository (``examples/...``), else its file name: no path of
    this machine goes into a summary."""
    try:
        return str(Path(path).resolve().relative_to(EXAMPLES.parent))
    except ValueError:
        return Path(path).name


def jsonable(value: Any) -> Any:
    """NumPy scalars and arrays, tuples -> JSON types; NaN and infinities -> None.

    Args:
        value: nested dicts, lists, tuples, arrays and scalars.

    Returns:
        The same structure of dicts (string keys), lists, floats, ints, bools, strings, None.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(float(value)) else float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def json_text(result: Mapping[str, Any], indent: int = 1) -> str:
    """``result`` as sorted, indented JSON (:func:`jsonable`), newline-terminated."""
    return json.dumps(jsonable(dict(result)), indent=indent, sort_keys=True) + "\n"


def write_json(path: str | Path, result: Mapping[str, Any]) -> None:
    """Write :func:`json_text` of ``result`` to ``path``."""
    Path(path).write_text(json_text(result))


def pyplot():
    """matplotlib's pyplot on the Agg backend (the scenes draw to files, never to a screen)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, out: str | Path, name: str, dpi: int = 110) -> list[Path]:
    """Lay out ``fig``, write it to ``out/name`` (PNG, ``dpi`` dots per inch), close it.

    Returns:
        ``[path]``: what a scene's ``draw`` returns.
    """
    import matplotlib.pyplot as plt

    from openactive.figures._common import DRAWING

    path = Path(out) / name
    with DRAWING:  # matplotlib's text layout is not thread-safe
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
    return [path]
