"""<u^2> against N (science §5 "<u^2> vs N"): per size the order point and the fit-free linear
response, and the laws of <u^2>(N) fitted with the measured errors.

:func:`u2_law`: the constant <u^2>_inf, the one-parameter log law C^f log sqrt(N) and the
affine law b + C^f log sqrt(N), with errors and chi^2 per degree of freedom;
:func:`u2_vs_N`: a part's sizes measured and fitted (scenes ``u2_vs_N`` and ``cq0_r``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from openactive.study.points import applied_f, in_linear_range, linear_response, order_point

#: The fits also made of the linear response's <u^2>(N), in ``fit["linear_response"]``.
LR_FIT_KEYS = ("u2_inf", "C_f", "eta", "C_f_affine", "eta_affine", "affine_offset")


def u2_law(N: Sequence[float], u2: Sequence[float], err: Sequence[float], q0_sq: float) -> dict:
    """The laws of <u^2>(N) weighted by 1/err^2 (:func:`openactive.analysis.u2_fit`).

    Args:
        N: sizes; u2: <u^2> per size [length^2]; err: their standard errors [length^2].
        q0_sq: |q0|^2 of the Bragg peak [1/length^2], for eta = |q0|^2 C^f / 2.

    Returns:
        ``N_range``; ``u2_inf`` and ``C_f`` with errors (sqrt(1 / sum w), sqrt(1 / sum w x^2),
        x = log sqrt(N)) and chi^2/dof; ``eta``; the affine law's ``C_f_affine`` (error from
        the weighted covariance, 2 sizes or more), ``affine_offset``, ``affine_chi2_dof`` (K -
        2 degrees of freedom, NaN for 2 sizes), ``eta_affine``; ``q0_sq``; ``preferred``;
        ``weighted`` (False where a size has no error: the fits are then unweighted and
        their errors and chi^2 NaN).
    """
    from openactive.analysis import u2_fit

    N, u2, err = (np.asarray([math.nan if x is None else x for x in v], dtype=np.float64)
                  for v in (N, u2, err))
    weighted = bool(np.all(np.isfinite(err) & (err > 0)))
    fit = u2_fit(N, u2, q0=math.sqrt(q0_sq), sigma=err if weighted else None)
    # a size without an error (one seed, a window shorter than its blocks): unweighted fits,
    # and no errors from weights that do not exist
    w = 1.0 / err**2 if weighted else np.full(N.size, math.nan)
    x = np.log(np.sqrt(N))
    dof = max(N.size - 1, 1)
    # the affine law b + C log sqrt(N): C is the growth rate whatever the size-independent
    # offset (short-wavelength modes, science §3's "C^f log(L/a)" holds up to a constant)
    design = np.column_stack([np.ones_like(x), x])
    # the weighted covariance (from the errors alone) needs 2 sizes; chi^2/dof needs 3
    cov = (np.linalg.inv(design.T @ (w[:, None] * design)) if N.size >= 2 and weighted
           else np.full((2, 2), np.nan))
    affine_err = float(np.sqrt(cov[1, 1]))
    return {
        "N_range": [int(N.min()), int(N.max())],
        "u2_inf": fit.constant, "u2_inf_err": float(np.sqrt(1.0 / w.sum())),
        "u2_inf_chi2_dof": fit.constant_residual / dof,
        "C_f": fit.C, "C_f_err": float(np.sqrt(1.0 / np.sum(w * x * x))),
        "C_f_chi2_dof": fit.log_residual / dof,
        "slope": fit.slope, "intercept": fit.intercept,
        "eta": fit.eta, "eta_err": q0_sq * float(np.sqrt(1.0 / np.sum(w * x * x))) / 2.0,
        "C_f_affine": fit.slope, "C_f_affine_err": affine_err,
        "affine_offset": fit.intercept,
        "affine_chi2_dof": fit.affine_residual / (N.size - 2) if N.size > 2 else math.nan,
        "eta_affine": q0_sq * fit.slope / 2.0, "eta_affine_err": q0_sq * affine_err / 2.0,
        "q0_sq": q0_sq, "preferred": fit.preferred,
        "weighted": weighted,
    }


def u2_linear_response(run: Any) -> dict[str, Any]:
    """The fit-free linear-response <u^2> [length^2] of a run (its model at its N, f, tau and
    conventions, :func:`~openactive.study.points.linear_response`), its applied f, and whether
    that is inside the linear range (:func:`~openactive.study.points.in_linear_range`)."""
    scene = run.scene
    return {"u2": float(linear_response(scene).u2), "applied_f": applied_f(scene),
            "in_linear_range": in_linear_range(scene)}


def u2_vs_N(part: Any) -> dict[str, Any]:
    """<u^2>(N) of a part whose grid is the size (``n_x``; seeds at each): per N the
    :func:`~openactive.study.points.order_point` with its linear response and the ratio
    measured / predicted; the :func:`u2_law` fits (|q0|^2 of the largest N) and, where every
    size is inside the linear range, the same fits of the predicted <u^2> with the measured
    errors as weights (what the measured constant or growth rate should be).

    Returns:
        ``{"points": [...], "fit": {...}, "all_steady": bool}``.
    """
    points = []
    for n_x in part.values("n_x"):
        runs = part.select(n_x=n_x)
        point = {"N": int(runs[0].row["N"]), **order_point(runs)}
        lr = u2_linear_response(runs[0])
        point["linear_response"] = {**lr, "ratio": point["u2"] / lr["u2"]}
        points.append(point)
    N = [p["N"] for p in points]
    q0_sq = points[-1]["q0_sq"]  # the largest N's Bragg peak
    err = [p["u2_err"] for p in points]
    fit = u2_law(N, [p["u2"] for p in points], err, q0_sq)
    if all(p["linear_response"]["in_linear_range"] for p in points):
        pred = u2_law(N, [p["linear_response"]["u2"] for p in points], err, q0_sq)
        fit["linear_response"] = {k: pred[k] for k in LR_FIT_KEYS}
    return {"points": points, "fit": fit, "all_steady": all(p["steady"] for p in points)}


#: A finite-size factor is taken at this many times the largest size's n_x (the N -> infinity
#: value: the mode sum's O(1/N) correction is then below 1e-3 of it at the study's sizes).
INFINITE_N_X_FACTOR = 8
#: A size is converged when its predicted shortfall is within this many relative errors.
CONVERGED_SIGMAS = 2.0


def u2_convergence(points: Sequence[Mapping[str, Any]], scene: Mapping[str, Any],
                   window: tuple[float, float]) -> dict[str, Any]:
    """Which sizes of a pair-wise model's <u^2>(N) are converged to N -> infinity, from its
    linear response (no fit), and the constant from those sizes.

    Two shortfalls of a finite run from <u^2>_inf, both from the linear response at each N:
    the finite tiling's or crystal's mode sum (``finite_size = u2_lr(N) / u2_lr(N_inf)``,
    N_inf = the largest N at :data:`INFINITE_N_X_FACTOR` x its n_x: the sum approaches the
    Brillouin-zone integral as O(1/N)), and the steady window's mean against the stationary
    value after the ordered start (``relaxed``, :meth:`relaxed_fraction` over ``window``).
    A size is converged when ``|1 - finite_size x relaxed|`` is at most
    :data:`CONVERGED_SIGMAS` relative standard errors; ``u2_inf`` is the weighted mean over
    the converged sizes (chi^2/dof over them), and ``u2_inf_corrected`` that over every size
    of ``u2 / (finite_size x relaxed)`` (its chi^2/dof tests the correction).

    Args:
        points: per size ``N``, ``u2`` and ``u2_err`` [length^2] (square sizes n_x = n_y, or
            ``n_x`` and ``n_y`` given).
        scene: the part's scene keys (model, f, tau, ... for the linear response).
        window: the steady window ``(t_start, t_end)`` [time].
    """
    rows, biggest = [], None
    for p in points:
        n_x = int(p.get("n_x") or round(math.sqrt(p["N"])))
        n_y = int(p.get("n_y") or p["N"] // n_x)
        lr = linear_response({**scene, "n_x": n_x, "n_y": n_y})
        rows.append((p, n_x, n_y, lr))
        biggest = max(biggest or (0, 0), (n_x, n_y))
    k = INFINITE_N_X_FACTOR
    u2_far = linear_response({**scene, "n_x": k * biggest[0], "n_y": k * biggest[1]}).u2
    out = []
    for p, _, _, lr in rows:
        finite, relaxed = lr.u2 / u2_far, lr.relaxed_fraction(*window)
        shortfall = 1.0 - finite * relaxed
        rel_err = p["u2_err"] / p["u2"] if p.get("u2_err") else math.nan
        out.append({"N": int(p["N"]), "finite_size": finite, "relaxed": relaxed,
                    "shortfall": shortfall, "relative_error": rel_err,
                    "converged": bool(abs(shortfall) <= CONVERGED_SIGMAS * rel_err),
                    "u2_corrected": p["u2"] / (finite * relaxed)})

    def constant(values: list[float], errors: list[float]) -> tuple[float, float, float]:
        w = 1.0 / np.square(errors)
        mean = float(np.sum(w * values) / np.sum(w))
        chi2 = float(np.sum(w * (np.asarray(values) - mean) ** 2)) / max(len(values) - 1, 1)
        return mean, float(np.sqrt(1.0 / np.sum(w))), chi2

    used = [(p, r) for (p, *_), r in zip(rows, out, strict=True) if r["converged"]]
    result: dict[str, Any] = {"sizes": out, "N_inf": k * k * biggest[0] * biggest[1],
                              "window": list(window)}
    if used:
        mean, err, chi2 = constant([p["u2"] for p, _ in used], [p["u2_err"] for p, _ in used])
        result.update(u2_inf=mean, u2_inf_err=err, u2_inf_chi2_dof=chi2,
                      N_converged=[r["N"] for _, r in used])
    mean, err, chi2 = constant([r["u2_corrected"] for r in out],
                               [p["u2_err"] / (r["finite_size"] * r["relaxed"])
                                for (p, *_), r in zip(rows, out, strict=True)])
    result.update(u2_inf_corrected=mean, u2_inf_corrected_err=err,
                  u2_inf_corrected_chi2_dof=chi2)
    return result
