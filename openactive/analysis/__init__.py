"""Analysis library: every measurement of science §4 on frames, NumPy arrays in and out.

Structure: :func:`structure_factor`, :func:`radial_average`, :func:`first_peak`.
Displacements: :func:`displacements`, :func:`nearest_site_displacements`,
:func:`displacement_spectrum`, :func:`mean_u2`, :func:`u2_fit`. Order: :func:`hexatic`,
:func:`translational`, :func:`global_order`, :func:`order_timeseries`,
:func:`voronoi_neighbours`. Correlations: :func:`correlation`.
Dynamics: :func:`msd`, :func:`self_intermediate_scattering`, :func:`log_lags`.
Density fluctuations: :class:`NumberVariance`, :func:`number_variance` (sigma^2(R) in windows).
Elasticity: :func:`polarized_spectrum` (longitudinal and transverse <|u_q|^2>),
:func:`moduli_from_spectrum` (bulk and shear moduli, the noise given).
Defects: :func:`defect_statistics`, :func:`defect_clusters` (free and bound dislocations, free
disclinations, from the coordination map).
Statistics: :func:`integrated_autocorrelation_time`, :func:`autocorrelation`,
:func:`block_error`, :func:`mean_error`, :func:`plateau`, :func:`plateau_over_seeds`,
:func:`power_law_fit`, :func:`log_law_fit`, :func:`small_q_slope`.

Accumulating objects in the manner of freud, for averages over frames:
:class:`StaticStructureFactor`, :class:`DisplacementSpectrum`, :class:`Correlation`
(``obj.compute(system, reset=False)`` adds frames, results are properties that raise
:class:`openactive.NotComputedError` before ``compute``). Their inputs go through
:func:`from_system`: a :class:`openactive.Frame`, a :class:`openactive.Trajectory`, a
``(box, positions)`` pair or a GSD frame.

A whole run directory (files, frame choice, figures) is the application
:func:`openactive.pipeline.analyze_run` (``openactive analyze DIR``), not part of this library.
This package never imports OpenMM.
"""

from openactive.analysis.correlation import Correlation, correlation
from openactive.analysis.defects import defect_clusters, defect_statistics, hexatic_exponent
from openactive.analysis.density import NumberVariance, number_variance
from openactive.analysis.dynamics import log_lags, msd, self_intermediate_scattering
from openactive.analysis.elastic import moduli_from_spectrum, polarized_spectrum
from openactive.analysis.fit import U2Fit, u2_fit
from openactive.analysis.order import (
    global_order,
    hexatic,
    order_timeseries,
    translational,
    voronoi_neighbours,
)
from openactive.analysis.spectrum import (
    DisplacementSpectrum,
    displacement_spectrum,
    displacements,
    mean_u2,
    nearest_site_displacements,
    site_change_series,
)
from openactive.analysis.statistics import (
    BlockEstimate,
    LogLawFit,
    Plateau,
    PowerLawFit,
    autocorrelation,
    block_error,
    integrated_autocorrelation_time,
    log_law_fit,
    mean_error,
    plateau,
    plateau_over_seeds,
    power_law_fit,
    small_q_slope,
    tau_from_autocorrelation,
)
from openactive.analysis.structure import (
    StaticStructureFactor,
    first_peak,
    radial_average,
    reciprocal_grid,
    structure_factor,
)
from openactive.analysis.system import from_system

__all__ = [
    "moduli_from_spectrum",
    "polarized_spectrum",
    "hexatic_exponent",
    "defect_clusters",
    "defect_statistics",
    "NumberVariance",
    "number_variance",
    "BlockEstimate",
    "Correlation",
    "DisplacementSpectrum",
    "LogLawFit",
    "Plateau",
    "PowerLawFit",
    "StaticStructureFactor",
    "U2Fit",
    "autocorrelation",
    "block_error",
    "correlation",
    "displacement_spectrum",
    "displacements",
    "first_peak",
    "from_system",
    "global_order",
    "hexatic",
    "integrated_autocorrelation_time",
    "log_lags",
    "log_law_fit",
    "mean_error",
    "mean_u2",
    "msd",
    "nearest_site_displacements",
    "order_timeseries",
    "plateau",
    "plateau_over_seeds",
    "power_law_fit",
    "radial_average",
    "reciprocal_grid",
    "self_intermediate_scattering",
    "site_change_series",
    "small_q_slope",
    "structure_factor",
    "tau_from_autocorrelation",
    "translational",
    "u2_fit",
    "voronoi_neighbours",
]
