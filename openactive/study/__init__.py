"""Reproducing the study's scenes (science §5): presets, parts, paper measurements, the scene
scripts' command line, JSON and figures. Each ``examples/<scene>/run.py`` is a short script
over this package: it declares its parts, its ``analyze`` and its ``draw``.

A scene is one or more *parts*, each a sweep file ``<part>_<preset>.toml`` next to the scene's
``run.py`` (or in the scene whose runs it shares), run with :class:`openactive.Sweep` into
``OUT/<part>/`` (one run directory per point, analyzed by ``openactive analyze``). The scene's
``analyze`` then turns what the runs' analysis wrote into its numbers (each with a statistical
error and, for fits, the fit range) and its ``draw`` into figures (drawing only), written to
``OUT/<scene>/summary.json`` and ``OUT/<scene>/*.png``. ``--publish`` copies the figures into
the scene's directory and the summary into ``examples/results/runs/<scene>.json``.

Presets: ``small`` (2 cores, 1-3 minutes) and ``paper`` (the study's sizes; a cluster's job,
``--scheduler tcp://HOST:8786``) are files; ``smoke`` is ``small`` with the tables of the part's
``<part>_smoke.toml`` merged in (shorter, for the test suite, ``tests/examples/test_scenes.py``).
``--paper PART ...`` runs the named parts at ``paper`` and the rest at ``--preset``: a scene
whose paper runs are done for some models only still has its figure and summary, with each
part's preset in its provenance and the summary's ``"preset"`` ``"mixed"``. Without ``-o``,
each part's runs live under the default output of its own preset, so paper runs are found
again whatever the mix. ``--analyze-only`` runs nothing: it analyzes the finished runs, or
stops naming the points that are not finished (:class:`UnfinishedRuns`).

Modules: :mod:`~openactive.study.parts` (a part's sweep and its runs),
:mod:`~openactive.study.scenes` (a scene's declaration and :func:`run_scene`),
:mod:`~openactive.study.cli` (the scripts' command lines), :mod:`~openactive.study.measures`
(the summaries' statistics), :mod:`~openactive.study.points` (order parameters, <u^2>,
correlation tails and the linear response of a grid point), :mod:`~openactive.study.u2`
(<u^2> against N), :mod:`~openactive.study.spectra` (the tissue's mode spectra, measured and
predicted), :mod:`~openactive.study.output` (where the scenes live, JSON, figures).

Statistics used by every scene (:mod:`openactive.analysis.statistics` underneath):

- :func:`block_mean`: mean of a (correlated) time series and the standard error of the mean
  of :data:`N_BLOCKS` consecutive equal blocks, std(blocks, ddof=1) / sqrt(n_blocks).
- :func:`plateau_halves`: the steady-state test: the first and second halves of the steady
  window (the run's second half) have means that agree within ``PLATEAU_SIGMAS`` combined
  errors; :func:`plateau_seeds` combines the seeds of a grid point into one such test.
- :func:`over_seeds`: seeds' time averages -> mean and standard error over seeds (n >= 2), or
  the block error of the one run's series.
- :func:`power_law`: a least-squares line through log y against log x over a stated range,
  the range recorded.

This package sits at the top of the data flow: nothing else in :mod:`openactive` imports it.
"""

from openactive.study.cli import main, results_arguments
from openactive.study.measures import (
    N_BLOCKS,
    PLATEAU_SIGMAS,
    SOLID_PSI6,
    block_mean,
    melting_interval,
    over_f,
    over_seeds,
    plateau_halves,
    plateau_seeds,
    power_law,
)
from openactive.study.output import (
    EXAMPLES,
    RESULTS_RUNS,
    json_text,
    jsonable,
    pyplot,
    relative,
    save_figure,
    write_json,
)
from openactive.study.parts import (
    Part,
    Run,
    UnfinishedRuns,
    deep_merge,
    frame_times,
    local_client,
    run_part,
    smoke_override,
    sweep_file,
    sweep_spec,
    sweep_tables,
    unfinished_points,
)
from openactive.study.points import (
    applied_f,
    correlation_tail,
    displacement_series,
    in_linear_range,
    linear_response,
    order_point,
)
from openactive.study.scenes import (
    PRESETS,
    SceneDef,
    default_output,
    part_presets,
    preset_label,
    run_scene,
)
from openactive.study.u2 import LR_FIT_KEYS, u2_law, u2_linear_response, u2_vs_N

__all__ = [
    "EXAMPLES", "LR_FIT_KEYS", "N_BLOCKS", "PLATEAU_SIGMAS", "PRESETS",
    "RESULTS_RUNS", "SOLID_PSI6", "Part", "Run", "SceneDef", "UnfinishedRuns", "applied_f",
    "block_mean", "correlation_tail", "deep_merge", "default_output", "displacement_series",
    "frame_times", "in_linear_range", "json_text", "jsonable", "linear_response", "local_client",
    "main", "melting_interval", "order_point", "over_f", "over_seeds", "part_presets",
    "plateau_halves", "plateau_seeds", "power_law", "preset_label", "pyplot", "relative",
    "results_arguments", "run_part", "run_scene", "save_figure", "smoke_override", "sweep_file",
    "sweep_spec", "sweep_tables", "u2_law", "u2_linear_response", "u2_vs_N", "unfinished_points",
    "write_json",
]
