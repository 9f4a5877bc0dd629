"""T1 transitions (neighbour exchange) of the vertex model (science §2).

An edge ``a-b`` shorter than ``threshold`` is replaced by the perpendicular edge of length
``length`` with the same midpoint: the two cells that shared the edge (P, R) lose a side and
stop being neighbours, the two cells at its ends (Qa, Qb) gain a side and become neighbours.
The new edge points from R's side to P's side, judged from the neighbouring vertices, so a
T1 is well defined even if a and b have just passed each other. The study's run script uses
``threshold = 0.02`` and ``length = 0.022`` (``length > threshold`` so that the new edge is
not flipped straight back).

Under jtVM the new junction gets a fresh tension drawn from the **stationary** OU
distribution N(0, f^2) (independent of the old one); the two junctions that changed a vertex
but separate the same pair of cells keep their tensions. The draw is a counter-based normal,
a fixed function of (seed key, step, edge), so a run split into pieces or resumed from a
checkpoint makes the same draws.

A T1 is refused (and counted as refused) if P or R is a triangle (it would become a
two-sided cell; the model has no T2 extrusion) or if the four cells are not distinct (tiny
boxes). A cell may have at most :data:`openactive.vertex.mesh.MAX_SIDES` sides.
T1s are checked at the start of every time step, and once more after the last step of each
``step(n)`` call, so that a state handed back has no edge below the threshold unless its T1 was
refused (see :func:`openactive.vertex._step.run_steps`; each step's T1 pass runs exactly
once, however a run is split into calls).

A T1 is also refused, and nothing changes, if one of the four cells would not be a simple
anticlockwise polygon afterwards: in a very thin wedge-shaped corner a perpendicular edge of
the given length can stick out of the cell. Such refusals were seen only far beyond melting
(f = 0.3: about 1 in 10^3 to 10^4 attempts) and are counted with the others
(``VertexEngine.t1_refused``).

Reference: A. G. Fletcher, M. Osterfield, R. E. Baker, S. Y. Shvartsman, Biophys. J. 106, 2291
(2014) (review of vertex models and their T1 rules).
"""

from __future__ import annotations

import numpy as np

from openactive.errors import SimulationError
from openactive.vertex import _checks, _kernel_vectors, _rng, _t1
from openactive.vertex.mesh import MAX_SIDES, Mesh


def t1_normals(key: int, step: int, n: int) -> np.ndarray:
    """The ``n`` standard normals that T1s at ``step`` would use for edges ``0..n-1``."""
    return _rng.hash_normals(np.uint64(key), np.int64(step), np.int64(n))


def t1_transitions(mesh: Mesh, threshold: float = 0.02, length: float = 0.022,
                   tension: np.ndarray | None = None, f: float = 0.0, key: int = 0,
                   step: int = 0) -> tuple[int, int]:
    """Perform a T1 on every edge shorter than ``threshold``, in edge order, in place.

    Args:
        mesh: the tiling (modified in place).
        threshold: edge length [length] below which an edge is flipped; default 0.02.
        length: length of the new edge [length]; default 0.022.
        tension: jtVM tensions ``(E,)``, updated in place for the new edges (or None).
        f: standard deviation of a new tension [energy/length].
        key, step: counters of the new-tension draws (see module docstring).

    Returns:
        ``(done, refused)`` numbers of transitions.

    Raises:
        SimulationError: if a cell would exceed MAX_SIDES sides.
    """
    fpar, _ = _kernel_vectors.pack(mesh.box, f=f, t1_threshold=threshold, t1_length=length)
    if tension is None:
        model, tension = _kernel_vectors.MODEL_SPVM, np.zeros(0)
    else:
        model = _kernel_vectors.MODEL_JTVM
    counters = np.zeros(2, dtype=np.int64)
    code, edge = _t1.t1_pass(mesh.positions, mesh.vertex_neighbours, mesh.vertex_cells,
                             mesh.vertex_edges, mesh.cell_vertices, mesh.cell_sides,
                             mesh.edge_vertices, tension, fpar, model, np.uint64(key),
                             np.int64(step), counters)
    if code != _checks.OK:
        raise SimulationError(f"T1 on edge {edge} would give a cell more than {MAX_SIDES} "
                              "sides")
    return int(counters[0]), int(counters[1])
