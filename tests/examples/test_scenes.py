"""The study's scenes (``examples/<scene>/run.py``, science §5) at their ``smoke`` preset (the
``small`` preset with shorter runs): each runs, writes its summary and figure, and its numbers
fall inside the ranges the physics gives (not frozen values). One LocalCluster of 2 workers
serves every scene; scenes that share runs (MSD vs f, C_q0(r)) reuse them.
"""

from __future__ import annotations

import importlib
import json
import logging
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from openactive import study

distributed = pytest.importorskip("distributed")

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))

#: Bragg peaks |q0|^2 of the reference lattices: disks at phi = 1 (a^2 sqrt(3)/2 = pi (D/2)^2,
#: D = 2) and tissues of unit cells (a^2 sqrt(3)/2 = A0 = 1); q0 = 4 pi / (sqrt(3) a).
A_DISK = math.sqrt(2.0 * math.pi / math.sqrt(3.0))
A_CELL = math.sqrt(2.0 / math.sqrt(3.0))
Q0_SQ = {m: (4.0 * math.pi / (math.sqrt(3.0) * a)) ** 2
         for m, a in (("pabp", A_DISK), ("abp", A_DISK), ("jtvm", A_CELL), ("spvm", A_CELL))}


def scene(name: str):
    return importlib.import_module(f"{name}.run").SCENE


@pytest.fixture(scope="module")
def scheduler():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.ERROR)
    yield cluster.scheduler_address
    cluster.close()


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """One output root per scene that owns runs (shared by the scenes that reuse them)."""
    root = tmp_path_factory.mktemp("scenes")
    return lambda owner: root / owner


def run(name: str, scheduler, outputs) -> dict:
    s = scene(name)
    out = outputs(s.shares or s.name)
    summary = study.run_scene(s, "smoke", out, client=scheduler, progress=False)
    written = json.loads((out / name / "summary.json").read_text())
    assert written == summary
    assert summary["preset"] == "smoke" and summary["scene"] == name
    for fig in summary["figures"]:
        assert (out / name / fig).stat().st_size > 10_000  # a drawn PNG
    for part in summary["parts"].values():  # provenance of every part
        assert part["N"] and part["duration"] > 0 and part["seeds"] and part["convention"]
        assert part["run_seconds"] > 0
    assert "/tmp" not in json.dumps(summary)  # no absolute paths of this machine
    return summary


def by_f(points: list[dict]) -> dict[float, dict]:
    return {p["f"]: p for p in points}


def assert_errors(point: dict, *keys: str) -> None:
    """Each key has an error, positive and below half its value; a one-seed <u^2> whose
    steady window is shorter than 2 blocks of 3 correlation times (its linear response's) has
    none, and says so by its correlation time."""
    for k in keys:
        err = point[f"{k}_err"]
        if err is None and k in point["plateau"] and point.get("u2_correlation_time_frames"):
            test = point["plateau"][k][0]  # undecided: its blocks are too long for it
            assert test["steady"] is None, point
            assert test["block_length"] >= 3 * point["u2_correlation_time_frames"], point
            continue
        assert err is not None and 0 < err < 0.5 * max(abs(point[k]), 1e-3), (k, point)


def test_order_vs_f(scheduler, outputs):
    s = run("order_vs_f", scheduler, outputs)
    assert s["parts"]["pabp"]["convention"]["force_prefactor"] == 0.5  # the study's f
    pabp, jtvm = (by_f(s["models"][m]["points"]) for m in ("pabp", "jtvm"))
    assert s["parts"]["jtvm"]["N"] == [108]
    # solids (the study's pABP f = 0.05; jtVM f = 0.005): bond and translational order
    for p in (pabp[0.05], jtvm[0.005]):
        assert p["Psi_6"] > 0.9 and p["Psi_q0"] > 0.9, p
        assert p["plateau"]["psi_6"][0]["first"][1] > 0  # a plateau test with errors
        assert_errors(p, "Psi_6", "Psi_q0", "u2")
    # liquids (pABP f = 0.2, jtVM f = 0.08): both order parameters drop together
    for p in (pabp[0.2], jtvm[0.08]):
        assert p["Psi_6"] < 0.5 and p["Psi_q0"] < 0.5, p
        # most particles have left their sites; from the nearest site <u^2> is bounded by
        # the Voronoi cell of a site (at most a^2 / 3, its corners' distance squared)
        assert p["hopped_fraction"] > 0.5, p
        assert p["u2_nearest_site"] < p["u2"] / 10, p
    assert s["models"]["pabp"]["melting_interval"] == [0.05, 0.2]
    assert s["models"]["jtvm"]["melting_interval"] == [0.005, 0.08]
    # q0 at the first Bragg peak of the lattice (the reciprocal grid resolves it exactly)
    assert pabp[0.05]["q0_sq"] == pytest.approx(Q0_SQ["pabp"], rel=1e-2)
    assert jtvm[0.005]["q0_sq"] == pytest.approx(Q0_SQ["jtvm"], rel=2e-2)


def test_msd_vs_f(scheduler, outputs):
    s = run("msd_vs_f", scheduler, outputs)
    for model, solid, liquid in (("pabp", 0.05, 0.2), ("jtvm", 0.005, 0.08)):
        pts = by_f(s["models"][model]["points"])
        p = pts[solid]
        # arrest: the MSD saturates at 2 <u^2> (positions decorrelate about fixed sites)
        assert p["slope"] < 0.25, p
        assert 0.5 < p["arrest_ratio"] < 1.2, p
        # the liquid diffuses: slope 1, up to the persistence (~2 tau) overshoot and caging
        q = pts[liquid]
        assert 0.7 < q["slope"] < 1.4, q
        assert q["fit_range"][1] > q["fit_range"][0] > 0


def test_snapshots(scheduler, outputs):
    s = run("snapshots", scheduler, outputs)
    pts = by_f(s["points"])
    assert pts[0.1]["Psi_6"] > 0.9 and pts[0.1]["defect_fraction"] < 0.01  # solid
    assert pts[0.15]["Psi_6"] < 0.5 and pts[0.15]["defect_fraction"] > 0.1  # liquid
    # the solid's disks keep their sites; most of the liquid's have left them
    assert pts[0.1]["site_changed_fraction"] == 0.0 and pts[0.15]["site_changed_fraction"] > 0.5


def test_u2_vs_N(scheduler, outputs):
    s = run("u2_vs_N", scheduler, outputs)
    for model in ("pabp", "abp", "jtvm", "spvm"):
        m = s["models"][model]
        assert len(m["points"]) >= 2
        for p in m["points"]:
            assert p["Psi_6"] > 0.8, (model, p)  # weakly driven solids
            assert_errors(p, "u2", "u2_nearest_site")
            # no particle of a weakly driven solid changes site: both <u^2> are one number
            assert p["hopped_fraction"] == 0.0, (model, p)
            assert p["u2_nearest_site"] == pytest.approx(p["u2"], rel=1e-12)
        fit = m["fit"]
        assert fit["N_range"][0] < fit["N_range"][1]
        # weighted by the sizes' errors, or (one seed, a window shorter than 2 blocks of 3
        # correlation times at some size) unweighted, with no errors
        assert fit["weighted"] == all(p["u2_err"] is not None for p in m["points"]), model
        if fit["weighted"]:
            assert fit["u2_inf_err"] > 0 and fit["C_f_err"] > 0
        assert fit["eta"] == pytest.approx(fit["q0_sq"] * fit["C_f"] / 2, rel=1e-12)
        assert fit["q0_sq"] == pytest.approx(Q0_SQ[model], rel=2e-2)
    # pair-wise pABP: <u^2> does not grow with N beyond its errors; ABP's grows
    p = s["models"]["pabp"]["points"]
    assert abs(p[-1]["u2"] - p[0]["u2"]) < 0.15 * p[0]["u2"]
    a = s["models"]["abp"]["points"]
    # (two seeds each: errors over seeds, 1 degree of freedom, so 2 of them)
    assert a[-1]["u2"] - a[0]["u2"] > 2 * math.hypot(a[-1]["u2_err"], a[0]["u2_err"])
    # the disks are in their linear range: the same affine fit of the linear response's <u^2>,
    # with the measured errors as weights (checked against numpy.polyfit), sits beside the fit
    for model in ("pabp", "abp"):
        m = s["models"][model]
        x = np.log(np.sqrt([p["N"] for p in m["points"]]))
        lr = [p["linear_response"]["u2"] for p in m["points"]]
        w = 1 / np.array([p["u2_err"] for p in m["points"]])
        slope, offset = np.polyfit(x, lr, 1, w=w)
        pred = m["fit"]["linear_response"]
        assert pred["C_f_affine"] == pytest.approx(slope, rel=1e-9, abs=1e-15)
        assert pred["affine_offset"] == pytest.approx(offset, rel=1e-9, abs=1e-15)
        assert pred["u2_inf"] == pytest.approx(np.sum(w**2 * lr) / np.sum(w**2), rel=1e-9)
    assert "linear_response" not in s["models"]["jtvm"]["fit"]  # far outside its linear range


def test_cq0_r(scheduler, outputs):
    s = run("cq0_r", scheduler, outputs)
    for model in ("pabp", "jtvm"):
        m = s["models"][model]
        # long-range order: C_q0 levels off at exp(-|q0|^2 <u^2>_inf / 2) of the u2 fit, within
        # 4 combined standard errors and the Gaussian approximation's O((q0^2 u2 / 2)^2) < 1e-2
        assert m["tail"] > 0.7
        tol = 4 * math.hypot(m["tail_err"], m["predicted_tail_err"]) + 1e-2
        assert m["tail"] == pytest.approx(m["predicted_tail"], abs=tol), m
    for model in ("abp", "spvm"):
        m = s["models"][model]
        assert m["predicted_eta"] > 0 and m["power_law"]["range"][0] > 0
        assert m["power_law"]["slope"] < 0.05  # C_q0 does not grow with r


def test_c6_cq0_vs_f(scheduler, outputs):
    s = run("c6_cq0_vs_f", scheduler, outputs)
    for model, solid, liquid in (("pabp", 0.05, 0.2), ("abp", 0.02, 0.2)):
        pts = by_f(s["models"][model]["points"])
        assert pts[solid]["C6_tail"] > 0.8 and pts[solid]["Cq0_tail"] > 0.6, pts[solid]
        assert pts[liquid]["C6_tail"] < 0.3 and pts[liquid]["Cq0_tail"] < 0.3, pts[liquid]
        assert s["models"][model]["melting_interval"] == [solid, liquid]
    # --analyze-only (no cluster, nothing runs) gives the same numbers from the same runs
    again = study.run_scene(scene("c6_cq0_vs_f"), "smoke", outputs("c6_cq0_vs_f"),
                         progress=False, analyze_only=True)
    assert again["models"] == s["models"]
    # the tails come from the pair sums the pipeline kept per frame and bin: against a direct
    # O(N^2) pair average over the same frames, psi recomputed from the trajectory
    from openactive.analysis import hexatic, translational

    npz = sorted(outputs("c6_cq0_vs_f").rglob("analysis/correlation.npz"))
    assert len(npz) == 4  # 2 models x 2 f x 1 seed
    for path in npz:
        r = study.Run(name=path.parents[1].name, params={}, directory=path.parents[1], row={})
        tail = study.correlation_tail([r], 0.5)
        lo, hi = tail["r_range"]
        assert 0.5 * 0.5 * min(r.summary["box"]) <= lo < 0.5 * 0.5 * min(r.summary["box"]) + 0.5
        traj, box = r.trajectory(), np.array(r.summary["box"])
        direct = []
        for t in tail["frames"][0]:
            pos = np.asarray(traj.positions[t], dtype=np.float64)
            psi = np.column_stack([hexatic(pos, tuple(box))[0],
                                   translational(pos, np.asarray(r.summary["q0"]))])
            d = pos[:, None, :] - pos[None, :, :]
            d -= box * np.round(d / box)
            dist = np.hypot(d[..., 0], d[..., 1])
            pair = (dist >= lo) & (dist < hi) & ~np.eye(len(pos), dtype=bool)
            direct.append([(psi[:, c, None] * psi[None, :, c].conj()).real[pair].mean()
                           for c in (0, 1)])
        direct = np.array(direct)
        assert tail["C6"][0] == pytest.approx(direct[:, 0].mean(), abs=1e-6)
        assert tail["Cq0"][0] == pytest.approx(direct[:, 1].mean(), abs=1e-6)
        err = direct.std(axis=0, ddof=1) / math.sqrt(len(direct))
        assert tail["C6"][1] == pytest.approx(err[0], rel=1e-4, abs=1e-8)


def test_sq_over_f2(scheduler, outputs):
    s = run("sq_over_f2", scheduler, outputs)
    solid = by_f(s["models"]["pabp"]["points"])[0.1]
    abp = by_f(s["models"]["abp"]["points"])[0.05]
    assert solid["phase"] == "solid" and abp["phase"] == "solid"
    # hyperuniform pair-wise solid: S ~ q^2 (slope > 1 beyond twice the fit error)
    assert solid["sq_exponent"] - 2 * solid["sq_exponent_err"] > 1.0, solid
    # particle-wise: S(0) > 0, so the exponent is at most 0 within twice its error (the
    # linear theory's flat S; S rising towards q -> 0 while the longest modes creep is below)
    assert abp["sq_exponent"] < 2 * abp["sq_exponent_err"], abp
    for p in (solid, abp):
        assert p["fit_q_range"][0] > 0 and p["fit_shells"] >= 3
        # the fit-free linear response on the same shells: its exponent is the measured one
        # within 3 of its errors (both solids are at the linear range's edge, applied f = 0.05)
        lr = p["linear_response"]
        assert lr["in_linear_range"] and lr["fit_q_range"] == p["fit_q_range"]
        assert abs(p["sq_exponent"] - lr["sq_exponent"]) < 3 * p["sq_exponent_err"], (p, lr)
        assert lr["tau_slow"] > 0


def test_dynamics(scheduler, outputs):
    s = run("dynamics", scheduler, outputs)
    abp = by_f(s["models"]["abp"]["points"])
    pabp = by_f(s["models"]["pabp"]["points"])
    # ABP f = 0.2: a liquid; from 5 persistence times on its MSD slope is 1, up to the
    # persistent walk's 1 + 2 tau / t (< 1.25) and caging
    liquid = abp[0.2]
    assert liquid["Psi_6"] < 0.5 and not liquid["arrested"]
    assert 0.8 < liquid["msd_slope"] < 1.3, liquid
    assert liquid["msd_fit_range"][0] >= 5 * 2 * 25.0
    # the solids stay arrested over the window: F_s does not decay
    for p in (abp[0.05], pabp[0.05]):
        assert p["arrested"] and p["Fs_final"] > 0.8, p
        assert p["hopped_fraction"] == 0.0, p  # and every disk keeps its site
    assert not pabp[0.2]["arrested"]
    for p in (liquid, pabp[0.2]):  # a value, or the first lag as its upper bound
        assert (p["tau_alpha"] is None) != (p["tau_alpha_below"] is None), p
    assert s["models"]["abp"]["dynamical_melting_interval"] == [0.05, 0.2]


def test_relaxation_time_interpolates_in_log_t_or_gives_a_bound():
    relaxation_time = importlib.import_module("dynamics.run").relaxation_time
    t = 10.0 * np.arange(1, 41)
    # F_s linear in log t crosses 1/e exactly where the interpolation puts it
    tau = 123.0
    fs = math.exp(-1.0) - 0.2 * np.log(t / tau)
    value, bound = relaxation_time(t, fs)
    assert value == pytest.approx(tau, rel=1e-12) and bound is None
    # decayed before the first lag: no value, the first lag bounds it
    assert relaxation_time(t, np.exp(-t / 4.0)) == (None, 10.0)
    # never below 1/e over the window: arrested
    assert relaxation_time(t, np.full(t.size, 0.9)) == (None, None)


def test_psi6_t(scheduler, outputs):
    s = run("psi6_t", scheduler, outputs)
    for p in s["points"]:
        assert p["psi6"][0] == pytest.approx(1.0, abs=1e-9)  # the ordered start
        assert 0.5 < p["psi6"][-1] < 1.0  # disordered a little, still a solid at N = 256
        # steady, not, or undecided (None: a window shorter than 4 blocks of 3 correlation times)
        assert p["steady"] in (True, False, None) and p["plateau"]["psi_6"][0]["first"][1] > 0
        assert p["t_plateau"] is not None and p["t_plateau"] < p["t"][-1]
        assert len(p["psi6_per_seed"]) == len(p["seeds"]) >= 1  # the series is their mean
        assert np.allclose(p["psi6"], np.mean(p["psi6_per_seed"], axis=0), rtol=0, atol=1e-12)
        # from the nearest site <u^2> can only be smaller (|u - hop| <= |u|, recentring
        # lowers it further), and equal where no particle changed site
        for u2, site, hop in zip(p["u2_per_seed"], p["u2_nearest_site_per_seed"],
                                 p["hopped_fraction_per_seed"], strict=True):
            u2, site, hop = map(np.asarray, (u2, site, hop))
            assert u2.shape == site.shape == hop.shape == (len(p["t"]),)
            assert np.all(site <= u2 + 1e-12) and np.all((hop >= 0) & (hop <= 1))
            np.testing.assert_allclose(site[hop == 0], u2[hop == 0], rtol=1e-12, atol=0)
        assert p["u2_nearest_site_plateau_over_seeds"]["n_seeds"] == len(p["seeds"])


def test_melting(scheduler, outputs):
    """Both starts at each f (16 x 16 disks, 6 x 6 cells; t = 300 and 100): the ordered start
    stays ordered where the crystal is stable, the disordered start (disks: random, relaxed;
    jtVM: a melted tiling) starts disordered; where both melt, they meet."""
    s = run("melting", scheduler, outputs)
    for model in ("pabp", "abp", "jtvm"):
        m = s["models"][model]
        pts = m["points"]
        assert [p["f"] for p in pts] == sorted(p["f"] for p in pts)
        low, high = pts[0], pts[-1]
        assert low["ordered"]["Psi_6"] > 0.8  # the least driven crystal stays one
        for p in pts:
            for start in ("ordered", "disordered"):
                assert 0 <= p[start]["defect_fraction"] <= 1 and p[start]["seeds"] == 1
        assert len(m["state"]) == len(pts) and m["tau_slow"] > 0
        if model != "jtvm":  # the disks melt within the smoke preset's f; the tiling does not
            assert high["ordered"]["Psi_6"] < 0.5 and high["disordered"]["Psi_6"] < 0.5
            assert m["state"][-1] == "liquid"  # melted from the lattice, still liquid from
            assert m["melting_interval_one_sided"] is not None  # the disordered start
    assert s["models"]["jtvm"]["starts"] == {"ordered": "tiling", "disordered": "file"}
    assert {"melting.png", "melting_psi6_t.png"} <= {Path(f).name for f in s["figures"]}


def test_ramp(scheduler, outputs):
    """f ramped 0.09 -> 0.2 -> 0.09 (the study's convention, 16 x 16, t = 600): the lattice
    melts on the way up, between the ends of the ramp, and each crossing is a value the ramp
    passed through; the state log's f is the ramp's."""
    s = run("ramp", scheduler, outputs)
    (seed,) = s["seeds"]
    melts = seed["Psi_6"]["melts_at"]
    assert melts is not None and 0.09 < melts < 0.2
    assert seed["Psi_6"]["freezes_at"] is None or 0.09 <= seed["Psi_6"]["freezes_at"] < melts
    assert s["Psi_6_melts_at"] == melts and s["Psi_6_melts_at_seeds"] == 1
    assert s["f_ramp"] == [[0.0, 0.09], [300.0, 0.2], [600.0, 0.09]]
    assert {Path(f).name for f in s["figures"]} == {"ramp.png"}


def test_observables(scheduler, outputs):
    """The solids' observables (16 x 16 disks, 8 x 8 cells, t = 400, 2 seeds): a crystal's
    number variance grows slower than R^2 at these radii (its surface term), the disks' moduli
    from the spectrum are within 5 errors (and 30 %) of the Hessian's, eta_6 is small (a solid's
    C_6 barely decays), no defects in a weakly driven crystal."""
    s = run("observables", scheduler, outputs)
    for model in ("pabp", "abp", "jtvm", "spvm"):
        m = s["models"][model]
        assert m["seeds"] == 2 and 0.5 < m["sigma2_exponent"] < 2.2, (model, m)
        assert abs(m["eta6"]) < 0.1 and m["defects"]["defect_fraction"] < 0.01, (model, m)
    for model in ("pabp", "abp"):
        m = s["models"][model]
        for key in ("B", "mu"):
            want = m[f"{key}_hessian"]
            assert abs(m[key] - want) < max(5 * m[f"{key}_err"], 0.3 * want), (model, key, m)
    assert s["models"]["pabp"]["S_exponent"] > s["models"]["abp"]["S_exponent"] + 1.0
    assert "B" not in s["models"]["jtvm"]  # the tissues' centroids are not their modes
    assert [Path(f).name for f in s["figures"]] == ["observables.png"]


def test_theory(outputs):
    s = run("theory", None, outputs)
    # exact stationary samples against the exact lattice sums: z-scores of independent frames
    # are N(0, 1); 14 of them stay within 4 sigma (fixed seeds)
    assert s["n_samples"] == 14 and s["max_abs_z"] < 4.0
    for c in s["curves"]:
        assert (c["u2_inf"] is None) != (c["log_slope"] is None)
        assert c["noise"] != "stress" or c["u2_inf"] > 0  # pair-wise: a finite limit
        assert c["noise"] != "force" or c["log_slope"] > 0  # particle-wise: log growth


def test_mixed_presets_pick_each_parts_sweep_file_and_run_directory(tmp_path, monkeypatch):
    """``--paper PART``: that part runs its ``_paper.toml`` under the paper output root, the
    others their ``_<preset>.toml``; the summary says "mixed", each part its own preset, and
    the command that reproduces it."""
    calls = {}

    class FakePart:
        def __init__(self, name, preset):
            self.name, self.preset = name, preset

        def provenance(self):
            return {"preset": self.preset}

    def fake_run_part(name, sweep_file, out, override, client=None, progress=True,
                      preset="small", stream=None):
        calls[name] = (Path(sweep_file).name, Path(out), dict(override or {}), preset)
        return FakePart(name, preset)

    monkeypatch.setattr(study.parts, "run_part", fake_run_part)
    monkeypatch.chdir(tmp_path)
    here = tmp_path / "scene"
    fake = study.SceneDef(name="fake", parts={"a": here, "b": here},
                       analyze=lambda parts, preset: {"seen": sorted(parts)},
                       draw=lambda summary, arrays, out: [],
                       smoke={"a": {"scene": {"duration": 1.0}}})
    summary = study.run_scene(fake, "smoke", client=object(), paper=["b"])
    assert calls["a"] == ("a_small.toml", Path("runs/examples/fake-smoke"),
                          {"scene": {"duration": 1.0}}, "smoke")
    assert calls["b"] == ("b_paper.toml", Path("runs/examples/fake-paper"), {}, "paper")
    assert summary["preset"] == "mixed" and summary["seen"] == ["a", "b"]
    assert summary["command"].endswith("--preset smoke --paper b")
    assert {k: v["preset"] for k, v in summary["parts"].items()} == {"a": "smoke", "b": "paper"}
    assert (tmp_path / "runs/examples/fake-mixed/fake/summary.json").is_file()
    assert study.preset_label(summary) == "paper: b; smoke: a"
    # every part at paper is the paper preset, not a mix, however it was asked for
    assert study.run_scene(fake, "paper", tmp_path / "o", client=object())["preset"] == "paper"
    every = study.run_scene(fake, "small", tmp_path / "o", client=object(), paper=["a", "b"])
    assert every["preset"] == "paper" and every["command"].endswith("run.py --preset paper")
    with pytest.raises(ValueError, match="--paper c: scene 'fake' has the parts a, b"):
        study.part_presets(fake, "small", ["c"])
    with pytest.raises(ValueError, match="preset 'huge'"):
        study.part_presets(fake, "huge")


def test_analyze_only_names_the_unfinished_points_and_runs_nothing(tmp_path, monkeypatch):
    """``--analyze-only`` on a part whose runs are missing stops before any run or analysis,
    naming each unfinished point and its state, and the queue command for paper parts."""
    def no_run(*args, **kwargs):
        raise AssertionError("run_part called: --analyze-only must not run")

    monkeypatch.setattr(study.parts, "run_part", no_run)
    c6 = scene("c6_cq0_vs_f")
    with pytest.raises(study.UnfinishedRuns) as err:
        study.run_scene(c6, "smoke", tmp_path, analyze_only=True, progress=False)
    text = str(err.value)
    for model, f in (("pabp", (0.05, 0.2)), ("abp", (0.02, 0.2))):
        assert f"{model} (smoke, {tmp_path / model})" in text
        # (names write each f to the grid's width: 0.2 as 0.20 beside 0.05)
        assert all(re.search(rf"f={x}0*_seed=1 \(new\)", text) for x in f), text
    assert "paper_queue.sh" not in text  # no paper part: the queue would not run them
    with pytest.raises(study.UnfinishedRuns, match="paper_queue.sh c6_cq0_vs_f/pabp$"):
        study.run_scene(c6, "smoke", tmp_path, analyze_only=True, paper=["pabp"])
    assert not any(tmp_path.iterdir())  # nothing written


def test_results_summary_is_rebuilt_from_the_committed_runs():
    """``examples/results/summary.json`` is what make_summary.py builds from runs/*.json (no
    number typed in), each entry with its provenance."""
    make = importlib.import_module("results.make_summary")
    built = make.build()
    committed = json.loads((EXAMPLES / "results" / "summary.json").read_text())
    assert json.loads(json.dumps(built)) == committed
    u2 = json.loads((EXAMPLES / "results" / "runs" / "u2_vs_N.json").read_text())
    order = json.loads((EXAMPLES / "results" / "runs" / "order_vs_f.json").read_text())
    want = {"pabp": ("u2_inf", "u2_inf_err", "q0_sq", "melting_interval", "sq_exponent"),
            "abp": ("C_f", "C_f_err", "eta", "q0_sq", "melting_interval", "sq_exponent"),
            "jtvm": ("u2_inf", "q0_sq", "melting_interval"), "spvm": ("C_f", "eta")}
    for model, keys in want.items():
        entry = committed[model]
        assert entry["f"] == make.HEADLINE_F[model]
        for k in (*keys, "N", "duration", "seeds", "convention", "wall_s"):
            assert entry[k] is not None, (model, k)
        # each source says the preset of the part it used; the entry lists them
        presets = sorted({src["preset"] for src in entry["sources"]})
        assert set(presets) <= {"small", "paper"}
        assert entry["preset"] == (presets[0] if len(presets) == 1 else presets)
        fit = u2["models"][model]["fit"]
        if "q0_sq" in keys:
            assert entry["q0_sq"] == fit["q0_sq"]
        if "u2_inf" in keys:  # the constant with each size's shortfalls divided out; the
            assert entry["u2_inf_all_sizes"] == fit["u2_inf"]  # plain one kept beside it
            conv = entry["u2_convergence"]["sizes"]
            assert [c["N"] for c in conv] == [p["N"] for p in u2["models"][model]["points"]]
            corrected = [p["u2"] / (c["finite_size"] * c["relaxed"])
                         for p, c in zip(u2["models"][model]["points"], conv, strict=True)]
            w = [(c["finite_size"] * c["relaxed"] / p["u2_err"]) ** 2
                 for p, c in zip(u2["models"][model]["points"], conv, strict=True)]
            assert entry["u2_inf"] == pytest.approx(np.dot(w, corrected) / np.sum(w),
                                                    rel=1e-12)
        if "C_f" in keys:  # the headline is the affine law's growth rate, the study's C^f
            assert (entry["C_f"], entry["eta"]) == (fit["C_f_affine"], fit["eta_affine"])
            assert entry["C_f_chi2_dof"] == fit["affine_chi2_dof"]
            assert (entry["C_f_through_origin"], entry["eta_through_origin"]) == (
                fit["C_f"], fit["eta"])
    assert committed["pabp"]["melting_interval"] == order["models"]["pabp"]["melting_interval"]
    assert committed["pabp"]["convention"]["force_prefactor"] == 0.5
    assert committed["spvm"]["convention"]["D_r"] == pytest.approx(0.2)  # 1/tau, the study's
