"""A scene (science §5): its declaration (:class:`SceneDef`), the preset of each of its parts,
and :func:`run_scene`, which runs the parts, analyzes and draws them and writes the summary.
"""

from __future__ import annotations

import shutil
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from openactive.study import parts as _parts
from openactive.study.output import EXAMPLES, RESULTS_RUNS, json_text, jsonable
from openactive.study.parts import (
    Part,
    UnfinishedRuns,
    deep_merge,
    local_client,
    smoke_override,
    sweep_file,
    unfinished_points,
)

#: The presets that are sweep files; ``smoke`` is ``small`` with each part's smoke override.
PRESETS = ("small", "paper")


class PartLines:
    """Progress lines of one of several parts run together: each line on its own, prefixed
    with the part's name (not redrawn in place, so that parts do not overwrite each other)."""

    def __init__(self, part: str, stream: Any = None) -> None:
        self.part, self.stream = part, stream if stream is not None else sys.stderr

    def isatty(self) -> bool:
        return False

    def write(self, text: str) -> int:
        lines = [line for line in text.splitlines() if line.strip()]
        for line in lines:
            self.stream.write(f"[{self.part}] {line}\n")
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


@dataclass
class SceneDef:
    """What a scene's ``run.py`` declares.

    Attributes:
        name: the scene (its directory's name in ``examples/``).
        parts: part name -> directory of its sweep files (``<part>_<preset>.toml``).
        analyze: ``(parts, preset) -> dict`` of numbers (with errors and fit ranges) and the
            arrays its figure needs under ``"_arrays"`` (not written to JSON).
        draw: ``(summary, arrays, out_dir) -> list of PNG paths`` (drawing only).
        smoke: part name -> overrides of the small preset's tables for ``--preset smoke``;
            None (default): each part's ``<part>_smoke.toml`` beside its sweep files.
        shares: the scene whose runs (and default output) this one reuses, if any.
        prepare: ``(part, preset, root, run) -> tables`` merged into the part's sweep tables
            before it runs (e.g. the path of a start configuration it first makes under
            ``root`` when ``run``; without ``run`` it only names it); None: nothing.
    """

    name: str
    parts: dict[str, Path]
    analyze: Callable[[dict[str, Part], str], dict]
    draw: Callable[[dict, dict, Path], list[Path]]
    smoke: dict[str, dict] | None = None
    shares: str | None = None
    prepare: Callable[[str, str, Path, bool], dict] | None = None

    def smoke_override(self, part: str) -> dict[str, Any]:
        """The smoke preset's override of ``part`` (see :attr:`smoke`)."""
        if self.smoke is not None:
            return self.smoke.get(part, {})
        return smoke_override(self.parts[part], part)


def default_output(scene: SceneDef, preset: str) -> Path:
    """``runs/examples/<scene or the scene it shares>-<preset>`` (relative to the cwd)."""
    return Path("runs") / "examples" / f"{scene.shares or scene.name}-{preset}"


def part_presets(scene: SceneDef, preset: str, paper: Sequence[str] = ()) -> dict[str, str]:
    """The preset of each part: ``"paper"`` for the parts named in ``paper``, else ``preset``.

    Raises:
        ValueError: an unknown preset, or a name in ``paper`` that is not a part of the scene.
    """
    if preset not in (*PRESETS, "smoke"):
        raise ValueError(f"preset {preset!r}: choose from {', '.join(PRESETS)} (or smoke)")
    unknown = sorted(set(paper) - set(scene.parts))
    if unknown:
        raise ValueError(f"--paper {' '.join(unknown)}: scene {scene.name!r} has the parts "
                         f"{', '.join(scene.parts) or '(none)'}")
    return {name: "paper" if name in paper else preset for name in scene.parts}


def preset_label(summary: Mapping[str, Any]) -> str:
    """The preset of a summary in words, for figure titles: ``"paper preset"``, or per part
    (``"paper: jtvm, spvm; small: pabp"``) when the parts used different presets."""
    if summary["preset"] != "mixed":
        return f"{summary['preset']} preset"
    by: dict[str, list[str]] = {}
    for name, prov in summary["parts"].items():
        by.setdefault(prov["preset"], []).append(name)
    return "; ".join(f"{p}: {', '.join(names)}" for p, names in sorted(by.items()))


def _check_finished(scene: SceneDef, presets: dict[str, str],
                    root: Callable[[str], Path], override: Callable[[str], dict]) -> None:
    """Raise :class:`UnfinishedRuns` naming every point of every part not finished."""
    missing = {}
    for name, where in scene.parts.items():
        todo = unfinished_points(name, sweep_file(where, name, presets[name]),
                                 root(presets[name]), override(name))
        if todo:
            missing[name] = todo
    if not missing:
        return
    lines = [f"  {name} ({presets[name]}, {root(presets[name]) / name}): "
             + ", ".join(f"{p} ({st})" for p, st in todo.items())
             for name, todo in missing.items()]
    queue = [f"{scene.shares or scene.name}/{n}" for n in missing if presets[n] == "paper"]
    raise UnfinishedRuns(
        f"--analyze-only: scene {scene.name!r} has points that are not finished:\n"
        + "\n".join(lines) + "\nrun them first: the same command without --analyze-only"
        + (f", or bash examples/results/paper_queue.sh {' '.join(queue)}" if queue else ""))


def run_scene(scene: SceneDef, preset: str = "small", out: str | Path | None = None, *,
              client: Any = None, scheduler: str | None = None, publish: bool = False,
              progress: bool = True, paper: Sequence[str] = (),
              analyze_only: bool = False) -> dict:
    """Run every part of ``scene`` at its preset, analyze, draw, write the summary.

    Args:
        scene: the scene's declaration.
        preset: ``"small"``, ``"paper"`` or ``"smoke"`` (small with the smoke overrides).
        out: the output root (default: :func:`default_output` of each part's preset for its
            runs, and of the scene's preset, or ``"mixed"``, for the summary and figures).
        client: a ``distributed.Client`` (or a scheduler's address) to run on (default: a
            LocalCluster of this machine, or ``scheduler``).
        scheduler: the address of an existing Dask scheduler.
        publish: copy the figures into the scene's directory and the summary into
            ``examples/results/runs/<scene>.json``.
        progress: progress lines of the sweeps.
        paper: parts to run at ``"paper"`` whatever ``preset`` is (:func:`part_presets`).
        analyze_only: run nothing: analyze and draw the runs already finished, after checking
            that every point of every part is (a publish of runs made earlier, without the
            risk of starting hours of runs for a point that is missing).

    Returns:
        The summary (as written to ``OUT/<scene>/summary.json``).

    Raises:
        UnfinishedRuns: with ``analyze_only``, the points that are not finished, per part,
            before anything is analyzed.
    """
    presets = part_presets(scene, preset, paper)
    used = set(presets.values())
    label = used.pop() if len(used) == 1 else ("mixed" if used else preset)

    def root(p: str) -> Path:
        return Path(out) if out is not None else default_output(scene, p)

    prepared: dict[str, dict] = {}

    def override(name: str) -> dict:
        smoke = scene.smoke_override(name) if presets[name] == "smoke" else {}
        if scene.prepare is None:
            return smoke
        if name not in prepared:
            prepared[name] = scene.prepare(name, presets[name], root(presets[name]),
                                           not analyze_only)
        return deep_merge(smoke, prepared[name])

    if analyze_only:
        _check_finished(scene, presets, root, override)
    t0 = time.perf_counter()
    own = None
    if client is None and scene.parts and not analyze_only:
        if scheduler is not None:
            from distributed import Client

            client = own = Client(scheduler)
        else:
            client = own = local_client()
    try:
        # the parts' sweeps go to the cluster together, so that no worker idles at the end
        # of one part while the next waits
        with ThreadPoolExecutor(max_workers=max(1, len(scene.parts))) as pool:
            futures = {
                name: pool.submit(_parts.run_part, name,
                                  sweep_file(where, name, presets[name]), root(presets[name]),
                                  override(name), client=client, progress=progress,
                                  preset=presets[name],
                                  stream=None if len(scene.parts) == 1 else PartLines(name))
                for name, where in scene.parts.items()
            }
            parts = {name: fut.result() for name, fut in futures.items()}
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    t_run = time.perf_counter() - t0
    result = scene.analyze(parts, preset)
    arrays = result.pop("_arrays", {})
    paper_parts = sorted(n for n, p in presets.items() if p == "paper" and label == "mixed")
    summary = {
        "scene": scene.name,
        "preset": label,
        "command": (f"python examples/{scene.name}/run.py --preset "
                    f"{preset if label == 'mixed' else label}"
                    + (f" --paper {' '.join(paper_parts)}" if paper_parts else "")),
        "parts": {name: p.provenance() for name, p in parts.items()},
        **result,
    }
    scene_out = root(label) / scene.name
    scene_out.mkdir(parents=True, exist_ok=True)
    figures = scene.draw(summary, arrays, scene_out)
    summary["figures"] = [Path(f).name for f in figures]
    summary["sweep_wall_s"] = t_run
    summary["wall_s"] = time.perf_counter() - t0
    summary = jsonable(summary)
    text = json_text(summary)
    (scene_out / "summary.json").write_text(text)
    if publish:
        here = EXAMPLES / scene.name
        for f in figures:
            shutil.copyfile(f, here / Path(f).name)
        RESULTS_RUNS.mkdir(parents=True, exist_ok=True)
        (RESULTS_RUNS / f"{scene.name}.json").write_text(text)
    return summary
