"""Locating a transition from both starts (openactive.study.transitions) on exact cases."""

from __future__ import annotations

import math

import pytest

from openactive.study.transitions import both_starts

F = [0.05, 0.06, 0.07, 0.08, 0.09]


def test_starts_that_meet_give_the_interval_between_solid_and_liquid() -> None:
    ordered = [(0.9, 0.01), (0.85, 0.01), (0.3, 0.02), (0.1, 0.01), (0.05, 0.01)]
    disordered = [(0.88, 0.01), (0.84, 0.01), (0.31, 0.02), (0.1, 0.01), (0.06, 0.01)]
    out = both_starts(F, ordered, disordered)
    assert out["state"] == ["solid", "solid", "liquid", "liquid", "liquid"]
    assert out["melting_interval"] == [0.06, 0.07] and out["split"] == []
    assert "both liquid from f = 0.07" in out["how"]


def test_starts_that_split_mark_a_hysteresis_window_inside_the_interval() -> None:
    ordered = [(0.9, 0.01), (0.8, 0.01), (0.75, 0.01), (0.2, 0.01), (0.05, 0.01)]
    disordered = [(0.9, 0.01), (0.8, 0.01), (0.2, 0.01), (0.1, 0.01), (0.05, 0.01)]
    out = both_starts(F, ordered, disordered)
    assert out["state"] == ["solid", "solid", "split", "split", "liquid"]
    assert out["melting_interval"] == [0.07, 0.09]  # the lattice start solid up to 0.07
    assert [s["f"] for s in out["split"]] == [0.07, 0.08]
    assert out["split"][0] == {"f": 0.07, "ordered": "solid", "disordered": "liquid",
                               "difference": pytest.approx(0.55)}
    assert "hysteresis" in out["how"] and "lattice start alone" in out["how"]


def test_a_disordered_start_that_never_orders_leaves_the_lower_end_to_the_lattice() -> None:
    """ABP at N = 16384, t = 10^4 (seed 1): the disordered start stays polycrystalline below
    melting, the lattice start melts between 0.08 and 0.09, both are liquid at 0.09."""
    f = [0.06, 0.07, 0.075, 0.08, 0.09]
    ordered = [(0.986, 0.001), (0.972, 0.002), (0.868, 0.01), (0.722, 0.02), (0.153, 0.01)]
    disordered = [(0.385, 0.02), (0.805, 0.01), (0.537, 0.02), (0.414, 0.02), (0.17, 0.01)]
    out = both_starts(f, ordered, disordered)
    assert out["state"] == ["split", "split", "split", "split", "liquid"]
    assert out["melting_interval"] == [0.08, 0.09]
    assert out["how"].startswith("both starts liquid from f = 0.09")
    assert "0.06, 0.07, 0.075, 0.08" in out["how"]


def test_the_agreement_criterion_is_sigmas_or_the_tolerance() -> None:
    # difference 0.04 <= tolerance 0.05: meet; 0.2 with errors 0.05 each: 0.2 <= 3 * 0.0707
    assert both_starts([0.1], [(0.6, math.nan)], [(0.56, math.nan)])["state"] == ["solid"]
    assert both_starts([0.1], [(0.7, 0.05)], [(0.5, 0.05)])["state"] == ["solid"]
    assert both_starts([0.1], [(0.7, 0.01)], [(0.5, 0.01)])["state"] == ["split"]


def test_an_unbracketed_transition_says_so_and_bad_input_is_refused() -> None:
    solid = [(0.9, 0.01)] * 3
    out = both_starts(F[:3], solid, solid)
    assert out["melting_interval"] is None and "not bracketed" in out["how"]
    with pytest.raises(ValueError, match="one entry per f"):
        both_starts(F, solid, solid)
    with pytest.raises(ValueError, match="must increase"):
        both_starts([0.2, 0.1, 0.3], solid, solid)

