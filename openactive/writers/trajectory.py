"""TrajectoryWriter: frames of a run, written in atomic segments (one per checkpoint interval).

Each segment is ``frames/NNNNNN.npz`` (float64: step, time, positions, angles / vertices) and
``trajectory/NNNNNN.dcd`` (float32, for mdtraj and VMD; read it with ``topology.pdb``). The
layout is documented in ``openactive/trajectory/reader.py``.
"""

from __future__ import annotations

from pathlib import Path

import mdtraj
import numpy as np

from openactive.frame import Frame
from openactive.writers._atomic import atomic_save_npz, atomic_write_bytes

NM_TO_ANGSTROM = 10.0  # DCD stores Angstrom; mdtraj.load turns it back into nm = [length]


class TrajectoryWriter:
    """Buffers frames and writes them as one segment on :meth:`flush`.

    Args:
        directory: the run directory.
        every: steps between frames (the writer's trigger period).
    """

    def __init__(self, directory: Path, every: int) -> None:
        self.directory = Path(directory)
        self.every = int(every)
        self._frames: list[Frame] = []

    def due(self, step: int) -> bool:
        return step % self.every == 0

    def write(self, frame: Frame) -> None:
        self._frames.append(frame)

    def flush(self, segment: int) -> bool:
        """Write the buffered frames as segment number ``segment`` (atomically); False when
        there was nothing to write."""
        if not self._frames:
            return False
        frames, self._frames = self._frames, []
        arrays = {
            "step": np.array([f.step_count for f in frames], dtype=np.int64),
            "time": np.array([f.time for f in frames]),
            "positions": np.stack([f.positions for f in frames]),
        }
        if frames[0].angles is not None:
            arrays["angles"] = np.stack([f.angles for f in frames])
        if frames[0].vertices is not None:
            arrays["vertices"] = np.stack([f.vertices for f in frames])
        atomic_save_npz(self.directory / "frames" / f"{segment:06d}.npz", **arrays)
        self._write_dcd(self.directory / "trajectory" / f"{segment:06d}.dcd", arrays, frames)
        return True

    def close(self) -> None:
        self._frames = []

    @staticmethod
    def _write_dcd(path: Path, arrays: dict, frames: list[Frame]) -> None:
        pos = arrays["positions"]
        xyz = np.zeros(pos.shape[:2] + (3,), dtype=np.float32)
        xyz[..., :2] = pos * NM_TO_ANGSTROM
        box = np.array(frames[0].box + (1.0,), dtype=np.float32) * NM_TO_ANGSTROM
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        with mdtraj.formats.DCDTrajectoryFile(str(tmp), "w", force_overwrite=True) as handle:
            handle.write(xyz, cell_lengths=np.tile(box, (len(frames), 1)),
                         cell_angles=np.full((len(frames), 3), 90.0, dtype=np.float32))
        atomic_write_bytes(path, tmp.read_bytes())
        tmp.unlink()


def write_topology(path: Path, positions: np.ndarray, box: tuple[float, float]) -> None:
    """A PDB topology of N single-atom residues for the DCD segments (atomic)."""
    top = mdtraj.Topology()
    chain = top.add_chain()
    for _ in range(positions.shape[0]):
        residue = top.add_residue("DSK", chain)
        top.add_atom("C", mdtraj.element.carbon, residue)
    xyz = np.zeros((1, positions.shape[0], 3), dtype=np.float32)
    xyz[0, :, :2] = positions
    traj = mdtraj.Trajectory(xyz, top, unitcell_lengths=np.array([[box[0], box[1], 1.0]]),
                             unitcell_angles=np.array([[90.0, 90.0, 90.0]]))
    tmp = Path(path).with_name(f".{Path(path).name}.tmp.pdb")
    traj.save_pdb(str(tmp))
    atomic_write_bytes(Path(path), tmp.read_bytes())
    tmp.unlink()
