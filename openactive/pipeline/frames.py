"""Which frames an analysis averages over: the steady window and an even spread of it.

``analyze`` and the closing summary of ``run`` both choose their frames here, so a run reports
one Psi_6.
"""

from __future__ import annotations

import numpy as np

#: the frames every static average uses, ``analyze`` and the closing summary of ``run`` alike
#: (so a run reports one Psi_6): at most STATIC_FRAMES of the steady window, which starts at
#: STEADY_FRACTION of the frames
STATIC_FRAMES = 50
STEADY_FRACTION = 0.5


def steady_window(n_frames: int, steady_fraction: float = STEADY_FRACTION) -> np.ndarray:
    """Indices of the frames from ``steady_fraction`` of the run on (at least the last)."""
    start = min(int(np.floor(steady_fraction * n_frames)), n_frames - 1)
    return np.arange(start, n_frames)


def spread(indices: np.ndarray, at_most: int) -> np.ndarray:
    """At most ``at_most`` entries of ``indices``, evenly spread, always keeping the last."""
    indices = np.asarray(indices)
    if indices.size <= at_most:
        return indices
    pick = np.unique(np.round(np.linspace(0, indices.size - 1, int(at_most))).astype(int))
    return indices[pick]
