"""Simulation: a scene's engine, its writers, the run loop, checkpoints and resume.

The loop follows HOOMD's order (step, then the writers that are due) and OpenMM's reporter
protocol: each writer has a trigger, and the simulation builds one :class:`~openactive.Frame`
for every step at which some writer is due. Every chunk of steps ends with a blow-up check; a
blow-up raises :class:`~openactive.SimulationError` and leaves the last good checkpoint in
place. Ctrl-C (SIGINT) is deferred to the end of the current chunk, where a checkpoint is
written, so ``openactive resume DIR`` carries on and gives the same result as an uninterrupted
run with the same seed. The simulation never asks which model it runs: everything goes through
the engine contract of :mod:`openactive.engine`.
"""

from __future__ import annotations

import contextlib
import datetime
import platform
import signal
import sys
import threading
import time
import weakref
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from openactive import run_directory as layout
from openactive import threads, toml
from openactive._version import __version__
from openactive.atomic import atomic_save_npz
from openactive.crystal import mean_distance
from openactive.engine import Engine, engine_class, engine_key
from openactive.errors import SceneError, SimulationError
from openactive.frame import Frame
from openactive.ramp import Schedule
from openactive.run_directory import RunDirectory
from openactive.scene import Scene
from openactive.trigger import Periodic
from openactive.writers.checkpoint import read_checkpoint, read_ledger, write_checkpoint
from openactive.writers.writer import Writer

#: Longest chunk of steps between two looks at Ctrl-C and the blow-up check.
MAX_CHUNK = 1000


#: A start-up step longer than this says what it is doing (Numba compiling) [s].
SLOW_START_S = 2.0


@contextlib.contextmanager
def notice_if_slow(enabled: bool, what: str, after_s: float = SLOW_START_S) -> Iterator[None]:
    """Say on stderr what is happening when the enclosed work takes longer than ``after_s``
    (Numba compiles a model's kernels on its first run on a machine), then how long it took;
    silent when it is quick or ``enabled`` is false."""
    if not enabled:
        yield
        return
    t0 = time.perf_counter()
    said = threading.Event()

    def say() -> None:
        said.set()
        print(f"openactive: {what} ...", file=sys.stderr, flush=True)

    timer = threading.Timer(after_s, say)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        if said.is_set():
            print(f"openactive: ... ready after {time.perf_counter() - t0:.1f} s",
                  file=sys.stderr, flush=True)


@contextlib.contextmanager
def whole_against_ctrl_c() -> Iterator[None]:
    """Hold SIGINT back while the enclosed write runs, then deliver it to the handler that was
    in force (the run loop's deferral, or Python's KeyboardInterrupt): a Ctrl-C never cuts a
    checkpoint or a segment in half, nor turns into the error of a half-closed file. Only in
    the main thread; elsewhere signals stay as they are."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[tuple[int, Any]] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: got.append((signum, frame)))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if got and callable(previous):
            previous(*got[0])
        elif got and previous == signal.SIG_DFL:
            raise KeyboardInterrupt


def make_engine(scene: Scene) -> Engine:
    """The engine of ``scene``'s model and route (the registry of :mod:`openactive.engine`,
    resolved once here)."""
    cls = engine_class(*engine_key(scene))
    try:
        return cls.from_scene(scene)
    except ValueError as exc:
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"scene rejected by the {scene.model} engine: {exc}") from exc


def check_time_step(scene: Scene) -> None:
    """Refuse a dt at or above the linear stability bound of the explicit integrators,
    2 zeta / lambda_max of the Hessian at the initial lattice or tiling
    (:func:`openactive.stability.max_stable_dt`), unless ``allow_unstable_dt = true``."""
    if scene.allow_unstable_dt:
        return
    from openactive.registry import family
    from openactive.stability import scene_max_stable_dt

    dt_max = scene_max_stable_dt(scene)
    if scene.dt >= dt_max:
        fam = family(scene.model)
        raise SceneError(
            f"scene key 'dt' = {scene.dt} is at or above the linear stability bound dt_max = "
            f"{dt_max:.4g} of the explicit integrators (2 zeta / lambda_max of the Hessian at "
            f"the initial {fam.initial_state}): {fam.instability()}"
            + f". Use dt <= {0.5 * dt_max:.3g} (docs/stability.md gives the error at each dt), "
            "or set allow_unstable_dt = true to run it anyway")


class Simulation:
    """Run a :class:`~openactive.Scene`.

    A run directory is locked (an exclusive ``flock``) for the Simulation's whole life: from
    the moment it is opened until :meth:`close`, the end of a ``with`` block, the object's
    collection or the process's exit, so a second writer (``openactive resume`` of the same
    directory, another Simulation) is refused between :meth:`run` calls too.

    Args:
        scene: a Scene, or keyword arguments for one.
        output: a run directory to write (None: run in memory only). An existing directory
            that already holds a run is an error; use :meth:`resume` to continue it.
        progress: show a progress bar (simulated time, steps/s, ETA) during :meth:`run`.

    Attributes:
        writers: the writers fired by their triggers after each step (frames, DCD, GSD for a
            run directory, as the scene's ``formats`` say); append your own.

    Example:
        >>> import openactive
        >>> sim = openactive.Simulation(openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1))
        >>> sim.run(10)
        >>> sim.state().positions.shape
        (64, 2)
    """

    def __init__(self, scene: Scene | None = None, output: str | Path | None = None,
                 progress: bool = False, **params: Any) -> None:
        if scene is None:
            scene = Scene(**params)
        elif params:
            raise TypeError("give a Scene or keyword arguments, not both")
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be an openactive.Scene, got {type(scene).__name__}")
        self.scene = scene
        self.progress = progress
        check_time_step(scene)
        self.threads = threads.configure(scene.threads)
        with notice_if_slow(progress, f"building the {scene.model} engine (Numba compiles its "
                            "kernels on the first run on this machine, then loads them from "
                            "its cache)"):
            self.engine = make_engine(scene)
        self._schedule = Schedule.of(scene)  # f and tau ramps (None: constant)
        self._applied: dict[str, float] | None = None
        self._follow_ramp()
        self._warm = False  # the step kernels have run once in this process
        self.directory: RunDirectory | None = None
        self.writers: list[Writer] = []
        self._segments = 0
        self._ledger: list[dict] = []  # the records of the segments written (checkpointed)
        self._wall = 0.0
        self._steps_run = 0
        self._last_frame_step = -1
        self._interrupted = False
        self._failed: str | None = None
        if output is not None:
            self._check_run_length()
            self._open(RunDirectory(output), fresh=True)

    # ------------------------------------------------------------------------ state access
    def state(self) -> Frame:
        """The current :class:`~openactive.frame.Frame` (positions unwrapped, float64)."""
        return self.engine.state()

    def set_positions(self, positions: np.ndarray) -> None:
        """Set ``(N, 2)`` positions [length] (disks and lattice sites)."""
        self.engine.set_state(positions=positions)

    def set_angles(self, angles: np.ndarray) -> None:
        """Set ``(N,)`` orientations [rad] (disk models)."""
        self.engine.set_state(angles=angles)

    def set_vertices(self, vertices: np.ndarray) -> None:
        """Set ``(V, 2)`` vertex positions [length] (vertex models)."""
        self.engine.set_state(vertices=vertices)

    def forces(self) -> dict[str, np.ndarray]:
        """``{"interaction": -dU/dr, "active": lambda}`` at the current state [energy/length]."""
        return self.engine.forces()

    def interaction_forces(self) -> np.ndarray:
        """-dU/dr at the current state [energy/length]: ``(N, 2)`` disks, ``(V, 2)`` vertices."""
        return self.engine.forces()["interaction"]

    def active_forces(self) -> np.ndarray:
        """The active forces lambda at the current state [energy/length]."""
        return self.engine.forces()["active"]

    def energy(self) -> float:
        """Potential energy U [energy]."""
        return float(self.engine.energy())

    # ------------------------------------------------------------------------ running
    def run(self, steps: int | None = None) -> None:
        """Advance ``steps`` steps (default: what is left of the scene's run length).

        Frames and checkpoints are written when an output directory is attached.
        """
        if steps is None:
            steps = max(self.scene.total_steps - self.engine.step_count, 0)
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
            raise ValueError(f"steps must be an integer >= 0, got {steps!r}")
        if self._failed is not None:
            where = (f"Simulation.resume({str(self.directory.path)!r})"
                     if self.directory is not None else "a new Simulation")
            raise SimulationError(f"this Simulation stopped: {self._failed}; continue from "
                                  f"the last good checkpoint with {where}")
        end = self.engine.step_count + int(steps)
        if self.directory is not None:
            self.directory.lock()  # before the try: a refused lock writes nothing
        bar = self._progress_bar(int(steps))
        t0 = time.perf_counter()
        status = "completed"
        try:
            last = self._check(None).positions
            with self._deferred_interrupt():
                while self.engine.step_count < end:
                    now = self.engine.step_count
                    stop = min(end, self._next_stop(now))
                    self._follow_ramp()
                    with notice_if_slow(self.progress and not self._warm, "compiling the step "
                                        "kernels (first run on this machine only)"):
                        self.engine.run(stop - now)
                    self._warm = True
                    self._follow_ramp()  # the values in force from this step on, as logged
                    self._steps_run += stop - now
                    frame = self._check(last, stop - now)
                    last = frame.positions
                    self._after_chunk(frame)
                    if bar is not None:
                        bar.update(stop - now)
                        bar.set_postfix_str(f"t={self.engine.time:.6g}", refresh=False)
                    if self._interrupted:
                        raise KeyboardInterrupt
        except KeyboardInterrupt:
            status = "interrupted"
            if self.directory is not None:
                self._save_checkpoint(status)
            raise
        except SimulationError as exc:
            status = f"failed: {exc}"
            self._failed = str(exc)
            raise
        except OSError as exc:
            status = f"failed: {exc}"
            raise SimulationError(f"cannot write the run directory: {exc}") from None
        finally:
            self._wall += time.perf_counter() - t0
            if bar is not None:
                bar.close()
            if self.directory is not None:  # the lock stays held until close() ...
                try:
                    if status == "completed":
                        if self.engine.step_count < self.scene.total_steps:
                            status = "stopped"  # this run() call ended, the run has not
                        self._save_checkpoint(status)
                    else:
                        with contextlib.suppress(OSError):
                            self._write_metadata(status)
                finally:
                    if self._failed is not None:  # ... unless the run failed: it is over
                        self.directory.unlock()

    def _next_stop(self, now: int) -> int:
        """The next step at which a writer or the checkpoint is due (chunks end there)."""
        stops = [now + MAX_CHUNK, Periodic(self.scene.output_every).next_after(now)]
        for w in self.writers:
            nxt = w.trigger.next_after(now)
            if nxt is not None:
                stops.append(nxt)
        if self.directory is not None:
            stops.append(Periodic(self.scene.checkpoint_every).next_after(now))
        if self._schedule is not None:
            change = self._schedule.next_change(now)
            if change is not None:
                stops.append(change)
        return min(stops)

    def _follow_ramp(self) -> None:
        """Give the engine the ramps' values for its current step (:mod:`openactive.ramp`);
        a function of the step alone, so chunks and resumes do not change a trajectory."""
        if self._schedule is None:
            return
        values = self._schedule.values(self.engine.step_count)
        if values != self._applied:
            self.engine.set_activity(**values)
            self._applied = values

    @contextlib.contextmanager
    def _deferred_interrupt(self) -> Iterator[None]:
        """SIGINT sets a flag that the loop reads at the end of each chunk (a second Ctrl-C
        interrupts at once). Only in the main thread; elsewhere signals stay as they are."""
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        self._interrupted = False

        def handler(signum: int, frame: Any) -> None:
            self._interrupted = True
            signal.signal(signal.SIGINT, previous)

        previous = signal.signal(signal.SIGINT, handler)
        try:
            yield
        finally:
            signal.signal(signal.SIGINT, previous)

    def _check(self, previous: np.ndarray | None, steps: int = 0) -> Frame:
        """Blow-up check after a chunk of ``steps`` steps: a non-finite position, or a runaway
        particle (cell) — one that moved more than half a box and more than half the mean
        spacing per step on average, which no stable overdamped step does; then the engine's
        own checks (e.g. a valid vertex mesh). Returns the current frame (which the writers
        due at this step then receive)."""
        e = self.engine
        frame = e.state()
        pos = frame.positions
        finite = np.all(np.isfinite(pos), axis=1)
        if not finite.all():
            raise SimulationError(
                f"blow-up at step {e.step_count}: particle {int(np.argmin(finite))} has a "
                f"non-finite position; lower dt (now {self.scene.dt}) or f (now {self.scene.f})")
        if previous is not None:
            jump = np.sqrt(((pos - previous) ** 2).sum(axis=1))
            spacing = mean_distance(e.box, pos.shape[0])
            limit = max(0.5 * min(e.box), 0.5 * spacing * steps)
            if jump.max() > limit:
                raise SimulationError(
                    f"blow-up at step {e.step_count}: particle {int(np.argmax(jump))} moved "
                    f"{jump.max():.3g} in {steps} steps, more than half the box and more than "
                    f"half the mean spacing per step ({limit:.3g}); lower dt (now "
                    f"{self.scene.dt}) or f (now {self.scene.f})")
        e.check()
        return frame

    def _after_chunk(self, frame: Frame) -> None:
        self._fire_writers(frame)
        if (self.directory is not None
                and self.engine.step_count % self.scene.checkpoint_every == 0):
            self._save_checkpoint("running")

    def _fire_writers(self, frame: Frame | None = None) -> None:
        """Give the writers due at this step its frame (``frame``, or a new one)."""
        step = self.engine.step_count
        if step == self._last_frame_step:
            return
        due = [w for w in self.writers if w.trigger(step)]
        if due:
            frame = self.engine.state() if frame is None else frame
            for w in due:
                w.write(frame)
            self._last_frame_step = step

    def _progress_bar(self, total: int) -> Any:
        if not self.progress or total == 0:
            return None
        from tqdm import tqdm

        return tqdm(total=total, unit="step", unit_scale=True, dynamic_ncols=True,
                    desc=f"{self.scene.model} N={self.scene.n}", mininterval=0.5)

    def close(self) -> None:
        """Flush and close the writers and release the run directory's lock."""
        for w in self.writers:
            w.close()
        if self.directory is not None:
            self.directory.unlock()

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------------ checkpoints
    def checkpoint(self, path: str | Path) -> None:
        """Write an exact checkpoint (scene + engine state with its RNG state) to ``path``."""
        write_checkpoint(Path(path), self.scene.to_dict(), self.engine.checkpoint(),
                         self._segments)

    @classmethod
    def resume(cls, path: str | Path, progress: bool = False, *, steps: int | None = None,
               duration: float | None = None) -> Simulation:
        """Continue from a checkpoint file, or from a run directory (outputs re-attached).

        Trajectory segments written after the directory's last checkpoint are discarded, so the
        continued run reproduces the uninterrupted one exactly. Every file the checkpoint
        vouches for is checked first (present, readable, its own bytes); a bad one is named.

        Args:
            path: the run directory (or a bare checkpoint file).
            progress: show a progress bar.
            steps, duration: a new run length (the scene keys of that name, so a total, not an
                addition; at least the steps already run): extends a finished or interrupted
                run, bit for bit as if the scene had asked for it at the start (the random
                streams do not depend on the run length). ``scene.toml`` and the next
                checkpoint then record it.
        """
        p = Path(path)
        if not p.exists():
            raise SimulationError(f"{str(p)!r} does not exist: give a run directory or a "
                                  "checkpoint file")
        directory = RunDirectory(p) if p.is_dir() else None
        if directory is not None:
            directory.open_existing()
        checkpoint = directory.file(layout.CHECKPOINT) if directory is not None else p
        try:
            scene_toml, state, segments = read_checkpoint(checkpoint)
            try:
                scene = Scene.from_dict(toml.loads(scene_toml))
            except (SceneError, toml.TOMLDecodeError) as exc:
                raise SimulationError(f"checkpoint {str(checkpoint)!r} holds a bad scene: "
                                      f"{exc}") from exc
            ledger = read_ledger(checkpoint)
            if directory is not None:
                _match_directory(directory, scene, checkpoint)
            longer = _run_length(scene, steps, duration)
            sim = cls(longer, progress=progress)
            sim.engine.restore(state)
            sim._applied = None
            sim._follow_ramp()
            if longer is not scene and longer.total_steps < sim.engine.step_count:
                what = "steps" if steps is not None else "duration"
                raise SimulationError(
                    f"{what} = {steps if steps is not None else duration} is "
                    f"{longer.total_steps} steps, fewer than the {sim.engine.step_count} "
                    f"already run; allowed: {what} >= "
                    f"{sim.engine.step_count if steps is not None else sim.engine.time}")
            sim._segments = segments
            sim._ledger = [e for e in ledger or [] if e["segment"] < segments]
            if directory is not None:
                directory.vouch(ledger, sim.engine.step_count)
                if "npz" in scene.formats:
                    directory.validate_segments(segments, scene.n, scene.output_every)
                sim._rebuild_derived(directory)
                sim._open(directory, fresh=False)
                if longer is not scene:  # the new length: in the checkpoint, then scene.toml
                    sim._save_checkpoint("running")
                    sim._write_derived(directory, (layout.SCENE,))
        except BaseException:
            if directory is not None:
                directory.unlock()
            raise
        return sim

    @classmethod
    def open(cls, directory: str | Path, scene: Scene, progress: bool = False) -> Simulation:
        """Run-or-resume: the Simulation of ``scene`` writing into ``directory``, resumed from
        its checkpoint where it has one (a finished run then has no steps left), started
        fresh where it has none (or only a start killed before its first checkpoint).

        A directory whose checkpoint holds another scene is an error naming the keys that
        differ (``threads`` and ``sort_every`` may differ: they change the speed, not the
        result); the directory
        is left as it is.
        """
        d = RunDirectory(directory)
        if d.has_checkpoint:
            _same_scene(d, scene)
            return cls.resume(d.path, progress=progress)
        return cls(scene, output=d.path, progress=progress)

    def _save_checkpoint(self, status: str) -> None:
        with whole_against_ctrl_c():
            self._commit_checkpoint(status)

    def _commit_checkpoint(self, status: str) -> None:
        assert self.directory is not None
        step = self.engine.step_count
        if step != self._last_frame_step and any(w.trigger(step) for w in self.writers):
            self._fire_writers()
        flushed = [w.flush(self._segments) for w in self.writers]
        if any(flushed):
            self._segments += 1
        for w in self.writers:  # what each segment writer just committed, to vouch for it
            self._ledger += getattr(w, "take_ledger", list)()
        write_checkpoint(self.directory.file(layout.CHECKPOINT), self.scene.to_dict(),
                         self.engine.checkpoint(), self._segments, self._ledger)
        self._write_metadata(status)

    # ------------------------------------------------------------------------ directory
    def _check_run_length(self) -> None:
        total, every = self.scene.total_steps, self.scene.output_every
        if every > total:
            raise SceneError(f"scene key 'output_every' = {every} exceeds the run length "
                             f"({total} steps): the run would write only its initial frame; "
                             f"lower output_every or lengthen the run")

    def _write_derived(self, directory: RunDirectory, names: tuple[str, ...]) -> None:
        """Write the files that follow from the scene and the engine alone (``scene.toml``,
        ``reference.npz``): at the start, and on resume where one is missing."""
        with whole_against_ctrl_c():
            self._write_derived_files(directory, names)

    def _write_derived_files(self, directory: RunDirectory, names: tuple[str, ...]) -> None:
        if layout.SCENE in names:
            self.scene.save(directory.file(layout.SCENE), resolved=True)
        if layout.REFERENCE in names:
            atomic_save_npz(directory.file(layout.REFERENCE), r0=self.engine.reference(),
                            box=np.asarray(self.engine.box, dtype=np.float64),
                            n_x=np.int64(self.scene.n_x), n_y=np.int64(self.scene.n_y))

    def _rebuild_derived(self, directory: RunDirectory) -> None:
        """On resume: rebuild exactly what can be (the scene, the reference sites, from the
        checkpoint's scene and the restored engine); the topology is rewritten by the DCD
        writer where it is missing, the GSD commit record by the GSD writer from the
        checkpoint's ledger."""
        missing = tuple(n for n in (layout.SCENE, layout.REFERENCE)
                        if not directory.file(n).is_file())
        if missing:
            self._write_derived(directory, missing)

    def _open(self, directory: RunDirectory, fresh: bool) -> None:
        if fresh:
            directory.create()
            try:
                self._write_derived(directory, (layout.SCENE, layout.REFERENCE))
            except OSError as exc:
                directory.unlock()
                raise SimulationError(f"cannot write the run directory {str(directory.path)!r}:"
                                      f" {exc.strerror or exc}") from None
        else:
            directory.truncate(self._segments)
        self.directory = directory
        # the lock is the Simulation's: released by close(), or when the object is collected
        weakref.finalize(self, directory.unlock)
        self.writers = self._default_writers(directory) + self.writers
        for w in self.writers:
            if not fresh and hasattr(w, "rebuild_record"):
                w.rebuild_record(self._ledger)  # a lost trajectory.gsd.json, from the ledger
            w.truncate(self._segments)
        self._last_frame_step = self.engine.step_count if not fresh else -1
        if fresh:
            try:
                self._fire_writers()  # write_at_start
                self._save_checkpoint("running")
            except OSError as exc:
                directory.unlock()
                raise SimulationError(f"cannot write the run directory {str(directory.path)!r}:"
                                      f" {exc.strerror or exc}") from None

    def _default_writers(self, directory: RunDirectory) -> list[Writer]:
        """The writers of the scene's ``formats``."""
        from openactive.writers.dcd import DCDWriter
        from openactive.writers.frames import FrameWriter

        trigger = Periodic(self.scene.output_every)
        out: list[Writer] = []
        formats = self.scene.formats
        if "npz" in formats:
            out.append(FrameWriter(directory, trigger))
        if "dcd" in formats:
            out.append(DCDWriter(directory, trigger, self.engine.reference(), self.engine.box))
        log = None
        if self.scene.log_every is not None:
            from openactive.state_log import StateLog

            log = StateLog(directory, Periodic(self.scene.log_every), self.engine,
                           self.scene.n_x)
            out.append(log)
        if "gsd" in formats:
            gsd = _gsd_writer(directory, trigger, self, log)
            if gsd is not None:
                out.append(gsd)
        return out

    def _write_metadata(self, status: str) -> None:
        assert self.directory is not None
        steps = self.engine.step_count
        meta = {
            "openactive_version": __version__,
            "python": platform.python_version(),
            "model": self.scene.model,
            "n": self.scene.n,
            "seed": self.scene.seed,
            "dt": self.scene.dt,
            "threads": self.threads,
            "omp_wait_policy": dict(threads.wait_policy),
            "formats": list(self.scene.formats),
            "conventions": {**self.scene.conventions(), **self.engine.metadata()},
            "status": status,
            "step_count": steps,
            "total_steps": self.scene.total_steps,
            "segments": self._segments,
            "time": self.engine.time,
            "wall_time_s": self._wall,
            "steps_per_s": self._steps_run / self._wall if self._wall > 0 else None,
            "written": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        }
        with whole_against_ctrl_c():
            self.directory.write_metadata(meta)


def _gsd_writer(directory: RunDirectory, trigger: Periodic, sim: Simulation,
                log: Any = None) -> Writer | None:
    """The GSD writer, when its module is installed (``gsd``); with a state ``log``, each frame
    carries its quantities in ``log/openactive/``."""
    try:
        from openactive.writers.gsd import GSDWriter
    except ImportError:
        return None
    return GSDWriter(directory, trigger, scene=sim.scene.resolved(),
                     reference=sim.engine.reference(),
                     conventions={**sim.scene.conventions(), **sim.engine.metadata()},
                     log=None if log is None else log.measure)


#: The scene keys of the run length, which an extension changes (Simulation.resume(steps=)).
RUN_LENGTH = ("steps", "duration")


def _run_length(scene: Scene, steps: int | None, duration: float | None) -> Scene:
    """``scene`` with a new run length (``steps`` or ``duration``, validated as the scene keys
    are), or ``scene`` itself when neither is given."""
    if steps is not None and duration is not None:
        raise SceneError("give steps or duration for the new run length, not both")
    if steps is None and duration is None:
        return scene
    return scene.replace(steps=steps, duration=duration)


def _differences(directory: RunDirectory, scene: Scene, ignore: tuple[str, ...]
                 ) -> tuple[dict, list[str]] | None:
    """``(the directory's scene, the keys where it differs from scene's)`` outside ``ignore``,
    both resolved; None where the directory has no ``scene.toml`` (rebuilt on resume, and the
    checkpoint's ledger vouches that the segments are its own). An unreadable one is an
    error."""
    path = directory.file(layout.SCENE)
    if not path.is_file():
        return None
    try:
        saved = Scene.from_dict(toml.loads(path.read_text())).resolved()
    except (OSError, toml.TOMLDecodeError, SceneError) as exc:
        raise SimulationError(f"{str(path)!r} cannot be read: {exc}") from None
    want = scene.resolved()
    return saved, sorted(k for k in set(saved) | set(want)
                         if k not in ignore and saved.get(k) != want.get(k))


def _same_scene(directory: RunDirectory, scene: Scene) -> None:
    """Refuse to continue a run of another scene in ``directory`` (``threads`` and
    ``sort_every`` may differ: they change the speed, not the result)."""
    found = _differences(directory, scene, ("threads", "sort_every"))
    if found and found[1]:
        saved, differ = found
        want = scene.resolved()
        raise SimulationError(
            f"{str(directory.path)!r} holds a run of another scene (keys {', '.join(differ)} "
            f"differ: {[saved.get(k) for k in differ]} there, "
            f"{[want.get(k) for k in differ]} here); give another output directory, or move "
            "this one away to start the new scene there")


def _match_directory(directory: RunDirectory, scene: Scene, checkpoint: Path) -> None:
    """The checkpoint's scene must be the directory's (a checkpoint copied from another run
    is refused); the run length may differ, as an extension writes the checkpoint first, then
    scene.toml."""
    found = _differences(directory, scene, RUN_LENGTH)
    if found and found[1]:
        raise SimulationError(f"checkpoint {str(checkpoint)!r} does not belong to this run "
                              f"directory: its scene differs from {layout.SCENE} in "
                              f"{', '.join(found[1])}")
