"""The main job's closing summary: the small-q slope fit against exact power laws, and
run_summary / format_summary on real run directories (disks and a tissue)."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive.analysis import global_order, hexatic, small_q_slope
from openactive.summary import format_summary, run_summary
from openactive.tissue import new_edges

Q = np.linspace(0.05, 2.0, 60)


def test_slope_of_exact_power_laws():
    fit = small_q_slope(Q, 0.37 * Q**2, n_shells=8)
    assert abs(fit["slope"] - 2.0) < 1e-12 and fit["slope_error"] < 1e-12
    assert abs(fit["amplitude"] - 0.37) < 1e-12
    assert fit["q_range"] == [Q[0], Q[7]] and fit["n_shells"] == 8
    flat = small_q_slope(Q, np.full_like(Q, 0.8), n_shells=8)
    assert abs(flat["slope"]) < 1e-12 and abs(flat["amplitude"] - 0.8) < 1e-12
    # shells with S = 0 (or q = 0) cannot enter a log fit: the next ones are taken
    S = 2.0 * Q**2
    S[:2] = 0.0
    assert small_q_slope(np.r_[0.0, Q], np.r_[1.0, S], 5)["q_range"] == [Q[2], Q[6]]


def test_slope_error_matches_the_scatter():
    # log-normal scatter sigma per shell: the slope's standard error is
    # sigma / sqrt(sum (x - xbar)^2); over 400 draws the slopes scatter by that much
    rng = np.random.default_rng(7)
    sigma, n = 0.1, 10
    x = np.log(Q[:n])
    expected = sigma / np.sqrt(np.sum((x - x.mean()) ** 2))
    fits = [small_q_slope(Q, 0.5 * Q**2 * np.exp(sigma * rng.standard_normal(Q.size)), n)
            for _ in range(400)]
    slopes = np.array([f["slope"] for f in fits])
    errors = np.array([f["slope_error"] for f in fits])
    assert abs(slopes.mean() - 2.0) < 4 * expected / np.sqrt(400)
    assert abs(slopes.std() / expected - 1) < 0.15  # 400 draws: ~3.5% standard error
    assert abs(np.sqrt(np.mean(errors**2)) / expected - 1) < 0.05


def test_slope_rejects_bad_input():
    with pytest.raises(ValueError, match="n_shells"):
        small_q_slope(Q, Q, n_shells=2)
    with pytest.raises(ValueError, match="3 shells"):
        small_q_slope(Q[:5], np.r_[0.0, 0.0, 0.0, 1.0, 1.0], n_shells=5)
    with pytest.raises(ValueError, match="matching"):
        small_q_slope(Q, Q[:-1])


def test_verdicts_know_the_model_s_prediction_and_say_when_the_fit_decides_nothing():
    base = {"model": "pabp", "N": 64, "time": 1.0, "frames": [1, 2], "n_frames": 3,
            "Psi_6": 0.9, "Psi_q0": 0.8, "u2": 0.01, "files": ["a.png"],
            "expected_exponent": 2}

    def text(slope, err, **kw):
        fit = {"slope": slope, "slope_error": err, "amplitude": 1.0, "q_range": [0.1, 0.3],
               "n_shells": 10}
        return format_summary({**base, **kw, "S_small_q": fit})

    assert "S ~ q^2, hyperuniform, as pabp's pair-wise forcing predicts" in text(2.28, 0.11)
    assert "not what pabp's pair-wise forcing predicts" in text(0.05, 0.1)  # a melted run?
    assert "inconclusive" in text(0.9, 0.1)
    assert "inconclusive" in text(1.0, 1.0)  # near both within its error
    # a jtVM of 144 cells: 0.68 +/- 0.25 is neither 2 nor 0 (the wrong verdict said "flat")
    jtvm = text(0.68, 0.25, model="jtvm", expected_exponent=2)
    assert "inconclusive" in jtvm and "particle-wise" not in jtvm
    abp = text(0.1, 0.1, model="abp", expected_exponent=0)
    assert "S(0) > 0, not hyperuniform, as abp's particle-wise forcing predicts" in abp
    out = text(1.9, 0.1)
    assert "Psi_6 = 0.900" in out and "q^(1.90 +/- 0.10)" in out and "[0.1, 0.3]" in out


def test_each_family_predicts_the_small_q_exponent():
    from openactive.registry import family

    cases = {("pabp", ()): 2, ("abp", ()): 0, ("jtvm", ()): 2, ("spvm", ()): 0,
             ("lattice", (("noise", "stress"),)): 2, ("lattice", (("noise", "force"),)): 0,
             ("lattice", (("noise", "fdt"), ("T1", 0.0))): 2,
             ("lattice", (("noise", "fdt"), ("T1", 0.1))): 0}
    for (model, keys), exponent in cases.items():
        assert family(model).small_q_exponent({"model": model, **dict(keys)}) == exponent


def test_run_summary_of_a_disk_run(tmp_path):
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1, seed=1, steps=200,
                             output_every=20, checkpoint_every=100)
    with openactive.Simulation(scene, output=tmp_path) as sim:
        sim.run()
    summary = run_summary(tmp_path, max_frames=4)
    traj = openactive.Trajectory.open(tmp_path)
    assert summary["N"] == 64 and summary["n_frames"] == len(traj) == 11
    assert summary["frames"] == [5, 7, 8, 10]  # 4 frames spread over the second half
    direct = np.mean([global_order(hexatic(traj.positions[t], traj.box)[0])
                      for t in summary["frames"]])
    assert abs(summary["Psi_6"] - direct) < 1e-12
    u = traj.positions[summary["frames"]] - traj.reference
    u -= u.mean(axis=1, keepdims=True)
    assert abs(summary["u2"] - np.mean(np.sum(u**2, axis=2))) < 1e-12
    assert 0 < summary["Psi_q0"] <= 1 and summary["S_small_q"]["n_shells"] == 10
    for name in ("snapshot.png", "structure_factor.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    text = format_summary(summary)
    assert text.startswith("openactive: pabp N = 64") and "small-q S(q) ~ q^(" in text


def test_the_closing_summary_and_analyze_report_one_psi6(tmp_path):
    """One run, one Psi_6: the summary ``openactive run`` prints and ``analyze`` average the
    same frames (``pipeline.frames.STATIC_FRAMES`` of the steady window) the same way."""
    from openactive.pipeline import analyze_run
    from openactive.pipeline.frames import STATIC_FRAMES

    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, f=0.1, seed=3, steps=1400,
                             output_every=10, checkpoint_every=700)
    with openactive.Simulation(scene, output=tmp_path) as sim:
        sim.run()
    closing = run_summary(tmp_path, figures=False)
    analysed = analyze_run(tmp_path, ["order", "spectrum"], progress=False, figures=False)
    assert len(closing["frames"]) == STATIC_FRAMES == len(analysed["static_frames"])
    assert closing["frames"] == analysed["static_frames"]
    for key in ("Psi_6", "Psi_q0", "u2"):
        assert closing[key] == pytest.approx(analysed[key], rel=1e-12), key


def test_run_summary_of_a_tissue_draws_polygons(tmp_path):
    scene = openactive.Scene(model="jtvm", n_x=6, n_y=6, f=0.6, dt=0.01, seed=2, steps=400,
                             output_every=100, checkpoint_every=200)
    with openactive.Simulation(scene, output=tmp_path) as sim:
        sim.run()
    traj = openactive.Trajectory.open(tmp_path)
    if traj.cells is None:
        pytest.skip("the vertex engine does not fill Frame.cells yet")
    summary = run_summary(tmp_path)
    assert summary["model"] == "jtvm" and summary["N"] == 36
    assert (tmp_path / "snapshot.png").stat().st_size > 5000
    t1 = new_edges(traj.cells[-2], traj.cells[-1])
    before = {tuple(sorted(e)) for row in traj.cells[-2] for e in zip(
        row[row >= 0], np.roll(row[row >= 0], -1), strict=True)}
    assert all(tuple(e) not in before for e in t1.tolist())


def test_the_readme_quotes_what_the_main_job_prints(tmp_path, capsys, monkeypatch):
    """`openactive run` on the embedded default scene is deterministic: the README's quoted
    closing summary is what it prints (every line but the figures' paths)."""
    import re
    from pathlib import Path

    from openactive.cli import main

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = re.search(r"```\n(openactive: pabp N = .*?)```", readme, flags=re.S)
    assert block, "README lacks the main job's quoted output"
    monkeypatch.chdir(tmp_path)
    assert main(["run", "-q"]) == 0
    printed = [line for line in capsys.readouterr().out.splitlines()
               if not line.strip().startswith("figures:")]
    assert printed == block.group(1).rstrip("\n").splitlines()
