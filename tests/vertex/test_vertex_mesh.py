"""Mesh builder, geometry (area, perimeter, area centroid) and mesh validation (science §2)."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.crystal import triangular_lattice
from openactive.errors import SimulationError
from openactive.vertex.mesh import Mesh, lattice_spacing

P_HEX = np.sqrt(2.0 * np.sqrt(3.0)) * 2.0  # perimeter of the unit-area regular hexagon


def perturbed(n_x: int = 5, n_y: int = 4, amp: float = 0.08, seed: int = 0) -> Mesh:
    mesh = Mesh.hexagonal(n_x, n_y)
    rng = np.random.default_rng(seed)
    mesh.positions[:] = np.mod(mesh.positions + amp * rng.standard_normal(mesh.positions.shape),
                               mesh.box)
    return mesh


def fan_reference(polygon: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Area, perimeter and area centroid of a polygon from a triangle fan (slow and obvious)."""
    area = 0.0
    moment = np.zeros(2)
    p0 = polygon[0]
    for k in range(1, len(polygon) - 1):
        p1, p2 = polygon[k], polygon[k + 1]
        a = 0.5 * ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]))
        area += a
        moment += a * (p0 + p1 + p2) / 3.0
    perimeter = sum(np.linalg.norm(polygon[(k + 1) % len(polygon)] - polygon[k])
                    for k in range(len(polygon)))
    return area, perimeter, moment / area


def test_hexagonal_counts_and_shape():
    mesh = Mesh.hexagonal(6, 4, A0=2.0)
    N = 24
    assert (mesh.n_cells, mesh.n_vertices, mesh.n_edges) == (N, 2 * N, 3 * N)
    A, P, _ = mesh.geometry()
    np.testing.assert_allclose(A, 2.0, rtol=1e-13)
    np.testing.assert_allclose(P, P_HEX * np.sqrt(2.0), rtol=1e-13)
    np.testing.assert_allclose(mesh.edge_lengths(), lattice_spacing(2.0) / np.sqrt(3.0),
                               rtol=1e-12)
    assert mesh.box[0] * mesh.box[1] == pytest.approx(N * 2.0, rel=1e-14)
    mesh.check()


def test_centroids_are_the_triangular_lattice():
    n_x, n_y = 5, 6
    mesh = Mesh.hexagonal(n_x, n_y)
    r0, box = triangular_lattice(n_x, n_y, lattice_spacing(1.0))
    assert mesh.box == pytest.approx(box, rel=1e-15)
    _, _, C = mesh.geometry()
    d = C - r0
    d -= np.asarray(box) * np.round(d / np.asarray(box))
    assert np.abs(d).max() < 1e-13


def test_centroid_area_perimeter_vs_triangle_fan():
    mesh = perturbed()
    A, P, C = mesh.geometry()
    L = np.asarray(mesh.box)
    for i in range(mesh.n_cells):
        a, p, c = fan_reference(mesh.polygon(i))
        assert A[i] == pytest.approx(a, rel=1e-12)
        assert P[i] == pytest.approx(p, rel=1e-12)
        d = C[i] - c
        d -= L * np.round(d / L)
        assert np.abs(d).max() < 1e-12
    assert A.sum() == pytest.approx(L.prod(), rel=1e-12)


def test_centroid_is_not_the_vertex_mean():
    mesh = perturbed(amp=0.1, seed=4)
    _, _, C = mesh.geometry()
    means = np.array([mesh.polygon(i).mean(0) for i in range(mesh.n_cells)])
    d = C - means
    d -= np.asarray(mesh.box) * np.round(d / np.asarray(mesh.box))
    assert np.abs(d).max() > 1e-3  # science §2 asks for the area centroid


@pytest.mark.parametrize("n_x, n_y", [(2, 4), (3, 3), (3, 2), (4.0, 4), (True, 4)])
def test_bad_sizes(n_x, n_y):
    with pytest.raises(ValueError, match="n_[xy]"):
        Mesh.hexagonal(n_x, n_y)


def test_check_detects_clockwise_cells():
    mesh = Mesh.hexagonal(4, 4)
    mesh.positions[:, 0] = np.mod(-mesh.positions[:, 0], mesh.box[0])  # mirror: all clockwise
    with pytest.raises(SimulationError, match="non-positive area"):
        mesh.check()


def test_check_detects_vertex_pushed_through_its_cell():
    mesh = Mesh.hexagonal(4, 4)
    v = mesh.cell_vertices[5, 0]
    poly = mesh.polygon(5)
    c = poly.mean(0)
    mesh.positions[v] = np.mod(c - 1.3 * (poly[0] - c), mesh.box)  # beyond the opposite vertex
    with pytest.raises(SimulationError, match="invalid vertex mesh"):
        mesh.check()


def test_check_detects_self_intersection():
    mesh = Mesh.hexagonal(4, 4)
    a, b = mesh.cell_vertices[5, 1], mesh.cell_vertices[5, 2]
    mesh.positions[[a, b]] = mesh.positions[[b, a]]  # a bow-tie: same area sum, crossing edges
    with pytest.raises(SimulationError, match="invalid vertex mesh"):
        mesh.check()


def test_check_detects_broken_topology():
    mesh = Mesh.hexagonal(4, 4)
    mesh.vertex_neighbours[3, 0] = mesh.vertex_neighbours[3, 1]
    with pytest.raises(SimulationError, match="vertex 3"):
        mesh.check()
    mesh = Mesh.hexagonal(4, 4)
    mesh.cell_sides[2] = 5
    mesh.cell_vertices[2, 5] = -1
    with pytest.raises(SimulationError, match="invalid vertex mesh"):
        mesh.check()


def test_check_detects_nan():
    mesh = Mesh.hexagonal(4, 4)
    mesh.positions[7, 1] = np.nan
    with pytest.raises(SimulationError, match="non-finite"):
        mesh.check()
