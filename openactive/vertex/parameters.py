"""The parameters of a vertex-model run (science §2): checked once, packed for the kernels,
described.

:class:`VertexParameters` holds the physical and numerical parameters of a jtVM or SPVM run,
validated on construction (one wording, :mod:`openactive.checks`), and is the one place that
turns them into what the rest needs: the kernels' parameter vectors
(:meth:`~VertexParameters.kernel_vectors`, through :func:`openactive.vertex._kernel_vectors.pack`),
the dict a checkpoint is matched against (:meth:`~VertexParameters.as_dict`) and the
conventions written to the run metadata (:meth:`~VertexParameters.metadata`). The equations
the parameters enter are those of :class:`~openactive.vertex.engine.VertexEngine`::

    zeta dr_mu/dt = -dU/dr_mu + lambda_mu,
    U = sum_i [k/(2 A0) (A_i - A0)^2 + k/2 (P_i - s0 sqrt(A0))^2],
    jtVM: tau dT/dt = -T + sqrt(2 f^2 tau) eta,   SPVM: dtheta/dt = sqrt(2 D_r) eta.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from openactive import checks
from openactive.units import SHAPE_INDEX, default_D_r
from openactive.vertex import _kernel_vectors
from openactive.vertex.dynamics import (
    INTEGRATORS,
    MODELS,
    angle_kick,
    ou_coefficients,
)
from openactive.vertex.mesh import MAX_SIDES, lattice_spacing

__all__ = ["VertexParameters"]


def _real(name: str, value: object, low: float, **kw: Any) -> float:
    return checks.real(f"VertexEngine: {name}", value, low, **kw)


@dataclass(frozen=True)
class VertexParameters:
    """Validated parameters of a jtVM / SPVM run (science §2).

    The fields are the arguments of :class:`~openactive.vertex.engine.VertexEngine` but
    ``parallel``, with its defaults, units and ranges (documented there); after construction
    ``D_r`` holds the rate in use (None is replaced by the default 1/(2 tau) (science §1),
    :func:`~openactive.vertex.dynamics.default_D_r`) and every value is a plain Python object.

    Raises:
        ValueError: an argument is out of range (the message names it, its value and range).
    """

    model: str
    n_x: int
    n_y: int
    f: float
    tau: float
    dt: float
    s0: float = SHAPE_INDEX
    k: float = 1.0
    A0: float = 1.0
    zeta: float = 1.0
    t1_threshold: float = 0.02
    t1_length: float = 0.022
    D_r: float | None = None
    integrator: str = "euler"
    remove_mean_force: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        checked: dict[str, Any] = {
            "model": checks.choice("VertexEngine: model", self.model, sorted(MODELS)),
            "integrator": checks.choice("VertexEngine: integrator", self.integrator,
                                        sorted(INTEGRATORS)),
            "n_x": checks.integer("VertexEngine: n_x", self.n_x, 3),
            "n_y": checks.integer("VertexEngine: n_y", self.n_y, 4, even=True),
            "f": _real("f", self.f, 0.0),
        }
        for name in ("tau", "dt", "s0", "k", "A0", "zeta", "t1_threshold"):
            checked[name] = _real(name, getattr(self, name), 0.0, low_open=True)
        checked["t1_length"] = _real("t1_length", self.t1_length, checked["t1_threshold"],
                                     low_open=True, high=math.sqrt(checked["A0"]),
                                     high_open=True)
        checked["D_r"] = (default_D_r(checked["tau"]) if self.D_r is None
                          else _real("D_r", self.D_r, 0.0))
        checked["remove_mean_force"] = checks.boolean("VertexEngine: remove_mean_force",
                                                      self.remove_mean_force)
        checked["seed"] = checks.integer("VertexEngine: seed", self.seed, 0)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @property
    def D_r_convention(self) -> str:
        """Which convention ``D_r`` follows: ``"default: D_r = 1/(2 tau)"``,
        ``"study: D_r = 1/tau"`` or ``"custom"``."""
        if math.isclose(self.D_r, 1.0 / self.tau, rel_tol=1e-12):
            return "study: D_r = 1/tau"
        if math.isclose(self.D_r, 0.5 / self.tau, rel_tol=1e-12):
            return "default: D_r = 1/(2 tau)"
        return "custom"

    def as_dict(self) -> dict[str, Any]:
        """Every parameter by name (``D_r`` resolved): what a checkpoint is matched against."""
        return dataclasses.asdict(self)

    def kernel_vectors(self, box: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        """The kernels' ``(fpar, ipar)`` for a tiling of this ``box`` [length]
        (:func:`openactive.vertex._kernel_vectors.pack`)."""
        return _kernel_vectors.pack(
            box, k=self.k, A0=self.A0, s0=self.s0, dt=self.dt, zeta=self.zeta, f=self.f,
            ou=ou_coefficients(self.f, self.tau, self.dt),
            angle_kick=angle_kick(self.D_r, self.dt), t1_threshold=self.t1_threshold,
            t1_length=self.t1_length, model=MODELS[self.model],
            integrator=INTEGRATORS[self.integrator], remove_mean_force=self.remove_mean_force)

    def metadata(self) -> dict[str, Any]:
        """Model conventions for the run metadata (JSON-serialisable)."""
        jtvm = self.model == "jtvm"
        return {
            "model": self.model,
            "energy": "U = sum_i [k/(2 A0) (A_i - A0)^2 + k/2 (P_i - P0)^2]",
            "P0": self.s0 * math.sqrt(self.A0),
            "active_force": ("jtVM: lambda_mu = sum_edges T_mu_nu l_hat_mu_nu (pair-wise)"
                             if jtvm else "SPVM: lambda_mu = f u(theta_mu) (particle-wise)"),
            "tension_variance": self.f ** 2 if jtvm else None,
            "tension_correlation_time": self.tau if jtvm else None,
            "tension_update": "exact OU: T <- T e^{-dt/tau} + f sqrt(1 - e^{-2 dt/tau}) N(0,1)",
            "D_r": None if jtvm else self.D_r,
            "D_r_convention": None if jtvm else self.D_r_convention,
            "t1_threshold": self.t1_threshold,
            "t1_length": self.t1_length,
            "t1_new_tension": "stationary N(0, f^2), counter-based draw (seed, step, edge)",
            "t1_checked": "every step",
            "max_sides": MAX_SIDES,
            "integrator": self.integrator,
            "remove_mean_force": self.remove_mean_force,
            "lattice_spacing": lattice_spacing(self.A0),
            "centroid": "area centroid (science §2), unwrapped, cell i = row * n_x + col",
            "rng": "numpy PCG64 (tensions/angles), SplitMix64 hash (T1 tensions)",
        }
