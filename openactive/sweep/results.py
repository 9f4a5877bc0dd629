"""A sweep's tables: ``results.csv`` (one row per run), ``means.csv`` (means and standard
errors over seeds), ``failed.json``, and the series its figures draw.

The mean of a scalar x over the n completed seeds of a point is xbar = sum x / n, its standard
error sqrt(sum (x - xbar)^2 / (n - 1)) / sqrt(n) (empty for n = 1).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from openactive.atomic import atomic_write_json, atomic_write_text

#: Summary scalars of ``analyze_run`` copied into results.csv (those present).
SCALARS: tuple[str, ...] = (
    "Psi_6", "Psi_q0", "u2", "q0_abs", "defect_fraction", "S_small_q", "S_max",
    "msd_final", "Fs_final", "psi6_timeseries_last",
)
#: Columns of a row besides the grid keys and the scalars.
HEAD = ("name",)
TAIL = ("model", "N", "steps", "force_prefactor", "status", "message", "threads", "seconds",
        "directory")
SEED = "seed"


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _csv(columns: Sequence[str], rows: Iterable[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return buffer.getvalue()


def scalars_present(rows: Iterable[dict[str, Any]]) -> list[str]:
    """The :data:`SCALARS` that at least one row has."""
    rows = list(rows)
    return [s for s in SCALARS if any(r.get(s) is not None for r in rows)]


def write_results(path: str | Path, rows: list[dict[str, Any]], keys: Sequence[str]) -> None:
    """``results.csv``: name, the grid keys, the summary scalars, then model, N, status, ..."""
    columns = [*HEAD, *keys, *scalars_present(rows), *TAIL]
    atomic_write_text(path, _csv(columns, rows))


def seed_means(rows: list[dict[str, Any]], keys: Sequence[str]) -> list[dict[str, Any]]:
    """One row per point of the grid without ``seed``: ``n_seeds`` (completed), ``n_failed``,
    and ``X_mean``, ``X_sem`` for each scalar X (standard error, None for one seed)."""
    group_keys = [k for k in keys if k != SEED]
    scalars = scalars_present(rows)
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(tuple(_cell(row.get(k)) for k in group_keys), []).append(row)
    out = []
    for members in groups.values():
        ok = [r for r in members if r.get("status") == "completed"]
        first = members[0]
        mean_row: dict[str, Any] = {k: first.get(k) for k in group_keys}
        mean_row.update(model=first.get("model"), N=first.get("N"), n_seeds=len(ok),
                        n_failed=len(members) - len(ok))
        for s in scalars:
            values = [float(r[s]) for r in ok if r.get(s) is not None]
            n = len(values)
            mean = sum(values) / n if n else None
            sem = None
            if n > 1:
                var = sum((v - mean) ** 2 for v in values) / (n - 1)
                sem = math.sqrt(var) / math.sqrt(n)
            mean_row[f"{s}_mean"] = mean
            mean_row[f"{s}_sem"] = sem
        out.append(mean_row)
    return out


def write_means(path: str | Path, means: list[dict[str, Any]], keys: Sequence[str]) -> None:
    """``means.csv``: the grid keys but seed, model, N, n_seeds, n_failed, X_mean, X_sem."""
    group_keys = [k for k in keys if k != SEED]
    stats = [c for row in means[:1] for c in row if c.endswith(("_mean", "_sem"))]
    columns = [*group_keys, "model", "N", "n_seeds", "n_failed", *stats]
    atomic_write_text(path, _csv(columns, means))


def write_failed(path: str | Path, rows: list[dict[str, Any]], keys: Sequence[str]) -> None:
    """``failed.json``: a list of ``{name, params, message, directory}`` of the failed runs."""
    failed = [{"name": r["name"], "params": {k: r.get(k) for k in keys},
               "message": r.get("message"), "directory": r.get("directory")}
              for r in rows if r.get("status") != "completed"]
    atomic_write_json(path, failed)


def series(means: list[dict[str, Any]], keys: Sequence[str], x: str,
           ys: Sequence[str]) -> list[dict[str, Any]]:
    """Curves for a figure: the seed means grouped by every grid key but ``x`` (and seed, and
    n_x / n_y when ``x`` is ``"N"``), each sorted by ``x``.

    Returns:
        A list of ``{"label": str, "x": [...], Y: [...], Y + "_err": [...]}`` for Y in ``ys``
        (points with no mean of Y are left out of that curve as None).
    """
    drop = {SEED, x} | ({"n_x", "n_y"} if x == "N" else set())
    label_keys = [k for k in keys if k not in drop]
    curves: dict[tuple, list[dict[str, Any]]] = {}
    for row in means:
        if row.get(x) is None:
            continue
        curves.setdefault(tuple(row.get(k) for k in label_keys), []).append(row)
    out = []
    for label, members in curves.items():
        members = sorted(members, key=lambda r: r[x])
        curve: dict[str, Any] = {
            "label": ", ".join(f"{k}={_cell(v)}" for k, v in zip(label_keys, label, strict=True)),
            "x": [r[x] for r in members],
        }
        for y in ys:
            curve[y] = [r.get(f"{y}_mean") for r in members]
            curve[f"{y}_err"] = [r.get(f"{y}_sem") for r in members]
        out.append(curve)
    return out
