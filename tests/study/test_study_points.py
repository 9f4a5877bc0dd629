"""The measurements of a grid point (:mod:`openactive.study.points`) on synthetic runs whose
analysis is known exactly: order parameters over seeds with their errors and plateau tests,
the pair-averaged tail of C(r), and the linear response and linear range of a scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

from openactive import study, theory


def order_summary(q0=(1.0, 2.0), defects=0.0) -> dict:
    return {"box": [20.0, 17.32], "n_x": 10, "q0": list(q0), "defect_fraction": defects}


def test_order_point_over_seeds(make_run):
    rng = np.random.default_rng(1)
    psi6 = [0.9 + 0.01 * rng.standard_normal(50) for _ in range(2)]
    psiq = [0.8 + 0.01 * rng.standard_normal(50) for _ in range(2)]
    runs = [make_run(f"seed={k}", order_summary(q0=(1.0, k), defects=0.1 * k),
                     order={"Psi_6": psi6[k], "Psi_q0": psiq[k]}) for k in range(2)]
    out = study.order_point(runs)
    means = [x.mean() for x in psi6]
    assert out["Psi_6"] == pytest.approx(np.mean(means), rel=1e-14)
    assert out["Psi_6_err"] == pytest.approx(np.std(means, ddof=1) / math.sqrt(2), rel=1e-12)
    assert out["Psi_6_error"] == "standard error over 2 seeds"
    assert out["Psi_q0"] == pytest.approx(np.mean([x.mean() for x in psiq]), rel=1e-14)
    assert out["plateau"]["psi_6"] == [study.plateau_halves(x) for x in psi6]
    assert out["plateau_over_seeds"]["psi_6"] == study.plateau_seeds(out["plateau"]["psi_6"])
    assert out["steady"] is out["plateau_over_seeds"]["psi_6"]["steady"]
    assert "u2" not in out  # analyzed without a steady window: no displacements
    assert out["q0_sq"] == pytest.approx(1.5, rel=1e-14)  # the mean of |q0|^2 = 1 and 2
    assert out["defect_fraction"] == pytest.approx(0.05)


def test_order_point_of_one_seed_has_block_errors(make_run):
    psi6 = np.linspace(0.5, 0.7, 40)
    run = make_run("seed=1", order_summary(), order={"Psi_6": psi6, "Psi_q0": psi6 / 2})
    out = study.order_point([run])
    assert out["Psi_6"] == pytest.approx(psi6.mean())
    assert out["Psi_6_err"] == pytest.approx(study.block_mean(psi6)[1], rel=1e-14)
    assert out["Psi_6_error"].startswith("block error")
    assert out["steady"] is False  # a steady rise of 0.2 across the window


def correlation(counts: np.ndarray, sums: np.ndarray, dr: float) -> dict:
    n_bins = counts.shape[1]
    return {"r": (np.arange(n_bins) + 0.5) * dr, "C6": sums[0, :, 0] / counts[0],
            "Cq0": sums[0, :, 1] / counts[0], "dr": np.float64(dr),
            "frames": np.arange(counts.shape[0]), "pair_counts": counts, "pair_sums": sums}


def test_correlation_tail_is_the_pair_average_over_whole_bins(make_run):
    rng = np.random.default_rng(0)
    box, dr, n_bins = [20.0, 18.0], 0.5, 18  # r_max = 9: bins up to 9
    counts = rng.integers(1, 50, size=(3, n_bins)).astype(float)
    sums = rng.uniform(0.0, 1.0, size=(3, n_bins, 2)) * counts[..., None]
    run = make_run("seed=1", {"box": box}, correlation=correlation(counts, sums, dr))
    tail = study.correlation_tail([run], 0.5)
    k = math.ceil(0.5 * 9.0 / dr)  # the first whole bin at or beyond r_max / 2 = 4.5
    assert tail["r_range"] == [k * dr, n_bins * dr]
    per_frame = sums[:, k:].sum(axis=1) / counts[:, k:].sum(axis=1)[:, None]
    for c, key in enumerate(("C6", "Cq0")):
        assert tail[key][0] == pytest.approx(per_frame[:, c].mean(), rel=1e-13)
        assert tail[key][1] == pytest.approx(per_frame[:, c].std(ddof=1) / math.sqrt(3),
                                             rel=1e-12)
    assert tail["n_frames"] == 3 and tail["frames"] == [[0, 1, 2]]
    # two seeds: their frames pooled
    other = make_run("seed=2", {"box": box}, correlation=correlation(counts, sums * 0.5, dr))
    both = study.correlation_tail([run, other], 0.5)
    assert both["n_frames"] == 6
    assert both["C6"][0] == pytest.approx(0.75 * per_frame[:, 0].mean(), rel=1e-13)
    with pytest.raises(ValueError, match="holds no whole bin"):
        study.correlation_tail([run], 1.5)
    wide = make_run("wide", {"box": [30.0, 30.0]}, correlation=correlation(counts, sums, dr))
    with pytest.raises(ValueError, match="different ranges"):
        study.correlation_tail([run, wide], 0.5)


def test_correlation_tail_needs_the_pair_sums(make_run):
    data = correlation(np.ones((1, 4)), np.ones((1, 4, 2)), 1.0)
    del data["pair_counts"]
    run = make_run("old", {"box": [8.0, 8.0]}, correlation=data)
    with pytest.raises(ValueError, match="openactive analyze .* --what correlation"):
        study.correlation_tail([run])


def test_the_linear_response_of_a_scene_is_its_familys():
    disk = {"model": "pabp", "n_x": 8, "n_y": 8, "f": 0.1, "force_prefactor": 0.5, "tau": 25.0}
    lr = study.linear_response(disk)
    ref = theory.DiskLinearResponse(8, 8, 0.1, 25.0, "pabp", prefactor=0.5)
    assert lr.u2 == pytest.approx(ref.u2, rel=1e-12)
    assert study.applied_f(disk) == pytest.approx(0.05)
    assert study.in_linear_range(disk)  # applied 0.05: the disks' edge, included
    assert not study.in_linear_range({**disk, "f": 0.2})
    # tissues: the family applies force_prefactor to f itself
    tissue = {"model": "spvm", "n_x": 6, "n_y": 6, "f": 1e-4, "force_prefactor": 0.5,
              "tau": 5.0, "D_r": 0.2}
    ref = theory.VertexLinearResponse(6, 6, 0.5e-4, 5.0, "spvm", D_r=0.2)
    assert study.linear_response(tissue).u2 == pytest.approx(ref.u2, rel=1e-12)
    assert study.in_linear_range(tissue) and not study.in_linear_range({**tissue, "f": 1e-3})
    # a Scene object gives the same as its keys
    import openactive

    scene = openactive.Scene(model="spvm", n_x=6, n_y=6, f=1e-4, force_prefactor=0.5, tau=5.0,
                             D_r=0.2, dt=0.01, steps=10)
    assert study.linear_response(scene).u2 == pytest.approx(ref.u2, rel=1e-12)
    assert study.applied_f(scene) == pytest.approx(0.5e-4)
