"""Figures (matplotlib, PNG; GIF/MP4 movies). They take arrays and never compute physics;
matplotlib is imported lazily inside the functions, on an Agg canvas (no pyplot backend
change)."""

from openactive.figures._common import Labels, save
from openactive.figures.correlations import plot_correlations
from openactive.figures.dynamics import plot_dynamics, plot_fs, plot_msd, plot_order_timeseries
from openactive.figures.movie import write_movie
from openactive.figures.ramp import plot_ramp
from openactive.figures.snapshots import (
    plot_coordination,
    plot_phase,
    plot_site_changes,
    plot_snapshots,
)
from openactive.figures.spectra import plot_displacement_spectrum, plot_structure_factor

__all__ = [
    "Labels",
    "plot_coordination",
    "plot_correlations",
    "plot_displacement_spectrum",
    "plot_dynamics",
    "plot_fs",
    "plot_msd",
    "plot_order_timeseries",
    "plot_phase",
    "plot_ramp",
    "plot_site_changes",
    "plot_snapshots",
    "plot_structure_factor",
    "save",
    "write_movie",
]
