"""Property tests (hypothesis) of the fused force kernel against the direct pair sum."""

from __future__ import annotations

import numpy as np
from disk_reference import direct_forces
from hypothesis import given, settings
from hypothesis import strategies as st

from openactive.particles.pair_forces import DiskForces

BOX = (12.0, 10.0)  # 4 x 3 cells of D' = 3: the cell-list branch with periodic neighbours


@settings(max_examples=30, deadline=None, derandomize=True)
@given(n=st.integers(2, 40), seed=st.integers(0, 2**32 - 1),
       f_pair=st.floats(0.0, 2.0), f_self=st.floats(0.0, 2.0),
       shift=st.tuples(st.integers(-3, 3), st.integers(-3, 3)))
def test_fused_kernel_equals_direct_sum_anywhere(n, seed, f_pair, f_self, shift):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 1, (n, 2)) * BOX
    theta = rng.uniform(-10, 10, n)
    kernel = DiskForces(2.0, 1.0, 0.5, f_self, f_pair, 3.0, *BOX)
    _, out = kernel.evaluate(pos + np.multiply(shift, BOX), theta)
    F, A_pair = direct_forces(pos, theta, BOX, "pabp", f_pair)
    _, A_self = direct_forces(pos, theta, BOX, "abp", f_self)
    expected = F + A_pair + A_self
    np.testing.assert_allclose(out[:, :2], expected, rtol=1e-10, atol=1e-12)
    assert np.all(out[:, 2] == 0.0)  # nothing along z: theta lives there on the fused route
    _, pair_only = DiskForces(2.0, 1.0, 0.5, 0.0, f_pair, 3.0, *BOX).evaluate(
        pos, theta, interaction=False)
    assert np.abs(pair_only[:, :2].sum(axis=0)).max() <= 1e-12 * max(1.0, n * f_pair)
