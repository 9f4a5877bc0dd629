"""The defect census on exact cases: a perfect crystal (none), hand-built coordination maps
with known clusters (a free dislocation, a bound pair, a free disclination, a neutral string),
and a crystal with one vacancy (its ring of neighbours, net charge, counted as charged)."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.analysis.defects import defect_clusters, defect_statistics
from openactive.crystal import lattice_spacing, triangular_lattice


def _chain(n: int, edges: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    i = np.array([a for a, b in edges] + [b for a, b in edges])
    j = np.array([b for a, b in edges] + [a for a, b in edges])
    return i, j


def test_a_perfect_crystal_has_no_defects() -> None:
    r, box = triangular_lattice(16, 16, lattice_spacing(1.0, 2.0))
    stats = defect_statistics(r, box)
    assert stats["defect_fraction"] == 0 and stats["n_clusters"] == 0


def test_each_kind_of_cluster_is_counted() -> None:
    # 0-1: a 5-7 pair (free dislocation); 2-3-4-5: 5-7-5-7 (bound pair); 6: a lone 5 (free
    # disclination); 7-8-9-10-11-12: a neutral string of six; 13-15: crystal (z = 6)
    z = np.array([5, 7, 5, 7, 5, 7, 5, 5, 7, 5, 7, 5, 7, 6, 6, 6])
    edges = [(0, 1), (2, 3), (3, 4), (4, 5), (7, 8), (8, 9), (9, 10), (10, 11), (11, 12),
             (1, 13), (6, 14), (12, 15)]
    i, j = _chain(len(z), edges)
    stats = defect_statistics(z=z, neighbours=(i, j))
    assert stats == {"defect_fraction": 13 / 16, "n_clusters": 4, "dislocations": 1,
                     "bound_dislocation_pairs": 1, "free_disclinations": 1,
                     "charged_clusters": 1, "other_neutral_clusters": 1}
    sizes = [len(c) for c in defect_clusters(z, i, j)]
    assert sizes == [6, 4, 2, 1]


def test_a_vacancy_is_a_ring_of_defects() -> None:
    r, box = triangular_lattice(16, 16, lattice_spacing(1.0, 2.0))
    stats = defect_statistics(np.delete(r, 100, axis=0), box)
    assert stats["n_clusters"] >= 1 and 0 < stats["defect_fraction"] < 0.05
    with pytest.raises(ValueError, match="positions and box"):
        defect_statistics(r)


def test_the_hexatic_exponent_of_exact_power_laws_and_its_phase() -> None:
    from openactive.analysis.defects import hexatic_exponent

    r = np.linspace(1.0, 40.0, 200)
    for eta, phase in ((0.0, "solid"), (0.12, "hexatic"), (0.25, "hexatic"), (0.6, "liquid")):
        out = hexatic_exponent(r, 0.9 * r**-eta, 3.0, 30.0)
        assert out["eta_6"] == pytest.approx(eta, abs=1e-12) and out["phase"] == phase
        assert out["r_range"][0] >= 3.0 and out["r_range"][1] <= 30.0
    rng = np.random.default_rng(1)  # a noisy solid: eta_6 within two errors of 0
    noisy = 0.9 * np.exp(0.01 * rng.standard_normal(r.size))
    assert hexatic_exponent(r, noisy, 3.0, 30.0)["phase"] == "solid"
