"""Numba forces of the vertex model (private): area/perimeter elasticity and active forces.

``U = sum_i [kA/2 (A_i - A0)^2 + kP/2 (P_i - P0)^2]`` (kA = k/A0, kP = k, science §2) and its
analytic gradient per vertex; jtVM ``lambda_mu = sum_edges T_mu_nu l_hat_mu_nu``, SPVM
``lambda_mu = f u(theta_mu)``. Layout of the arrays: :mod:`openactive.vertex._geometry`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from openactive.vertex._geometry import mi_folded
from openactive.vertex._kernel_vectors import (
    F_A0,
    F_F,
    F_KA,
    F_KP,
    F_LX,
    F_LY,
    F_P0,
    MODEL_JTVM,
)


@njit(cache=True)
def energy(area, perim, kA, A0, kP, P0):
    """``U = sum_i [kA/2 (A_i - A0)^2 + kP/2 (P_i - P0)^2]`` (kA = k/A0, kP = k) [energy]."""
    U = 0.0
    for i in range(area.shape[0]):
        U += 0.5 * kA * (area[i] - A0) ** 2 + 0.5 * kP * (perim[i] - P0) ** 2
    return U


@njit(cache=True)
def vertex_elastic(v, pos, vnbr, vcell, area, perim, fpar):
    """Interaction force ``-dU/dr_v`` on vertex ``v`` and its three edge unit vectors:
    ``(fx, fy, e0x, e0y, e1x, e1y, e2x, e2y)``.

    With next = vnbr[v, j], prev = vnbr[v, j+1] in cell c = vcell[v, j] (d = minimum-image
    separations from v, e = d/|d|): dA_c/dr_v = (d_j.y - d_j+1.y, d_j+1.x - d_j.x)/2 and
    dP_c/dr_v = -(e_j + e_j+1).
    """
    Lx = fpar[F_LX]
    Ly = fpar[F_LY]
    kA = fpar[F_KA]
    A0 = fpar[F_A0]
    kP = fpar[F_KP]
    P0 = fpar[F_P0]
    x = pos[v, 0]
    y = pos[v, 1]
    d0x = mi_folded(pos[vnbr[v, 0], 0] - x, Lx)
    d0y = mi_folded(pos[vnbr[v, 0], 1] - y, Ly)
    d1x = mi_folded(pos[vnbr[v, 1], 0] - x, Lx)
    d1y = mi_folded(pos[vnbr[v, 1], 1] - y, Ly)
    d2x = mi_folded(pos[vnbr[v, 2], 0] - x, Lx)
    d2y = mi_folded(pos[vnbr[v, 2], 1] - y, Ly)
    il0 = 1.0 / np.sqrt(d0x * d0x + d0y * d0y)
    il1 = 1.0 / np.sqrt(d1x * d1x + d1y * d1y)
    il2 = 1.0 / np.sqrt(d2x * d2x + d2y * d2y)
    e0x = d0x * il0
    e0y = d0y * il0
    e1x = d1x * il1
    e1y = d1y * il1
    e2x = d2x * il2
    e2y = d2y * il2
    # cell between 0 and 1
    c = vcell[v, 0]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx = -gA * 0.5 * (d0y - d1y) + gP * (e0x + e1x)
    fy = -gA * 0.5 * (d1x - d0x) + gP * (e0y + e1y)
    # cell between 1 and 2
    c = vcell[v, 1]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx += -gA * 0.5 * (d1y - d2y) + gP * (e1x + e2x)
    fy += -gA * 0.5 * (d2x - d1x) + gP * (e1y + e2y)
    # cell between 2 and 0
    c = vcell[v, 2]
    gA = kA * (area[c] - A0)
    gP = kP * (perim[c] - P0)
    fx += -gA * 0.5 * (d2y - d0y) + gP * (e2x + e0x)
    fy += -gA * 0.5 * (d0x - d2x) + gP * (e2y + e0y)
    return fx, fy, e0x, e0y, e1x, e1y, e2x, e2y


@njit(cache=True)
def _vertex_force(v, pos, vnbr, vcell, vedge, area, perim, fpar, model, tension, theta):
    """Interaction and active force on vertex ``v``: ``(fx, fy, ax, ay)``.

    jtVM: ``a = sum_j T_j e_j`` over the three edges; SPVM: ``a = f u(theta_v)``. (Hot loops
    call the model-specific branches separately: a per-vertex ``if`` lets LLVM speculate the
    SPVM cos/sin for jtVM too.)
    """
    fx, fy, e0x, e0y, e1x, e1y, e2x, e2y = vertex_elastic(v, pos, vnbr, vcell, area, perim,
                                                           fpar)
    if model == MODEL_JTVM:
        t0 = tension[vedge[v, 0]]
        t1 = tension[vedge[v, 1]]
        t2 = tension[vedge[v, 2]]
        ax = t0 * e0x + t1 * e1x + t2 * e2x
        ay = t0 * e0y + t1 * e1y + t2 * e2y
    else:
        f = fpar[F_F]
        ax = f * np.cos(theta[v])
        ay = f * np.sin(theta[v])
    return fx, fy, ax, ay


@njit(cache=True)
def forces(pos, vnbr, vcell, vedge, area, perim, fpar, model, tension, theta):
    """Interaction forces ``-dU/dr`` ``(V, 2)`` and active forces ``(V, 2)`` (no mean removed)."""
    V = pos.shape[0]
    f_int = np.empty((V, 2))
    f_act = np.empty((V, 2))
    for v in range(V):
        fx, fy, ax, ay = _vertex_force(v, pos, vnbr, vcell, vedge, area, perim, fpar, model,
                                       tension, theta)
        f_int[v, 0] = fx
        f_int[v, 1] = fy
        f_act[v, 0] = ax
        f_act[v, 1] = ay
    return f_int, f_act
