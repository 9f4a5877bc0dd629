"""Read ``DIR/trajectory.gsd`` (written by :class:`openactive.writers.gsd.GSDWriter`) into the
arrays :class:`~openactive.Trajectory` holds, so a run that kept only its GSD trajectory
(``formats = ["gsd"]``) opens like any other.

Chunks of the file (HOOMD schema 1.4; per frame unless marked "frame 0", where GSD readers
take the value for every frame):

===============================  =============================================================
``configuration/step``           step number
``configuration/box``            ``[Lx, Ly, 0, 0, 0, 0]`` (frame 0; ``dimensions`` = 2)
``particles/types``              ``["disk"]`` (disk models), ``["site"]`` (lattice) or
                                 ``["V", "C"]`` (vertices, cell centroids) (frame 0)
``particles/position``           wrapped float32, z = 0, box centred on the origin
``particles/image``              image flags: ``r = position + image * L + origin``
``particles/orientation``        ``(cos theta/2, 0, 0, sin theta/2)`` (disk models)
``particles/diameter``           [length] (frame 0)
``bonds/group``                  cell edges (vertex models; changes with T1s)
``log/openactive/time``          simulated time [time], float64
``log/openactive/cells``         ``(N, MAX_SIDES)`` int32 vertex lists, -1 padded (tissues)
``log/openactive/n_vertices``    number of vertex particles, listed first (tissues, frame 0)
``log/openactive/origin``        ``(Lx/2, Ly/2)``: openactive's box is ``[0, L)`` (frame 0)
``log/openactive/reference``     ``(N, 2)`` float64 reference sites r_i^0 (frame 0)
``log/openactive/scene``         the resolved scene, JSON as uint8 bytes (frame 0)
``log/openactive/conventions``   the run's conventions, JSON as uint8 bytes (frame 0)
===============================  =============================================================

Positions come back to float32 rounding of the wrapped values (~6e-8 L).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from openactive.errors import SimulationError


def read_gsd(path: str | os.PathLike) -> dict[str, object]:
    """Every complete frame of an openactive GSD file.

    A frame torn by a kill -9 (some of its chunks missing) ends the read.

    Args:
        path: the ``trajectory.gsd`` file.

    Returns:
        A dict with the keys of a ``frames/NNNNNN.npz`` segment: ``step (T,)``, ``time (T,)``,
        ``positions (T, N, 2)`` unwrapped float64 [length] (disks, sites or cell centroids),
        and where the model has them ``angles (T, N)`` [rad], ``vertices (T, V, 2)``
        [length] (unwrapped by their image flags) and ``cells (T, N, MAX_SIDES)``; plus
        ``box (2,)``, ``reference (N, 2)``, ``scene`` and ``conventions``
        (dicts).

    Raises:
        SimulationError: the file is missing, unreadable, or not an openactive GSD file.
    """
    import gsd.fl

    p = Path(path)
    try:
        f = gsd.fl.open(str(p), "r")
    except Exception as exc:  # noqa: BLE001 - any failure to open is corruption
        raise SimulationError(f"{str(p)!r} is not a readable GSD file: {exc}") from exc
    with f:
        if f.schema != "hoomd" or not f.chunk_exists(frame=0, name="log/openactive/origin"):
            raise SimulationError(f"{str(p)!r} is not an openactive GSD trajectory")

        def first(name: str) -> np.ndarray:
            return f.read_chunk(frame=0, name=name)

        box = first("configuration/box")[:2].astype(np.float64)
        origin = first("log/openactive/origin").astype(np.float64)
        tissue = f.chunk_exists(frame=0, name="log/openactive/n_vertices")
        n_v = int(first("log/openactive/n_vertices")[0]) if tissue else 0
        has_angles = f.chunk_exists(frame=0, name="particles/orientation")
        required = ["particles/position", "particles/image", "log/openactive/time",
                    "configuration/step"]
        required += ["particles/orientation"] if has_angles else []
        required += ["bonds/group", "log/openactive/cells"] if tissue else []
        step, time, pos, angles, verts, cells = [], [], [], [], [], []
        for t in range(f.nframes):
            if not all(f.chunk_exists(frame=t, name=n) for n in required):
                break
            r = f.read_chunk(frame=t, name="particles/position")[:, :2].astype(np.float64)
            img = f.read_chunk(frame=t, name="particles/image")[:, :2].astype(np.float64)
            r = r + img * box + origin
            pos.append(r[n_v:])
            if tissue:
                verts.append(r[:n_v])
                cells.append(f.read_chunk(frame=t, name="log/openactive/cells"))
            if has_angles:
                q = f.read_chunk(frame=t, name="particles/orientation").astype(np.float64)
                angles.append(2.0 * np.arctan2(q[:, 3], q[:, 0]))
            step.append(int(f.read_chunk(frame=t, name="configuration/step")[0]))
            time.append(float(f.read_chunk(frame=t, name="log/openactive/time")[0]))
        if not pos:
            raise SimulationError(f"{str(p)!r} holds no complete frame: the run wrote nothing")
        out: dict[str, object] = {
            "step": np.array(step, dtype=np.int64),
            "time": np.array(time, dtype=np.float64),
            "positions": np.stack(pos),
            "box": box,
            "reference": first("log/openactive/reference").astype(np.float64),
            "scene": json.loads(bytes(first("log/openactive/scene"))),
            "conventions": json.loads(bytes(first("log/openactive/conventions"))),
        }
        if has_angles:
            out["angles"] = np.stack(angles)
        if tissue:
            out["vertices"] = np.stack(verts)
            out["cells"] = np.stack(cells)
        return out
