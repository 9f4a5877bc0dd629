"""analyze_run on a synthetic run directory written here (layout of trajectory/reader.py)."""

import json

import numpy as np
import pytest

from openactive.crystal import triangular_lattice
from openactive.errors import SimulationError
from openactive.pipeline import DEFAULT_WHAT, WHAT, analyze_run


def write_run(directory, n_x=16, n_y=16, frames=8, amp=0.05, seed=0, model="pabp", pos=None):
    """A fluctuating crystal: lattice sites plus small random displacements (or the
    ``(frames, N, 2)`` positions ``pos``)."""
    a = 1.9046
    r0, box = triangular_lattice(n_x, n_y, a)
    rng = np.random.default_rng(seed)
    if pos is None:
        pos = r0[None] + amp * rng.standard_normal((frames,) + r0.shape)
    frames = len(pos)
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "scene.toml").write_text(f'model = "{model}"\nseed = 1\n')
    np.savez(directory / "reference.npz", r0=r0, box=np.array(box), n_x=n_x, n_y=n_y)
    (directory / "frames").mkdir(exist_ok=True)
    np.savez(
        directory / "frames" / "000000.npz",
        step=np.arange(frames) * 100,
        time=np.arange(frames) * 1.0,
        positions=pos,
        angles=rng.uniform(0, 2 * np.pi, (frames, len(r0))),
    )
    return r0, box, pos


def test_default_analysis_writes_everything(tmp_path):
    run = tmp_path / "run"
    r0, box, pos = write_run(run)
    summary = analyze_run(run, progress=False)
    out = run / "analysis"
    for name in ("structure", "spectrum", "order", "correlation", "dynamics", "timeseries"):
        assert (out / f"{name}.npz").is_file()
    for png in (
        "structure_factor",
        "displacement_spectrum",
        "snapshots",
        "correlations",
        "dynamics",
        "timeseries",
    ):
        assert (out / f"{png}.png").stat().st_size > 1000
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk == summary
    assert summary["what"] == list(DEFAULT_WHAT)
    # a crystal: strong order, q0 on the first Bragg shell, <u^2> = 2 amp^2 (1 - 1/N)
    assert summary["Psi_6"] > 0.9 and summary["Psi_q0"] > 0.9
    assert summary["q0_abs"] == pytest.approx(4 * np.pi / (1.9046 * np.sqrt(3)), rel=1e-9)
    assert summary["u2"] == pytest.approx(2 * 0.05**2, rel=0.1)
    assert summary["steady_window"] == [4, 7]
    assert not list(out.glob(".*tmp*"))  # atomic writes leave no temporary file
    with np.load(out / "dynamics.npz") as d:
        assert d["t"].tolist() == d["lags"].tolist()  # frames 1.0 apart
        # uncorrelated frames: MSD = 2 (2 amp^2)(1 - 1/N) at every lag
        np.testing.assert_allclose(d["msd"], 4 * 0.05**2, rtol=0.1)
    with np.load(out / "correlation.npz") as c:
        assert np.nanmin(c["Cq0"]) > 0.8


def test_what_subset_and_movie(tmp_path):
    run = tmp_path / "run"
    write_run(run, n_x=8, n_y=8, frames=4)
    summary = analyze_run(run, what=["movie", "timeseries"], progress=False)
    assert summary["what"] == ["timeseries", "movie"]
    out = run / "analysis"
    assert (out / "movie.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert not (out / "structure.npz").exists()
    # a later analysis of another measurement keeps the earlier ones in "what"
    again = analyze_run(run, what=["order"], progress=False, figures=False)
    assert again["what"] == ["order", "timeseries", "movie"]
    assert "Psi_6" in again and "psi6_timeseries_last" in again


def test_timeseries_defects_u2_and_hops(tmp_path):
    """Frames with known answers: the lattice (no defect, <u^2> = 0), the lattice shifted
    with a wave u_i = A cos(q.r_i^0) e_x on a lattice wavevector (no defect, <u^2> = A^2 / 2
    exactly, the shift being drift), the wave with one row moved on by 2 sites and one
    particle swapped with its neighbour (a perfect crystal again: no defect, and <u^2> from
    the nearest sites that of the wave), and Poisson points, whose Voronoi cells are
    hexagons with probability 0.29447 (the Poisson-Voronoi value)."""
    n_x = n_y = 32
    a = 1.9046
    r0, box = triangular_lattice(n_x, n_y, a)
    q = 2 * np.pi * 3 / box[0]
    wave = r0 + np.array([0.3, -0.2]) + np.column_stack([0.1 * np.cos(q * r0[:, 0]),
                                                         np.zeros(len(r0))])
    slipped = wave.copy()
    slipped[5 * n_x:6 * n_x] += [2 * a, 0.0]  # row 5 on by two sites (periodic in x)
    slipped[[0, 1]] = slipped[[1, 0]]  # particles 0 and 1 swap sites
    poisson = np.random.default_rng(4).uniform(0, 1, r0.shape) * np.array(box)
    run = tmp_path / "run"
    write_run(run, n_x=n_x, n_y=n_y, pos=np.stack([r0, wave, slipped, poisson]))
    analyze_run(run, what=["timeseries"], progress=False, figures=False)
    with np.load(run / "analysis" / "timeseries.npz") as ts:
        assert ts["frames"].tolist() == [0, 1, 2, 3]
        assert ts["defect_fraction"][:3].tolist() == [0.0, 0.0, 0.0]
        # hops: none, none, the row and the two swapped particles
        np.testing.assert_array_equal(ts["hopped_fraction"][:3], [0, 0, (n_x + 2) / len(r0)])
        # from the nearest site, each particle keeps a wave value (the swap trades two):
        # the same <u^2> as the wave's
        np.testing.assert_allclose(ts["u2_nearest_site"][:3], [0.0, 0.1**2 / 2, 0.1**2 / 2],
                                   atol=1e-12)
        # from the sites, the row's 2a counts: <u^2> grows by (2a)^2 n_x / N minus its drift
        assert ts["u2"][2] > ts["u2"][1] + 0.9 * (2 * a) ** 2 * n_x / len(r0)
        np.testing.assert_allclose(ts["u2"][:2], [0.0, 0.1**2 / 2], atol=1e-12)
        assert ts["psi6"][0] == pytest.approx(1.0, abs=1e-12)
        # 1024 cells: binomial error sqrt(0.294 * 0.706 / 1024) = 0.014 (scatter over 10
        # seeds: 0.016, mean 0.705); 4 such errors
        assert ts["defect_fraction"][3] == pytest.approx(1 - 0.29447, abs=0.065)


def test_unknown_name_lists_the_valid_ones(tmp_path):
    with pytest.raises(ValueError) as err:
        analyze_run(tmp_path, what=["structure", "sq"], progress=False)
    assert "'sq'" in str(err.value)
    for name in WHAT:
        assert name in str(err.value)


def test_missing_and_corrupt_directories(tmp_path):
    with pytest.raises(SimulationError, match="does not exist"):
        analyze_run(tmp_path / "nowhere", progress=False)
    run = tmp_path / "run"
    write_run(run, n_x=4, n_y=4, frames=2)
    (run / "frames" / "000000.npz").write_bytes(b"not an npz")
    with pytest.raises(SimulationError, match="corrupt"):
        analyze_run(run, progress=False)


def test_nan_frame_is_reported(tmp_path):
    run = tmp_path / "run"
    r0, box, pos = write_run(run, n_x=4, n_y=4, frames=3)
    pos[2, 5] = np.nan
    np.savez(run / "frames" / "000000.npz", step=np.arange(3), time=np.arange(3.0), positions=pos)
    with pytest.raises(SimulationError, match="frame 2"):
        analyze_run(run, progress=False)


def test_q_max_option_and_command_line(tmp_path):
    from openactive.cli import main
    from openactive.crystal import bragg_peak
    from openactive.pipeline import Q_MAX_MARGIN

    run = tmp_path / "run"
    write_run(run, n_x=8, n_y=8, frames=4)
    summary = analyze_run(run, what=["structure"], progress=False, figures=False)
    assert summary["options"]["q_max"] == pytest.approx(Q_MAX_MARGIN * bragg_peak(1.9046))
    with np.load(run / "analysis" / "structure.npz") as s:
        assert np.hypot(*s["q"].T).max() <= Q_MAX_MARGIN * bragg_peak(1.9046) * (1 + 1e-12)
    assert main(["analyze", str(run), "-q", "--what", "structure", "--q-max", "2.5"]) == 0
    on_disk = json.loads((run / "analysis" / "summary.json").read_text())
    assert on_disk["options"]["q_max"] == 2.5
    with np.load(run / "analysis" / "structure.npz") as s:
        assert np.hypot(*s["q"].T).max() <= 2.5
    with pytest.raises(ValueError, match="q_max"):
        analyze_run(run, what=["structure"], progress=False, q_max=-1.0)
