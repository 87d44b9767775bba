"""plant_sim.borrow: borrowed views are the same arrays, and numba counts no references to them.

The count is read from the compiled function's LLVM (``inspect_llvm``): numba's increments
and decrements are calls of ``NRT_incref`` / ``NRT_decref``; on a borrowed view's null
meminfo LLVM folds them away."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from plant_sim.borrow import borrowed, keep


@njit
def _inner(a: Any, t: Any) -> float:
    return float(a[0] + t[0][1][0, 0] + t[1][2])


@njit
def _sum_borrowed(a: Any, t: Any, n: int) -> float:
    a, t = borrowed((a, t))
    own = np.ones(3)
    loc = borrowed(own)
    s = 0.0
    for _ in range(n):
        s += _inner(a, t) + loc[1]
    a[1] = s  # writes go to the caller's array
    keep(own)
    return s


@njit
def _sum_owned(a: Any, t: Any, n: int) -> float:
    s = 0.0
    for _ in range(n):
        s += _inner(a, t)
    return s


def _args() -> tuple[np.ndarray, tuple[tuple[float, np.ndarray], np.ndarray]]:
    return np.arange(3.0), ((1.0, np.full((2, 2), 5.0)), np.arange(4.0))


def test_borrowed_views_are_the_arrays() -> None:
    a, t = _args()
    assert _sum_borrowed(a, t, 10) == 10 * (0.0 + 5.0 + 2.0 + 1.0)
    assert a[1] == 80.0  # written through the view
    assert _sum_owned(a, t, 1) == 7.0


def test_no_reference_counting_below_borrowed() -> None:
    a, t = _args()
    _sum_borrowed(a, t, 1)
    ll = _sum_borrowed.inspect_llvm(_sum_borrowed.signatures[0])
    assert "call void @NRT_incref" not in ll
