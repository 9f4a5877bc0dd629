"""Lazy attributes of a package (PEP 562): its public names imported on first use, so that
importing the package stays light (``import openactive`` loads no OpenMM; the model registry
imports every family's package, and a run of one model needs no other's engine)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_getattr(package: str, names: Mapping[str, str],
                 namespace: dict[str, Any]) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package``: ``names[name]`` is the module each public
    name is imported from; any other name is tried as a submodule. The value found is kept in
    ``namespace`` (the package's globals), so each is imported once."""
    def __getattr__(name: str) -> Any:
        if name in names:
            value = getattr(importlib.import_module(names[name]), name)
        else:  # a submodule or subpackage
            try:
                value = importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        namespace[name] = value
        return value

    return __getattr__
