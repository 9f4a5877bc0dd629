"""Analysis layer: every measurement of SPEC §4, NumPy arrays in and out.

Structure: :func:`structure_factor`, :func:`radial_average`, :func:`first_peak`.
Displacements: :func:`displacements`, :func:`displacement_spectrum`, :func:`mean_u2`,
:func:`u2_fit`. Order: :func:`hexatic`, :func:`translational`, :func:`global_order`,
:func:`order_timeseries`, :func:`voronoi_neighbors`. Correlations: :func:`correlation`.
Dynamics: :func:`msd`, :func:`self_intermediate_scattering`, :func:`log_lags`.
A whole run directory: :func:`analyze_run` (``openactive analyze DIR``).

This package never imports OpenMM.
"""

from openactive.analysis.correlation import correlation
from openactive.analysis.dynamics import log_lags, msd, self_intermediate_scattering
from openactive.analysis.fit import U2Fit, u2_fit
from openactive.analysis.order import (
    global_order,
    hexatic,
    order_timeseries,
    translational,
    voronoi_neighbors,
)
from openactive.analysis.pipeline import WHAT, analyze_run
from openactive.analysis.spectrum import (
    displacement_spectrum,
    displacements,
    mean_u2,
)
from openactive.analysis.structure import (
    first_peak,
    radial_average,
    reciprocal_grid,
    structure_factor,
)

__all__ = [
    "WHAT",
    "U2Fit",
    "analyze_run",
    "correlation",
    "displacement_spectrum",
    "displacements",
    "first_peak",
    "global_order",
    "hexatic",
    "log_lags",
    "mean_u2",
    "msd",
    "order_timeseries",
    "radial_average",
    "reciprocal_grid",
    "self_intermediate_scattering",
    "structure_factor",
    "translational",
    "u2_fit",
    "voronoi_neighbors",
]
