"""What a sweep costs beyond its steps, for ``openactive sweep --dry-run``: the stepping (each
model family's ``throughput``), each point's engine build and writes, its analysis and figures,
the cluster's start and the sweep's closing tables, and, on a machine whose Numba cache is
cold, the compilation.

The constants are wall seconds measured on the 2-core development machine with a warm cache
(``benchmarks/startup.py``, RESULTS.md "startup", and the analysis timed in-process at N = 256
to 4096, 11 to 41 frames); a sweep of small points is dominated by them, not by its steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from openactive import registry

#: a LocalCluster's start (processes, imports of openactive, numpy, dask) [s]
SWEEP_START_S = 5.0
#: results.csv, means.csv and the sweep's figures at the end [s] (with the start: 7.2 s, a
#: sweep's wall time less its points' seconds in their worker)
SWEEP_TAIL_S = 2.2
#: one point's engine build, run directory, checkpoints and metadata [s]
POINT_START_S = 1.0
#: the analysis without figures: a constant and a cost per frame and site [s]
ANALYSIS_S = 0.1
ANALYSIS_PER_FRAME_SITE_S = 6e-6
#: the analysis figures (6 by default; the snapshot grows with N) [s]
FIGURES_S = 1.6
FIGURES_PER_SITE_S = 2e-4
#: Numba compiling the analysis kernels on a cold cache, once per worker [s]
ANALYSIS_COMPILE_S = 20.0


def analysis_seconds(n: int, frames: int, what: Sequence[str] | None, figures: bool) -> float:
    """Wall time [s] of one run's analysis: ``frames`` frames of ``n`` sites, the measurements
    ``what`` (None: the default six), with or without their figures."""
    share = 1.0 if what is None else min(len(what), 6) / 6.0
    seconds = ANALYSIS_S + share * ANALYSIS_PER_FRAME_SITE_S * frames * n
    if figures:
        seconds += share * (FIGURES_S + FIGURES_PER_SITE_S * n)
    return seconds


def point_seconds(point: Any, what: Sequence[str] | None, figures: bool) -> float:
    """Wall time [s] of one point on one core, warm cache: stepping, start, analysis."""
    if point.scene is None:
        return 0.0
    every = int(point.scene.get("output_every", 100))
    frames = point.steps // every + 1
    return (point.estimated_seconds() + POINT_START_S
            + analysis_seconds(point.n, frames, what, figures))


def sweep_seconds(points: Sequence[Any], workers: int, what: Sequence[str] | None,
                  figures: bool) -> float:
    """Wall time [s] of running ``points`` on ``workers`` workers, warm cache."""
    work = sum(point_seconds(p, what, figures) for p in points)
    return SWEEP_START_S + work / max(workers, 1) + SWEEP_TAIL_S


def compile_seconds(models: Sequence[str]) -> float:
    """Extra wall time [s] per worker on a cold Numba cache: each family's kernels once
    (:attr:`~openactive.registry.ModelFamily.compile_s`) and the analysis'."""
    families = {id(registry.family(m)): registry.family(m) for m in models}
    return ANALYSIS_COMPILE_S + sum(f.compile_s for f in families.values())
