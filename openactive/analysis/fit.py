"""Fits of the finite-size scaling of <u^2>(N) (science §3, §4).

Pair-wise (stress) noise gives <u^2> -> constant as N -> infinity; particle-wise (force) noise
gives <u^2> ~ C^f log sqrt(N) (log(L / a) with L / a ~ sqrt(N)), hence the power-law decay
C_q0(r) ~ r^(-eta) with eta = |q0|^2 C^f / 2.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class U2Fit:
    """Result of :func:`u2_fit`. Also readable as a mapping (``fit["C"]``).

    Attributes:
        constant: best constant ``<u^2> = c`` [length^2].
        constant_residual: weighted sum of squared residuals of the constant fit [length^4].
        C: best ``<u^2> = C log sqrt(N)`` (one parameter, as in science §4) [length^2].
        log_residual: weighted sum of squared residuals of that fit [length^4].
        slope: slope of the two-parameter fit ``<u^2> = b + slope log sqrt(N)`` [length^2].
        intercept: its intercept b [length^2].
        affine_residual: its weighted sum of squared residuals [length^4].
        eta: ``|q0|^2 C / 2`` if ``q0`` was given, else None (dimensionless).
        preferred: ``"constant"`` or ``"log"``, the one-parameter fit with the smaller residual.
    """

    constant: float
    constant_residual: float
    C: float
    log_residual: float
    slope: float
    intercept: float
    affine_residual: float
    eta: float | None
    preferred: str

    def __getitem__(self, key: str) -> object:
        return getattr(self, key)

    def as_dict(self) -> dict:
        """Plain dict (JSON-serialisable) of the fields."""
        return asdict(self)


def u2_fit(
    N: np.ndarray,
    u2: np.ndarray,
    q0: np.ndarray | float | None = None,
    sigma: np.ndarray | None = None,
) -> U2Fit:
    """Fit <u^2>(N) to a constant and to ``C log sqrt(N)`` (science §4), least squares.

    Args:
        N: ``(K,)`` system sizes (numbers of particles or cells), > 1.
        u2: ``(K,)`` measured <u^2> [length^2].
        q0: Bragg wavevector (2-vector or its magnitude) [1/length] for ``eta = |q0|^2 C / 2``.
        sigma: optional ``(K,)`` standard errors of ``u2``; the fits are weighted by
            ``1 / sigma^2`` (default: unweighted).

    Returns:
        :class:`U2Fit`.
    """
    N = np.asarray(N, dtype=np.float64).ravel()
    u2 = np.asarray(u2, dtype=np.float64).ravel()
    if N.shape != u2.shape or N.size < 2:
        raise ValueError(f"need two or more matching N and u2 values, got {N.size} and {u2.size}")
    if np.any(N <= 1):
        raise ValueError(f"every N must be > 1 (log sqrt(N) > 0), got {N.tolist()}")
    w = np.ones_like(u2) if sigma is None else 1.0 / np.asarray(sigma, dtype=np.float64) ** 2
    x = np.log(np.sqrt(N))

    constant = float(np.sum(w * u2) / np.sum(w))
    constant_residual = float(np.sum(w * (u2 - constant) ** 2))

    C = float(np.sum(w * x * u2) / np.sum(w * x * x))
    log_residual = float(np.sum(w * (u2 - C * x) ** 2))

    sw = np.sqrt(w)
    A = np.column_stack([np.ones_like(x), x]) * sw[:, None]
    (intercept, slope), *_ = np.linalg.lstsq(A, u2 * sw, rcond=None)
    affine_residual = float(np.sum(w * (u2 - intercept - slope * x) ** 2))

    eta = None
    if q0 is not None:
        q0_2 = float(np.sum(np.square(np.asarray(q0, dtype=np.float64))))
        eta = q0_2 * C / 2.0
    return U2Fit(
        constant=constant,
        constant_residual=constant_residual,
        C=C,
        log_residual=log_residual,
        slope=float(slope),
        intercept=float(intercept),
        affine_residual=affine_residual,
        eta=eta,
        preferred="constant" if constant_residual <= log_residual else "log",
    )
