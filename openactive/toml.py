"""The one TOML reader of the package: the standard library's ``tomllib`` (Python >= 3.11) or
its back-port ``tomli`` (Python 3.10, a dependency there), as :func:`loads` and
:data:`TOMLDecodeError`. Writing goes through ``tomli_w`` where it is needed."""

from __future__ import annotations

import sys

if sys.version_info >= (3, 11):
    from tomllib import TOMLDecodeError, loads
else:  # pragma: no cover - Python 3.10
    from tomli import TOMLDecodeError, loads

__all__ = ["TOMLDecodeError", "loads"]
