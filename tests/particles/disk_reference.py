"""Slow, obvious NumPy references for the disk models (SPEC §1), used by the tests only."""

from __future__ import annotations

import numpy as np


def direct_forces(positions, angles, box, model, f, D=2.0, Dp=3.0, k=1.0, c=0.5):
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
            if model == "pabp" and r < Dp:
                A[i] += f * (1 - r / Dp) * (u[i] - u[j])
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
