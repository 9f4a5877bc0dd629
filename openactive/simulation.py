"""Simulation: a scene's engine, its writers, the run loop, checkpoints and resume.

The loop follows HOOMD's order (step, then the writers that are due) and OpenMM's reporter
protocol: frames every ``output_every`` steps, a checkpoint every ``checkpoint_every`` steps.
Every chunk of steps ends with a blow-up check; a blow-up raises
:class:`~openactive.SimulationError` and leaves the last good checkpoint in place. Ctrl-C writes
a checkpoint at the current step, so ``openactive resume DIR`` carries on and gives the same
result as an uninterrupted run with the same seed.
"""

from __future__ import annotations

import datetime
import platform
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from openactive.errors import SceneError, SimulationError
from openactive.frame import Frame
from openactive.scene import LATTICE_MODELS, PARTICLE_MODELS, VERTEX_MODELS, Scene
from openactive.writers._atomic import atomic_save_npz, atomic_write_json
from openactive.writers.checkpoint import read_checkpoint, write_checkpoint
from openactive.writers.trajectory import TrajectoryWriter, write_topology

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

CHECKPOINT_NAME = "checkpoint.npz"


def make_engine(scene: Scene) -> Any:
    """The engine of ``scene.model``: OpenMM disks, Numba vertex tissue or the exact lattice."""
    if scene.model in PARTICLE_MODELS:
        from openactive.particles.engine import ParticleEngine

        return ParticleEngine(scene)
    try:
        if scene.model in VERTEX_MODELS:
            from openactive.vertex.engine import VertexEngine

            return VertexEngine(
                model=scene.model, n_x=scene.n_x, n_y=scene.n_y,
                f=scene.force_prefactor * scene.f, tau=scene.tau_value, dt=scene.dt,
                s0=scene.s0, k=scene.k, A0=scene.A0, zeta=scene.zeta,
                t1_threshold=scene.t1_threshold, t1_length=scene.t1_length,
                D_r=scene.D_r_value, integrator=scene.integrator,
                remove_mean_force=scene.remove_mean_force, seed=scene.seed)
        if scene.model in LATTICE_MODELS:
            from openactive.lattice.engine import LatticeEngine

            return LatticeEngine(
                n_x=scene.n_x, n_y=scene.n_y, noise=scene.noise, sigma=scene.sigma,
                f=scene.force_prefactor * scene.f, tau=scene.tau_value, k=scene.k,
                zeta=scene.zeta, gamma=scene.gamma, T1=scene.T1, T2=scene.T2, dt=scene.dt,
                seed=scene.seed)
    except ValueError as exc:
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"scene rejected by the {scene.model} engine: {exc}") from exc
    raise SceneError(f"scene key 'model' = {scene.model!r} has no engine")  # pragma: no cover


class Simulation:
    """Run a :class:`~openactive.Scene`.

    Args:
        scene: a Scene, or keyword arguments for one.
        output: a run directory to write (None: run in memory only). An existing directory
            that already holds a run is an error; use :meth:`resume` to continue it.
        progress: show a progress bar (simulated time, steps/s, ETA) during :meth:`run`.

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
        self.engine = make_engine(scene)
        self.directory: Path | None = None
        self._writer: TrajectoryWriter | None = None
        self._segments = 0
        self._wall = 0.0
        self._steps_run = 0
        self._last_frame_step = -1
        self._last_positions: np.ndarray | None = None
        if output is not None:
            self._open(Path(output), fresh=True)

    # ------------------------------------------------------------------------ state access
    def state(self) -> Frame:
        """The current :class:`~openactive.frame.Frame` (positions unwrapped, float64)."""
        e = self.engine
        angles = e.angles() if self.scene.model in PARTICLE_MODELS else None
        vertices = e.vertices() if self.scene.model in VERTEX_MODELS else None
        return Frame(positions=e.positions(), angles=angles, vertices=vertices,
                     box=tuple(float(v) for v in e.box), time=e.time, step_count=e.step_count)

    def set_positions(self, positions: np.ndarray) -> None:
        """Set ``(N, 2)`` positions [length] (disk models; use :meth:`set_vertices` for
        tissues)."""
        if not hasattr(self.engine, "set_positions"):
            raise SimulationError(f"model {self.scene.model!r} cannot set positions directly"
                                  + ("; use set_vertices" if self.scene.model in VERTEX_MODELS
                                     else ""))
        self.engine.set_positions(positions)

    def set_angles(self, angles: np.ndarray) -> None:
        """Set ``(N,)`` orientations [rad] (disk models)."""
        if self.scene.model not in PARTICLE_MODELS:
            raise SimulationError(f"model {self.scene.model!r} has no particle angles")
        self.engine.set_angles(angles)

    def set_vertices(self, vertices: np.ndarray) -> None:
        """Set ``(V, 2)`` vertex positions [length] (vertex models)."""
        if not hasattr(self.engine, "set_vertices"):
            raise SimulationError(f"model {self.scene.model!r} has no vertices")
        self.engine.set_vertices(vertices)

    def interaction_forces(self) -> np.ndarray:
        """-dU/dr at the current state [energy/length]: ``(N, 2)`` disks, ``(V, 2)`` vertices."""
        return self.engine.interaction_forces()

    def active_forces(self) -> np.ndarray:
        """The active forces lambda at the current state [energy/length]."""
        return self.engine.active_forces()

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
        end = self.engine.step_count + int(steps)
        every = self.scene.output_every
        bar = self._progress_bar(int(steps))
        self._last_positions = self._check(None)
        t0 = time.perf_counter()
        status = "completed"
        try:
            while self.engine.step_count < end:
                now = self.engine.step_count
                stop = min(end, (now // every + 1) * every)
                self.engine.step(stop - now)
                self._steps_run += stop - now
                self._last_positions = self._check(self._last_positions)
                self._after_chunk()
                if bar is not None:
                    bar.update(stop - now)
                    bar.set_postfix_str(f"t={self.engine.time:.6g}", refresh=False)
        except KeyboardInterrupt:
            status = "interrupted"
            if self.directory is not None:
                self._write_frame_if_due()
                self._save_checkpoint()
            raise
        except SimulationError as exc:
            status = f"failed: {exc}"
            raise
        finally:
            self._wall += time.perf_counter() - t0
            if bar is not None:
                bar.close()
            if self.directory is not None:
                if status == "completed":
                    self._save_checkpoint()
                self._write_metadata(status)

    def _check(self, previous: np.ndarray | None) -> np.ndarray:
        """Blow-up check after each chunk: a NaN, or a particle (cell) that moved more than half
        a box since ``previous``; then the engine's own checks (e.g. a valid vertex mesh).
        Returns the current positions."""
        e = self.engine
        pos = e.positions()
        finite = np.all(np.isfinite(pos), axis=1)
        if not finite.all():
            raise SimulationError(
                f"blow-up at step {e.step_count}: particle {int(np.argmin(finite))} has a "
                f"non-finite position; lower dt (now {self.scene.dt}) or f (now {self.scene.f})")
        if previous is not None:
            jump = np.sqrt(((pos - previous) ** 2).sum(axis=1))
            half = 0.5 * min(e.box)
            if jump.max() > half:
                raise SimulationError(
                    f"blow-up at step {e.step_count}: particle {int(np.argmax(jump))} moved "
                    f"{jump.max():.3g} in one output interval, more than half the box "
                    f"({half:.3g}); lower dt (now {self.scene.dt}) or f (now {self.scene.f})")
        if hasattr(e, "check"):
            e.check()
        return pos

    def _after_chunk(self) -> None:
        if self._writer is None:
            return
        self._write_frame_if_due()
        if self.engine.step_count % self.scene.checkpoint_every == 0:
            self._save_checkpoint()

    def _write_frame_if_due(self) -> None:
        assert self._writer is not None
        step = self.engine.step_count
        if self._writer.due(step) and step != self._last_frame_step:
            self._writer.write(self.state())
            self._last_frame_step = step

    def _progress_bar(self, total: int) -> Any:
        if not self.progress or total == 0:
            return None
        from tqdm import tqdm

        return tqdm(total=total, unit="step", unit_scale=True, dynamic_ncols=True,
                    desc=f"{self.scene.model} N={self.scene.n}", mininterval=0.5)

    # ------------------------------------------------------------------------ checkpoints
    def checkpoint(self, path: str | Path) -> None:
        """Write an exact checkpoint (scene + engine state with its RNG state) to ``path``."""
        write_checkpoint(Path(path), self.scene.to_dict(), self.engine.get_state(),
                         self._segments)

    @classmethod
    def resume(cls, path: str | Path, progress: bool = False) -> Simulation:
        """Continue from a checkpoint file, or from a run directory (outputs re-attached).

        Trajectory segments written after the directory's last checkpoint are discarded, so the
        continued run reproduces the uninterrupted one exactly.
        """
        p = Path(path)
        directory = p if p.is_dir() else None
        checkpoint = p / CHECKPOINT_NAME if directory is not None else p
        if directory is not None and not checkpoint.is_file():
            raise SimulationError(f"{str(p)!r} holds no {CHECKPOINT_NAME}: not a resumable "
                                  "openactive run directory")
        scene_toml, state, segments = read_checkpoint(checkpoint)
        try:
            scene = Scene.from_dict(tomllib.loads(scene_toml))
        except (SceneError, tomllib.TOMLDecodeError) as exc:
            raise SimulationError(f"checkpoint {str(checkpoint)!r} holds a bad scene: {exc}") \
                from exc
        sim = cls(scene, progress=progress)
        sim.engine.set_state(state)
        sim._segments = segments
        if directory is not None:
            sim._open(directory, fresh=False)
        return sim

    def _save_checkpoint(self) -> None:
        assert self._writer is not None and self.directory is not None
        if self._writer.flush(self._segments):
            self._segments += 1
        write_checkpoint(self.directory / CHECKPOINT_NAME, self.scene.to_dict(),
                         self.engine.get_state(), self._segments)

    # ------------------------------------------------------------------------ directory
    def _open(self, directory: Path, fresh: bool) -> None:
        if fresh:
            if (directory / CHECKPOINT_NAME).exists() or (directory / "frames").exists():
                raise SimulationError(
                    f"{str(directory)!r} already holds a run; continue it with `openactive "
                    "resume` or choose another output directory")
            directory.mkdir(parents=True, exist_ok=True)
            self.scene.save(directory / "scene.toml", resolved=True)
            reference = self.engine.reference()
            atomic_save_npz(directory / "reference.npz", r0=reference,
                            box=np.asarray(self.engine.box, dtype=np.float64),
                            n_x=np.int64(self.scene.n_x), n_y=np.int64(self.scene.n_y))
            write_topology(directory / "topology.pdb", reference, tuple(self.engine.box))
        else:
            for sub in ("frames", "trajectory"):
                folder = directory / sub
                if folder.is_dir():
                    for seg in folder.iterdir():
                        stem = seg.name.split(".")[0]
                        if not stem.isdigit() or int(stem) >= self._segments:
                            seg.unlink() if seg.is_file() else shutil.rmtree(seg)
        self.directory = directory
        self._writer = TrajectoryWriter(directory, self.scene.output_every)
        self._last_frame_step = self.engine.step_count if not fresh else -1
        if fresh:
            self._write_frame_if_due()  # write_at_start
            self._save_checkpoint()
            self._write_metadata("running")

    def _write_metadata(self, status: str) -> None:
        assert self.directory is not None
        from openactive import __version__

        steps = self.engine.step_count
        meta = {
            "openactive_version": __version__,
            "python": platform.python_version(),
            "model": self.scene.model,
            "n": self.scene.n,
            "seed": self.scene.seed,
            "dt": self.scene.dt,
            "conventions": {**self.scene.conventions(), **self.engine.conventions()},
            "status": status,
            "step_count": steps,
            "time": self.engine.time,
            "wall_time_s": self._wall,
            "steps_per_s": self._steps_run / self._wall if self._wall > 0 else None,
            "written": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        }
        atomic_write_json(self.directory / "metadata.json", meta)

