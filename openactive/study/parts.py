"""The parts of a scene (science §5): one sweep file each, run with :class:`openactive.Sweep`.

A part ``<part>`` of a scene is the sweep file ``<part>_<preset>.toml`` in a scene's
directory (:func:`sweep_file`); the ``smoke`` preset is ``<part>_small.toml`` with the tables
of ``<part>_smoke.toml`` merged in (:func:`smoke_override`). :func:`run_part` runs it into
``OUT/<part>/`` (finished points skipped) and returns a :class:`Part`: its :class:`Run` s, one
per point, each reading what its run directory holds through
:class:`openactive.run_directory.RunDirectory`.
"""

from __future__ import annotations

import copy
import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from openactive import toml
from openactive.run_directory import RunDirectory
from openactive.study.output import relative


@dataclass
class Run:
    """One finished run directory of a part: its grid values and what it wrote.

    Attributes:
        name: the point's name in the sweep (``f=0.1_seed=1``).
        params: the point's grid values.
        directory: the run directory.
        row: the point's row of the sweep's results (``N``, ``seconds``, ...).
    """

    name: str
    params: dict[str, Any]
    directory: Path
    row: dict[str, Any]

    @property
    def files(self) -> RunDirectory:
        """The run directory's reader."""
        return RunDirectory(self.directory)

    @property
    def summary(self) -> dict:
        """The scalars of ``openactive analyze`` (box, n_x, q0, steady window, options, ...)."""
        return self.files.analysis_summary()

    @property
    def metadata(self) -> dict:
        """The run's metadata (model, conventions, time, wall time)."""
        return self.files.metadata()

    def analysis(self, name: str) -> dict[str, np.ndarray]:
        """The arrays of the measurement ``name`` (``"order"``, ``"correlation"``, ...)."""
        return self.files.analysis(name)

    def state_log(self) -> dict[str, np.ndarray]:
        """The columns of the run's state log (:func:`openactive.trajectory.read_state_log`)."""
        from openactive.trajectory import read_state_log

        return read_state_log(self.directory)

    def trajectory(self):
        """The run's :class:`openactive.Trajectory`."""
        import openactive

        return openactive.Trajectory.open(self.directory)

    @property
    def scene(self) -> dict[str, Any]:
        """The run's resolved scene keys (model, n_x, f, tau, force_prefactor, D_r, ...)."""
        return self.trajectory().scene


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(b)))
    return a == b


@dataclass
class Part:
    """One sweep of a scene, run.

    Attributes:
        name: the part (a sweep file's ``<part>``, e.g. the model).
        sweep_file: the sweep file it ran.
        tables: its tables, the preset's override merged in.
        directory: ``OUT/<part>/``, one run directory per point.
        runs: the points' :class:`Run` s, in the sweep's order.
        wall_s: wall time of the sweep [s].
        preset: ``"small"``, ``"paper"`` or ``"smoke"``.
    """

    name: str
    sweep_file: Path
    tables: dict[str, Any]
    directory: Path
    runs: list[Run] = field(default_factory=list)
    wall_s: float = 0.0
    preset: str = "small"

    @property
    def base(self) -> dict[str, Any]:
        """The sweep's ``[scene]`` table (the keys every point shares)."""
        return self.tables.get("scene", {})

    def select(self, **params: Any) -> list[Run]:
        """The runs whose grid values match ``params`` (floats to 1e-12 relative)."""
        return [r for r in self.runs
                if all(k in r.params and _same(r.params[k], v) for k, v in params.items())]

    def values(self, key: str) -> list[Any]:
        """The distinct values of a grid key, sorted."""
        return sorted({r.params[key] for r in self.runs if key in r.params})

    def provenance(self) -> dict[str, Any]:
        """Model, preset, sweep file, N, duration, dt, seeds, convention and wall times of this
        part (for summaries; times in [time] and [s])."""
        first = self.runs[0]
        meta = first.metadata
        conv = meta.get("conventions", {})
        convention = {k: conv[k] for k in ("force_prefactor", "D_r", "D_r_convention", "tau")
                      if conv.get(k) is not None}
        convention["f"] = ("the study's (applied force = force_prefactor * f, science §1)"
                           if conv.get("force_prefactor", 1.0) != 1.0
                           else "as in science §1 and the study (force_prefactor = 1)")
        return {
            "model": meta.get("model"),
            "preset": self.preset,
            "sweep": relative(self.sweep_file),
            "N": sorted({int(r.row["N"]) for r in self.runs}),
            "duration": float(meta.get("time", 0.0)),
            "dt": float(meta.get("dt", 0.0)),
            "seeds": sorted({int(r.params.get("seed", first.row.get("seed", 0)))
                             for r in self.runs}),
            "convention": convention,
            "run_seconds": float(sum(float(r.row.get("seconds") or 0.0) for r in self.runs)),
            "wall_s": self.wall_s,
        }


def sweep_file(directory: str | Path, part: str, preset: str) -> Path:
    """``directory/<part>_<preset>.toml``, the ``small`` one for ``preset = "smoke"``."""
    return Path(directory) / f"{part}_{'small' if preset == 'smoke' else preset}.toml"


def smoke_override(directory: str | Path, part: str) -> dict[str, Any]:
    """The tables of ``directory/<part>_smoke.toml``, merged into the small preset for the
    ``smoke`` preset (shorter runs, for the test suite); ``{}`` without that file."""
    path = Path(directory) / f"{part}_smoke.toml"
    return toml.loads(path.read_text()) if path.is_file() else {}


def frame_times(scene: Mapping[str, Any]) -> np.ndarray:
    """The times of a run's frames [time] from its scene keys (a sweep's ``[scene]`` table):
    every ``output_every`` steps of ``dt`` up to ``duration``, the first at t = 0."""
    every = float(scene["output_every"]) * float(scene["dt"])
    n_frames = int(round(float(scene["duration"]) / every)) + 1
    return np.arange(n_frames) * every


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` merged in, table by table (override wins; copies)."""
    out = copy.deepcopy(dict(base))
    for k, v in override.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def sweep_tables(path: str | Path, override: Mapping[str, Any] | None = None) -> dict:
    """The tables of a sweep file with an override merged in."""
    return deep_merge(toml.loads(Path(path).read_text()), override or {})


def sweep_spec(path: str | Path, override: Mapping[str, Any] | None = None):
    """``(tables, SweepSpec)`` of a sweep file with an override merged in."""
    from openactive.sweep import SweepSpec

    tables = sweep_tables(path, override)
    return tables, SweepSpec.from_dict(tables, base_dir=Path(path).parent, source=Path(path))


def run_part(name: str, path: str | Path, out: str | Path,
             override: Mapping[str, Any] | None, client: Any = None, progress: bool = True,
             preset: str = "small", stream: Any = None) -> Part:
    """Run one sweep into ``out/<name>/`` (finished points are skipped) and collect its runs.

    Args:
        name: the part.
        path: its sweep file.
        out: the output root.
        override: tables merged into the sweep file's (the smoke preset's), or None.
        client: a ``distributed.Client`` to run on (default: the sweep's own LocalCluster).
        progress: the sweep's progress lines.
        preset: the preset, recorded in the part's provenance.
        stream: where the progress lines go (default stderr).

    Raises:
        RuntimeError: a point failed (its message is in ``OUT/<part>/failed.json``).
    """
    import openactive

    tables, spec = sweep_spec(path, override)
    directory = Path(out) / name
    t0 = time.perf_counter()
    result = openactive.Sweep(spec, directory, scheduler=client, progress=progress,
                              stream=stream).run()
    if not result.ok:
        msgs = "; ".join(f"{r['name']}: {r.get('message')}" for r in result.failed)
        raise RuntimeError(f"part {name!r} of {path}: {len(result.failed)} point(s) "
                           f"failed: {msgs}")
    part = Part(name=name, sweep_file=Path(path), tables=tables, directory=directory,
                wall_s=time.perf_counter() - t0, preset=preset)
    for p, row in zip(spec.points(), result.rows, strict=True):
        part.runs.append(Run(name=p.name, params=dict(p.params), directory=directory / p.name,
                             row=row))
    return part


class UnfinishedRuns(RuntimeError):
    """``--analyze-only`` found points of a scene that are not finished (none is analyzed)."""


def unfinished_points(name: str, path: str | Path, out: str | Path,
                      override: Mapping[str, Any] | None) -> dict[str, str]:
    """The points of one part that are not finished in ``out/<name>/``: point -> its state
    (:meth:`openactive.Sweep.states`); nothing runs."""
    import openactive

    states = openactive.Sweep(sweep_spec(path, override)[1], Path(out) / name,
                              progress=False).states()
    return {p: st for p, st in states.items() if st != "finished"}


def local_client(workers: int | None = None):
    """A Dask client on a LocalCluster like the one :class:`openactive.Sweep` starts (one
    single-threaded worker process per core, or ``workers``), to share between the parts of a
    scene."""
    from distributed import Client, LocalCluster

    from openactive import threads

    cluster = LocalCluster(n_workers=workers or threads.available(), threads_per_worker=1,
                           processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster)
