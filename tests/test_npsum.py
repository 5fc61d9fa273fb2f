"""swfg.npsum: numba kernels' sums to numpy's bits."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg.npsum import npsum


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2000), st.integers(0, 2**32 - 1))
def test_npsum_is_numpys_sum_to_the_bit(n, seed):
    # values over 12 orders of magnitude: a left-to-right sum differs from numpy's pairwise one
    rng = np.random.default_rng(seed)
    a = rng.random(n) * 10.0 ** rng.integers(-6, 6, n)
    assert npsum(a) == a.sum()
    lo = n // 3
    assert npsum(a[lo:]) == a[lo:].sum()  # a slice, as the kernels sum their runs


def test_a_running_sum_would_differ():
    # the reason for npsum: numba's own np.sum adds from left to right
    from numba import njit

    a = np.random.default_rng(0).random(1000) * 10.0 ** np.random.default_rng(1).integers(-6, 6, 1000)
    assert njit(lambda x: x.sum())(a) != a.sum() and npsum(a) == a.sum()
