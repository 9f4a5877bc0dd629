"""from_system: one way in for a Frame, a trajectory, a (box, positions) pair or a GSD frame."""

from types import SimpleNamespace

import numpy as np
import pytest

import openactive
from openactive.analysis import from_system


def test_every_kind_of_input_gives_box_and_positions():
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 3, (10, 2))
    box = (3.0, 2.5)
    frame = openactive.Frame(positions=pos, angles=None, vertices=None, box=box, time=0.0,
                             step_count=0)
    traj = SimpleNamespace(box=box, positions=np.stack([pos, pos + 1]))
    gsd = SimpleNamespace(configuration=SimpleNamespace(box=[3.0, 2.5, 0.0, 0, 0, 0]),
                          particles=SimpleNamespace(position=np.column_stack([pos, 0 * pos[:, 0]])
                                                    .astype(np.float32)))
    for system in (frame, (box, pos), [box, pos]):
        b, p = from_system(system)
        assert b == box
        np.testing.assert_array_equal(p, pos)
    b, p = from_system(traj)
    assert b == box and p.shape == (2, 10, 2)
    b, p = from_system(gsd)
    assert b == box
    np.testing.assert_allclose(p, pos, rtol=1e-6)


def test_bad_inputs_are_named():
    with pytest.raises(TypeError, match="Frame, a Trajectory"):
        from_system(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="box"):
        from_system(((0.0, 1.0), np.zeros((4, 2))))
    with pytest.raises(ValueError, match="shape"):
        from_system(((1.0, 1.0), np.zeros((4, 3))))
    with pytest.raises(ValueError, match="NaN"):
        from_system(((1.0, 1.0), np.full((4, 2), np.nan)))
