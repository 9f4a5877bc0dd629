"""Shared driver of the study's scenes (SPEC §5): ``examples/<scene>/run.py`` uses it.

A scene is one or more *parts*, each a sweep file ``<part>_<preset>.toml`` next to the scene's
``run.py`` (or in the scene whose runs it shares), run with :class:`openactive.Sweep` into
``OUT/<part>/`` (one run directory per point, analysed by ``openactive analyze``). The scene's
``analyse`` then turns the runs' ``analysis/`` files into its numbers (each with a statistical
error and, for fits, the fit range) and its ``draw`` into figures (drawing only), written to
``OUT/<scene>/summary.json`` and ``OUT/<scene>/*.png``. ``--publish`` copies the figures into
the scene's directory and the summary into ``examples/results/runs/<scene>.json``.

Presets: ``small`` (2 cores, 1-3 minutes) and ``paper`` (the study's sizes; a cluster's job,
``--scheduler tcp://HOST:8786``) are files; ``smoke`` is ``small`` with the scene's ``SMOKE``
overrides (shorter, for the test suite, ``tests/examples/test_scenes.py``). ``--paper PART ...``
runs the named parts at ``paper`` and the rest at ``--preset``: a scene whose paper runs are
done for some models only still has its figure and summary, with each part's preset in its
provenance and the summary's ``"preset"`` ``"mixed"``. Without ``-o``, each part's runs live
under the default output of its own preset, so paper runs are found again whatever the mix.
``--analyse-only`` runs nothing: it analyses the finished runs, or stops naming the points
that are not finished (:class:`UnfinishedRuns`).

Statistics used by every scene:

- :func:`block_error`: mean of a (correlated) time series and the standard error of the mean
  of ``n_blocks`` consecutive block averages, std(blocks, ddof=1) / sqrt(n_blocks).
- :func:`plateau`: the steady-state test: the first and second halves of the steady window
  (the run's second half) have means that agree within ``PLATEAU_SIGMAS`` combined errors;
  :func:`plateau_over_seeds` combines the seeds of a grid point into one such test.
- :func:`over_seeds`: seeds' time averages -> mean and standard error over seeds (n >= 2), or
  the block error of the one run's series.
- :func:`power_law`: a least-squares line through log y against log x over a stated range
  (:func:`openactive.summary.small_q_slope` on the range), the range recorded.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import shutil
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from openactive import toml

EXAMPLES = Path(__file__).resolve().parent
RESULTS_RUNS = EXAMPLES / "results" / "runs"
PRESETS = ("small", "paper")
#: Default number of blocks of a block error, and of frames per half-window of the plateau test.
N_BLOCKS = 5
#: Two windows agree when their means differ by at most this many combined standard errors.
PLATEAU_SIGMAS = 2.0
#: A run counts as a solid (for the plateau of <u^2>, and the melting interval) above this Psi_6.
SOLID_PSI6 = 0.5


# ------------------------------------------------------------------------------- runs
@dataclass
class Run:
    """One finished run directory of a part: its grid values and its analysis files."""

    name: str
    params: dict[str, Any]
    directory: Path
    row: dict[str, Any]

    @property
    def summary(self) -> dict:
        """``analysis/summary.json``."""
        return json.loads((self.directory / "analysis" / "summary.json").read_text())

    @property
    def metadata(self) -> dict:
        """``metadata.json`` (conventions, wall time)."""
        return json.loads((self.directory / "metadata.json").read_text())

    def npz(self, name: str) -> dict[str, np.ndarray]:
        """``analysis/<name>.npz`` as a dict of arrays."""
        with np.load(self.directory / "analysis" / f"{name}.npz") as data:
            return {k: data[k] for k in data.files}

    def trajectory(self):
        """The run's :class:`openactive.Trajectory`."""
        import openactive

        return openactive.Trajectory.open(self.directory)


@dataclass
class Part:
    """One sweep of a scene, run."""

    name: str
    sweep_file: Path
    tables: dict[str, Any]
    directory: Path
    runs: list[Run] = field(default_factory=list)
    wall_s: float = 0.0
    preset: str = "small"

    @property
    def base(self) -> dict[str, Any]:
        return self.tables.get("scene", {})

    def select(self, **params: Any) -> list[Run]:
        """The runs whose grid values match ``params`` (floats to 1e-12)."""
        def same(a, b) -> bool:
            if isinstance(a, float) or isinstance(b, float):
                return abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(b)))
            return a == b
        return [r for r in self.runs
                if all(k in r.params and same(r.params[k], v) for k, v in params.items())]

    def values(self, key: str) -> list[Any]:
        """The distinct values of a grid key, sorted."""
        return sorted({r.params[key] for r in self.runs if key in r.params})

    def provenance(self) -> dict[str, Any]:
        """Preset, N, duration, seeds, convention and wall time of this part (for summaries)."""
        first = self.runs[0]
        meta = first.metadata
        conv = meta.get("conventions", {})
        convention = {k: conv[k] for k in ("force_prefactor", "D_r", "D_r_convention", "tau")
                      if conv.get(k) is not None}
        convention["f"] = ("the study's (applied force = force_prefactor * f, SPEC §1)"
                           if conv.get("force_prefactor", 1.0) != 1.0
                           else "as in SPEC and the study (force_prefactor = 1)")
        return {
            "model": meta.get("model"),
            "preset": self.preset,
            "sweep": _relative(self.sweep_file),
            "N": sorted({int(r.row["N"]) for r in self.runs}),
            "duration": float(meta.get("time", 0.0)),
            "dt": float(meta.get("dt", 0.0)),
            "seeds": sorted({int(r.params.get("seed", first.row.get("seed", 0)))
                             for r in self.runs}),
            "convention": convention,
            "run_seconds": float(sum(float(r.row.get("seconds") or 0.0) for r in self.runs)),
            "wall_s": self.wall_s,
        }


def _relative(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(EXAMPLES.parent))
    except ValueError:
        return Path(path).name


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` merged in, table by table (override wins)."""
    out = copy.deepcopy(dict(base))
    for k, v in override.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def sweep_tables(sweep_file: Path, override: Mapping[str, Any] | None = None) -> dict:
    """The tables of a sweep file with an override merged in."""
    tables = toml.loads(Path(sweep_file).read_text())
    return deep_merge(tables, override or {})


def sweep_spec(sweep_file: Path, override: Mapping[str, Any] | None = None):
    """``(tables, SweepSpec)`` of a sweep file with an override merged in."""
    from openactive.sweep import SweepSpec

    tables = sweep_tables(sweep_file, override)
    spec = SweepSpec.from_dict(tables, base_dir=Path(sweep_file).parent, source=Path(sweep_file))
    return tables, spec


def run_part(name: str, sweep_file: Path, out: Path, override: Mapping[str, Any] | None,
             client: Any = None, progress: bool = True, preset: str = "small") -> Part:
    """Run one sweep (finished points are skipped) and collect its runs.

    Raises:
        RuntimeError: a point failed (its message is in ``OUT/<part>/failed.json``).
    """
    import openactive

    tables, spec = sweep_spec(sweep_file, override)
    directory = out / name
    t0 = time.perf_counter()
    result = openactive.Sweep(spec, directory, scheduler=client, progress=progress).run()
    if not result.ok:
        msgs = "; ".join(f"{r['name']}: {r.get('message')}" for r in result.failed)
        raise RuntimeError(f"part {name!r} of {sweep_file}: {len(result.failed)} point(s) "
                           f"failed: {msgs}")
    part = Part(name=name, sweep_file=Path(sweep_file), tables=tables, directory=directory,
                wall_s=time.perf_counter() - t0, preset=preset)
    for p, row in zip(spec.points(), result.rows, strict=True):
        part.runs.append(Run(name=p.name, params=dict(p.params), directory=directory / p.name,
                             row=row))
    return part


class UnfinishedRuns(RuntimeError):
    """``--analyse-only`` found points of a scene that are not finished (none is analysed)."""


def unfinished_points(name: str, sweep_file: Path, out: Path,
                      override: Mapping[str, Any] | None) -> dict[str, str]:
    """The points of one part that are not finished in ``OUT/<part>/`` (point -> its state,
    :meth:`openactive.Sweep.states`); nothing runs."""
    import openactive

    states = openactive.Sweep(sweep_spec(sweep_file, override)[1], out / name,
                              progress=False).states()
    return {p: st for p, st in states.items() if st != "finished"}


def local_client(workers: int | None = None):
    """A Dask client on a LocalCluster like the one :class:`openactive.Sweep` starts (one
    single-threaded worker process per core), to share between the parts of a scene."""
    import logging

    from distributed import Client, LocalCluster

    from openactive import threads

    cluster = LocalCluster(n_workers=workers or threads.available(), threads_per_worker=1,
                           processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster)


# ------------------------------------------------------------------------------- statistics
def block_error(series: Sequence[float], n_blocks: int = N_BLOCKS) -> tuple[float, float]:
    """Mean of a time series and its error from ``n_blocks`` consecutive block means.

    Returns:
        ``(mean, error)``; error = std(block means, ddof=1) / sqrt(n_blocks) (NaN with fewer
        than 2 blocks' worth of values).
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    n = min(int(n_blocks), x.size)
    if n < 2:
        return float(x.mean()) if x.size else math.nan, math.nan
    blocks = np.array([b.mean() for b in np.array_split(x, n)])
    return float(x.mean()), float(blocks.std(ddof=1) / math.sqrt(n))


def plateau(series: Sequence[float], n_blocks: int = N_BLOCKS) -> dict[str, Any]:
    """Steady-state test of a series over the steady window: its two halves' means agree
    within :data:`PLATEAU_SIGMAS` combined block errors.

    Returns:
        ``{"first": [mean, err], "second": [mean, err], "difference_sigmas", "steady"}``.
    """
    x = np.asarray(series, dtype=np.float64).ravel()
    half = x.size // 2
    m1, e1 = block_error(x[:half], n_blocks)
    m2, e2 = block_error(x[half:], n_blocks)
    err = math.hypot(e1, e2)
    z = abs(m1 - m2) / err if err > 0 else (0.0 if m1 == m2 else math.inf)
    return {"first": [m1, e1], "second": [m2, e2], "difference_sigmas": float(z),
            "steady": bool(z <= PLATEAU_SIGMAS)}


def plateau_over_seeds(tests: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One steady-state test of a grid point from the :func:`plateau` tests of its seeds: the
    seed mean of (second - first half) against its combined block error,
    sqrt(sum(e1^2 + e2^2)) / n_seeds. (Asking every seed to pass at 2 sigma would fail a
    steady point with 4 seeds and 2 quantities a third of the time.)

    Returns:
        ``{"difference": [mean, err], "difference_sigmas", "n_seeds", "steady"}``.
    """
    d = np.array([t["second"][0] - t["first"][0] for t in tests], dtype=np.float64)
    var = np.array([t["first"][1] ** 2 + t["second"][1] ** 2 for t in tests], dtype=np.float64)
    mean, err = float(d.mean()), float(np.sqrt(var.sum()) / d.size)
    z = abs(mean) / err if err > 0 else (0.0 if mean == 0 else math.inf)
    return {"difference": [mean, err], "difference_sigmas": float(z), "n_seeds": int(d.size),
            "steady": bool(z <= PLATEAU_SIGMAS)}


def over_seeds(per_seed: Sequence[float], series: Sequence[float] | None = None) -> dict:
    """Mean and standard error over seeds, or (one seed) the block error of its series."""
    v = np.asarray(per_seed, dtype=np.float64)
    if v.size >= 2:
        return {"mean": float(v.mean()), "err": float(v.std(ddof=1) / math.sqrt(v.size)),
                "error": f"standard error over {v.size} seeds"}
    mean, err = block_error(series if series is not None else v)
    return {"mean": float(v[0]) if v.size else mean, "err": err,
            "error": f"block error ({N_BLOCKS} blocks of the steady window, one seed)"}


def power_law(x: Sequence[float], y: Sequence[float], lo: float, hi: float) -> dict[str, Any]:
    """``y = A x^slope`` fitted over ``lo <= x <= hi`` (positive y only).

    Returns:
        ``{"slope", "slope_error", "amplitude", "range": [x_min, x_max], "n_points"}``.
    """
    from openactive.summary import small_q_slope

    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    sel = (x >= lo) & (x <= hi) & (y > 0) & np.isfinite(y)
    fit = small_q_slope(x[sel], y[sel], n_shells=max(3, int(sel.sum())))
    return {"slope": fit["slope"], "slope_error": fit["slope_error"],
            "amplitude": fit["amplitude"], "range": fit["q_range"], "n_points": fit["n_shells"]}


def displacement_series(run: Run) -> dict[str, np.ndarray]:
    """Per frame of the steady window: ``"u2"``, <u^2> from the lattice sites (SPEC §4,
    centre-of-mass drift removed); ``"u2_nearest_site"``, <u^2> from each particle's nearest
    site, and ``"hopped_fraction"``, the fraction of particles nearer another site than their
    own (:func:`openactive.analysis.nearest_site_displacements`: the elastic part of u^2 and
    the particles that changed site, which <u^2> from the sites counts too)."""
    from openactive.analysis import site_change_series

    traj = run.trajectory()
    lo, hi = run.summary["steady_window"]
    a = float(run.summary["box"][0]) / int(run.summary["n_x"])
    pos = np.asarray(traj.positions[lo:hi + 1], dtype=np.float64)
    return site_change_series(pos, traj.reference, a)


#: Where the linear response of :mod:`openactive.theory` holds (README, ``benchmarks/RESULTS.md``):
#: the disk crystal up to an applied f ~ 0.04-0.05; the vertex tiling at s0 = 3.72 only for
#: f of order 1e-4 (its shear modulus is 2.3e-3).
LINEAR_F_MAX = {"abp": 0.05, "pabp": 0.05, "jtvm": 1e-4, "spvm": 1e-4}


def force_prefactor(run: Run) -> float:
    """The run's force_prefactor (applied f = force_prefactor * f, SPEC §1): from its metadata's
    conventions, else its scene, else 1."""
    scene = run.trajectory().scene
    return float(run.metadata.get("conventions", {}).get(
        "force_prefactor", scene.get("force_prefactor", 1.0)))


def disk_response(run: Run) -> tuple[Any, float]:
    """The fit-free :class:`openactive.theory.DiskLinearResponse` of a disk run (its n_x, n_y,
    f, tau, model and conventions), and its applied f (force_prefactor * f)."""
    from openactive import theory

    scene = run.trajectory().scene
    prefactor = force_prefactor(run)
    f = float(scene["f"])
    lr = theory.DiskLinearResponse(int(scene["n_x"]), int(scene["n_y"]), f, float(scene["tau"]),
                                   scene["model"], prefactor=prefactor, D_r=scene.get("D_r"))
    return lr, f * prefactor


def correlation_tail(runs: Sequence[Run], fraction: float = 0.5) -> dict[str, Any]:
    """C_6 and C_q0 averaged over every pair with r in [fraction r_max, r_max] (r_max =
    min(Lx, Ly) / 2), one frame at a time over the C(r) frames of every run in ``runs`` (the
    seeds of one point), from the pair counts and sums per frame and bin that the pipeline
    keeps in ``analysis/correlation.npz``.

    Each pair counts once (a ratio of pair sums over the range, not a mean of the bins), so
    the bins between the lattice shells, which hold few pairs, do not weigh as much as the
    shells: the tail is the pair average SPEC §4 defines. The range is that of the whole bins
    in it, ``[ceil(fraction r_max / dr) dr, n_bins dr]``. Error: the standard error of the
    per-frame values (frames of the steady windows, taken as independent).

    Returns:
        ``{"C6": [mean, err], "Cq0": [mean, err], "r_range": [lo, hi], "n_frames": n,
        "frames": [[frame, ...] per run]}``.
    """
    values, frames, ranges = [], [], set()
    for run in runs:
        corr = run.npz("correlation")
        if "pair_counts" not in corr:
            raise ValueError(f"{run.directory}/analysis/correlation.npz holds no pair sums "
                             "(it was written before they were kept): analyse the run again: "
                             f"openactive analyze {run.directory} --what correlation")
        r_max = 0.5 * min(run.summary["box"])
        dr = float(corr["dr"])
        counts, sums = corr["pair_counts"], corr["pair_sums"]  # (T, n_bins), (T, n_bins, 2)
        k_lo = int(math.ceil(fraction * r_max / dr - 1e-9))
        n_bins = counts.shape[1]
        if not 0 <= k_lo < n_bins:
            raise ValueError(f"fraction = {fraction!r}: [fraction r_max, r_max] holds no whole "
                             f"bin of the {n_bins} bins of width {dr:.4g} in correlation.npz")
        values.append(sums[:, k_lo:].sum(axis=1) / counts[:, k_lo:].sum(axis=1)[:, None])
        frames.append(corr["frames"].tolist())
        ranges.add((k_lo * dr, n_bins * dr))
    if len(ranges) != 1:
        raise ValueError(f"the runs' tails cover different ranges {sorted(ranges)}: same box "
                         "and bins needed")
    v = np.concatenate(values)
    err = v.std(axis=0, ddof=1) / math.sqrt(len(v)) if len(v) > 1 else np.full(2, math.nan)
    return {"C6": [float(v[:, 0].mean()), float(err[0])],
            "Cq0": [float(v[:, 1].mean()), float(err[1])],
            "r_range": list(ranges.pop()), "n_frames": len(v), "frames": frames}


def order_point(runs: Sequence[Run]) -> dict[str, Any]:
    """Psi_6, Psi_q0, <u^2> of one grid point over its seeds, with errors, the plateau tests
    of |psi_6|(t) and <u^2>(t) of every seed, and |q0|^2; beside <u^2>, <u^2> from the
    nearest site and the fraction of particles that changed site
    (:func:`displacement_series`), with the plateau test of the first. ``steady``: the
    seeds' combined |psi_6|(t) plateau test holds (:func:`plateau_over_seeds`) and, for a
    solid (Psi_6 >= :data:`SOLID_PSI6`), the combined <u^2>(t) test too (<u^2> from the
    sites: a crystal whose particles keep trading places is not counted steady)."""
    psi6 = [r.npz("order")["Psi_6"] for r in runs]
    psiq = [r.npz("order")["Psi_q0"] for r in runs]
    out: dict[str, Any] = {}
    for key, series in (("Psi_6", psi6), ("Psi_q0", psiq)):
        s = over_seeds([x.mean() for x in series], series[0])
        out[key], out[f"{key}_err"], out[f"{key}_error"] = s["mean"], s["err"], s["error"]
    out["plateau"] = {"psi_6": [plateau(x) for x in psi6]}
    if all("steady_window" in r.summary for r in runs):  # every analysed run has one
        series = [displacement_series(r) for r in runs]
        for key in ("u2", "u2_nearest_site", "hopped_fraction"):
            x = [d[key] for d in series]
            s = over_seeds([v.mean() for v in x], x[0])
            out[key], out[f"{key}_err"], out[f"{key}_error"] = s["mean"], s["err"], s["error"]
            if key != "hopped_fraction":
                out["plateau"][key] = [plateau(v) for v in x]
    out["plateau_over_seeds"] = {k: plateau_over_seeds(v) for k, v in out["plateau"].items()}
    # a liquid's <u^2> from the lattice sites grows without bound: its plateau is not asked for
    solid = out["Psi_6"] >= SOLID_PSI6
    combined = out["plateau_over_seeds"]
    out["steady"] = combined["psi_6"]["steady"] and (
        not solid or "u2" not in combined or combined["u2"]["steady"])
    q0 = [np.asarray(r.summary["q0"], dtype=np.float64) for r in runs]
    out["q0_sq"] = float(np.mean([q @ q for q in q0]))
    out["defect_fraction"] = float(np.mean([r.summary["defect_fraction"] for r in runs]))
    return out


def over_f(part: Part, point: Callable[[float, list[Run]], tuple[dict, Any]]
           ) -> tuple[list[dict], list[Any]]:
    """``point(f, runs)`` -> ``(values, curve)`` at every f of a part's grid (the runs of its
    seeds), in increasing f. Returns the points (``{"f": f, **values}``) and the curves."""
    points, curves = [], []
    for f in part.values("f"):
        values, curve = point(f, part.select(f=f))
        points.append({"f": f, **values})
        curves.append(curve)
    return points, curves


def melting_interval(f: Sequence[float], psi6: Sequence[float], threshold: float = 0.5
                     ) -> list[float] | None:
    """``[lo, hi]``: the largest f whose Psi_6 >= ``threshold`` below the smallest larger f
    whose Psi_6 < ``threshold`` (None if the grid does not bracket melting)."""
    pairs = sorted(zip(f, psi6, strict=True))
    for (f1, p1), (f2, p2) in zip(pairs, pairs[1:], strict=False):
        if p1 >= threshold > p2:
            return [float(f1), float(f2)]
    return None


def jsonable(value: Any) -> Any:
    """NumPy scalars and arrays, tuples -> JSON types; NaN -> None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(float(value)) else float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


# ------------------------------------------------------------------------------- a scene
@dataclass
class SceneDef:
    """What a scene's ``run.py`` declares.

    Attributes:
        name: the scene (its directory's name).
        parts: part name -> directory of its sweep files (``<part>_<preset>.toml``).
        analyse: ``(parts, preset) -> dict`` of numbers (with errors and fit ranges) and the
            arrays its figure needs under ``"_arrays"`` (not written to JSON).
        draw: ``(summary, arrays, out_dir) -> list of PNG paths`` (drawing only).
        smoke: part name -> overrides of the small preset's tables for ``--preset smoke``.
        shares: the scene whose runs (and default output) this one reuses, if any.
    """

    name: str
    parts: dict[str, Path]
    analyse: Callable[[dict[str, Part], str], dict]
    draw: Callable[[dict, dict, Path], list[Path]]
    smoke: dict[str, dict] = field(default_factory=dict)
    shares: str | None = None


def default_output(scene: SceneDef, preset: str) -> Path:
    """``runs/examples/<scene or the scene it shares>-<preset>`` (relative to the cwd)."""
    return Path("runs") / "examples" / f"{scene.shares or scene.name}-{preset}"


def part_presets(scene: SceneDef, preset: str, paper: Sequence[str] = ()) -> dict[str, str]:
    """The preset of each part: ``"paper"`` for the parts named in ``paper``, else ``preset``.

    Raises:
        ValueError: an unknown preset, or a name in ``paper`` that is not a part of the scene.
    """
    if preset not in (*PRESETS, "smoke"):
        raise ValueError(f"preset {preset!r}: choose from {', '.join(PRESETS)} (or smoke)")
    unknown = sorted(set(paper) - set(scene.parts))
    if unknown:
        raise ValueError(f"--paper {' '.join(unknown)}: scene {scene.name!r} has the parts "
                         f"{', '.join(scene.parts) or '(none)'}")
    return {name: "paper" if name in paper else preset for name in scene.parts}


def preset_label(summary: Mapping[str, Any]) -> str:
    """The preset of a summary in words, for figure titles: ``"paper preset"``, or per part
    (``"paper: jtvm, spvm; small: pabp"``) when the parts used different presets."""
    if summary["preset"] != "mixed":
        return f"{summary['preset']} preset"
    by: dict[str, list[str]] = {}
    for name, prov in summary["parts"].items():
        by.setdefault(prov["preset"], []).append(name)
    return "; ".join(f"{p}: {', '.join(names)}" for p, names in sorted(by.items()))


def run_scene(scene: SceneDef, preset: str = "small", out: str | Path | None = None, *,
              client: Any = None, scheduler: str | None = None, publish: bool = False,
              progress: bool = True, paper: Sequence[str] = (),
              analyse_only: bool = False) -> dict:
    """Run every part of ``scene`` at its preset, analyse, draw, write the summary.

    Args:
        scene: the scene's declaration.
        preset: ``"small"``, ``"paper"`` or ``"smoke"`` (small with ``scene.smoke``).
        paper: parts to run at ``"paper"`` whatever ``preset`` is (:func:`part_presets`).
        out: the output root (default: :func:`default_output` of each part's preset for its
            runs, and of the scene's preset, or ``"mixed"``, for the summary and figures).
        client: a ``distributed.Client`` to run on (default: a LocalCluster of this machine,
            or ``scheduler``).
        scheduler: the address of an existing Dask scheduler.
        publish: copy the figures into the scene's directory and the summary into
            ``examples/results/runs/<scene>.json``.
        progress: progress lines of the sweeps.
        analyse_only: run nothing: analyse and draw the runs already finished, after checking
            that every point of every part is (a publish of runs made earlier, without the
            risk of starting hours of runs for a point that is missing).

    Returns:
        The summary (as written to ``OUT/<scene>/summary.json``).

    Raises:
        UnfinishedRuns: with ``analyse_only``, the points that are not finished, per part,
            before anything is analysed.
    """
    presets = part_presets(scene, preset, paper)
    used = set(presets.values())
    label = used.pop() if len(used) == 1 else ("mixed" if used else preset)

    def root(p: str) -> Path:
        return Path(out) if out is not None else default_output(scene, p)

    def file(name: str) -> str:
        return "small" if presets[name] == "smoke" else presets[name]

    def override(name: str) -> dict:
        return scene.smoke.get(name, {}) if presets[name] == "smoke" else {}

    if analyse_only:
        missing = {}
        for name, where in scene.parts.items():
            todo = unfinished_points(name, Path(where) / f"{name}_{file(name)}.toml",
                                     root(presets[name]), override(name))
            if todo:
                missing[name] = todo
        if missing:
            lines = [f"  {name} ({presets[name]}, {root(presets[name]) / name}): "
                     + ", ".join(f"{p} ({st})" for p, st in todo.items())
                     for name, todo in missing.items()]
            queue = [f"{scene.shares or scene.name}/{n}" for n in missing
                     if presets[n] == "paper"]
            raise UnfinishedRuns(
                f"--analyse-only: scene {scene.name!r} has points that are not finished:\n"
                + "\n".join(lines) + "\nrun them first: the same command without "
                "--analyse-only"
                + (f", or bash examples/results/paper_queue.sh {' '.join(queue)}"
                   if queue else ""))
    t0 = time.perf_counter()
    own = None
    if client is None and scene.parts and not analyse_only:
        if scheduler is not None:
            from distributed import Client

            client = own = Client(scheduler)
        else:
            client = own = local_client()
    try:
        # the parts' sweeps go to the cluster together, so that no worker idles at the end
        # of one part while the next waits
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=max(1, len(scene.parts))) as pool:
            futures = {
                name: pool.submit(run_part, name, Path(where) / f"{name}_{file(name)}.toml",
                                  root(presets[name]), override(name),
                                  client=client, progress=progress and len(scene.parts) == 1,
                                  preset=presets[name])
                for name, where in scene.parts.items()
            }
            parts = {name: fut.result() for name, fut in futures.items()}
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    t_run = time.perf_counter() - t0
    result = scene.analyse(parts, preset)
    arrays = result.pop("_arrays", {})
    paper_parts = sorted(n for n, p in presets.items() if p == "paper" and label == "mixed")
    summary = {
        "scene": scene.name,
        "preset": label,
        "command": (f"python examples/{scene.name}/run.py --preset "
                    f"{preset if label == 'mixed' else label}"
                    + (f" --paper {' '.join(paper_parts)}" if paper_parts else "")),
        "parts": {name: p.provenance() for name, p in parts.items()},
        **result,
    }
    scene_out = root(label) / scene.name
    scene_out.mkdir(parents=True, exist_ok=True)
    figures = scene.draw(summary, arrays, scene_out)
    summary["figures"] = [Path(f).name for f in figures]
    summary["sweep_wall_s"] = t_run
    summary["wall_s"] = time.perf_counter() - t0
    summary = jsonable(summary)
    text = json.dumps(summary, indent=1, sort_keys=True) + "\n"
    (scene_out / "summary.json").write_text(text)
    if publish:
        here = EXAMPLES / scene.name
        for f in figures:
            shutil.copyfile(f, here / Path(f).name)
        RESULTS_RUNS.mkdir(parents=True, exist_ok=True)
        (RESULTS_RUNS / f"{scene.name}.json").write_text(text)
    return summary


def main(scene: SceneDef, argv: Sequence[str] | None = None) -> dict:
    """The command line of a scene's ``run.py``."""
    parser = argparse.ArgumentParser(
        prog=f"python examples/{scene.name}/run.py",
        description=f"Run and analyse the scene {scene.name!r} (SPEC §5); see its README.")
    parser.add_argument("--preset", choices=[*PRESETS, "smoke"], default="small",
                        help="small: 2 cores, 1-3 minutes; paper: the study's sizes (a "
                             "cluster); smoke: shorter than small (the test suite)")
    parser.add_argument("--paper", nargs="+", default=[], metavar="PART",
                        help="run these parts at the paper preset and the others at --preset "
                             f"(parts: {', '.join(scene.parts) or 'none'}); the summary's "
                             "preset is then 'mixed', each part's is in its provenance")
    parser.add_argument("-o", "--output", default=None,
                        help="output root (default runs/examples/<scene>-<preset>); the runs go "
                             "to OUT/<part>/, the summary and figures to OUT/<scene>/")
    parser.add_argument("--scheduler", default=None,
                        help="address of an existing Dask scheduler (tcp://HOST:8786); OUT must "
                             "be on a path its workers share")
    parser.add_argument("--analyse-only", action="store_true",
                        help="run nothing: analyse the finished runs (stops, naming them, if "
                             "any point of a part is not finished)")
    parser.add_argument("--publish", action="store_true",
                        help="copy the figures into the scene's directory and the summary into "
                             "examples/results/runs/ (what is committed)")
    args = parser.parse_args(argv)
    try:
        part_presets(scene, args.preset, args.paper)
    except ValueError as exc:
        parser.error(str(exc))
    try:
        summary = run_scene(scene, args.preset, args.output, scheduler=args.scheduler,
                            publish=args.publish, paper=args.paper,
                            analyse_only=args.analyse_only)
    except UnfinishedRuns as exc:
        parser.exit(2, f"{parser.prog}: {exc}\n")
    out = Path(args.output) if args.output else default_output(scene, summary["preset"])
    print(f"{scene.name} ({summary['preset']}): {summary['wall_s']:.0f} s; summary "
          f"{out / scene.name / 'summary.json'}; figures {', '.join(summary['figures'])}",
          file=sys.stderr)
    return summary


def results_arguments(script: str, doc: str, stem: str, default: Path,
                      argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line of a theory-only script that writes ``<stem>.json`` and
    ``<stem>.png``: ``--results DIR`` (default ``default``, the script's directory)."""
    parser = argparse.ArgumentParser(prog=f"python {script}", description=doc.split("\n\n")[0])
    parser.add_argument("--results", type=Path, default=default,
                        help=f"where {stem}.json and {stem}.png go (default: here)")
    args = parser.parse_args(argv)
    args.results.mkdir(parents=True, exist_ok=True)
    return args


def write_json(path: Path, result: Mapping[str, Any]) -> None:
    """``result`` as sorted, indented JSON (:func:`jsonable`), newline-terminated."""
    Path(path).write_text(json.dumps(jsonable(dict(result)), indent=1, sort_keys=True) + "\n")


def save_figure(fig: Any, out: Path, name: str, dpi: int = 110) -> list[Path]:
    """Lay out ``fig``, write it to ``out/name`` (PNG), close it; returns ``[path]`` (what a
    scene's ``draw`` returns)."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    path = Path(out) / name
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return [path]


def pyplot():
    """matplotlib's pyplot on the Agg backend (the scenes draw to files, never to a screen)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
