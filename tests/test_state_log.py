"""The state log (scene key log_every): state.csv and the GSD frames' log/ hold, every K steps,
the energy, Psi_6, Psi_q0, <u^2> and T1 count of the state, each equal to a direct measurement
of the run's own frames; resumed, the log is the uninterrupted one's."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import openactive
from openactive.analysis import displacements, global_order, hexatic, mean_u2, translational
from openactive.crystal import reciprocal_vectors


def _scene(model: str, **kw) -> openactive.Scene:
    keys = dict(model=model, n_x=6, n_y=6, f=0.05 if model == "pabp" else 0.02, steps=60,
                output_every=20, checkpoint_every=20, log_every=20, formats=["npz", "gsd"],
                seed=4)
    return openactive.Scene(**{**keys, **kw})


def _rows(path) -> list[dict]:
    with open(path) as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize("model", ["pabp", "jtvm"])
def test_each_row_is_the_measurement_of_its_frame(tmp_path, model) -> None:
    with openactive.Simulation(_scene(model), output=tmp_path / "r") as sim:
        sim.run()
        energy_now = sim.energy()
    rows = _rows(tmp_path / "r" / "state.csv")
    traj = openactive.Trajectory.open(tmp_path / "r")
    assert [int(r["step"]) for r in rows] == list(traj.steps) == [0, 20, 40, 60]
    q0 = reciprocal_vectors(traj.box[0] / traj.n_x)[1]
    for row, frame in zip(rows, traj, strict=True):
        psi6 = global_order(hexatic(frame.positions, frame.box)[0])
        assert float(row["Psi_6"]) == pytest.approx(psi6, rel=1e-12)
        assert float(row["Psi_q0"]) == pytest.approx(
            global_order(translational(frame.positions, q0)), rel=1e-12)
        u2 = mean_u2(displacements(frame.positions[None], traj.reference))
        assert float(row["u2"]) == pytest.approx(u2, rel=1e-12)
        assert float(row["time"]) == pytest.approx(frame.time)
    assert float(rows[-1]["energy"]) == pytest.approx(energy_now, rel=1e-12)
    assert (rows[0]["t1_count"] == "0") == (model == "jtvm")  # tissues only
    import gsd.hoomd

    with gsd.hoomd.open(str(tmp_path / "r" / "trajectory.gsd")) as frames:
        logged = [float(f.log["openactive/Psi_6"][0]) for f in frames]
    np.testing.assert_allclose(logged, [float(r["Psi_6"]) for r in rows], rtol=1e-12)


def test_a_resumed_log_is_the_uninterrupted_one(tmp_path) -> None:
    with openactive.Simulation(_scene("pabp"), output=tmp_path / "whole") as sim:
        sim.run()
    sim = openactive.Simulation(_scene("pabp"), output=tmp_path / "part")
    sim.run(40)
    sim.directory.unlock()  # died after the checkpoint at 40 ...
    with open(tmp_path / "part" / "state.csv", "a") as handle:
        handle.write("50,9,9,9,9,9,,\n")  # ... and a row past it survived somehow
    with openactive.Simulation.resume(tmp_path / "part") as again:
        again.run()
    drop = "steps_per_s"  # wall-clock
    whole = [{k: v for k, v in r.items() if k != drop} for r in _rows(tmp_path / "whole" /
                                                                      "state.csv")]
    part = [{k: v for k, v in r.items() if k != drop} for r in _rows(tmp_path / "part" /
                                                                     "state.csv")]
    assert part == whole


def test_no_log_without_the_key(tmp_path) -> None:
    with openactive.Simulation(_scene("pabp", log_every=None), output=tmp_path / "r") as sim:
        sim.run()
    assert not (tmp_path / "r" / "state.csv").exists()
