"""The vertex kernel's normals drawn ahead in blocks (openactive/vertex/_normals.py): block sizes,
and the normals handed to the kernel are those of one synchronous draw."""

from __future__ import annotations

import numpy as np
import pytest

from openactive.vertex import _normals
from openactive.vertex._normals import NormalBlocks, noise_blocks


@pytest.mark.parametrize("n", [1, 3, 7, 100, 4097])
@pytest.mark.parametrize("width", [0, 1, 108, 1000, 100000])
def test_blocks_cover_the_call(n, width):
    blocks = noise_blocks(n, width)
    assert sum(blocks) == n and min(blocks) >= 1
    assert all(b == blocks[0] for b in blocks[:-1]) and blocks[-1] <= blocks[0]
    w = max(width, 1)
    if blocks[0] > 1:  # a block holds at most _NOISE_BLOCK normals, unless it is one step
        assert blocks[0] * w <= _normals._NOISE_BLOCK
    # at least _MIN_BLOCKS blocks, unless that would make a block under _MIN_NOISE normals
    if len(blocks) < min(n, _normals._MIN_BLOCKS):
        assert blocks[0] * w < _normals._MIN_NOISE + w


@pytest.mark.parametrize("width", [0, 5, 3000])
def test_kernel_sees_one_synchronous_draw(width, monkeypatch):
    monkeypatch.setattr(_normals, "_NOISE_BLOCK", 4 * max(width, 1))
    n = 37
    seen = []
    done = NormalBlocks().run(np.random.default_rng(5), n, width,
                              lambda noise, b: seen.append(noise[:b].copy()) or True)
    assert done and len(seen) == len(noise_blocks(n, width)) > 1
    got = np.concatenate(seen)
    assert got.shape == (n, width)
    np.testing.assert_array_equal(got, np.random.default_rng(5).standard_normal((n, width)))


def test_run_stops_at_the_first_failing_block(monkeypatch):
    monkeypatch.setattr(_normals, "_NOISE_BLOCK", 10)
    calls = []
    rng = np.random.default_rng(1)
    done = NormalBlocks().run(rng, 9, 10, lambda noise, b: calls.append(b) or len(calls) < 2)
    assert not done and calls == [1, 1]
    # the draw ahead of the failing block has finished: the stream stands after 3 rows
    np.testing.assert_array_equal(rng.standard_normal(10),
                                  np.random.default_rng(1).standard_normal((4, 10))[3])
