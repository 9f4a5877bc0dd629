"""Reduced units, documented once (science §1, §2).

Disk models: D/2 = 1 [length], k (D/2)^2 = 1 [energy], zeta/k = 1 [time].
Vertex models: sqrt(A0) = 1 [length], k A0 = 1 [energy], zeta/k = 1 [time].

Inside OpenMM a reduced length is one nm, a reduced time one ps and a reduced energy one
kJ/mol; the overdamped programs never use masses or kB T, so these labels carry no physics.
This is the only module that strips ``openmm.unit`` quantities.
"""

from __future__ import annotations

import numpy as np


def strip(quantity: object) -> np.ndarray:
    """The bare NumPy value of an OpenMM ``Quantity`` (already in nm / ps / kJ/mol), float64."""
    value = getattr(quantity, "_value", quantity)
    return np.asarray(value, dtype=np.float64)


# The models' physical defaults, written once (every key table, engine argument and theory
# default reads these).

#: Disk diameter D [length] (D/2 = 1).
DISK_DIAMETER = 2.0
#: pABP's activity range D'/D (science §1).
DPRIME_RATIO = 1.5
#: Persistence time tau of the disk models and of the harmonic lattice [time].
TAU_DISKS = 25.0
#: Persistence time tau of the vertex models [time].
TAU_TISSUES = 5.0
#: Target shape index s0 = P0 / sqrt(A0) of the vertex models (the regular hexagon of unit
#: area has perimeter 3.7224, so the hexagonal tiling is rigid and force-free).
SHAPE_INDEX = 3.72


def default_D_r(tau: float) -> float:
    """Rotational diffusion of ``dtheta/dt = sqrt(1/tau) eta``: ``D_r = 1/(2 tau)`` [1/time]
    (science §1, so ``<u(t).u(0)> = exp(-t/(2 tau))``); the study's vertex engine used 1/tau."""
    return 1.0 / (2.0 * tau)
