"""NumPy's pairwise summation, compiled (numba), so that sums over a rollout made inside a
kernel are the very numbers ``np.sum`` / ``np.mean`` give on the same values (NumPy's
``pairwise_sum`` in ``numpy/_core/src/umath/loops_utils.h.src``: blocks of at most 128 summed
with eight running sums, halves beyond; re-implemented, not copied).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["block_sum", "maximum", "pairwise_sum"]


@njit(cache=True, inline="always")
def maximum(a, b):  # pragma: no cover - compiled
    """``np.maximum(a, b)`` for numbers (b when equal: max(-0.0, 0.0) is 0.0)."""
    return a if a > b else b


@njit(cache=True)
def block_sum(a, lo, n):  # pragma: no cover - compiled
    """NumPy's sum of a[lo:lo+n] for n <= 128: sequential below 8, else eight running sums."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    m = n - n % 8
    for i in range(lo + 8, lo + m, 8):
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    for i in range(lo + m, lo + n):
        res += a[i]
    return res


@njit(cache=True)
def pairwise_sum(a, lo, n):  # pragma: no cover - compiled
    """Sum of a[lo:lo+n] in NumPy's order (``pairwise_sum`` in its ``loops_utils``: blocks of
    at most 128, halves beyond), so a compiled mean equals NumPy's; the halving runs on an
    explicit stack (numba's cache does not take recursive functions)."""
    if n <= 128:
        return block_sum(a, lo, n)
    todo_lo = np.empty(128, dtype=np.int64)
    todo_n = np.empty(128, dtype=np.int64)
    todo_joined = np.empty(128, dtype=np.bool_)
    vals = np.empty(128)
    top, nv = 1, 0
    todo_lo[0], todo_n[0], todo_joined[0] = lo, n, False
    while top > 0:
        top -= 1
        b_lo, b_n, joined = todo_lo[top], todo_n[top], todo_joined[top]
        if b_n <= 128:
            vals[nv] = block_sum(a, b_lo, b_n)
            nv += 1
        elif joined:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
        else:
            n2 = b_n // 2
            n2 -= n2 % 8
            todo_lo[top], todo_n[top], todo_joined[top] = b_lo, b_n, True
            todo_lo[top + 1], todo_n[top + 1], todo_joined[top + 1] = b_lo + n2, b_n - n2, False
            todo_lo[top + 2], todo_n[top + 2], todo_joined[top + 2] = b_lo, n2, False
            top += 3
    return vals[0]
