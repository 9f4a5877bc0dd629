"""The paper's measurements of one grid point (science §4), from what its runs wrote.

:func:`order_point`: Psi_6, Psi_q0, <u^2> over the seeds of a point with errors and plateau
tests; :func:`displacement_series`: <u^2>(t) from the sites and from the nearest site, and the
fraction of particles that changed site; :func:`correlation_tail`: C_6 and C_q0 averaged over
the pairs of the tail of C(r). The fit-free linear response of a run is its model family's
(:func:`linear_response`, :func:`applied_f`), trusted within its family's ``linear_f_max``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from openactive import registry
from openactive.scene import Scene
from openactive.study.measures import SOLID_PSI6, over_seeds, plateau_halves, plateau_seeds


def _scene(run_or_scene: Any) -> Mapping[str, Any]:
    """The scene keys of a Scene, a scene mapping (a run's, or a sweep's table) or a Run."""
    if isinstance(run_or_scene, Mapping):
        return run_or_scene
    if isinstance(run_or_scene, Scene):
        return run_or_scene.resolved()
    return run_or_scene.scene


def applied_f(run_or_scene: Any) -> float:
    """The applied force amplitude force_prefactor * f of a run, a Scene or a scene mapping
    (science §1)."""
    scene = _scene(run_or_scene)
    return float(scene["f"]) * float(scene.get("force_prefactor", 1.0))


def linear_response(run_or_scene: Any) -> Any:
    """The fit-free linear response of a run (or its Scene, or a scene mapping): its family's
    (:meth:`openactive.registry.ModelFamily.linear_response`, the run's N, f, tau and
    conventions)."""
    scene = _scene(run_or_scene)
    return registry.family(scene["model"]).linear_response(scene)


def in_linear_range(run_or_scene: Any) -> bool:
    """Whether the run's applied f is inside its family's ``linear_f_max`` (where the linear
    response holds)."""
    scene = _scene(run_or_scene)
    most = registry.family(scene["model"]).linear_f_max
    return most is not None and applied_f(scene) <= most


def displacement_series(run: Any) -> dict[str, np.ndarray]:
    """Per frame of the steady window: ``"u2"``, <u^2> from the lattice sites (science §4,
    centre-of-mass drift removed) [length^2]; ``"u2_nearest_site"``, <u^2> from each
    particle's nearest site, and ``"hopped_fraction"``, the fraction of particles nearer
    another site than their own (:func:`openactive.analysis.site_change_series`: the elastic
    part of u^2 and the particles that changed site, which <u^2> from the sites counts too)."""
    from openactive.analysis import site_change_series

    traj = run.trajectory()
    summary = run.summary
    lo, hi = summary["steady_window"]
    a = float(summary["box"][0]) / int(summary["n_x"])
    pos = np.asarray(traj.positions[lo:hi + 1], dtype=np.float64)
    return site_change_series(pos, traj.reference, a)


def correlation_tail(runs: Sequence[Any], fraction: float = 0.5) -> dict[str, Any]:
    """C_6 and C_q0 averaged over every pair with r in [fraction r_max, r_max] (r_max =
    min(Lx, Ly) / 2), one frame at a time over the C(r) frames of every run in ``runs`` (the
    seeds of one point), from the pair counts and sums per frame and bin that the pipeline
    keeps with its correlation measurement.

    Each pair counts once (a ratio of pair sums over the range, not a mean of the bins), so
    the bins between the lattice shells, which hold few pairs, do not weigh as much as the
    shells: the tail is the pair average science §4 defines. The range is that of the whole bins
    in it, ``[ceil(fraction r_max / dr) dr, n_bins dr]``. Error: the standard error of the
    per-frame values (frames of the steady windows, taken as independent).

    Returns:
        ``{"C6": [mean, err], "Cq0": [mean, err], "r_range": [lo, hi] [length],
        "n_frames": n, "frames": [[frame, ...] per run]}``.
    """
    values, frames, ranges = [], [], set()
    for run in runs:
        corr = run.analysis("correlation")
        if "pair_counts" not in corr:
            raise ValueError(f"the correlation measurement of {run.directory} holds no pair "
                             "sums (it was made before they were kept): analyze the run again: "
                             f"openactive analyze {run.directory} --what correlation")
        r_max = 0.5 * min(run.summary["box"])
        dr = float(corr["dr"])
        counts, sums = corr["pair_counts"], corr["pair_sums"]  # (T, n_bins), (T, n_bins, 2)
        k_lo = int(math.ceil(fraction * r_max / dr - 1e-9))
        n_bins = counts.shape[1]
        if not 0 <= k_lo < n_bins:
            raise ValueError(f"fraction = {fraction!r}: [fraction r_max, r_max] holds no whole "
                             f"bin of the {n_bins} bins of width {dr:.4g} of the correlation")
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


def u2_correlation_time(run: Any) -> float | None:
    """The correlation time of the series <u^2>(t) of a solid run [frame intervals], from its
    linear response (:meth:`~openactive.theory.linear_response._LinearResponse.
    u2_correlation_time`: every mode's relaxation and noise, no fit). None where the family
    has none (the exact lattice) or its linear response cannot be built."""
    try:
        tau = linear_response(run).u2_correlation_time()
    except (AttributeError, ValueError, NotImplementedError, np.linalg.LinAlgError):
        return None
    scene = _scene(run)
    return tau / (float(scene["output_every"]) * float(scene["dt"]))


def order_point(runs: Sequence[Any]) -> dict[str, Any]:
    """Psi_6, Psi_q0, <u^2> of one grid point over its seeds, with errors
    (:func:`~openactive.study.measures.over_seeds`), the plateau tests of |psi_6|(t) and
    <u^2>(t) of every seed, and |q0|^2; beside <u^2>, <u^2> from the nearest site and the
    fraction of particles that changed site (:func:`displacement_series`), with the plateau
    test of the first.

    ``steady``: the seeds' combined |psi_6|(t) plateau test holds
    (:func:`~openactive.study.measures.plateau_seeds`) and, for a solid (Psi_6 >=
    :data:`~openactive.study.measures.SOLID_PSI6`), the combined <u^2>(t) test too (<u^2>
    from the sites: a crystal whose particles keep trading places is not counted steady);
    None (undecided) where a test's window is too short for its blocks. A solid's <u^2>
    blocks are at least 3 x :func:`u2_correlation_time` long. Runs analyzed without a steady
    window give no <u^2>.
    """
    order = [r.analysis("order") for r in runs]
    psi6 = [o["Psi_6"] for o in order]
    psiq = [o["Psi_q0"] for o in order]
    out: dict[str, Any] = {}
    for key, series in (("Psi_6", psi6), ("Psi_q0", psiq)):
        s = over_seeds([x.mean() for x in series], series[0])
        out[key], out[f"{key}_err"], out[f"{key}_error"] = s["mean"], s["err"], s["error"]
    out["plateau"] = {"psi_6": [plateau_halves(x) for x in psi6]}
    summaries = [r.summary for r in runs]
    solid = out["Psi_6"] >= SOLID_PSI6
    if all("steady_window" in s for s in summaries):  # every analyzed run has one
        series = [displacement_series(r) for r in runs]
        tau = u2_correlation_time(runs[0]) if solid else None
        out["u2_correlation_time_frames"] = tau
        for key in ("u2", "u2_nearest_site", "hopped_fraction"):
            x = [d[key] for d in series]
            s = over_seeds([v.mean() for v in x], x[0], tau=tau)
            out[key], out[f"{key}_err"], out[f"{key}_error"] = s["mean"], s["err"], s["error"]
            if key != "hopped_fraction":
                out["plateau"][key] = [plateau_halves(v, tau=tau) for v in x]
    out["plateau_over_seeds"] = {k: plateau_seeds(v) for k, v in out["plateau"].items()}
    # a liquid's <u^2> from the lattice sites grows without bound: its plateau is not asked for
    combined = out["plateau_over_seeds"]
    tests = [combined["psi_6"]["steady"]]
    if solid and "u2" in combined:
        tests.append(combined["u2"]["steady"])
    out["steady"] = False if False in tests else (None if None in tests else True)
    q0 = [np.asarray(s["q0"], dtype=np.float64) for s in summaries]
    out["q0_sq"] = float(np.mean([q @ q for q in q0]))
    out["defect_fraction"] = float(np.mean([s["defect_fraction"] for s in summaries]))
    return out
