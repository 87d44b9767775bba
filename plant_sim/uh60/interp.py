"""Table interpolation helpers for the plant's numba kernels (no allocation, clamped ends).

All functions are ``@njit(cache=True)`` and take 1-D/2-D float64 arrays.

- ``interp1(xs, ys, x)``: piecewise-linear on an increasing grid ``xs``; ``x`` clamped to
  [xs[0], xs[-1]].
- ``interp2(xs, ys, table, x, y)``: bilinear; ``table[i, j]`` is the value at
  (``xs[i]``, ``ys[j]``), i.e. rows follow ``xs``; both coordinates clamped.
- ``interp1_uniform(x0, dx, ys, x)`` and ``interp2_uniform(x0, dx, y0, dy, table, x, y)``:
  the same on uniform grids (``xs = x0 + dx * arange(n)``), no search; used by the rotor kernel.
- ``locate(xs, x)``: index ``i`` with xs[i] <= x < xs[i+1] (clamped to 0..n-2), binary search.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def locate(xs: np.ndarray, x: float) -> int:
    """Index i (0..n-2) of the grid interval holding x (binary search, clamped)."""
    n = xs.shape[0]
    if x <= xs[0]:
        return 0
    if x >= xs[n - 1]:
        return int(n - 2)
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def interp1(xs: np.ndarray, ys: np.ndarray, x: float) -> float:
    """Piecewise-linear interpolation of ys(xs) at x, clamped at both ends."""
    n = xs.shape[0]
    if x <= xs[0]:
        return float(ys[0])
    if x >= xs[n - 1]:
        return float(ys[n - 1])
    i = locate(xs, x)
    t = (x - xs[i]) / (xs[i + 1] - xs[i])
    return float(ys[i] + t * (ys[i + 1] - ys[i]))


@njit(cache=True)
def interp2(xs: np.ndarray, ys: np.ndarray, table: np.ndarray, x: float, y: float) -> float:
    """Bilinear interpolation of table[i, j] = f(xs[i], ys[j]) at (x, y), clamped."""
    nx = xs.shape[0]
    ny = ys.shape[0]
    xc = min(max(x, xs[0]), xs[nx - 1])
    yc = min(max(y, ys[0]), ys[ny - 1])
    i = locate(xs, xc)
    j = locate(ys, yc)
    tx = (xc - xs[i]) / (xs[i + 1] - xs[i])
    ty = (yc - ys[j]) / (ys[j + 1] - ys[j])
    f00 = table[i, j]
    f01 = table[i, j + 1]
    f10 = table[i + 1, j]
    f11 = table[i + 1, j + 1]
    return float((1.0 - tx) * ((1.0 - ty) * f00 + ty * f01) + tx * ((1.0 - ty) * f10 + ty * f11))


@njit(cache=True)
def interp1_uniform(x0: float, dx: float, ys: np.ndarray, x: float) -> float:
    """Linear interpolation on the uniform grid x0 + dx*k (k = 0..n-1), clamped."""
    n = ys.shape[0]
    i, t, side = uniform1_cell(x0, dx, n, x)
    if side < 0:
        return float(ys[0])
    if side > 0:
        return float(ys[n - 1])
    return float(ys[i] + t * (ys[i + 1] - ys[i]))


@njit(cache=True)
def interp2_uniform(
    x0: float, dx: float, y0: float, dy: float, table: np.ndarray, x: float, y: float
) -> float:
    """Bilinear interpolation of table[i, j] = f(x0 + i dx, y0 + j dy), clamped."""
    i, j, tx, ty = uniform2_cell(x0, dx, table.shape[0], y0, dy, table.shape[1], x, y)
    return bilinear(table[i, j], table[i, j + 1], table[i + 1, j], table[i + 1, j + 1], tx, ty)


# The searches and weights of the two uniform lookups on scalars only, for kernels that read
# the table entries themselves: an array handed to a helper in a hot loop costs a reference
# count increment and decrement per call (atomic operations), more than the lookup.
@njit(cache=True, inline="always")
def uniform1_cell(x0: float, dx: float, n: int, x: float) -> tuple[int, float, int]:
    """(i, t, side) of :func:`interp1_uniform` on n points: side -1 below the grid (value
    ys[0]), +1 above it (ys[n-1]), else 0 and the value is ys[i] + t (ys[i+1] - ys[i])."""
    return scaled1_cell((x - x0) / dx, n)


@njit(cache=True, inline="always")
def scaled1_cell(s: float, n: int) -> tuple[int, float, int]:
    """:func:`uniform1_cell` on the scaled coordinate s = (x - x0) / dx (a kernel that holds
    1 / dx forms it with a product)."""
    if s <= 0.0:
        return 0, 0.0, -1
    if s >= n - 1:
        return 0, 0.0, 1
    i = int(s)
    if i > n - 2:
        i = n - 2
    return i, s - i, 0


@njit(cache=True, inline="always")
def uniform2_cell(
    x0: float, dx: float, nx: int, y0: float, dy: float, ny: int, x: float, y: float
) -> tuple[int, int, float, float]:
    """(i, j, tx, ty) of :func:`interp2_uniform` on an (nx, ny) table, both clamped."""
    return scaled2_cell((x - x0) / dx, nx, (y - y0) / dy, ny)


@njit(cache=True, inline="always")
def scaled2_cell(sx: float, nx: int, sy: float, ny: int) -> tuple[int, int, float, float]:
    """:func:`uniform2_cell` on the scaled coordinates sx = (x - x0) / dx, sy = (y - y0) / dy."""
    sx = min(max(sx, 0.0), nx - 1.0)
    sy = min(max(sy, 0.0), ny - 1.0)
    i = int(sx)
    if i > nx - 2:
        i = nx - 2
    j = int(sy)
    if j > ny - 2:
        j = ny - 2
    return i, j, sx - i, sy - j


@njit(cache=True, inline="always")
def bilinear(f00: float, f01: float, f10: float, f11: float, tx: float, ty: float) -> float:
    """The bilinear blend of :func:`interp2_uniform` (f_ij at the cell corners)."""
    return (1.0 - tx) * ((1.0 - ty) * f00 + ty * f01) + tx * ((1.0 - ty) * f10 + ty * f11)
