"""The one place the sweep imports the analysis pipeline (``analyze_run``): from
``openactive.pipeline`` where it lives now, else from ``openactive.analysis.pipeline``."""

from __future__ import annotations

import importlib

try:
    _module = importlib.import_module("openactive.pipeline")
except ModuleNotFoundError as exc:  # pragma: no cover - depends on the package layout
    if exc.name != "openactive.pipeline":
        raise
    _module = importlib.import_module("openactive.analysis.pipeline")

analyze_run = _module.analyze_run
#: names ``analyze_run`` accepts in ``what`` (None where the pipeline does not declare them)
WHAT: tuple[str, ...] | None = getattr(_module, "WHAT", None)
