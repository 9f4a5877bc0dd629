"""Shared program builder of the overdamped active integrators (SPEC §1).

Every integrator here steps

    zeta dr_mu/dt = F_mu + lambda_mu,        dtheta_mu/dt = sqrt(2 D_r) eta_mu

with no translational noise. The angle lives in the per-DOF variable ``theta`` (its z
component; the x and y components are unused), the positions keep z = 0 between steps, and the
subclass says how the in-plane force ``F + lambda`` is evaluated (``_emit_force``).

Schemes (``scheme``):
* ``"euler"``: Euler–Maruyama, r_{n+1} = r_n + dt/zeta G(r_n, theta_n), then theta_{n+1}.
* ``"heun"``: stochastic Heun (predictor–corrector) for the positions,
  r* = r_n + dt/zeta G(r_n, theta_n),
  r_{n+1} = r_n + dt/(2 zeta) [G(r_n, theta_n) + G(r*, theta_{n+1})];
  the angle noise is additive, so the scheme is of order 2 in the drift.
"""

from __future__ import annotations

import math

import openmm

from openactive.particles.forces import INTERACTION_GROUP

SCHEMES = ("euler", "heun")
#: ``"fused"``: one float64 Numba pass behind a ``PythonForce`` (exact; CPU and Reference).
#: ``"kernel"``: OpenMM's own kernels only (CUDA, OpenCL; no host copies per step).
ROUTES = ("fused", "kernel")


class OverdampedActiveIntegrator(openmm.CustomIntegrator):
    """Base class: builds the program in ``__init__`` from ``_emit_force``.

    Args:
        dt: time step [time], > 0.
        zeta: friction coefficient [energy time / length^2], > 0.
        D_r: rotational diffusion coefficient [1/time], >= 0.
        scheme: ``"euler"`` or ``"heun"``.
        route: ``"fused"`` or ``"kernel"``; must match how the System was built
            (``openactive.particles.system.build``).
    """

    def __init__(self, dt: float, zeta: float, D_r: float, scheme: str = "euler",
                 route: str = "fused") -> None:
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
        if not (zeta > 0 and math.isfinite(zeta)):
            raise ValueError(f"zeta must be a finite number > 0, got {zeta!r}")
        if not (D_r >= 0 and math.isfinite(D_r)):
            raise ValueError(f"D_r must be a finite number >= 0, got {D_r!r}")
        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
        if route not in ROUTES:
            raise ValueError(f"route must be one of {ROUTES}, got {route!r}")
        super().__init__(dt)
        self.route = route
        self.zeta = float(zeta)
        self.D_r = float(D_r)
        self.scheme = scheme
        self.addGlobalVariable("mobility", 1.0 / zeta)
        self.addGlobalVariable("D_r", D_r)
        self.addPerDofVariable("theta", 0.0)
        self.addPerDofVariable("mxy", 1.0)  # (1, 1, 0): set by set_masks()
        self.addPerDofVariable("mz", 0.0)  # (0, 0, 1)
        self.addPerDofVariable("g", 0.0)
        self._declare()
        if scheme == "euler":
            self._emit_force("g")
            self.addComputePerDof("x", "x + dt*mobility*g")
            self.addComputePerDof("theta", "theta + sqrt(2*D_r*dt)*gaussian")
        else:
            self.addPerDofVariable("x0", 0.0)
            self.addPerDofVariable("g2", 0.0)
            self.addComputePerDof("x0", "x")
            self._emit_force("g")
            self.addComputePerDof("theta", "theta + sqrt(2*D_r*dt)*gaussian")
            self.addComputePerDof("x", "x0 + dt*mobility*g")
            self._emit_force("g2")
            self.addComputePerDof("x", "x0 + 0.5*dt*mobility*(g + g2)")

    def set_masks(self, n: int) -> None:
        """Fill the constant mask variables for ``n`` particles (call once per Context)."""
        self.setPerDofVariableByName("mxy", [openmm.Vec3(1.0, 1.0, 0.0)] * n)
        self.setPerDofVariableByName("mz", [openmm.Vec3(0.0, 0.0, 1.0)] * n)

    # subclass hooks -------------------------------------------------------------------------
    def _declare(self) -> None:
        """Add the variables the force program needs."""

    def _emit_force(self, target: str) -> None:
        """Add computations that store the in-plane force G = F + lambda at the current
        positions (z = 0) and angles into per-DOF ``target``, leaving z = 0."""
        if self.route == "fused":
            self._emit_fused(target)
        else:
            self._emit_kernel(target)

    def _emit_fused(self, target: str) -> None:
        """Fused route: group 0 is a ``PythonForce`` that reads theta from z."""
        self.addComputePerDof("x", "x + theta*mz")
        self.addComputePerDof(target, f"f{INTERACTION_GROUP}*mxy")
        self.addComputePerDof("x", "x*mxy")

    def _emit_kernel(self, target: str) -> None:
        """Kernel route: forces evaluated by OpenMM's own kernels (subclass-specific)."""
        raise NotImplementedError
