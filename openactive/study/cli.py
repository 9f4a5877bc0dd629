"""The command lines of the scene scripts (science §5): :func:`main` for ``examples/<scene>/run.py``
(``--preset``, ``--paper``, ``-o``, ``--scheduler``, ``--analyze-only``, ``--publish``) and
:func:`results_arguments` for the theory-only scripts that write one JSON and one figure.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from openactive.study.parts import UnfinishedRuns
from openactive.study.scenes import PRESETS, SceneDef, default_output, part_presets, run_scene


def main(scene: SceneDef, argv: Sequence[str] | None = None) -> dict:
    """The command line of a scene's ``run.py``: run it (:func:`run_scene`) and print where
    its summary and figures went.

    Args:
        scene: the scene's declaration.
        argv: the arguments (default ``sys.argv[1:]``).

    Returns:
        The summary.
    """
    parser = argparse.ArgumentParser(
        prog=f"python examples/{scene.name}/run.py",
        description=f"Run and analyze the scene {scene.name!r} (science §5); see its README.")
    parser.add_argument("--preset", choices=[*PRESETS, "smoke"], default="small",
                        help="small: 2 cores, 1-3 minutes; paper: the study's sizes (a "
                             "cluster); smoke: shorter than small (the test suite)")
    parser.add_argument("--paper", nargs="+", default=[], metavar="PART",
                        help="run these parts at the paper preset and the others at --preset "
                             f"(parts: {', '.join(scene.parts) or 'none'}); the summary's "
                             "preset is then 'mixed', each part's is in its provenance")
    parser.add_argument("-o", "--output", default=None,
                        help="output root (default runs/examples/<scene>-<preset>); the runs go "
                             "to OUT/<part>/, the summary and figures to OUT/<scene>/")
    parser.add_argument("--scheduler", default=None,
                        help="address of an existing Dask scheduler (tcp://HOST:8786); OUT must "
                             "be on a path its workers share")
    parser.add_argument("--analyze-only", action="store_true",
                        help="run nothing: analyze the finished runs (stops, naming them, if "
                             "any point of a part is not finished)")
    parser.add_argument("--publish", action="store_true",
                        help="copy the figures into the scene's directory and the summary into "
                             "examples/results/runs/ (what is committed)")
    args = parser.parse_args(argv)
    try:
        part_presets(scene, args.preset, args.paper)
    except ValueError as exc:
        parser.error(str(exc))
    try:
        summary = run_scene(scene, args.preset, args.output, scheduler=args.scheduler,
                            publish=args.publish, paper=args.paper,
                            analyze_only=args.analyze_only)
    except UnfinishedRuns as exc:
        parser.exit(2, f"{parser.prog}: {exc}\n")
    out = Path(args.output) if args.output else default_output(scene, summary["preset"])
    print(f"{scene.name} ({summary['preset']}): {summary['wall_s']:.0f} s; summary "
          f"{out / scene.name / 'summary.json'}; figures {', '.join(summary['figures'])}",
          file=sys.stderr)
    return summary


def results_arguments(script: str, doc: str, stem: str, default: Path,
                      argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line of a theory-only script that writes ``<stem>.json`` and
    ``<stem>.png``: ``--results DIR`` (default ``default``, the script's directory; made if
    missing).

    Args:
        script: the script's path for the usage line (``examples/u2_vs_N/finite_time.py``).
        doc: its docstring (the first paragraph is the description).
        stem: the name of its JSON and figure.
        default: the default ``--results``.
        argv: the arguments (default ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(prog=f"python {script}", description=doc.split("\n\n")[0])
    parser.add_argument("--results", type=Path, default=default,
                        help=f"where {stem}.json and {stem}.png go (default: here)")
    args = parser.parse_args(argv)
    args.results.mkdir(parents=True, exist_ok=True)
    return args
