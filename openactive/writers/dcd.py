"""DCDWriter: the positions of a run as DCD segments, ``trajectory/NNNNNN.dcd``, plus
``topology.pdb`` (float32, z = 0, for mdtraj and VMD)::

    openactive.trajectory.load_mdtraj("DIR")

joins the segments into one ``mdtraj.Trajectory`` with the run's times (``mdtraj.load`` of
the files alone numbers each file's frames from 0 again); positions are in reduced units (DCD
stores Angstrom; mdtraj turns them back into nm = [length]).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive.atomic import atomic_path
from openactive.frame import Frame
from openactive.run_directory import TOPOLOGY, TRAJECTORY, RunDirectory
from openactive.trigger import Trigger
from openactive.writers.writer import SegmentWriter

NM_TO_ANGSTROM = 10.0


class DCDWriter(SegmentWriter):
    """Buffers frames and writes them as one DCD segment on :meth:`flush`.

    Args:
        directory: the run directory.
        trigger: when to take a frame (``Periodic(output_every)``).
        reference: ``(N, 2)`` reference sites, for ``topology.pdb`` (written at once unless
            it exists).
        box: ``(Lx, Ly)`` [length].
    """

    def __init__(self, directory: RunDirectory, trigger: Trigger, reference: np.ndarray,
                 box: tuple[float, float]) -> None:
        super().__init__(directory, trigger)
        topology = directory.file(TOPOLOGY)
        if not topology.is_file():
            write_topology(topology, reference, box)

    def _commit(self, segment: int, frames: list[Frame]) -> None:
        pos = np.stack([f.positions for f in frames])
        xyz = np.zeros(pos.shape[:2] + (3,), dtype=np.float32)
        xyz[..., :2] = pos * NM_TO_ANGSTROM
        box = np.array(frames[0].box + (1.0,), dtype=np.float32) * NM_TO_ANGSTROM
        import mdtraj  # here, not at import: mdtraj imports OpenMM, which a numba run avoids

        with atomic_path(self.directory.segment(TRAJECTORY, segment)) as tmp:
            with mdtraj.formats.DCDTrajectoryFile(str(tmp), "w", force_overwrite=True) as dcd:
                dcd.write(xyz, cell_lengths=np.tile(box, (len(frames), 1)),
                          cell_angles=np.full((len(frames), 3), 90.0, dtype=np.float32))
            remove_creation_time(tmp)

    def _segment_file(self, segment: int) -> Path:
        return self.directory.segment(TRAJECTORY, segment)


#: What replaces the DCD plugin's "REMARKS Created <date> at <time>" title line, so that two
#: identical runs write identical bytes.
DCD_REMARK = b"REMARKS written by openactive"


def remove_creation_time(path: Path) -> None:
    """Overwrite the wall-clock time the DCD plugin writes into a DCD's title block (one
    80-character title line) with :data:`DCD_REMARK`; the rest of the file is unchanged."""
    with open(path, "r+b") as handle:
        head = handle.read(512)
        at = head.find(b"REMARKS Created")
        if at >= 0:
            handle.seek(at)
            handle.write(DCD_REMARK.ljust(80))


def write_topology(path: Path, positions: np.ndarray, box: tuple[float, float]) -> None:
    """A PDB topology of N single-atom residues for the DCD segments (atomic)."""
    import mdtraj

    top = mdtraj.Topology()
    chain = top.add_chain()
    for _ in range(positions.shape[0]):
        residue = top.add_residue("DSK", chain)
        top.add_atom("C", mdtraj.element.carbon, residue)
    xyz = np.zeros((1, positions.shape[0], 3), dtype=np.float32)
    xyz[0, :, :2] = positions
    traj = mdtraj.Trajectory(xyz, top, unitcell_lengths=np.array([[box[0], box[1], 1.0]]),
                             unitcell_angles=np.array([[90.0, 90.0, 90.0]]))
    with atomic_path(path) as tmp:
        pdb = tmp.with_suffix(".pdb")  # mdtraj picks the format from the suffix
        try:
            traj.save_pdb(str(pdb))
            # mdtraj's first REMARK carries today's date: dropped, so identical runs match
            lines = pdb.read_text().splitlines(keepends=True)
            tmp.write_text("".join(x for x in lines if not x.startswith("REMARK   1 CREATED")))
        finally:
            pdb.unlink(missing_ok=True)
