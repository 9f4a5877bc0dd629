"""Linear theory of science §3: continuum formulas (``continuum``), the exact harmonic lattice
(``lattice``), and the fit-free linear response (``linear_response``, its machinery) of the
disk crystal (``disk_response``) and of the vertex tiling (``vertex_response``).

The lattice geometry these use (sites, bond and reciprocal vectors, the mode grid
``lattice_wavevectors`` and the Brillouin-zone reduction) lives in :mod:`openactive.crystal`.
"""

from openactive.theory.continuum import (
    c_force,
    c_q0_long_range,
    c_q0_power_law,
    correlation_lengths,
    eta_exponent,
    spectrum_force,
    spectrum_stress,
    structure_factor_small_q,
    u2_force,
    u2_from_spectrum,
    u2_inf_stress,
    u2_stress,
)
from openactive.theory.disk_response import (
    DiskLinearResponse,
    disk_dynamical_matrix,
    disk_u2,
    pabp_kernel,
)
from openactive.theory.lattice import (
    NOISES,
    lattice_kernel,
    lattice_log_slope,
    lattice_spectrum,
    lattice_u2,
    lattice_u2_inf,
    lattice_u2_variance,
)
from openactive.theory.linear_response import (
    neighbour_vectors,
    stationary_covariance,
    transient_covariance,
)
from openactive.theory.vertex_response import (
    VertexLinearResponse,
    hexagon_centroid_jacobian,
    hexagon_energy_hessian,
    hexagon_vertices,
    vertex_u2,
)

__all__ = [
    "NOISES",
    "DiskLinearResponse",
    "VertexLinearResponse",
    "c_force",
    "c_q0_long_range",
    "c_q0_power_law",
    "correlation_lengths",
    "disk_dynamical_matrix",
    "disk_u2",
    "eta_exponent",
    "hexagon_centroid_jacobian",
    "hexagon_energy_hessian",
    "hexagon_vertices",
    "lattice_kernel",
    "lattice_log_slope",
    "lattice_spectrum",
    "lattice_u2",
    "lattice_u2_inf",
    "lattice_u2_variance",
    "neighbour_vectors",
    "pabp_kernel",
    "spectrum_force",
    "spectrum_stress",
    "stationary_covariance",
    "structure_factor_small_q",
    "transient_covariance",
    "u2_force",
    "u2_from_spectrum",
    "u2_inf_stress",
    "u2_stress",
    "vertex_u2",
]
