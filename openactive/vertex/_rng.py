"""Counter-based normal numbers of the vertex model (private): the tensions of T1-made edges.

A fixed function of ``(key, step, index)``, so the draws do not depend on how a run is cut
into calls or resumed from a checkpoint.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _splitmix64(x):
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


@njit(cache=True)
def hash_normal(key, step, index):
    """A standard normal number that is a fixed function of ``(key, step, index)``.

    SplitMix64 hashing of the counters gives two 53-bit uniforms, Box-Muller a normal. Used for
    the tension of an edge created by a T1 at ``step`` so that draws do not depend on how the
    run was cut into calls.
    """
    h = _splitmix64(key ^ np.uint64(step))
    h = _splitmix64(h ^ np.uint64(index))
    h2 = _splitmix64(h)
    u1 = (np.float64(h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)
    u2 = np.float64(h2 >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


@njit(cache=True)
def hash_normals(key, step, n):
    """``hash_normal(key, step, i)`` for ``i < n`` (for tests)."""
    out = np.empty(n)
    for i in range(n):
        out[i] = hash_normal(key, step, i)
    return out
