"""``a.sum()`` to numpy's bits inside numba kernels: numpy sums a contiguous float64 array
pairwise (blocks of 128 values with eight accumulators each), numba's ``np.sum`` from left to
right, so a kernel that compares a sum with a threshold would otherwise decide differently from
the numpy code it replaces, in the last bits."""
from __future__ import annotations

import numpy as np

from .jit import njit


@njit()
def _block(a, lo, n):
    """numpy's pairwise-summation leaf (n ≤ 128): eight accumulators, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r = a[lo:lo + 8].copy()
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(aot=("float64[::1]",))
def npsum(a):
    """``a.sum()`` with numpy's pairwise summation (the same additions in the same order, so the
    same bits as ``np.sum`` on a contiguous float64 array). Its recursion runs on an explicit
    stack: a recursive kernel segfaulted when numba loaded it from its cache."""
    lo_s, n_s = np.empty(64, np.int64), np.empty(64, np.int64)
    stage, left = np.zeros(64, np.int64), np.zeros(64)
    sp, ret = 0, 0.0
    lo_s[0], n_s[0] = 0, a.shape[0]
    while sp >= 0:
        if n_s[sp] <= 128:
            ret = _block(a, lo_s[sp], n_s[sp])
            sp -= 1
            while sp >= 0:  # hand the result up: a left half starts its right half, a right half adds
                if stage[sp] == 1:
                    left[sp], stage[sp] = ret, 2
                    n2 = n_s[sp] // 2
                    n2 -= n2 % 8
                    lo_s[sp + 1], n_s[sp + 1], stage[sp + 1] = lo_s[sp] + n2, n_s[sp] - n2, 0
                    sp += 1
                    break
                ret = left[sp] + ret
                sp -= 1
        else:
            n2 = n_s[sp] // 2
            n2 -= n2 % 8
            stage[sp] = 1
            lo_s[sp + 1], n_s[sp + 1], stage[sp + 1] = lo_s[sp], n2, 0
            sp += 1
    return ret
