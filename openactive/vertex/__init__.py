"""Vertex models of tissues (science §2): jtVM (pair-wise junction tensions) and SPVM
(self-propelled vertices) on a periodic tiling with T1 transitions, on NumPy/Numba."""

from typing import TYPE_CHECKING

from openactive._lazy import lazy_getattr

# imported here, not on first use: the function ``energy`` shares its name with its module,
# which the import of openactive.vertex.energy (by observables.py) would otherwise bind here
from openactive.vertex.energy import energy, interaction_forces

if TYPE_CHECKING:  # pragma: no cover
    from openactive.units import default_D_r
    from openactive.vertex.dynamics import active_forces, ou_coefficients
    from openactive.vertex.engine import VertexEngine
    from openactive.vertex.mesh import MAX_SIDES, Mesh, lattice_spacing
    from openactive.vertex.parameters import VertexParameters
    from openactive.vertex.transitions import t1_normals, t1_transitions

#: Where each public name lives, imported on first use: the model registry imports every
#: family's package, and a run or an analysis of another model needs none of its engines.
_LAZY = {
    "default_D_r": "openactive.units",
    "active_forces": "openactive.vertex.dynamics",
    "ou_coefficients": "openactive.vertex.dynamics",
    "VertexEngine": "openactive.vertex.engine",
    "MAX_SIDES": "openactive.vertex.mesh",
    "Mesh": "openactive.vertex.mesh",
    "lattice_spacing": "openactive.vertex.mesh",
    "VertexParameters": "openactive.vertex.parameters",
    "t1_normals": "openactive.vertex.transitions",
    "t1_transitions": "openactive.vertex.transitions",
}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())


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
