"""Topological defects of a 2D packing from its Voronoi coordination z_i (science §4): the
disclination charge q_i = 6 - z_i, the clusters of neighbouring defects, and what each is, as
KTHNY melting reads them (Nelson and Halperin, Phys. Rev. B 19, 2457 (1979)): a neutral pair
(a 5 beside a 7) is a dislocation, two of them together (a neutral quartet) a bound dislocation
pair, the crystal's own thermal defects; an isolated neutral pair is a free dislocation, the
mark of the hexatic phase; a cluster of net charge holds free disclinations, the mark of the
liquid. Larger neutral clusters (grain boundaries, strings) are counted apart.
:func:`hexatic_exponent` reads the other KTHNY mark: C_6(r) ~ r^(-eta_6) with eta_6 <= 1/4 in
the hexatic phase.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from openactive.analysis.order import voronoi_neighbours

__all__ = ["ETA6_HEXATIC_MAX", "defect_clusters", "defect_statistics", "hexatic_exponent"]


def defect_clusters(z: np.ndarray, i: np.ndarray, j: np.ndarray) -> list[np.ndarray]:
    """The clusters of neighbouring defects (z != 6): index arrays, largest first.

    Args:
        z: ``(N,)`` coordination numbers.
        i, j: the neighbour pairs (both directions, as :func:`voronoi_neighbours` gives).
    """
    from scipy.sparse import coo_matrix  # here: scipy.sparse is 0.2 s of an analysis' start
    from scipy.sparse.csgraph import connected_components

    z = np.asarray(z)
    defect = z != 6
    keep = defect[i] & defect[j]
    n = z.size
    graph = coo_matrix((np.ones(int(keep.sum())), (i[keep], j[keep])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    clusters = [np.flatnonzero((label == k) & defect) for k in np.unique(label[defect])]
    return sorted(clusters, key=len, reverse=True)


def defect_statistics(positions: np.ndarray | None = None, box: tuple[float, float] | None = None,
                      *, z: np.ndarray | None = None, neighbours: tuple | None = None
                      ) -> dict[str, Any]:
    """The defect census of one frame (module docstring).

    Give ``positions`` and ``box`` (the Voronoi neighbours are computed), or ``z`` and
    ``neighbours`` = ``(i, j)`` directly.

    Returns:
        ``defect_fraction`` (z != 6), ``dislocations`` (isolated 5-7 pairs: free
        dislocations), ``bound_dislocation_pairs`` (neutral quartets), ``free_disclinations``
        (the net charge, summed in absolute value over the charged clusters),
        ``charged_clusters``, ``other_neutral_clusters`` (neutral, more than 4 defects), and
        ``n_clusters``.
    """
    if z is None or neighbours is None:
        if positions is None or box is None:
            raise ValueError("give positions and box, or z and neighbours")
        i, j, _ = voronoi_neighbours(np.asarray(positions, dtype=np.float64), box)
        z = np.bincount(i, minlength=len(positions))
    else:
        i, j = (np.asarray(a) for a in neighbours)
        z = np.asarray(z)
    charge = 6 - z
    clusters = defect_clusters(z, i, j)
    out = {"defect_fraction": float(np.mean(z != 6)), "n_clusters": len(clusters),
           "dislocations": 0, "bound_dislocation_pairs": 0, "free_disclinations": 0,
           "charged_clusters": 0, "other_neutral_clusters": 0}
    for members in clusters:
        net = int(charge[members].sum())
        if net != 0:
            out["charged_clusters"] += 1
            out["free_disclinations"] += abs(net)
        elif len(members) == 2:
            out["dislocations"] += 1
        elif len(members) == 4:
            out["bound_dislocation_pairs"] += 1
        else:
            out["other_neutral_clusters"] += 1
    return out


#: KTHNY's bound on the hexatic phase's exponent: C_6(r) ~ r^(-eta_6) with eta_6 <= 1/4 (at
#: the hexatic-liquid transition eta_6 = 1/4); a solid has C_6 -> constant (eta_6 = 0).
ETA6_HEXATIC_MAX = 0.25


def hexatic_exponent(r: np.ndarray, c6: np.ndarray, r_min: float, r_max: float
                     ) -> dict[str, Any]:
    """The exponent eta_6 of C_6(r) ~ r^(-eta_6) over ``[r_min, r_max]`` (a least-squares power
    law, :func:`~openactive.analysis.statistics.power_law_fit`, its error from the residuals),
    and what it says against KTHNY's bound: ``"solid"`` (eta_6 within 2 errors of 0),
    ``"hexatic"`` (positive, at most 1/4 within 2 errors), ``"liquid"`` (above 1/4 by more
    than 2 errors: C_6 decays faster than the hexatic phase allows).

    Args:
        r: ``(K,)`` distances [length]. c6: ``(K,)`` C_6(r) (|C_6| where complex).
        r_min, r_max: the fit range [length] (past the first neighbour shells).
    """
    from openactive.analysis.statistics import power_law_fit

    fit = power_law_fit(np.asarray(r, dtype=np.float64), np.abs(np.asarray(c6)), lo=r_min,
                        hi=r_max)
    eta, err = -fit.exponent, fit.exponent_error
    if eta <= 2.0 * err:
        phase = "solid"
    elif eta - 2.0 * err <= ETA6_HEXATIC_MAX + 1e-12:  # rounding of an exact 1/4
        phase = "hexatic"
    else:
        phase = "liquid"
    return {"eta_6": eta, "eta_6_error": err, "r_range": list(fit.range),
            "n_bins": fit.n_points, "phase": phase}
