"""Running a theory-only example script into a temporary directory, and comparing the JSON
it writes with the committed one."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path


def run_script(module: str, out: Path, stem: str) -> dict:
    """``<module>.main(["--results", out])``; checks that ``<stem>.png`` was drawn and returns
    ``<stem>.json``."""
    importlib.import_module(module).main(["--results", str(out)])
    assert (out / f"{stem}.png").stat().st_size > 10_000  # a drawn PNG
    return json.loads((out / f"{stem}.json").read_text())


def close(a, b, rel: float = 1e-9) -> bool:
    """Nested JSON values equal, floats to ``rel`` (eigen-solvers differ in the last digits
    between machines)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k], rel) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(close(x, y, rel) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(a, b, rel_tol=rel, abs_tol=1e-15)
    return a == b
