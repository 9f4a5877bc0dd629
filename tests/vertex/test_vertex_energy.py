"""Energy and analytic forces of the vertex model (science §2), and relaxation at f = 0."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.vertex.energy import energy, interaction_forces
from openactive.vertex.engine import VertexEngine
from openactive.vertex.mesh import Mesh
from openactive.vertex.transitions import t1_transitions

P_HEX = 2.0 * np.sqrt(2.0 * np.sqrt(3.0))


def energy_reference(mesh: Mesh, k: float, A0: float, s0: float) -> float:
    """U = sum_i k/(2 A0) (A_i - A0)^2 + k/2 (P_i - P0)^2 from explicit polygon loops."""
    U = 0.0
    for i in range(mesh.n_cells):
        poly = mesh.polygon(i)
        x, y = poly[:, 0], poly[:, 1]
        A = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        P = np.sum(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1))
        U += k / (2 * A0) * (A - A0) ** 2 + k / 2 * (P - s0 * np.sqrt(A0)) ** 2
    return U


def perturbed(n_x, n_y, amp, seed, A0=1.0):
    mesh = Mesh.hexagonal(n_x, n_y, A0)
    rng = np.random.default_rng(seed)
    mesh.positions[:] = np.mod(mesh.positions + amp * rng.standard_normal(mesh.positions.shape),
                               mesh.box)
    return mesh


def central_differences(mesh: Mesh, k, A0, s0, h=1e-6) -> np.ndarray:
    grad = np.zeros_like(mesh.positions)
    base = mesh.positions.copy()
    for v in range(mesh.n_vertices):
        for d in range(2):
            mesh.positions[:] = base
            mesh.positions[v, d] += h
            up = energy(mesh, k, A0, s0)
            mesh.positions[:] = base
            mesh.positions[v, d] -= h
            um = energy(mesh, k, A0, s0)
            grad[v, d] = (up - um) / (2 * h)
    mesh.positions[:] = base
    return grad


@pytest.mark.parametrize("seed, k, A0, s0", [(0, 1.0, 1.0, 3.72), (1, 2.5, 0.7, 3.9),
                                             (2, 0.5, 1.3, 3.5)])
def test_forces_match_central_differences(seed, k, A0, s0):
    mesh = perturbed(4, 4, 0.08 * np.sqrt(A0), seed, A0)
    F = interaction_forces(mesh, k, A0, s0)
    # central differences: truncation error ~ h^2 U''' ~ 1e-12, rounding ~ eps U / h ~ 1e-10
    G = central_differences(mesh, k, A0, s0)
    assert np.abs(F + G).max() <= 1e-7 * np.abs(F).max()


def test_forces_match_central_differences_after_t1s():
    # a tiling with 4-, 5-, 7- and 8-sided cells
    mesh = perturbed(5, 4, 0.03, 3)
    for e in (0, 7, 19, 33):
        a, b = mesh.edge_vertices[e]
        mid = mesh.positions[a] + 0.5 * (np.mod(mesh.positions[b] - mesh.positions[a]
                                                + 0.5 * np.asarray(mesh.box), mesh.box)
                                         - 0.5 * np.asarray(mesh.box))
        mesh.positions[a] = np.mod(mid, mesh.box)
        mesh.positions[b] = np.mod(mid + 1e-3, mesh.box)
        done, _ = t1_transitions(mesh, 0.02, 0.3)
        assert done == 1
    mesh.check()
    assert len(set(mesh.cell_sides.tolist())) > 2
    F = interaction_forces(mesh)
    G = central_differences(mesh, 1.0, 1.0, 3.72)
    assert np.abs(F + G).max() <= 1e-7 * np.abs(F).max()


def test_energy_vs_reference_loop():
    mesh = perturbed(4, 6, 0.1, 5)
    assert energy(mesh, 1.7, 1.0, 3.8) == pytest.approx(energy_reference(mesh, 1.7, 1.0, 3.8),
                                                        rel=1e-12)


def test_forces_add_up_to_zero():
    F = interaction_forces(perturbed(6, 6, 0.1, 7))
    assert np.abs(F.sum(0)).max() < 1e-12 * np.abs(F).max() * len(F)


def test_hexagonal_tiling_is_force_free():
    mesh = Mesh.hexagonal(6, 6)
    F = interaction_forces(mesh, 1.0, 1.0, 3.72)
    assert np.abs(F).max() < 1e-13
    assert energy(mesh) == pytest.approx(36 * 0.5 * (P_HEX - 3.72) ** 2, rel=1e-10)


@pytest.mark.parametrize("integrator", ["euler", "heun"])
def test_hexagonal_tiling_is_stable(integrator):
    """A small perturbation relaxes back at f = 0 with U decreasing monotonically."""
    eng = VertexEngine(model="jtvm", n_x=6, n_y=6, f=0.0, tau=5.0, dt=0.01,
                       integrator=integrator)
    U_hex = eng.energy()
    rng = np.random.default_rng(11)
    eng.set_vertices(eng.vertices() + 0.01 * rng.standard_normal((eng.n_vertices, 2)))
    U = [eng.energy()]
    for _ in range(300):
        eng.step(100)
        U.append(eng.energy())
    U = np.array(U)
    # monotone up to rounding of U (~1e-16 N)
    assert np.all(np.diff(U) <= 1e-14)
    # at s0 = 3.72 the tiling is only just rigid (P_hex - P0 = 0.0024 sets the shear modulus),
    # so shear modes relax on times ~ 1e2-1e3: by t = 300, U - U_hex is down by ~3e-5
    assert U[-1] - U_hex < 1e-4 * (U[0] - U_hex)
    np.testing.assert_allclose(eng.areas(), 1.0, atol=1e-5)
    np.testing.assert_allclose(eng.perimeters(), P_HEX, atol=2e-5)
    assert np.abs(eng.interaction_forces()).max() < 5e-5
    assert eng.t1_count == 0


def test_heun_is_second_order():
    """Deterministic relaxation (f = 0): global error ~ dt for Euler, ~ dt^2 for Heun."""

    def run(integrator, dt, t_end=2.0):
        eng = VertexEngine(model="jtvm", n_x=4, n_y=4, f=0.0, tau=5.0, dt=dt,
                           integrator=integrator)
        rng = np.random.default_rng(2)
        eng.set_vertices(eng.vertices() + 0.05 * rng.standard_normal((eng.n_vertices, 2)))
        eng.step(int(round(t_end / dt)))
        return eng.vertices()

    exact = run("heun", 0.000625)
    L = np.asarray(VertexEngine(model="jtvm", n_x=4, n_y=4, f=0.0, tau=5.0, dt=0.1).box)

    def err(r):
        d = r - exact
        return np.abs(d - L * np.round(d / L)).max()

    # halving dt from 0.01: the ratios are 2.02 and 3.73 (stiff modes, lambda dt ~ 0.1,
    # still bend the Heun ratio below its asymptotic 4)
    e_euler = [err(run("euler", dt)) for dt in (0.01, 0.005)]
    e_heun = [err(run("heun", dt)) for dt in (0.01, 0.005)]
    assert 1.8 < e_euler[0] / e_euler[1] < 2.3
    assert 3.3 < e_heun[0] / e_heun[1] < 4.5
    assert e_heun[1] < 0.01 * e_euler[1]
