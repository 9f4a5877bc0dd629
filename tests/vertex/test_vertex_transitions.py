"""T1 transitions: geometry, topology, new tensions, refusals, and a long stress run."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from openactive.vertex.engine import VertexEngine
from openactive.vertex.mesh import Mesh
from openactive.vertex.transitions import t1_normals, t1_transitions


def minimum_image(d, box):
    L = np.asarray(box)
    return d - L * np.round(d / L)


def shorten(mesh: Mesh, e: int, length: float, flip: bool = False) -> None:
    """Move the ends of edge e symmetrically about its midpoint to the given length."""
    a, b = mesh.edge_vertices[e]
    d = minimum_image(mesh.positions[b] - mesh.positions[a], mesh.box)
    mid = mesh.positions[a] + 0.5 * d
    u = d / np.linalg.norm(d) * (-1 if flip else 1)
    mesh.positions[a] = np.mod(mid - 0.5 * length * u, mesh.box)
    mesh.positions[b] = np.mod(mid + 0.5 * length * u, mesh.box)


def cells_of_edge(mesh: Mesh, e: int) -> set[int]:
    a, b = mesh.edge_vertices[e]
    return set(mesh.vertex_cells[a].tolist()) & set(mesh.vertex_cells[b].tolist())


def shares_edge(mesh: Mesh, c1: int, c2: int) -> bool:
    return any(cells_of_edge(mesh, e) == {c1, c2} for e in range(mesh.n_edges))


@pytest.mark.parametrize("flip", [False, True])
def test_single_t1(flip):
    mesh = Mesh.hexagonal(6, 6)
    e = 40
    shorten(mesh, e, 0.01, flip=flip)  # flip: a and b have just passed each other
    a, b = mesh.edge_vertices[e]
    old_d = minimum_image(mesh.positions[b] - mesh.positions[a], mesh.box)
    old_mid = mesh.positions[a] + 0.5 * old_d
    losing = cells_of_edge(mesh, e)
    gaining = (set(mesh.vertex_cells[a].tolist()) | set(mesh.vertex_cells[b].tolist())) - losing
    assert len(losing) == 2 and len(gaining) == 2
    tension = np.random.default_rng(0).standard_normal(mesh.n_edges)
    before = tension.copy()
    area_total = mesh.areas().sum()

    done, refused = t1_transitions(mesh, 0.02, 0.022, tension=tension, f=0.3, key=5, step=9)

    assert (done, refused) == (1, 0)
    mesh.check()
    new_d = minimum_image(mesh.positions[b] - mesh.positions[a], mesh.box)
    assert np.linalg.norm(new_d) == pytest.approx(0.022, rel=1e-10)
    assert abs(np.dot(new_d, old_d)) < 1e-12  # perpendicular
    np.testing.assert_allclose(minimum_image(mesh.positions[a] + 0.5 * new_d - old_mid,
                                             mesh.box), 0.0, atol=1e-14)
    assert cells_of_edge(mesh, e) == gaining  # neighbour exchange
    assert not shares_edge(mesh, *losing)
    assert all(mesh.cell_sides[c] == 5 for c in losing)
    assert all(mesh.cell_sides[c] == 7 for c in gaining)
    assert (mesh.n_cells, mesh.n_vertices, mesh.n_edges) == (36, 72, 108)
    assert mesh.areas().sum() == pytest.approx(area_total, rel=1e-13)
    # the new junction gets a fresh stationary draw; the others keep their tensions
    assert tension[e] == 0.3 * t1_normals(5, 9, e + 1)[e]
    np.testing.assert_array_equal(np.delete(tension, e), np.delete(before, e))


def test_engine_makes_t1_on_the_next_step():
    # a long new edge (0.1), so that it is not flipped back within the first step
    eng = VertexEngine(model="jtvm", n_x=6, n_y=6, f=0.0, tau=5.0, dt=0.01, t1_length=0.1)
    mesh = eng.mesh.copy()
    shorten(mesh, 17, 0.015)
    eng.set_vertices(mesh.positions)
    eng.step(1)
    assert eng.t1_count == 1
    assert np.bincount(eng.mesh.cell_sides).tolist() == [0, 0, 0, 0, 0, 2, 32, 2]
    # the hexagonal solid heals: the new edge shrinks and the reverse T1 restores hexagons
    eng.step(2000)
    assert eng.t1_count == 2
    assert np.all(eng.mesh.cell_sides == 6)


def test_t1_refused_on_a_triangle():
    """Shrink one cell to a triangle by three T1s; a fourth T1 on it is refused."""
    mesh = Mesh.hexagonal(6, 6)
    c = 14
    for _ in range(3):
        verts = mesh.cell_vertices[c, : mesh.cell_sides[c]]
        a, b = verts[0], verts[1]
        e = int(mesh.vertex_edges[a, list(mesh.vertex_neighbours[a]).index(b)])
        shorten(mesh, e, 0.01)
        assert t1_transitions(mesh, 0.02, 0.1) == (1, 0)
        mesh.check()
    assert mesh.cell_sides[c] == 3
    a, b = mesh.cell_vertices[c, :2]
    e = int(mesh.vertex_edges[a, list(mesh.vertex_neighbours[a]).index(b)])
    shorten(mesh, e, 0.01)
    before = mesh.copy()
    assert t1_transitions(mesh, 0.02, 0.1) == (0, 1)
    np.testing.assert_array_equal(mesh.cell_vertices, before.cell_vertices)
    np.testing.assert_array_equal(mesh.positions, before.positions)


def test_t1_refused_and_undone_if_a_cell_would_self_intersect():
    # a new edge of length 3 sticks out through the far sides of the two cells that lose the
    # old edge (they are 1.07 wide): the T1 must be undone, bit for bit
    mesh = Mesh.hexagonal(6, 6)
    shorten(mesh, 25, 0.01)
    tension = np.linspace(-1.0, 1.0, mesh.n_edges)
    before, t_before = mesh.copy(), tension.copy()
    assert t1_transitions(mesh, 0.02, 3.0, tension=tension, f=0.5) == (0, 1)
    for name in ("positions", "vertex_neighbours", "vertex_cells", "vertex_edges",
                 "cell_vertices", "cell_sides", "edge_vertices"):
        np.testing.assert_array_equal(getattr(mesh, name), getattr(before, name), err_msg=name)
    np.testing.assert_array_equal(tension, t_before)
    mesh.check()


def test_t1_normals_are_standard_normal():
    # 2e5 draws: mean and variance within 5 standard errors, and a KS test
    x = np.concatenate([t1_normals(123, step, 20_000) for step in range(10)])
    M = x.size
    assert abs(x.mean()) < 5 / np.sqrt(M)
    assert abs(x.var() - 1) < 5 * np.sqrt(2 / M)
    assert stats.kstest(x, "norm").pvalue > 1e-4
    assert not np.array_equal(t1_normals(1, 0, 10), t1_normals(2, 0, 10))
    assert not np.array_equal(t1_normals(1, 0, 10), t1_normals(1, 1, 10))


def stress(n_x, n_y, steps, f, model="jtvm", integrator="euler"):
    eng = VertexEngine(model=model, n_x=n_x, n_y=n_y, f=f, tau=5.0, dt=0.01, seed=1,
                       integrator=integrator)
    N = eng.n_cells
    area = eng.box[0] * eng.box[1]
    for _ in range(steps // 1000):
        eng.step(1000)  # full mesh check after each call
        assert (eng.n_cells, eng.n_vertices, eng.n_edges) == (N, 2 * N, 3 * N)
        assert eng.mesh.vertex_neighbours.shape == (2 * N, 3)  # 3-fold by construction ...
        assert eng.mesh.cell_sides.sum() == 6 * N  # ... and each vertex in 3 cells
        assert eng.areas().sum() == pytest.approx(area, rel=1e-10)
    return eng


def test_stress_run_many_t1s():
    """10^5 steps at f = 0.3 (far beyond melting, f_c ~ 0.05) on 6 x 6 cells: ~2e4 T1s.

    (On 4 x 4 cells, cells this elongated reach half the box; the mesh check stops that.)
    """
    eng = stress(6, 6, 100_000, 0.3)
    assert eng.t1_count > 10_000
    assert np.all(np.isfinite(eng.centroids()))


@pytest.mark.validate  # opt in with --validate (tests/conftest.py)
@pytest.mark.parametrize("model, integrator", [("jtvm", "euler"), ("jtvm", "heun"),
                                               ("spvm", "euler")])
def test_stress_run_long(model, integrator):
    """10^6 steps at f = 0.3 on 8 x 8 cells (opt in with --validate; ~1 min each).

    jtVM makes ~3.5e5 T1s, SPVM ~2e4. (Far beyond this, e.g. SPVM at f = 0.6, vertices are
    pushed through non-adjacent edges of thin cells without any edge getting short: the mesh
    check then stops the run, as it must.)
    """
    eng = stress(8, 8, 1_000_000, 0.3, model, integrator)
    assert eng.t1_count > (100_000 if model == "jtvm" else 10_000)
    assert eng.t1_refused < 1e-2 * eng.t1_count
