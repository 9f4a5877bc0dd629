"""Reduced units, documented once (SPEC §1, §2).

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
