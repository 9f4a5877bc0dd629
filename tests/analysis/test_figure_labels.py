"""Figures a referee accepts: a title with model, N, f and t on per-run figures, units on the
axes, readable log ticks, C(r) on log-spaced bins, the MSD with its 2 <u^2> plateau, F_s with
its k, the steady window on |psi_6|(t), the S(q) fit range in the legend."""

from __future__ import annotations

import numpy as np

from openactive.figures import (
    Labels,
    plot_correlations,
    plot_displacement_spectrum,
    plot_dynamics,
    plot_order_timeseries,
)
from openactive.figures.correlations import log_binned
from openactive.figures.summary import plot_structure_factor_fit

L = Labels(title="pabp N = 1024, f = 0.1 (applied 0.05), t = 1000", length="D/2")


def test_log_binning_averages_within_log_spaced_bins() -> None:
    r = np.arange(1.0, 101.0)
    x, y = log_binned(r, 2.0 * r, per_decade=4)
    assert len(x) == 8 and np.all(np.diff(x) > 0)  # 2 decades, 4 bins each (one empty)
    np.testing.assert_allclose(y, 2.0 * x)  # the mean of a line is the line at the mean r
    assert np.all(np.diff(np.log10(x))[1:-1] > 0.15)  # log-spaced, not crowded


def test_per_run_figures_carry_title_and_units() -> None:
    q = np.geomspace(0.1, 2.0, 50)
    ax = plot_displacement_spectrum(q, 3.0 + 0 * q, q_radial=q[::5], u2q_radial=3.0 + 0 * q[::5],
                                    labels=L)
    assert ax.figure._suptitle.get_text() == L.title
    assert ax.get_xlabel() == "$|q|$ [1/(D/2)]" and "(D/2)$^2$" in ax.get_ylabel()
    guides = {line.get_label(): line for line in ax.get_lines()}
    assert {r"$\propto q^0$", r"$\propto q^{-2}$", "radial average"} <= set(guides)
    # the guides start at the radial average's smallest shell, through the data
    assert guides[r"$\propto q^0$"].get_ydata()[0] == 3.0
    r = np.linspace(1.0, 30.0, 300)
    ax = plot_correlations(r, {"C6": 0.96 + 0.01 * np.sin(r)}, labels=L)
    assert ax.get_xlabel() == "$r$ [D/2]"
    minor = ax.yaxis.get_minor_formatter()  # less than a decade: plain numbers at 2 and 5
    assert type(minor).__name__ == "FuncFormatter" and minor(0.95, 0) == "0.95"


def test_dynamics_timeseries_and_fit_figures_say_what_they_show() -> None:
    t = np.geomspace(10, 500, 20)
    fig = plot_dynamics(t, 6e-3 * (1 - np.exp(-t / 50)), np.exp(-t / 1e4), u2=3.04e-3,
                        k=[np.pi, 0.0], labels=L)
    msd, fs = fig.axes
    labels = [line.get_label() for line in msd.get_lines()]
    assert any("2\\langle u^2\\rangle$ = 0.00608" in x for x in labels)
    assert fs.get_lines()[0].get_label() == r"$|k|$ = 3.14 / (D/2)"
    assert msd.get_xlabel() == "$t$ [time]" and fig._suptitle.get_text() == L.title
    ax = plot_order_timeseries(np.arange(10.0), np.ones(10), steady_from=5.0, labels=L)
    assert "steady window" in [h.get_label() for h in ax.get_legend().legend_handles]
    fit = {"slope": 2.28, "slope_error": 0.11, "amplitude": 1.0, "q_range": [0.1, 0.37],
           "n_shells": 10}
    ax = plot_structure_factor_fit(np.geomspace(0.1, 3, 30), np.geomspace(1e-6, 1, 30), fit,
                                   labels=L)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("over q in [0.1, 0.37] (10 shells)" in x for x in texts)
