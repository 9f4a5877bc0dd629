"""Base of the accumulating analysis objects (the pattern of freud's ``util._Compute``).

A subclass takes its physical parameters in ``__init__``, accumulates frames in ``compute``
(``reset=True`` starts afresh, ``compute`` returns ``self``), and each result property calls
:meth:`Compute._require` first, which raises :class:`openactive.NotComputedError` before the
first ``compute``.
"""

from __future__ import annotations

from openactive.errors import NotComputedError


class Compute:
    """Accumulating analysis object (subclasses set ``_n_frames`` in ``compute``)."""

    _n_frames: int = 0

    def _require(self, name: str) -> None:
        if self._n_frames == 0:
            raise NotComputedError(
                f"{type(self).__name__}.{name} is not available: call compute() first"
            )

    @property
    def n_frames(self) -> int:
        """Number of frames accumulated since the last reset (0 before ``compute``)."""
        return self._n_frames

    def _repr_args(self) -> str:  # pragma: no cover - every subclass overrides it
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._repr_args()})"
