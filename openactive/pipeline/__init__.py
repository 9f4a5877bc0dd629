"""The analysis application: ``openactive analyze DIR`` on one run directory.

:mod:`openactive.analysis` is the library (measurements on frames, no files); this package is
the application that reads a run directory, picks the frames, runs one function per
measurement (:mod:`openactive.pipeline.measurements`), and writes ``DIR/analysis/``::

    analysis/summary.json          scalars: Psi_6, Psi_q0, q0, |q0|, <u^2>, frames used, the
                                   options (q_max, ...); paths relative to DIR, none absolute
    analysis/structure.npz         q (M, 2), S (M,), q_radial, S_radial, q0
    analysis/spectrum.npz          q (N-1, 2), u2q, q_radial, u2q_radial, u2
    analysis/order.npz             frames, Psi_6, Psi_q0 (per frame), and psi6, psi_q0, z,
                                   positions of the last static frame
    analysis/correlation.npz       r, C6, Cq0
    analysis/dynamics.npz          lags [frames], t [time], msd, Fs, k
    analysis/timeseries.npz        frames, t, psi6 (|<psi_6>| per frame)
    analysis/*.png, movie.gif      the figures

Which frames feed which measurement: static averages (S(q), <|u_q|^2>, <u^2>, psi_6, psi_q0,
Psi_x, C_x(r)) use the *steady window*, the frames with index >= ``steady_fraction * T``
(default the second half of the run), evenly subsampled to at most ``max_frames``; C_x(r) uses
at most ``correlation_frames`` of them; the psi_6(t) time series uses up to ``max_frames``
frames spread over the whole run; MSD and F_s use every frame of the steady window; the movie
up to ``movie_frames`` frames over the whole run. S(q) reaches ``q_max``, by default
:data:`Q_MAX_MARGIN` times the first Bragg peak ``4 pi / (sqrt(3) a)`` of the run's reference
lattice, so q0 is found for disks, tissues and the harmonic lattice alike.
"""

from openactive.pipeline.frames import STATIC_FRAMES, STEADY_FRACTION, spread, steady_window
from openactive.pipeline.run import (
    DEFAULT_WHAT,
    Q_MAX_MARGIN,
    WHAT,
    analyze_run,
    default_q_max,
    validate_what,
)

__all__ = ["DEFAULT_WHAT", "Q_MAX_MARGIN", "STATIC_FRAMES", "STEADY_FRACTION", "WHAT",
           "analyze_run", "default_q_max", "spread", "steady_window", "validate_what"]
