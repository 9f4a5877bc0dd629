"""Overdamped active Brownian particles (particle-wise activity), science §1 "ABP".

    zeta dr_mu/dt = -dU/dr_mu + f u(theta_mu),    dtheta_mu/dt = sqrt(2 D_r) eta_mu

with D_r = 1/(2 tau) by default (so <dtheta^2> = dt/tau). Reference: P. Romanczuk et al.,
Eur. Phys. J. Spec. Top. 202, 1 (2012); the 2024 pair-wise study that docs/science.md describes.
"""

from __future__ import annotations

from integrators._overdamped import OverdampedActiveIntegrator
from integrators.force_groups import INTERACTION_GROUP


class ActiveBrownianIntegrator(OverdampedActiveIntegrator):
    """``CustomIntegrator`` for ABP.

    Fused route: group 0 returns repulsion + f u(theta), reading theta from z. Kernel route:
    group 0 is the repulsion alone and the drive ``f_self * (cos theta, sin theta, 0)`` is a
    vector expression of the program.

    Args:
        dt: time step [time]. zeta: friction [energy time/length^2]. D_r: rotational diffusion
            [1/time]. f: drive [energy/length] (used by the kernel route only).
        scheme: ``"euler"`` or ``"heun"``. route: ``"fused"`` or ``"kernel"``.
    """

    def __init__(self, dt: float, zeta: float, D_r: float, f: float, scheme: str = "euler",
                 route: str = "fused") -> None:
        self.f = float(f)
        super().__init__(dt, zeta, D_r, scheme, route)

    def _declare(self) -> None:
        self.addGlobalVariable("f_self", self.f)

    def _emit_kernel(self, target: str) -> str:
        # at z = 0 the repulsion has no z-component: group 0 is G without the drive
        self.addComputePerDof(target, f"f{INTERACTION_GROUP}")
        return "f_self*vector(cos(_z(theta)), sin(_z(theta)), 0)"
