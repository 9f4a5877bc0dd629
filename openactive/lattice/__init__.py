"""The exact harmonic-lattice model of science §3 (``model = "lattice"``): the engine and the exact
one-step transitions of a mode that it applies."""

from typing import TYPE_CHECKING

from openactive._lazy import lazy_getattr

if TYPE_CHECKING:  # pragma: no cover
    from openactive.lattice.engine import LatticeEngine
    from openactive.lattice.exact_update import ou_driven_update, white_update

#: Where each public name lives, imported on first use: the model registry imports every
#: family's package, and a run or an analysis of another model needs none of its engines.
_LAZY = {
    "LatticeEngine": "openactive.lattice.engine",
    "ou_driven_update": "openactive.lattice.exact_update",
    "white_update": "openactive.lattice.exact_update",
}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())


__all__ = ["LatticeEngine", "ou_driven_update", "white_update"]
