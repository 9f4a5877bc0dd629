"""Sweeps: a grid of runs over scene keys on Dask, from one laptop to a cluster.

``openactive sweep SWEEP.toml -o DIR`` and :class:`Sweep` read a sweep file
(:mod:`openactive.sweep.spec`), run every point on a ``distributed.LocalCluster`` or an
existing cluster (:mod:`openactive.sweep.runner`), and aggregate ``results.csv``,
``means.csv``, ``failed.json`` and the figures (:mod:`openactive.sweep.results`).
"""

from openactive.sweep.runner import Sweep, SweepResult, run_point
from openactive.sweep.spec import Point, SweepError, SweepSpec

__all__ = ["Point", "Sweep", "SweepError", "SweepResult", "SweepSpec", "run_point"]
