"""Overdamped pair-wise active Brownian particles (action–reaction activity), science §1 "pABP".

    zeta dr_mu/dt = -dU/dr_mu + f sum_{nu != mu} (u(theta_mu) - u(theta_nu)) beta(r_mu_nu),
    dtheta_mu/dt = sqrt(2 D_r) eta_mu,    beta(r) = (1 - r/D') Theta(D' - r)

The active forces of every pair cancel, so the centre of mass does not move.
Reference: the 2024 pair-wise active-force study described in docs/science.md.

Two force routes (``route``):
* ``"fused"`` (CPU, Reference; exact in float64): the System's group 0 is a ``PythonForce``
  wrapping :class:`~openactive.particles.openmm.forces.FusedDiskForce`, which reads theta from z and
  returns repulsion + pair activity from one Numba pass.
* ``"kernel"`` (CUDA, OpenCL; everything inside OpenMM's kernels): group 0 holds the repulsion,
  group 1 :func:`~openactive.particles.openmm.forces.pair_active_zforce`; two extra evaluations with
  z = eps (c + cos theta), then z = eps (c + sin theta), give the two components up to O(eps^2).
"""

from __future__ import annotations

from integrators._overdamped import OverdampedActiveIntegrator
from integrators.force_groups import ACTIVE_GROUP, INTERACTION_GROUP


class PairActiveBrownianIntegrator(OverdampedActiveIntegrator):
    """``CustomIntegrator`` for pABP.

    Args:
        dt: time step [time]. zeta: friction. D_r: rotational diffusion [1/time].
        scheme: ``"euler"`` or ``"heun"``.
        route: ``"fused"`` or ``"kernel"`` (must match how the System was built).
        eps: z-offset scale of the kernel route [length] (default 1e-3).
        offset: the constant c > 1 of the kernel route (default 2).
    """

    def __init__(self, dt: float, zeta: float, D_r: float, scheme: str = "euler",
                 route: str = "fused", eps: float = 1e-3, offset: float = 2.0) -> None:
        if not eps > 0:
            raise ValueError(f"eps must be > 0, got {eps!r}")
        if not offset > 1:
            raise ValueError(f"offset must be > 1 (keeps z > 0), got {offset!r}")
        self.eps = float(eps)
        self.offset = float(offset)
        super().__init__(dt, zeta, D_r, scheme, route)

    def _declare(self) -> None:
        if self.route == "kernel":
            self.addGlobalVariable("eps_shift", self.eps)
            self.addGlobalVariable("c_shift", self.offset)
            self.addPerDofVariable("fx", 0.0)
            self.addPerDofVariable("fy", 0.0)

    def _emit_kernel(self, target: str) -> str:
        # three force evaluations: the repulsion at z = 0 (it has no z-component there), then
        # group 1's z-force at z = eps (c + cos theta), then at z = eps (c + sin theta): the x
        # and y components of lambda. OpenMM reads force variables only outside vector
        # functions, so each z-force goes through a per-DOF variable first.
        a = f"f{ACTIVE_GROUP}"
        self.addComputePerDof(target, f"f{INTERACTION_GROUP}")
        self.addComputePerDof("x", "x + eps_shift*(c_shift + cos(theta))*mz")
        self.addComputePerDof("fx", a)
        self.addComputePerDof("x", "x*mxy + eps_shift*(c_shift + sin(theta))*mz")
        self.addComputePerDof("fy", a)
        return "vector(_z(fx), _z(fy), 0)"
