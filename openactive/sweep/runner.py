"""Run a sweep on Dask: every point one task, on a ``distributed.LocalCluster`` of this machine
or on an existing cluster (``scheduler=ADDRESS``), with run directories on a shared path.

Per task (:func:`run_point`, on a worker): set the run's threads (:mod:`openactive.threads`),
run the scene fresh or resume it from its checkpoint (``Simulation.resume``), analyse it
(``analyze_run``), and write ``RUN/sweep.json``, the run's row of ``results.csv``. A run with
that file is finished and is skipped next time; any other run is resumed, so an interrupted
sweep started again ends with the results of an uninterrupted one. A failing run returns its
message and the other runs go on.

Threads: by default a LocalCluster of one single-threaded worker process per core, and one
thread per run (processes, because OpenMM and Numba hold the GIL in long calls; one thread per
run because small runs scale badly with threads, so that many runs side by side finish a grid
sooner: see the sweep section of ``benchmarks/RESULTS.md``). On an existing cluster a run gets
``cores // task slots`` of its host. A scene's own ``threads`` key wins over both.
"""

from __future__ import annotations

import json
import os
import sys
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO
from urllib.parse import urlparse

from openactive import threads as _threads
from openactive.atomic import atomic_write_json
from openactive.errors import SimulationError
from openactive.run_directory import RunDirectory
from openactive.sweep import estimate
from openactive.sweep import results as _results
from openactive.sweep.progress import Progress
from openactive.sweep.spec import Point, SweepSpec, parse_point_name, same_value

ROW_FILE = "sweep.json"
#: How long a run waits for another process's lock on its directory [s].
LOCK_WAIT_S = 60.0


# ------------------------------------------------------------------------------- one run
#: Most LocalCluster workers per core (each is a process running one point at a time).
MAX_WORKERS_PER_CORE = 4
#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT_S = 10.0
#: The address schemes of a Dask scheduler.
SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def _check_address(address: Any) -> None:
    """A scheduler address must look like ``tcp://HOST:PORT`` (refused before any work)."""
    text = str(address)
    scheme, sep, rest = text.partition("://")
    host, colon, port = rest.rpartition(":")
    if not isinstance(address, str) or not sep or scheme not in SCHEMES or (
            scheme != "inproc" and not (colon and host and port.isdigit()
                                        and 0 < int(port) < 65536)):
        raise ValueError(f"scheduler = {address!r} is not a Dask scheduler address; allowed: "
                         f"{'|'.join(SCHEMES)}://HOST:PORT (PORT 1-65535), or a "
                         "distributed.Client")


def run_point(directory: str, scene: dict[str, Any], row: dict[str, Any],
              threads_by_host: Mapping[str, int] | None, what: list[str] | None,
              figures: bool) -> dict[str, Any]:
    """Run (or resume) one point, analyse it, and return its row (also ``RUN/sweep.json``).

    Args:
        directory: the run directory (on a path the workers share).
        scene: the point's scene keys.
        row: the row's grid values, name, model, N, steps (filled in with the results).
        threads_by_host: threads per run by worker host (None: all cores); ignored when the
            scene sets ``threads``.
        what: analyses (None: the pipeline's default). figures: per-run analysis figures.

    Returns:
        The row: ``status`` ``"completed"`` with the summary scalars, or ``"failed"`` with
        ``message``. Never raises for a failing run.
    """
    from openactive.pipeline import analyze_run
    from openactive.scene import Scene
    from openactive.simulation import Simulation

    t0 = time.perf_counter()
    out = dict(row)
    d = Path(directory)
    try:
        keys = dict(scene)
        if "threads" not in keys:
            keys["threads"] = _threads_here(threads_by_host)
        out["threads"] = _threads.configure(keys["threads"])
        point = Scene.from_dict(keys)
        _wait_until_unlocked(d, LOCK_WAIT_S)
        with Simulation.open(d, point) as sim:  # releases the run directory's lock when done
            sim.run()
        summary = analyze_run(d, what=what, progress=False, figures=figures)
    except Exception as exc:  # noqa: BLE001 - a failing point is reported, never fatal
        out.update(status="failed", message=f"{type(exc).__name__}: {exc}",
                   seconds=time.perf_counter() - t0)
        return out
    for name in _results.SCALARS:
        value = summary.get(name)
        out[name] = float(value) if isinstance(value, (int, float)) else None
    out.update(status="completed", message=None, seconds=time.perf_counter() - t0)
    atomic_write_json(d / ROW_FILE, {"scene": scene, "row": out})
    return out


def _sweep_title(means: list[dict[str, Any]], with_n: bool) -> str:
    """The sweep figures' title: the models (and N), and what the error bars are."""
    models = sorted({str(r["model"]) for r in means if r.get("model")})
    sizes = sorted({int(r["N"]) for r in means if r.get("N")})
    seeds = sorted({int(r.get("n_seeds") or 0) for r in means})
    n = f", N = {', '.join(map(str, sizes))}" if with_n and sizes else ""
    bars = (f"error bars: standard error over {'/'.join(map(str, seeds))} seeds"
            if seeds and max(seeds) > 1 else "one seed: no error bars")
    return f"{', '.join(models)}{n}; {bars}"


def _length_unit(means: list[dict[str, Any]]) -> str:
    """The unit of length of the sweep's models (their family's), "length" if they differ."""
    from openactive.registry import family, models

    names = {str(r["model"]) for r in means if r.get("model")} & set(models())
    units = {family(m).length_unit for m in names}
    return units.pop() if len(units) == 1 else "length"


def mark_interrupted(directory: Path) -> bool:
    """After a sweep's Ctrl-C: a run whose metadata still says "running" but whose lock is
    free (its worker is gone) is marked "interrupted", as a run interrupted by itself is;
    True if it was. A run still locked (a worker finishing its checkpoint) is left alone."""
    run = RunDirectory(directory)
    try:
        meta = run.metadata()
    except SimulationError:
        return False
    if meta.get("status") != "running":
        return False
    try:
        run.lock()
    except SimulationError:
        return False
    try:
        run.write_metadata({**meta, "status": "interrupted"})
    finally:
        run.unlock()
    return True


def finished_row(directory: str | Path, scene: dict[str, Any]) -> dict[str, Any] | None:
    """The stored row of a finished run of ``scene`` in ``directory``, or None."""
    try:
        stored = json.loads((Path(directory) / ROW_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(stored, dict) or stored.get("scene") != scene:
        return None
    return stored.get("row")


def _duration(seconds: float) -> str:
    """``seconds`` as s, min or h."""
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / 3600:.3g} h"


def _wait_until_unlocked(directory: Path, timeout: float) -> None:
    """Wait up to ``timeout`` [s] for another process's lock on the run directory to go (the
    workers of a sweep killed a moment ago may still be exiting); past it, the directory is
    reported as in use."""
    if not directory.is_dir():
        return
    probe = RunDirectory(directory)
    probe.lock(wait=timeout)
    probe.unlock()


def _threads_here(threads_by_host: Mapping[str, int] | None) -> int | None:
    if not threads_by_host:
        return None
    try:
        from distributed import get_worker

        host = urlparse(get_worker().address).hostname
    except (ImportError, ValueError):
        return None
    return threads_by_host.get(host)


def _worker_slots(dask_worker) -> tuple[str, int, int]:
    """(host, task slots, cores) of one worker (run on each worker by ``Client.run``)."""
    return urlparse(dask_worker.address).hostname, int(dask_worker.state.nthreads), \
        _threads.available()


def threads_per_host(client) -> dict[str, int]:
    """Threads per run on each host of a cluster: its cores // its workers' task slots."""
    slots: dict[str, int] = {}
    cores: dict[str, int] = {}
    for host, n, c in client.run(_worker_slots).values():
        slots[host] = slots.get(host, 0) + n
        cores[host] = max(cores.get(host, 1), c)
    return {h: max(1, cores[h] // slots[h]) for h in slots}


# ------------------------------------------------------------------------------- the sweep
@dataclass
class SweepResult:
    """What a sweep wrote.

    Attributes:
        rows: one per point (the rows of ``results.csv``), in the points' order.
        means: means and standard errors over seeds (``means.csv``).
        failed: the rows of the failed points (``failed.json``).
        skipped: names of the points finished before this sweep started.
        directory: the sweep directory. figures: the PNGs written.
    """

    rows: list[dict[str, Any]]
    means: list[dict[str, Any]]
    failed: list[dict[str, Any]]
    skipped: list[str]
    directory: Path
    figures: list[Path]

    @property
    def ok(self) -> bool:
        """True if no point failed."""
        return not self.failed


class Sweep:
    """A grid of runs on Dask (see :mod:`openactive.sweep` and ``openactive sweep``).

    Args:
        spec: a sweep file path, its parsed tables (a dict), or a :class:`SweepSpec`.
        output: the sweep directory: one run directory per point, ``results.csv``,
            ``means.csv``, ``failed.json`` and the figures.
        workers: worker processes of the LocalCluster (default: one per core); not with
            ``scheduler``.
        scheduler: the address of an existing Dask scheduler (``tcp://host:8786``) or a
            ``distributed.Client``; the run directories must be on a path its workers share.
        progress: draw the progress line. stream: where (default stderr).

    Example:
        >>> import openactive
        >>> sweep = openactive.Sweep({"scene": {"model": "pabp", "n_x": 8, "n_y": 8,
        ...                                     "steps": 100},
        ...                           "grid": {"f": [0.02, 0.05], "seed": [1, 2]}}, "runs")
        >>> [p.name for p in sweep.points]
        ['f=0.02_seed=1', 'f=0.02_seed=2', 'f=0.05_seed=1', 'f=0.05_seed=2']
    """

    def __init__(self, spec: str | Path | Mapping[str, Any] | SweepSpec, output: str | Path, *,
                 workers: int | None = None, scheduler: Any = None, progress: bool = True,
                 stream: TextIO | None = None) -> None:
        if isinstance(spec, SweepSpec):
            self.spec = spec
        elif isinstance(spec, Mapping):
            self.spec = SweepSpec.from_dict(spec)
        else:
            self.spec = SweepSpec.load(spec)
        if workers is not None:
            most = MAX_WORKERS_PER_CORE * _threads.available()
            if isinstance(workers, bool) or not isinstance(workers, int) or \
                    not 1 <= workers <= most:
                raise ValueError(f"workers = {workers!r} is out of range; allowed: 1 <= workers "
                                 f"<= {most} ({MAX_WORKERS_PER_CORE} per core of this "
                                 "machine; a larger cluster is given by scheduler=ADDRESS)")
            if scheduler is not None:
                raise ValueError("give workers (for a LocalCluster) or scheduler (an existing "
                                 "cluster), not both")
        self.output = Path(output)
        if scheduler is not None and not hasattr(scheduler, "submit"):
            _check_address(scheduler)
        self.workers = workers
        self.scheduler = scheduler
        self.progress = progress
        self.stream = stream if stream is not None else sys.stderr
        self.points: list[Point] = self.spec.points()

    def __repr__(self) -> str:
        return (f"Sweep({str(self.spec.source or '<dict>')!r}, {str(self.output)!r}, "
                f"workers={self.workers!r}, scheduler={self.scheduler!r})")

    # ---------------------------------------------------------------------------- dry run
    def dry_run(self) -> str:
        """The points, their state and estimated cost, as a text table (nothing runs): each
        point's wall time on one core with a warm Numba cache (stepping, engine build,
        analysis and figures, :mod:`openactive.sweep.estimate`), the sweep's on its workers
        with the cluster's start and the closing tables, and what a cold cache adds."""
        workers = self.workers or _threads.available()
        what, figures = self.spec.what, self.spec.figures
        lines = [f"{len(self.points)} points -> {self.output}/"]
        width = max([len(p.name) for p in self.points] + [5])
        lines.append(f"{'point':<{width}}  {'model':<7} {'N':>7} {'steps':>9} "
                     f"{'steps x N':>11} {'est. [s]':>9}  state")
        total_cost = 0.0
        todo = []
        states = self.states()
        for p in self.points:
            state = states[p.name]
            if p.scene is None:
                lines.append(f"{p.name:<{width}}  {'-':<7} {'-':>7} {'-':>9} {'-':>11} "
                             f"{'-':>9}  invalid: {p.error}")
                continue
            seconds = estimate.point_seconds(p, what, figures)
            if state != "finished":
                total_cost += p.cost
                todo.append(p)
            lines.append(f"{p.name:<{width}}  {p.model:<7} {p.n:>7} {p.steps:>9} "
                         f"{p.cost:>11.3g} {seconds:>9.3g}  {state}")
        if todo:
            wall = estimate.sweep_seconds(todo, min(workers, len(todo)), what, figures)
            cold = estimate.compile_seconds(sorted({p.model for p in todo}))
            stepping = sum(p.estimated_seconds() for p in todo)
            lines.append(f"to run: {len(todo)} points, {total_cost:.3g} particle-steps; ~"
                         f"{_duration(wall)} on {min(workers, len(todo))} workers ("
                         f"{_duration(stepping)} of it stepping, on one core), plus ~"
                         f"{cold:.0f} s per worker if this machine's Numba cache is cold (the "
                         "first run after installing)")
        else:
            lines.append("to run: nothing (every point is finished)")
        return "\n".join(lines)

    def states(self) -> dict[str, str]:
        """Each point's state in ``output`` (nothing runs): ``"finished"`` (skipped by
        :meth:`run`), ``"resume"`` (a checkpoint to resume from), ``"new"``, or ``"invalid"``
        (its scene failed validation)."""
        out = {}
        found = self._renamed()
        for p in self.points:
            d = found.get(p.name, self.output / p.name)
            if p.scene is None:
                out[p.name] = "invalid"
            elif finished_row(d, p.scene) is not None:
                out[p.name] = "finished"
            else:
                out[p.name] = "resume" if RunDirectory(d).has_checkpoint else "new"
        return out

    # ---------------------------------------------------------------------------- run
    def run(self) -> SweepResult:
        """Run every unfinished point, then write the tables and figures.

        Returns:
            The :class:`SweepResult`; ``.ok`` is False if a point failed.
        """
        rows: dict[str, dict[str, Any]] = {}
        todo: list[Point] = []
        skipped: list[str] = []
        self._adopt_renamed()
        for p in self.points:
            base = self._row(p)
            if p.scene is None:
                rows[p.name] = {**base, "status": "failed", "message": p.error}
                continue
            stored = finished_row(self.output / p.name, p.scene)
            if stored is not None:
                rows[p.name] = {**stored, "name": p.name, "directory": base["directory"]}
                skipped.append(p.name)
            else:
                todo.append(p)
        bar = Progress(total=len(self.points), cost=sum(p.cost for p in todo),
                       stream=self.stream, enabled=self.progress)
        n_failed = sum(r["status"] != "completed" for r in rows.values())
        resumed = sum(RunDirectory(self.output / p.name).has_checkpoint for p in todo)
        bar.update(done=len(rows), skipped=len(skipped), failed=n_failed, resumed=resumed)
        if todo:
            for name, row in self._compute(todo, bar, len(rows), n_failed):
                rows[name] = row
        bar.close()
        self.output.mkdir(parents=True, exist_ok=True)
        return self._write([rows[p.name] for p in self.points], skipped)

    def _renamed(self) -> dict[str, Path]:
        """Point name -> an existing directory of ``output`` named otherwise for the same
        values (an older version's names, or widths before the grid changed), for the points
        whose own directory does not exist."""
        if not self.output.is_dir():
            return {}
        missing = {p.name: p for p in self.points if not (self.output / p.name).exists()}
        if not missing:
            return {}
        keys = self.spec.keys
        out: dict[str, Path] = {}
        names = {p.name for p in self.points}
        for d in sorted(self.output.iterdir()):
            if d.name in names or not d.is_dir():
                continue
            texts = parse_point_name(d.name, keys)
            if texts is None:
                continue
            for name, p in missing.items():
                if name not in out and all(same_value(texts[k], p.params[k]) for k in keys):
                    out[name] = d
                    break
        return out

    def _adopt_renamed(self) -> None:
        """Rename the directories :meth:`_renamed` finds to their points' names, each under
        its lock (a directory another process is writing is reported as in use)."""
        for name, old in self._renamed().items():
            directory = RunDirectory(old)
            directory.lock(wait=LOCK_WAIT_S)
            try:
                os.rename(old, self.output / name)
            finally:
                directory.unlock()

    def _row(self, p: Point) -> dict[str, Any]:
        f_convention = (p.scene or {}).get("force_prefactor", 1.0)  # applied f = this x f
        return {"name": p.name, **p.params, "model": p.model, "N": p.n or None,
                "steps": p.steps or None, "force_prefactor": f_convention,
                "directory": str(self.output / p.name)}

    def _client(self):
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            if isinstance(self.scheduler, Client):
                return self.scheduler, None, False
            try:
                return Client(self.scheduler, timeout=CONNECT_TIMEOUT_S), None, True
            except (OSError, TimeoutError) as exc:
                raise ValueError(f"cannot reach the Dask scheduler at {self.scheduler!r} "
                                 f"within {CONNECT_TIMEOUT_S:g} s ({exc}); start it, or check "
                                 "the address") from None
        import logging

        cluster = LocalCluster(n_workers=self.workers or _threads.available(),
                               threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
        return Client(cluster), cluster, True

    def _compute(self, todo: list[Point], bar: Progress, done: int, failed: int):
        client, cluster, own = self._client()
        self.output.mkdir(parents=True, exist_ok=True)  # once there is a cluster to run on
        try:
            hosts = threads_per_host(client)
            futures = {}
            cost = {}
            tag = uuid.uuid4().hex[:8]
            for p in todo:
                fut = client.submit(run_point, str(self.output / p.name), p.scene, self._row(p),
                                    hosts, self.spec.what, self.spec.figures, priority=p.cost,
                                    key=f"openactive-sweep-{tag}-{p.name}", pure=False)
                futures[fut] = p.name
                cost[fut] = p.cost
            pending = set(futures)
            cost_done = 0.0
            last_poll = 0.0
            running = 0
            while pending:
                finished = [f for f in pending if f.done()]
                for fut in finished:
                    pending.discard(fut)
                    name = futures[fut]
                    try:
                        row = fut.result()
                    except Exception as exc:  # noqa: BLE001 - a lost worker, a killed task
                        p = next(p for p in todo if p.name == name)
                        row = {**self._row(p), "status": "failed",
                               "message": f"{type(exc).__name__}: {exc}"}
                    done += 1
                    failed += row.get("status") != "completed"
                    cost_done += cost[fut]
                    yield name, row
                now = time.monotonic()
                if now - last_poll > 1.0 or finished:
                    keys = {f.key for f in pending}
                    try:  # a worker holds more tasks than it has threads: count those
                        slots = client.nthreads()
                        running = sum(min(len(keys.intersection(v)), slots.get(w, 1))
                                      for w, v in client.processing().items())
                    except Exception:  # noqa: BLE001 - the display only
                        running = min(len(pending), running)
                    last_poll = now
                bar.update(done=done, running=running, failed=failed, cost_done=cost_done)
                if pending:
                    time.sleep(0.2)
        except KeyboardInterrupt:
            interrupted = True
            raise
        else:
            interrupted = False
        finally:
            if own:
                client.close()
            if cluster is not None:
                cluster.close()
            if interrupted:
                for p in todo:
                    mark_interrupted(self.output / p.name)

    def _write(self, rows: list[dict[str, Any]], skipped: list[str]) -> SweepResult:
        from openactive.figures.sweep import plot_order_vs_f, plot_u2_vs_n

        keys = self.spec.keys
        _results.write_results(self.output / "results.csv", rows, keys)
        means = _results.seed_means(rows, keys)
        _results.write_means(self.output / "means.csv", means, keys)
        _results.write_failed(self.output / "failed.json", rows, keys)
        figures = []
        scalars = set(_results.scalars_present(rows))
        if "f" in keys and {"Psi_6", "Psi_q0"} <= scalars:
            curves = _results.series(means, keys, "f", ("Psi_6", "Psi_q0"))
            figures.append(plot_order_vs_f(curves, self.output / "order_vs_f.png",
                                           title=_sweep_title(means, with_n=True)))
        n_values = {r.get("N") for r in means if r.get("N")}
        if len(n_values) > 1 and "u2" in scalars:
            curves = _results.series(means, keys, "N", ("u2",))
            figures.append(plot_u2_vs_n(curves, self.output / "u2_vs_N.png",
                                        title=_sweep_title(means, with_n=False),
                                        length=_length_unit(means)))
        failed = [r for r in rows if r.get("status") != "completed"]
        return SweepResult(rows=rows, means=means, failed=failed, skipped=skipped,
                           directory=self.output, figures=figures)
