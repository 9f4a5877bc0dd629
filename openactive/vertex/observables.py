"""What a vertex-model state measures (science §2, §4): sizes, time, the unwrapped cell centroids
and their reference sites, areas, perimeters, the energy U and the forces per vertex.

:class:`TissueObservables` is the read-only half of :class:`~openactive.vertex.engine.
VertexEngine`; the engine holds the state these read (``_p`` its parameters, ``_mesh``, the
tracked centroids ``_cent`` and ``_reference``, the active variables ``_tension`` / ``_theta``,
the kernel vectors ``_fpar`` / ``_ipar``, ``_step``, ``_dt``, the T1 ``_counters`` and
``_parallel``) and everything that changes it.
"""

from __future__ import annotations

import numpy as np

from openactive.frame import Frame
from openactive.vertex import _forces, _geometry, _kernel_vectors
from openactive.vertex.energy import interaction_forces as _interaction_forces
from openactive.vertex.mesh import Mesh


class TissueObservables:
    """The observables of a tiling state (units: reduced, sqrt(A0) = 1, k A0 = 1)."""

    # ------------------------------------------------------------------ sizes and time
    @property
    def model(self) -> str:
        """``"jtvm"`` or ``"spvm"``."""
        return self._p.model

    @property
    def box(self) -> tuple[float, float]:
        """``(Lx, Ly)`` [length]."""
        return self._mesh.box

    @property
    def n_cells(self) -> int:
        """Number of cells N."""
        return self._mesh.n_cells

    @property
    def n_vertices(self) -> int:
        """Number of vertices V = 2N."""
        return self._mesh.n_vertices

    @property
    def n_edges(self) -> int:
        """Number of edges E = 3N."""
        return self._mesh.n_edges

    @property
    def step_count(self) -> int:
        """Steps taken."""
        return self._step

    @property
    def time(self) -> float:
        """Simulated time ``step_count * dt`` [time]."""
        return self._step * self._dt

    @property
    def dt(self) -> float:
        """Time step [time]."""
        return self._dt

    @property
    def parallel(self) -> bool:
        """Whether the threaded kernels are used (results are the same either way)."""
        return self._parallel

    @property
    def t1_count(self) -> int:
        """Cumulative number of T1 transitions."""
        return int(self._counters[0])

    @property
    def t1_refused(self) -> int:
        """Cumulative number of refused T1 attempts (short edge of a triangular cell, ...)."""
        return int(self._counters[1])

    @property
    def mesh(self) -> Mesh:
        """The tiling (live object; do not modify it, use :meth:`set_vertices`)."""
        return self._mesh

    @property
    def tensions(self) -> np.ndarray:
        """jtVM edge tensions ``(E,)`` [energy/length] (a copy; empty for SPVM)."""
        return self._tension.copy()

    @property
    def angles(self) -> np.ndarray:
        """SPVM vertex angles ``(V,)`` [rad], unwrapped (a copy; empty for jtVM)."""
        return self._theta.copy()

    # ------------------------------------------------------------------ observables
    def centroids(self) -> np.ndarray:
        """Unwrapped area centroids of the cells, ``(N, 2)`` [length] (science §2).

        Tracked continuously: on every step each centroid moves to the periodic image nearest
        its previous value, so displacements from :meth:`reference` are meaningful.
        """
        return self._cent.copy()

    def reference(self) -> np.ndarray:
        """Initial centroids ``(N, 2)`` [length]: the triangular lattice of spacing
        ``a = sqrt(2/sqrt(3) A0)`` numbered ``i = row * n_x + col``, or the centroids of the
        frame the run started from (``initial = "file"``)."""
        return self._reference.copy()

    def vertices(self) -> np.ndarray:
        """Vertex positions ``(V, 2)`` [length], folded into the box."""
        return self._mesh.positions.copy()

    def state(self) -> Frame:
        """The current :class:`~openactive.frame.Frame`: ``positions`` the unwrapped cell
        centroids ``(N, 2)``, ``vertices`` ``(V, 2)``, ``cells`` the ``(N, MAX_SIDES)`` vertex
        lists padded with -1, ``angles`` None (copies)."""
        return Frame(positions=self.centroids(), angles=None, vertices=self.vertices(),
                     box=self.box, time=self.time, step_count=self._step,
                     cells=self._mesh.cell_vertices.copy())

    def _geometry(self) -> tuple[np.ndarray, np.ndarray]:
        A, P, _, _ = _geometry.geometry(self._mesh.positions, self._mesh.cell_vertices,
                                        self._mesh.cell_sides, *self._mesh.box)
        return A, P

    def energy(self) -> float:
        """Elastic energy U [energy] (science §2)."""
        A, P = self._geometry()
        return float(_forces.energy(A, P, self._fpar[_kernel_vectors.F_KA], self._p.A0, self._p.k,
                                    self._fpar[_kernel_vectors.F_P0]))

    def areas(self) -> np.ndarray:
        """Cell areas ``(N,)`` [length^2]."""
        return self._mesh.areas()

    def perimeters(self) -> np.ndarray:
        """Cell perimeters ``(N,)`` [length]."""
        return self._mesh.perimeters()

    def interaction_forces(self) -> np.ndarray:
        """``-dU/dr`` per vertex, ``(V, 2)`` [energy/length] (analytic)."""
        return _interaction_forces(self._mesh, self._p.k, self._p.A0, self._p.s0)

    def active_forces(self) -> np.ndarray:
        """Active forces lambda per vertex, ``(V, 2)`` [energy/length] (jtVM tensions along the
        edges, or SPVM ``f u(theta)``); the dynamics additionally subtract the mean total
        force when ``remove_mean_force`` is on."""
        A, P = self._geometry()
        m = self._mesh
        _, f_act = _forces.forces(m.positions, m.vertex_neighbours, m.vertex_cells,
                                  m.vertex_edges, A, P, self._fpar,
                                  self._ipar[_kernel_vectors.I_MODEL], self._tension, self._theta)
        return f_act

    def forces(self) -> dict[str, np.ndarray]:
        """``{"interaction": -dU/dr, "active": lambda}`` per vertex, each ``(V, 2)``
        [energy/length] (:meth:`interaction_forces`, :meth:`active_forces`)."""
        return {"interaction": self.interaction_forces(), "active": self.active_forces()}
