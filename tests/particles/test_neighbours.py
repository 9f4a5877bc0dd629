"""The Verlet list of the fused kernel (``openactive/particles/_neighbours.py``) vs brute force."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.crystal import lattice_spacing, triangular_lattice
from openactive.particles._neighbours import VerletList


def crystal(n_x: int, n_y: int, seed: int = 0, noise: float = 0.3):
    lattice, box = triangular_lattice(n_x, n_y, lattice_spacing(1.0, 2.0))
    rng = np.random.default_rng(seed)
    return lattice + rng.normal(0.0, noise, lattice.shape), np.asarray(box), rng


def wrapped(pos: np.ndarray, box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w = pos - box * np.floor(pos / box)
    return np.ascontiguousarray(w[:, 0]), np.ascontiguousarray(w[:, 1])


def pairs_within(pos: np.ndarray, box: np.ndarray, r: float) -> set[tuple[int, int]]:
    """All ordered pairs (i, j), i != j, closer than r (minimum image), by brute force."""
    d = pos[None, :, :] - pos[:, None, :]
    d -= box * np.round(d / box)
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    i, j = np.nonzero(dist < r)
    return set(zip(i.tolist(), j.tolist(), strict=True))


def listed(nl: VerletList) -> set[tuple[int, int]]:
    return {(i, int(j)) for i in range(nl.n)
            for j in nl.neighbours[nl.start[i]:nl.start[i + 1]]}


@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("shape, cutoff", [((12, 12), 2.0), ((12, 12), 3.0), ((4, 4), 2.0)])
def test_build_lists_exactly_the_pairs_within_the_list_radius(shape, cutoff, parallel):
    pos, box, _ = crystal(*shape)
    nl = VerletList(len(pos), box, cutoff, 0.3, parallel=parallel)
    nl.build(*wrapped(pos, box))
    assert nl.small == (shape == (4, 4))  # the all-pairs branch in a box of < 3 cells
    assert listed(nl) == pairs_within(pos, box, nl.r_list)
    for i in range(nl.n):  # rows sorted by index (the force pass relies on it)
        row = nl.neighbours[nl.start[i]:nl.start[i + 1]]
        assert np.all(np.diff(row) > 0)


@pytest.mark.parametrize("parallel", [False, True])
def test_list_stays_complete_under_motion_and_rebuilds_past_half_the_skin(parallel):
    pos, box, rng = crystal(12, 12, seed=1)
    skin = 0.4
    nl = VerletList(len(pos), box, 3.0, skin, parallel=parallel)
    assert nl.update(*wrapped(pos, box))  # first call builds
    for _ in range(30):
        # random walks; each particle moves less than skin/2 from where the list was built
        # only for a while, so some calls rebuild and some do not
        pos = pos + rng.normal(0.0, 0.03, pos.shape)
        before = nl.builds
        x, y = wrapped(pos, box)
        d = pos - np.column_stack([nl.x0, nl.y0])
        d -= box * np.round(d / box)
        must_rebuild = np.hypot(d[:, 0], d[:, 1]).max() > skin / 2
        assert nl.update(x, y) == must_rebuild
        assert nl.builds == before + must_rebuild
        assert pairs_within(pos, box, nl.cutoff) <= listed(nl)


def test_one_particle_crossing_the_skin_in_one_step_forces_a_rebuild():
    pos, box, _ = crystal(12, 12, seed=2, noise=0.0)
    nl = VerletList(len(pos), box, 3.0, 0.4)
    nl.update(*wrapped(pos, box))
    # move particle 0 next to a particle it was far from: far beyond the list radius before
    target = 50
    assert (0, target) not in listed(nl)
    pos[0] = pos[target] + np.array([0.0, 1.0])
    assert nl.update(*wrapped(pos, box))
    assert (0, target) in listed(nl) and (target, 0) in listed(nl)
    # a move just under skin/2 does not rebuild
    pos[1] += np.array([0.199, 0.0])
    assert not nl.update(*wrapped(pos, box))


def test_rewrapping_positions_by_whole_boxes_is_no_motion():
    pos, box, _ = crystal(12, 12, seed=3)
    nl = VerletList(len(pos), box, 2.0, 0.4)
    nl.update(*wrapped(pos, box))
    shifted = pos + box * np.array([3.0, -2.0])
    # positions given unwrapped a different way: same wrapped values up to rounding
    assert not nl.update(*wrapped(shifted, box))


def test_bad_skin_and_too_small_box_are_refused():
    with pytest.raises(ValueError, match="skin"):
        VerletList(10, (20.0, 20.0), 2.0, 0.0)
    with pytest.raises(ValueError, match="list radius"):
        VerletList(10, (6.0, 20.0), 3.0, 0.5)


@pytest.mark.parametrize("parallel", [False, True])
def test_a_row_fuller_than_the_scan_width_widens_and_rescans(parallel):
    """Rows are scanned into a fixed width (twice a uniform fluid's count); a cluster far
    denser than that (a quarter of the disks in one small patch) must still give the exact,
    index-sorted list."""
    pos, box, rng = crystal(12, 12, noise=0.1)
    pos[:36] = box / 2 + rng.uniform(-1.0, 1.0, (36, 2))
    nl = VerletList(len(pos), tuple(box), 2.0, 0.4, parallel=parallel)
    width = nl._rows.shape[1]
    nl.build(*wrapped(pos, box))
    assert np.diff(nl.start).max() > width and nl._rows.shape[1] > width
    assert listed(nl) == pairs_within(pos, box, nl.r_list)
    for i in range(nl.n):
        row = nl.neighbours[nl.start[i]:nl.start[i + 1]]
        assert np.all(np.diff(row) > 0)
