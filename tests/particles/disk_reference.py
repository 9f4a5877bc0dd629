"""Slow, obvious NumPy references for the disk models (science §1), used by the tests only."""

from __future__ import annotations

import numpy as np


def direct_forces(positions, angles, box, model, f, D=2.0, Dprime=3.0, k=1.0, c=0.5):
    """Direct O(N^2) pair sums: (-dU/dr, lambda), each (N, 2), minimum image."""
    L = np.asarray(box, dtype=float)
    n = len(positions)
    F = np.zeros((n, 2))
    A = np.zeros((n, 2))
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            d = positions[j] - positions[i]
            d -= L * np.round(d / L)
            r = np.hypot(*d)
            if r < D:
                F[i] -= 2 * c * k * (D - r) * d / r
            if model == "pabp" and r < Dprime:
                A[i] += f * (1 - r / Dprime) * (u[i] - u[j])
    if model == "abp":
        A = f * u
    return F, A


def direct_energy(positions, box, D=2.0, k=1.0, c=0.5):
    """U = sum_{i<j} c k (D - r)^2 Theta(D - r)."""
    L = np.asarray(box, dtype=float)
    d = positions[None, :, :] - positions[:, None, :]
    d -= L * np.round(d / L)
    r = np.hypot(d[..., 0], d[..., 1])
    iu = np.triu_indices(len(positions), 1)
    r = r[iu]
    return float(np.sum(np.where(r < D, c * k * (D - r) ** 2, 0.0)))


def tree_forces(positions, angles, box, model, f, D=2.0, Dprime=3.0, k=1.0, c=0.5):
    """The same sums over the pairs a periodic scipy cKDTree finds (for N too large for loops)."""
    from scipy.spatial import cKDTree

    L = np.asarray(box, dtype=float)
    wrapped = np.mod(positions, L)
    pairs = cKDTree(wrapped, boxsize=L).query_pairs(max(D, Dprime), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = wrapped[j] - wrapped[i]
    d -= L * np.round(d / L)
    r = np.hypot(d[:, 0], d[:, 1])
    n = len(positions)
    g = np.where(r < D, 2 * c * k * (D - r) / r, 0.0)[:, None] * d
    F = np.zeros((n, 2))
    np.add.at(F, i, -g)
    np.add.at(F, j, g)
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    if model == "abp":
        return F, f * u
    b = np.where(r < Dprime, f * (1 - r / Dprime), 0.0)[:, None] * (u[i] - u[j])
    A = np.zeros((n, 2))
    np.add.at(A, i, b)
    np.add.at(A, j, -b)
    return F, A
