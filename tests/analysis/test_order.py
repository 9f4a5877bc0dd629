"""Hexatic and translational order against lattices with known answers (science §4)."""

import numpy as np
import pytest
import qhull_reference

from openactive.analysis import (
    first_peak,
    global_order,
    hexatic,
    order_timeseries,
    structure_factor,
    translational,
    voronoi_neighbours,
)
from openactive.crystal import triangular_lattice


def square_lattice(n, a=1.0):
    x, y = np.meshgrid((np.arange(n) + 0.5) * a, (np.arange(n) + 0.5) * a)
    return np.column_stack([x.ravel(), y.ravel()]), (n * a, n * a)


@pytest.mark.parametrize("shape", [(8, 8), (12, 6), (3, 4)])
def test_perfect_triangular_lattice(shape):
    r, box = triangular_lattice(*shape, 1.7)
    psi, z = hexatic(r, box)
    # bonds at multiples of 60 degrees: exp(6 i theta) = 1 exactly, up to rounding
    np.testing.assert_allclose(psi, 1.0, atol=1e-12)
    assert np.all(z == 6)
    assert global_order(psi) == pytest.approx(1.0, abs=1e-12)


def test_perfect_square_lattice_is_zero():
    # Four co-circular points per square: Qhull draws an arbitrary diagonal, whose dual
    # Voronoi edge has zero length. Voronoi neighbours drop it, so z = 4 and
    # psi_6 = (1 - 1 + 1 - 1)/4 = 0 exactly, with no randomness.
    r, box = square_lattice(10)
    psi, z = hexatic(r, box)
    assert np.all(z == 4)
    np.testing.assert_allclose(np.abs(psi), 0.0, atol=1e-12)


def test_jittered_square_lattice_has_no_global_hexatic_order():
    # With a tiny jitter the diagonals are real (but random) neighbours: local psi_6 is
    # +-i/3-like, the global average cancels to O(1/sqrt(N)); 0.1 is > 5 sigma for N = 900.
    r, box = square_lattice(30)
    r = r + 1e-6 * np.random.default_rng(0).standard_normal(r.shape)
    psi, z = hexatic(r, box)
    assert global_order(psi) < 0.1
    assert np.mean(z) == pytest.approx(6.0, abs=1e-12)  # Euler: mean degree 6 on a torus


def test_bond_flip_gives_two_dislocation_pairs():
    # Push the two ends of one bond apart (length 1 -> 1.5) and pull the other two corners of
    # its rhombus in (to 0.67 < 0.75 from the centre, inside the circle on that bond as
    # diameter, so the angles opposite the bond exceed 90 degrees): the Delaunay diagonal
    # flips, the ends lose a neighbour (z = 5) and the others gain one (z = 7), a bound pair
    # of 5-7 dislocations.
    n = 8
    r, box = triangular_lattice(n, n, 1.0)
    i = 3 * n + 3  # an interior site (row 3, column 3)
    j = i + 1  # bond along x
    # the two common neighbours of i and j, in the rows above and below
    d = np.hypot(*(r - 0.5 * (r[i] + r[j])).T)
    k, l = np.argsort(d)[2:4]
    r = r.copy()
    r[i] += [-0.25, 0.0]
    r[j] += [0.25, 0.0]
    for m in (k, l):
        r[m] += 0.2 * np.sign(0.5 * (r[i, 1] + r[j, 1]) - r[m, 1]) * np.array([0.0, 1.0])
    psi, z = hexatic(r, box)
    assert sorted(np.flatnonzero(z == 5).tolist()) == sorted([i, j])
    assert sorted(np.flatnonzero(z == 7).tolist()) == sorted([k, l])
    assert np.count_nonzero(z == 6) == len(r) - 4
    ii, jj, _ = voronoi_neighbours(r, box)
    pairs = set(zip(ii.tolist(), jj.tolist(), strict=True))
    assert (k, l) in pairs and (i, j) not in pairs
    assert {(i, k), (i, l), (j, k), (j, l)} <= pairs  # each 5 touches each 7


def test_neighbours_are_symmetric_and_periodic():
    r, box = triangular_lattice(10, 8, 1.0)
    rng = np.random.default_rng(1)
    r = r + 0.12 * rng.standard_normal(r.shape)
    i, j, d = voronoi_neighbours(r, box)
    forward = {(a, b): v for a, b, v in zip(i.tolist(), j.tolist(), d, strict=True)}
    for (a, b), v in forward.items():
        np.testing.assert_allclose(forward[(b, a)], -v, atol=1e-12)
    # bond vectors are the minimum images of the position differences
    raw = r[j] - r[i]
    L = np.array(box)
    np.testing.assert_allclose(d, raw - L * np.round(raw / L), atol=1e-12)
    psi, z = hexatic(r, box)
    for shift in ([box[0], -2 * box[1]], [0.37, -1.91]):
        psi_s, z_s = hexatic(r + np.array(shift), box)
        np.testing.assert_array_equal(z_s, z)
        np.testing.assert_allclose(psi_s, psi, atol=1e-12)


def test_translational_order_on_a_perfect_lattice():
    r, box = triangular_lattice(12, 10, 1.9)
    q, S = structure_factor(r, box, 5.0)
    q0 = first_peak(q, S)
    psi_q = translational(r, q0)
    np.testing.assert_allclose(psi_q, 1.0, atol=1e-12)
    # any particle as origin, wrapped positions or a whole-box shift: still 1 (q0 on the grid)
    np.testing.assert_allclose(translational(np.mod(r + 5.0, box), q0, r0=7), 1.0, atol=1e-10)
    # a uniform rotation of the phase does not change |Psi|; a random phase field kills it
    rng = np.random.default_rng(2)
    shifted = r + rng.uniform(0, 1, r.shape) * 3.0
    assert global_order(translational(r, q0)) == pytest.approx(1.0)
    assert global_order(translational(shifted, q0)) < 0.3


def test_timeseries_and_global_order_over_frames():
    r, box = triangular_lattice(8, 8, 1.0)
    rng = np.random.default_rng(3)
    frames = np.stack([r, r + 0.3 * rng.standard_normal(r.shape)])
    ts = order_timeseries(frames, box)
    assert ts.shape == (2,)
    assert ts[0] == pytest.approx(1.0) and ts[1] < ts[0]
    psi = np.stack([hexatic(f, box)[0] for f in frames])
    assert global_order(psi) == pytest.approx(ts.mean())


def test_small_box_needs_images_of_images():
    # 12 particles: the padding is wider than the box, so images beyond the first shell
    r, box = triangular_lattice(3, 4, 1.0)
    psi, z = hexatic(r, box)
    assert np.all(z == 6)
    np.testing.assert_allclose(psi, 1.0, atol=1e-12)


def test_against_freud():
    freud = pytest.importorskip("freud")
    r, box = triangular_lattice(16, 16, 1.0)
    rng = np.random.default_rng(4)
    r = r + 0.15 * rng.standard_normal(r.shape)
    psi, z = hexatic(r, box)
    fbox = freud.box.Box(box[0], box[1], is2D=True)
    points = np.zeros((len(r), 3))
    points[:, :2] = np.mod(r, box) - 0.5 * np.array(box)
    voro = freud.locality.Voronoi()
    voro.compute((fbox, points))
    hex_ = freud.order.Hexatic(k=6)
    hex_.compute((fbox, points), neighbors=voro.nlist)
    nz = np.bincount(voro.nlist.query_point_indices, minlength=len(r))
    np.testing.assert_array_equal(nz, z)
    # freud stores positions in float32: |r| <= 8 carries ~5e-7 absolute error per bond
    # component, i.e. ~5e-7 in theta and 6x that in exp(6 i theta): 3e-5 is a safe bound
    np.testing.assert_allclose(hex_.particle_order, psi, atol=3e-5)


def _bond_set(i, j, d):
    return {(int(a), int(b), round(float(x), 8), round(float(y), 8))
            for a, b, (x, y) in zip(i, j, d, strict=True)}


@pytest.mark.parametrize("case", ["crystal", "perturbed", "liquid", "tiny", "unwrapped"])
def test_voronoi_kernel_equals_the_qhull_triangulation(case):
    """Same bonds and psi_6 as the periodic Delaunay triangulation of a padded copy."""
    rng = np.random.default_rng(11)
    r, box = triangular_lattice(14, 12, 1.1)
    if case == "perturbed":
        r = r + 0.08 * rng.standard_normal(r.shape)
    elif case == "liquid":
        r = rng.uniform(0, 1, (3000, 2)) * np.array([50.0, 37.0])
        box = (50.0, 37.0)
    elif case == "tiny":
        r = rng.uniform(0, 1, (7, 2)) * np.array([2.0, 3.0])
        box = (2.0, 3.0)
    elif case == "unwrapped":
        r = rng.uniform(-60, 90, (400, 2))
        box = (11.0, 9.0)
    psi, z = hexatic(r, box)
    psi_ref, z_ref = qhull_reference.hexatic(r, box)
    np.testing.assert_array_equal(z, z_ref)
    np.testing.assert_allclose(psi, psi_ref, rtol=0, atol=1e-12)
    assert _bond_set(*voronoi_neighbours(r, box)) == _bond_set(
        *qhull_reference.voronoi_neighbours(r, box))


def test_voronoi_kernel_reports_a_bad_configuration():
    r = np.zeros((5, 2))  # coincident points: no cell is closed
    with pytest.raises(RuntimeError, match="Voronoi cell"):
        hexatic(r, (3.0, 3.0))
    with pytest.raises(ValueError, match="k must be"):
        hexatic(triangular_lattice(4, 4, 1.0)[0], (4.0, 4 * np.sqrt(3) / 2), k=0)
