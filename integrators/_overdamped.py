"""Shared program builder of the overdamped active integrators (science §1).

Every integrator here steps

    zeta dr_mu/dt = F_mu + lambda_mu,        dtheta_mu/dt = sqrt(2 D_r) eta_mu

with no translational noise. The system is two-dimensional, so the z coordinate is free; what
it carries depends on the force route (``route``):

* ``"fused"`` (CPU, Reference): z_mu *is* theta_mu. Force group 0 is a ``PythonForce`` that
  reads theta from z and returns F + lambda in-plane and exactly 0 along z, so one per-DOF
  computation advances positions and angles together. (OpenMM's CPU platform evaluates a
  per-DOF expression serially, ~20 ns per degree of freedom: the fewer, the faster.)
* ``"kernel"`` (CUDA, OpenCL): z = 0 between steps and theta is the z component of the per-DOF
  variable ``theta``; the subclass's ``_emit_kernel`` evaluates the in-plane force with
  OpenMM's own kernels.

Schemes (``scheme``):

* ``"euler"``: Euler–Maruyama, r_{n+1} = r_n + dt/zeta G(r_n, theta_n), theta_{n+1} =
  theta_n + sqrt(2 D_r dt) xi_n.
* ``"heun"``: stochastic Heun (predictor–corrector) for the positions,
  r* = r_n + dt/zeta G(r_n, theta_n),
  r_{n+1} = r_n + dt/(2 zeta) [G(r_n, theta_n) + G(r*, theta_{n+1})];
  the angle noise is additive, so the scheme is of order 2 in the drift.
"""

from __future__ import annotations

import math

import openmm

from integrators.force_groups import INTERACTION_GROUP

SCHEMES = ("euler", "heun")
#: ``"fused"``: one float64 Numba pass behind a ``PythonForce`` (exact; CPU and Reference).
#: ``"kernel"``: OpenMM's own kernels only (CUDA, OpenCL; no host copies per step).
ROUTES = ("fused", "kernel")

F0 = f"f{INTERACTION_GROUP}"
KICK = "sqrt(2*D_r*dt)*gaussian"


class OverdampedActiveIntegrator(openmm.CustomIntegrator):
    """Base class: builds the program in ``__init__``.

    Args:
        dt: time step [time], > 0.
        zeta: friction coefficient [energy time / length^2], > 0.
        D_r: rotational diffusion coefficient [1/time], >= 0.
        scheme: ``"euler"`` or ``"heun"``.
        route: ``"fused"`` or ``"kernel"``; must match how the System was built
            (``openactive.particles.openmm.system.build``).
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
        self.addPerDofVariable("mz", 0.0)  # (0, 0, 1): set by set_masks()
        if route == "fused":
            self._build_fused()
        else:
            self._build_kernel()

    def _build_fused(self) -> None:
        """Angles in z; the fused force has no z-component."""
        if self.scheme == "euler":
            self.addComputePerDof("x", f"x + dt*mobility*{F0} + mz*{KICK}")
            return
        self.addPerDofVariable("x0", 0.0)
        self.addPerDofVariable("g", 0.0)
        self.addComputePerDof("x0", "x")
        self.addComputePerDof("g", F0)
        self.addComputePerDof("x", f"x0 + dt*mobility*g + mz*{KICK}")
        # corrector; mz*(x - x0) carries theta_{n+1} - theta_n over from the predictor
        self.addComputePerDof("x", f"x0 + 0.5*dt*mobility*(g + {F0}) + mz*(x - x0)")

    def _build_kernel(self) -> None:
        """Angles in the per-DOF variable ``theta``; z = 0 between steps. Each force stage is
        the subclass's :meth:`_emit_kernel` (the group-0 force into a per-DOF variable, plus an
        expression for the rest of G); the position update that follows also resets z
        (``x*mxy``), so a stage that shifts z costs no kernel of its own to undo it."""
        self.addPerDofVariable("theta", 0.0)
        self.addPerDofVariable("mxy", 1.0)  # (1, 1, 0): set by set_masks()
        self.addPerDofVariable("g", 0.0)
        self._declare()
        if self.scheme == "euler":
            extra = self._emit_kernel("g")
            self.addComputePerDof("x", f"x*mxy + dt*mobility*(g + {extra})")
            self.addComputePerDof("theta", f"theta + {KICK}")
        else:
            self.addPerDofVariable("x0", 0.0)
            self.addPerDofVariable("g2", 0.0)
            self.addComputePerDof("x0", "x")
            extra = self._emit_kernel("g")
            self.addComputePerDof("g", f"g + {extra}")  # the second stage overwrites its inputs
            self.addComputePerDof("theta", f"theta + {KICK}")
            self.addComputePerDof("x", "x0 + dt*mobility*g")
            extra = self._emit_kernel("g2")
            self.addComputePerDof("x", f"x0 + 0.5*dt*mobility*(g + (g2 + {extra}))")

    def set_masks(self, n: int) -> None:
        """Fill the constant mask variables for ``n`` particles (call once per Context)."""
        self.setPerDofVariableByName("mz", [openmm.Vec3(0.0, 0.0, 1.0)] * n)
        if self.route == "kernel":
            self.setPerDofVariableByName("mxy", [openmm.Vec3(1.0, 1.0, 0.0)] * n)

    # subclass hooks (kernel route) ------------------------------------------------------------
    def _declare(self) -> None:
        """Add the variables the kernel-route force program needs."""

    def _emit_kernel(self, target: str) -> str:
        """Add computations that store the force of group 0 at the current positions (z = 0)
        in per-DOF ``target`` and return an expression (of per-DOF variables, evaluated in the
        update that follows) for the rest of the in-plane force G = F + lambda. The
        computations may leave z shifted; the update resets it."""
        raise NotImplementedError
