"""Linear stability and time-step error of the explicit integrators (Euler–Maruyama, Heun).

Every model steps ``zeta dr/dt = -dU/dr + lambda`` explicitly. Linearised about its initial
lattice (disks, science §1) or tiling (vertex models, §2), each Fourier mode q obeys
``zeta du_q/dt = -D(q) u_q + lambda_q`` with ``D(q)`` the Hessian (dynamical matrix, pre-stress
included, from :mod:`openactive.theory`). With ``x = dt d / zeta`` for an eigenvalue d of D(q),
one step multiplies the mode by the amplification factor

    Euler:  a(x) = 1 - x,            Heun:  a(x) = 1 - x + x^2 / 2,

and both are stable (|a| < 1) exactly for 0 < x < 2, so for both schemes

    dt < dt_max = 2 zeta / lambda_max,      lambda_max = max_q max eig D(q).

The noise does not change this bound (it is additive at linear order); the exact harmonic
lattice is integrated exactly and has none. Nonlinear terms (the
fluctuating pre-stress, pABP's position-dependent beta) shift the measured blow-up dt by a few
per cent at most in the solid (``tests/test_stability.py``, ``docs/stability.md``).

Below dt_max the schemes converge to the wrong stationary state by an amount that this module
also computes exactly at linear order (O(f^2)): with the active force sampled at the step
times, ``<lambda_n lambda_m^+> = C(q) rho^|n - m|`` and ``rho = exp(-nu dt)`` (exact for the
Brownian angle, nu = D_r, and for the exactly updated OU tension, nu = 1/tau), the chain

    u_{n+1} = a u_n + b0 lambda_n + b1 lambda_{n+1}
    (Euler: b0 = dt/zeta, b1 = 0; Heun: b0 = (dt/2 zeta)(1 - x), b1 = dt/(2 zeta))

has, per pair of eigenmodes k, l of D(q), the stationary covariance
``Sigma_kl = Ct_kl [(b0_k b0_l + b1^2) S_0 + b0_k b1 S_+ + b1 b0_l S_-]`` with
``S_s = sum_{j,l >= 0} a_k^j a_l^l rho^|j - l + s|`` in closed form (:func:`_geometric_sums`).
As dt -> 0 it tends to :func:`openactive.theory.stationary_covariance` (the continuous-time
linear response); its relative difference from it is the discretisation error of ``<u^2>``
and of ``<|u_q|^2>`` that a long run converges to.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from openactive.registry import family

__all__ = [
    "SCHEMES",
    "amplification",
    "hessian_max_eigenvalue",
    "max_stable_dt",
    "scene_max_stable_dt",
    "discrete_covariance",
    "discrete_u_q2",
    "discrete_u2",
]

SCHEMES = ("euler", "heun")
#: Brillouin-zone grid used when no lattice shape is given (it contains the M and K points,
#: where the disk and vertex Hessians peak).
_GRID = 48


def amplification(x: np.ndarray | float, scheme: str = "euler") -> np.ndarray:
    """One-step amplification factor ``a(x)`` of a linear mode, ``x = dt d / zeta``.

    Args:
        x: ``dt`` times the mode's relaxation rate (dimensionless).
        scheme: ``"euler"`` (``1 - x``) or ``"heun"`` (``1 - x + x^2/2``).
    """
    _scheme(scheme)
    x = np.asarray(x, dtype=np.float64)
    return 1.0 - x if scheme == "euler" else 1.0 - x + 0.5 * x * x


def hessian_max_eigenvalue(model: str, *, n_x: int | None = None, n_y: int | None = None,
                           **params: Any) -> float:
    """Largest eigenvalue of the Hessian of U at the initial lattice/tiling [energy/length^2].

    Over the modes of the ``n_x x n_y`` lattice when both are given (exact for that N), else
    over a 48 x 48 Brillouin-zone grid (the supremum over all N, to < 1e-3 relative). The
    Hessian is the model family's (:meth:`openactive.registry.ModelFamily.stiffness`, whose
    keyword arguments ``params`` are: disks ``phi``, ``D``, ``k``, ``pair_energy``, per-pair
    energy ``c k (D - r)^2``; vertex models ``s0``, ``k``, ``A0``). 0 for a disk lattice
    without contacts (a >= D).
    """
    nx, ny = (n_x, n_y) if n_x is not None and n_y is not None else (_GRID, _GRID)
    response = family(model).stiffness(model, nx, ny, **params)
    if response is None:
        return 0.0
    q = response.wavevectors.reshape(-1, 2)[1:]
    return float(np.linalg.eigvalsh(response.dynamical_matrix(q)).max())


def max_stable_dt(model: str, *, integrator: str = "euler", n_x: int | None = None,
                  n_y: int | None = None, zeta: float = 1.0, **params: Any) -> float:
    """Linear stability bound of the explicit integrators, ``2 zeta / lambda_max`` [time].

    Args:
        model: a model name; a model integrated exactly (``"lattice"``) gives ``inf``.
        integrator: ``"euler"`` or ``"heun"`` (the same bound, see the module docstring).
        n_x, n_y: lattice shape (optional; without them the bound holds for every N).
        zeta: friction [energy time/length^2].
        **params: the model's stiffness parameters (:func:`hessian_max_eigenvalue`).

    Returns:
        dt_max [time]; ``inf`` where the Hessian has no positive eigenvalue or the model is
        integrated exactly.

    Example:
        >>> round(max_stable_dt("pabp"), 4)  # 2 / (6 k - 2 k (D - a) / a) at phi = 1
        0.339
    """
    _scheme(integrator)
    if family(model).exact:
        return math.inf
    if not (zeta > 0 and math.isfinite(zeta)):
        raise ValueError(f"zeta must be a finite number > 0, got {zeta!r}")
    lam = hessian_max_eigenvalue(model, n_x=n_x, n_y=n_y, **params)
    return math.inf if lam <= 0 else 2.0 * zeta / lam


def scene_max_stable_dt(scene: Any) -> float:
    """:func:`max_stable_dt` of an :class:`openactive.Scene` (its family's stiffness keys)."""
    fam = family(scene.model)
    if fam.exact:
        return math.inf
    integrator = scene.integrator if "integrator" in scene.keys() else "euler"
    return max_stable_dt(scene.model, integrator=integrator, n_x=scene.n_x, n_y=scene.n_y,
                         zeta=scene.zeta, **fam.stiffness_params(scene))


def _scheme(scheme: str) -> None:
    if scheme not in SCHEMES:
        raise ValueError(f"integrator must be one of {SCHEMES}, got {scheme!r}")


def _geometric_sums(x: np.ndarray, y: np.ndarray, rho: float):
    """``S_s(x, y) = sum_{j,l >= 0} x^j y^l rho^|j - l + s|`` for s = 0, +1, -1."""
    g = 1.0 / (1.0 - x * y)
    s0 = (1.0 - rho * rho * x * y) * g / ((1.0 - rho * x) * (1.0 - rho * y))
    sp = (rho / (1.0 - rho * x) + y / (1.0 - rho * y)) * g
    sm = (rho / (1.0 - rho * y) + x / (1.0 - rho * x)) * g
    return s0, sp, sm


def discrete_covariance(Dq: np.ndarray, C: np.ndarray, nu: float, dt: float,
                        scheme: str = "euler", zeta: float = 1.0) -> np.ndarray:
    """Stationary ``<u u^+>`` of a scheme applied to ``zeta du/dt = -D u + lambda``.

    The discrete-time counterpart of :func:`openactive.theory.stationary_covariance` (module
    docstring): ``<lambda_n lambda_m^+> = C exp(-nu dt |n - m|)`` at the step times.

    Args:
        Dq: ``(..., n, n)`` Hermitian stiffness [energy/length^2].
        C: ``(..., n, n)`` Hermitian noise covariance [force^2].
        nu: noise decay rate [1/time], >= 0.
        dt: time step [time], > 0.
        scheme: ``"euler"`` or ``"heun"``.
        zeta: friction.

    Returns:
        ``(..., n, n)`` complex covariance [length^2] at the step times.

    Raises:
        ValueError: if a mode is unstable at this dt (``|a(x)| >= 1``).
    """
    _scheme(scheme)
    if not (dt > 0 and nu >= 0 and zeta > 0):
        raise ValueError(f"need dt > 0, nu >= 0, zeta > 0; got dt={dt!r}, nu={nu!r}, "
                         f"zeta={zeta!r}")
    evals, V = np.linalg.eigh(Dq)
    h = dt / zeta
    x = h * evals
    a = amplification(x, scheme)
    if np.any(np.abs(a) >= 1.0) or np.any(evals <= 0):
        raise ValueError(f"dt = {dt} is unstable for this Hessian: dt x lambda_max / zeta = "
                         f"{float(x.max()):.4g} (stable below 2)")
    rho = math.exp(-nu * dt)
    if scheme == "euler":
        b0 = np.full_like(x, h)
        b1 = 0.0
    else:
        b0 = 0.5 * h * (1.0 - x)
        b1 = 0.5 * h
    ak, al = a[..., :, None], a[..., None, :]
    s0, sp, sm = _geometric_sums(ak, al, rho)
    bk, bl = b0[..., :, None], b0[..., None, :]
    W = (bk * bl + b1 * b1) * s0 + bk * b1 * sp + b1 * bl * sm
    Vh = np.conj(np.swapaxes(V, -1, -2))
    Ct = Vh @ C @ V
    return V @ (Ct * W) @ Vh


def discrete_u_q2(response: Any, dt: float,
                  scheme: str = "euler") -> np.ndarray:
    """``<|u_q|^2> / N`` [length^2] that a run with this dt and scheme converges to, at O(f^2).

    Args:
        response: a :class:`~openactive.theory.DiskLinearResponse` or
            :class:`~openactive.theory.VertexLinearResponse` (its ``u_q2`` is the dt -> 0
            limit).
        dt: time step [time]. scheme: ``"euler"`` or ``"heun"``.

    Returns:
        ``(n_y, n_x)`` array in the layout of ``response.u_q2`` (0 at q = 0).
    """
    q = response.wavevectors.reshape(-1, 2)[1:]
    Dq, C, nu, G = response.mode_terms(q)
    cov = discrete_covariance(Dq, C, nu, dt, scheme, response.zeta)
    if G is not None:
        cov = G @ cov @ np.conj(np.swapaxes(G, -1, -2))
    out = np.zeros(response.n_x * response.n_y)
    out[1:] = np.real(np.trace(cov, axis1=-2, axis2=-1))
    return out.reshape(response.n_y, response.n_x)


def discrete_u2(response: Any, dt: float,
                scheme: str = "euler") -> float:
    """``<u^2>`` [length^2] of the discretised linear dynamics (mean of :func:`discrete_u_q2`);
    ``discrete_u2 / response.u2 - 1`` is the time-step error at O(f^2)."""
    return float(np.mean(discrete_u_q2(response, dt, scheme)))
