"""Exception classes of openactive (pattern of hoomd/error.py)."""

from __future__ import annotations


class SceneError(ValueError):
    """A scene parameter is missing, of the wrong type or out of range.

    The message names the key path (``[scene].dt``), the offending value and the allowed range.
    """


class SimulationError(RuntimeError):
    """A run failed: a blow-up (NaN, a jump larger than half a box), an invalid mesh, or a
    corrupt / missing run directory. The message says what happened and what was kept."""


class NotComputedError(AttributeError):
    """A result property was read before ``compute()`` was called."""


class SweepError(ValueError):
    """A sweep file is malformed: the message names the table, the key and what is allowed."""
