"""Overdamped vertex dynamics with pair-wise or particle-wise active forces (science §2).

    zeta dr_mu/dt = -dU/dr_mu + lambda_mu    (no translational thermal noise)

* **jtVM** (junction tensions, pair-wise): ``lambda_mu = sum_{edges mu-nu} T_mu_nu l_hat_mu_nu``
  with ``l_mu_nu = r_nu - r_mu``; the two ends of an edge get opposite forces, so the active
  forces add up to zero exactly. Each edge tension is an Ornstein-Uhlenbeck process
  ``tau dT/dt = -T + sqrt(2 f^2 tau) eta`` (stationary variance f^2, correlation
  ``exp(-|t|/tau)``), advanced exactly:
  ``T <- T exp(-dt/tau) + f sqrt(1 - exp(-2 dt/tau)) N(0, 1)``.
* **SPVM** (self-propelled vertices, particle-wise): ``lambda_mu = f u(theta_mu)``,
  ``theta <- theta + sqrt(2 D_r dt) N(0, 1)`` (exact for a Brownian angle). Science §1's
  ``dtheta/dt = sqrt(1/tau) eta`` is ``D_r = 1/(2 tau)`` (the default); the study's vertex
  engine used ``D_r = 1/tau``.

Integrators (positions; the active variables are always advanced exactly):

* ``"euler"`` (Euler-Maruyama): ``r_n+1 = r_n + dt/zeta F(r_n, T_n)``.
* ``"heun"``: ``r* = r_n + dt/zeta F(r_n, T_n)``,
  ``r_n+1 = r_n + dt/(2 zeta) [F(r_n, T_n) + F(r*, T_n+1)]`` (second order in dt for the
  deterministic part).

``F`` is the total force, from which the mean over vertices is subtracted when
``remove_mean_force`` is on (as in the study's run script).

References: the 2024 study restated in science §2 (jtVM and SPVM as used here); fluctuating
junction tensions: M. Krajnc, S. Dasgupta, P. Ziherl, J. Prost, Phys. Rev. E 98, 022409 (2018);
self-propelled vertices: D. L. Barton et al., PLoS Comput. Biol. 13, e1005569 (2017).
"""

from __future__ import annotations

import math

import numpy as np

from openactive.units import default_D_r
from openactive.vertex import _forces, _geometry, _kernel_vectors
from openactive.vertex._kernel_vectors import INTEGRATORS, MODELS
from openactive.vertex.mesh import Mesh

__all__ = ["INTEGRATORS", "MODELS", "active_forces", "angle_kick", "default_D_r",
           "ou_coefficients"]


def ou_coefficients(f: float, tau: float, dt: float) -> tuple[float, float]:
    """Exact OU step ``T <- decay T + kick N(0,1)``: ``(exp(-dt/tau), f sqrt(1 - exp(-2dt/tau)))``.

    Args:
        f: stationary standard deviation of the tension [energy/length].
        tau: correlation time [time].
        dt: time step [time].
    """
    decay = math.exp(-dt / tau)
    return decay, f * math.sqrt(-math.expm1(-2.0 * dt / tau))


def angle_kick(D_r: float, dt: float) -> float:
    """Standard deviation ``sqrt(2 D_r dt)`` of an angle increment over ``dt``."""
    return math.sqrt(2.0 * D_r * dt)


def active_forces(mesh: Mesh, model: str, f: float, tension: np.ndarray | None = None,
                  theta: np.ndarray | None = None) -> np.ndarray:
    """Active forces lambda on the vertices, ``(V, 2) numpy.ndarray`` [energy/length].

    Args:
        mesh: the tiling.
        model: ``"jtvm"`` (needs ``tension``, ``(E,)``) or ``"spvm"`` (needs ``theta``, ``(V,)``).
        f: SPVM self-propulsion magnitude (unused by jtVM, whose scale is in the tensions).
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {sorted(MODELS)}, got {model!r}")
    code = MODELS[model]
    if code == _kernel_vectors.MODEL_JTVM:
        if tension is None or np.shape(tension) != (mesh.n_edges,):
            raise ValueError(f"jtvm needs tension of shape ({mesh.n_edges},)")
        tension = np.ascontiguousarray(tension, dtype=np.float64)
        theta = np.zeros(0)
    else:
        if theta is None or np.shape(theta) != (mesh.n_vertices,):
            raise ValueError(f"spvm needs theta of shape ({mesh.n_vertices},)")
        theta = np.ascontiguousarray(theta, dtype=np.float64)
        tension = np.zeros(0)
    A, P, _, _ = _geometry.geometry(mesh.positions, mesh.cell_vertices, mesh.cell_sides, *mesh.box)
    fpar, _ = _kernel_vectors.pack(mesh.box, f=f)
    _, f_act = _forces.forces(mesh.positions, mesh.vertex_neighbours, mesh.vertex_cells,
                        mesh.vertex_edges, A, P, fpar, code, tension, theta)
    return f_act
