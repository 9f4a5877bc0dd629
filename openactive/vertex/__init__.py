"""Vertex models of tissues (science §2): jtVM (pair-wise junction tensions) and SPVM
(self-propelled vertices) on a periodic tiling with T1 transitions, on NumPy/Numba."""

from openactive.units import default_D_r
from openactive.vertex.dynamics import active_forces, ou_coefficients
from openactive.vertex.energy import energy, interaction_forces
from openactive.vertex.engine import VertexEngine
from openactive.vertex.mesh import MAX_SIDES, Mesh, lattice_spacing
from openactive.vertex.parameters import VertexParameters
from openactive.vertex.transitions import t1_normals, t1_transitions

__all__ = [
    "MAX_SIDES",
    "Mesh",
    "VertexEngine",
    "VertexParameters",
    "active_forces",
    "default_D_r",
    "energy",
    "interaction_forces",
    "lattice_spacing",
    "ou_coefficients",
    "t1_normals",
    "t1_transitions",
]
