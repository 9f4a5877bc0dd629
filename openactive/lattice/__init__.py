"""The exact harmonic-lattice model of science §3 (``model = "lattice"``): the engine and the exact
one-step transitions of a mode that it applies."""

from openactive.lattice.engine import LatticeEngine
from openactive.lattice.exact_update import ou_driven_update, white_update

__all__ = ["LatticeEngine", "ou_driven_update", "white_update"]
