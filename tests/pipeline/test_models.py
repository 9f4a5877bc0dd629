"""analyze_run on a weakly driven solid of every model, run through ``openactive.Simulation``:
the default q_max comes from the run's lattice, so q0 is found at its first Bragg peak and both
Psi_6 and Psi_q0 see the crystal (a fixed q_max = 5 missed the tissues' peak at 6.75
and the harmonic lattice's at 7.26)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import openactive
from openactive.crystal import bragg_peak
from openactive.pipeline import Q_MAX_MARGIN, analyze_run

_SHORT = dict(n_x=8, n_y=8, steps=300, output_every=50, checkpoint_every=300, seed=3)

SOLIDS = {
    "abp": dict(model="abp", f=0.01, **_SHORT),
    "pabp": dict(model="pabp", f=0.02, **_SHORT),
    "jtvm": dict(model="jtvm", f=0.005, **_SHORT),
    "spvm": dict(model="spvm", f=0.005, **_SHORT),
    "lattice": dict(model="lattice", noise="stress", sigma=0.05, **_SHORT),
}


@pytest.mark.parametrize("model", sorted(SOLIDS))
def test_weakly_driven_solid_is_ordered_at_its_bragg_peak(model, tmp_path):
    directory = tmp_path / model
    openactive.Simulation(openactive.Scene(**SOLIDS[model]), output=directory).run()
    summary = analyze_run(directory, what=["structure", "order"], progress=False,
                          figures=False)
    traj = openactive.Trajectory.open(directory)
    a = traj.box[0] / traj.n_x  # the reference lattice's spacing
    peak = bragg_peak(a)
    assert summary["options"]["q_max"] == pytest.approx(Q_MAX_MARGIN * peak, rel=1e-12)
    assert summary["Psi_6"] > 0.9
    assert summary["Psi_q0"] > 0.9
    # q0 is a reciprocal-lattice vector of the reference sites: on the box grid, exactly |b|
    assert summary["q0_abs"] == pytest.approx(peak, rel=1e-9)
    np.testing.assert_allclose(np.abs(np.exp(1j * traj.reference @ np.array(summary["q0"]))
                                      .mean()), 1.0, rtol=1e-9)
    # no absolute path of this machine in the summary
    text = (directory / "analysis" / "summary.json").read_text()
    assert str(tmp_path) not in text and "directory" not in json.loads(text)
    assert all(not f.startswith("/") for f in summary["files"])
