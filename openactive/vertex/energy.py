"""Area and perimeter elasticity of the vertex model (science §2).

    U = sum_i [ k/(2 A0) (A_i - A0)^2 + k/2 (P_i - P0)^2 ],   P0 = s0 sqrt(A0),

in reduced units sqrt(A0) = 1, k A0 = 1 [energy]. The force on vertex mu is the analytic
gradient, summed over the three cells i around mu (neighbours prev/next of mu in cell i,
anticlockwise):

    -dU/dr_mu = -sum_i [ k/A0 (A_i - A0) dA_i/dr_mu + k (P_i - P0) dP_i/dr_mu ],
    dA_i/dr_mu = (1/2) (y_next - y_prev, x_prev - x_next),
    dP_i/dr_mu = (r_mu - r_prev)/|r_mu - r_prev| + (r_mu - r_next)/|r_mu - r_next|.

References: R. Farhadifar et al., Curr. Biol. 17, 2095 (2007); D. Bi, J. H. Lopez,
J. M. Schwarz, M. L. Manning, Nat. Phys. 11, 1074 (2015) (rigidity below s0 ~ 3.81).
"""

from __future__ import annotations

import numpy as np

from openactive.units import SHAPE_INDEX
from openactive.vertex import _forces, _geometry, _kernel_vectors
from openactive.vertex.mesh import Mesh


def energy(mesh: Mesh, k: float = 1.0, A0: float = 1.0, s0: float = SHAPE_INDEX) -> float:
    """Elastic energy U [energy] of the tiling.

    Args:
        mesh: the tiling.
        k: area and perimeter stiffness [energy / length^2]; default 1.
        A0: preferred area [length^2]; default 1.
        s0: target shape index P0/sqrt(A0); default :data:`openactive.units.SHAPE_INDEX` (3.72).
    """
    A, P, _, _ = _geometry.geometry(mesh.positions, mesh.cell_vertices, mesh.cell_sides,
                                    *mesh.box)
    return float(_forces.energy(A, P, k / A0, A0, k, s0 * np.sqrt(A0)))


def interaction_forces(mesh: Mesh, k: float = 1.0, A0: float = 1.0,
                       s0: float = SHAPE_INDEX) -> np.ndarray:
    """Analytic forces ``-dU/dr`` on the vertices, ``(V, 2) numpy.ndarray`` [energy/length].

    Args are those of :func:`energy`. The forces add up to zero (translation invariance).
    """
    A, P, _, _ = _geometry.geometry(mesh.positions, mesh.cell_vertices, mesh.cell_sides,
                                    *mesh.box)
    fpar, _ = _kernel_vectors.pack(mesh.box, k=k, A0=A0, s0=s0)
    f_int, _ = _forces.forces(mesh.positions, mesh.vertex_neighbours, mesh.vertex_cells,
                              mesh.vertex_edges, A, P, fpar, _kernel_vectors.MODEL_SPVM,
                              np.zeros(0), np.zeros(mesh.n_vertices))
    return f_int
