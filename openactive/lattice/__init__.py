"""The exact harmonic-lattice model of science §3 (``model = "lattice"``): the engine and the exact
one-step transitions of a mode that it applies."""

from typing import TYPE_CHECKING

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


def __getattr__(name: str):
    import importlib

    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
    else:  # a submodule
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value
    return value


__all__ = ["LatticeEngine", "ou_driven_update", "white_update"]
