"""The exact harmonic-lattice model of SPEC §3 (``model = "lattice"``)."""

from openactive.lattice.engine import LatticeEngine

__all__ = ["LatticeEngine"]
