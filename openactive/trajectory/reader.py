"""Read a run directory written by ``openactive run`` (any model: abp, pabp, jtvm, spvm, lattice).

Layout of a run directory ``DIR`` (all files written atomically)::

    DIR/scene.toml            the fully resolved scene
    DIR/metadata.json         versions, platform, precision, seed, conventions, timing
    DIR/reference.npz         r0 (N, 2) reference sites, box (2,), n_x, n_y
    DIR/frames/NNNNNN.npz     one segment per checkpoint interval: step (T,), time (T,),
                              positions (T, N, 2) float64 unwrapped, angles (T, N) [particles],
                              vertices (T, V, 2) [vertex models]
    DIR/trajectory/NNNNNN.dcd the same positions for mdtraj/VMD (float32, z = 0), with
    DIR/topology.pdb          a topology: ``mdtraj.load(sorted(glob('DIR/trajectory/*.dcd')),
                              top='DIR/topology.pdb')`` gives positions in reduced units
    DIR/checkpoint.*          the last good checkpoint

Positions are in reduced units [length], times in [time].
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from openactive import toml
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.run_directory import (
    FRAMES,
    GSD,
    METADATA,
    REFERENCE,
    SCENE,
    RunDirectory,
    check_segment,
)


@dataclass
class Trajectory:
    """All frames of a run directory, concatenated in time order.

    Attributes:
        steps: ``(T,) numpy.ndarray`` step numbers.
        times: ``(T,) numpy.ndarray`` simulated times [time].
        positions: ``(T, N, 2) numpy.ndarray`` unwrapped positions (cell centroids for
            vertex models) [length].
        angles: ``(T, N) numpy.ndarray`` or None: particle orientations [rad].
        vertices: ``(T, V, 2) numpy.ndarray`` or None: vertex positions (vertex models).
        cells: ``(T, N, MAX_SIDES) numpy.ndarray`` of int or None: each cell's anticlockwise
            vertices, -1 padded (vertex models; the topology changes with T1s).
        reference: ``(N, 2) numpy.ndarray`` reference sites r_i^0 (the initial lattice).
        box: ``(Lx, Ly)`` [length].
        n_x, n_y: lattice shape of the reference sites (site i = row * n_x + col).
        scene: the resolved scene as a plain dict.
        metadata: the run metadata as a plain dict.
    """

    steps: np.ndarray
    times: np.ndarray
    positions: np.ndarray
    reference: np.ndarray
    box: tuple[float, float]
    n_x: int
    n_y: int
    angles: np.ndarray | None = None
    vertices: np.ndarray | None = None
    cells: np.ndarray | None = None
    scene: dict = field(default_factory=dict)
    metadata: dict = field(default_factory=dict)

    @property
    def model(self) -> str:
        """The scene's model name."""
        return str(self.scene.get("model", ""))

    def __len__(self) -> int:
        return int(self.steps.shape[0])

    def __getitem__(self, index: int | slice | np.ndarray) -> Frame | Trajectory:
        """``traj[k]``: frame k as a :class:`~openactive.Frame` (negative k from the end);
        ``traj[a:b:c]`` or an array of indices: a Trajectory of those frames (the same
        reference, box, scene and metadata), as gsd and mdtraj index theirs."""
        if isinstance(index, (int, np.integer)) and not isinstance(index, bool):
            k = int(index)
            if not -len(self) <= k < len(self):
                raise IndexError(f"frame {k} of a trajectory of {len(self)} frames")
            k %= len(self)
            return Frame(positions=self.positions[k],
                         angles=None if self.angles is None else self.angles[k],
                         vertices=None if self.vertices is None else self.vertices[k],
                         box=self.box, time=float(self.times[k]),
                         step_count=int(self.steps[k]),
                         cells=None if self.cells is None else self.cells[k])
        if isinstance(index, slice) or (isinstance(index, (list, np.ndarray))
                                        and np.asarray(index).dtype.kind in "iu"):
            pick = np.arange(len(self))[index]
            return replace(self, **{name: getattr(self, name)[pick] for name in
                                    ("steps", "times", "positions", "angles", "vertices", "cells")
                                    if getattr(self, name) is not None})
        raise TypeError(f"a trajectory is indexed by an int, a slice or an integer array, not "
                        f"{type(index).__name__}")

    def __iter__(self) -> Iterator[Frame]:
        """The frames in time order, each a :class:`~openactive.Frame`."""
        for k in range(len(self)):
            yield self[k]

    @classmethod
    def open(cls, directory: str | Path) -> Trajectory:
        """Read every segment of ``directory``; a missing or corrupt directory is a
        :class:`~openactive.SimulationError` that names the file."""
        d = Path(directory)
        if not d.is_dir():
            raise SimulationError(f"run directory {str(d)!r} does not exist")
        for name in (SCENE, REFERENCE):
            if not (d / name).is_file():
                raise SimulationError(
                    f"{str(d / name)!r} is missing: {str(d)!r} is not an openactive run directory"
                )
        try:
            scene = toml.loads((d / SCENE).read_text())
        except Exception as exc:  # noqa: BLE001 - any parse failure is corruption
            raise SimulationError(f"{str(d / 'scene.toml')!r} is corrupt: {exc}") from exc
        metadata = {}
        if (d / METADATA).is_file():
            try:
                metadata = json.loads((d / METADATA).read_text())
            except json.JSONDecodeError as exc:
                raise SimulationError(f"{str(d / 'metadata.json')!r} is corrupt: {exc}") from exc
        ref = _load_npz(d / REFERENCE)
        segments = RunDirectory(d).segments(FRAMES)
        if segments:
            parts = [_load_npz(p) for p in segments]
        elif (d / GSD).is_file():  # a run that kept only its GSD trajectory
            from openactive.trajectory.gsdfile import read_gsd

            parts = [read_gsd(d / GSD)]
        else:
            raise SimulationError(f"{str(d / 'frames')!r} holds no frames: the run wrote nothing")

        _check_segments(segments or [d / GSD], parts, ref["r0"].shape[0],
                        int(scene.get("output_every", 0)))

        def cat(key: str) -> np.ndarray | None:
            if key not in parts[0]:
                return None
            return np.concatenate([p[key] for p in parts], axis=0)

        box = tuple(float(v) for v in ref["box"])
        return cls(
            steps=cat("step"),
            times=cat("time"),
            positions=cat("positions"),
            angles=cat("angles"),
            vertices=cat("vertices"),
            cells=cat("cells"),
            reference=ref["r0"],
            box=(box[0], box[1]),
            n_x=int(ref["n_x"]),
            n_y=int(ref["n_y"]),
            scene=scene,
            metadata=metadata,
        )


def _check_segments(paths: list[Path], parts: list[dict], n: int, output_every: int) -> None:
    """Every segment holds N = ``n`` positions and the steps continue from one segment to the
    next (:func:`openactive.run_directory.check_segment`); a bad one is named."""
    expected = 0
    for path, part in zip(paths, parts, strict=True):
        pos, steps = part.get("positions"), part.get("step")
        if pos is None or steps is None:
            raise SimulationError(f"segment {str(path)!r} lacks 'positions' or 'step'")
        expected = check_segment(path, steps, pos.shape, n, output_every, expected)


def _load_npz(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    except Exception as exc:  # noqa: BLE001
        raise SimulationError(f"{str(path)!r} is corrupt or unreadable: {exc}") from exc
