"""Arc tangents for the plant's hot loops, faster than the C library's and within one ulp of it.

``atan2(y, x)`` of glibc (the correctly rounded IBM code) costs ~50 ns a call on the plant's
machine; the main rotor calls it at every blade element and the hose at every joint. These
are the classic FreeBSD/Sun fdlibm ``s_atan.c`` and ``e_atan2.c`` algorithms (argument
reduction to |x| < 7/16 by atan(x) = atan(c) + atan((x - c)/(1 + c x)) with c in {1/2, 1,
3/2, inf}, then an 11-term odd polynomial; error < 1 ulp), written on scalars for numba. Off
the finite, nonzero quadrants (x or y zero, infinite or NaN) :func:`atan2` returns
``math.atan2`` itself. ``tests/plant/test_kernel_speedups.py`` bounds the difference (at most
2 ulp).

The algorithms and constants are fdlibm's, which carries this notice:

    Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.

    Developed at SunPro, a Sun Microsystems, Inc. business.
    Permission to use, copy, modify, and distribute this
    software is freely granted, provided that this notice
    is preserved.
"""

from __future__ import annotations

import math

from numba import njit

# atan of the reduction points 1/2, 1, 3/2, inf: high and low parts (fdlibm atanhi/atanlo)
_HI0 = 4.63647609000806093515e-01
_HI1 = 7.85398163397448278999e-01
_HI2 = 9.82793723247329054082e-01
_HI3 = 1.57079632679489655800e00
_LO0 = 2.26987774529616870924e-17
_LO1 = 3.06161699786838301793e-17
_LO2 = 1.39033110312309984516e-17
_LO3 = 6.12323399573676603587e-17
# odd polynomial coefficients (fdlibm aT[0..10])
_T0 = 3.33333333333329318027e-01
_T1 = -1.99999999998764832476e-01
_T2 = 1.42857142725034663711e-01
_T3 = -1.11111104054623557880e-01
_T4 = 9.09088713343650656196e-02
_T5 = -7.69187620504482999495e-02
_T6 = 6.66107313738753120669e-02
_T7 = -5.83357013379057348645e-02
_T8 = 4.97687799461593236017e-02
_T9 = -3.65315727442169155270e-02
_T10 = 1.62858201153657823623e-02
_PI = 3.14159265358979311600e00
_PI_LO = 1.22464679914735317720e-16
_TINY = 3.725290298461914e-09  # 2**-28: atan(a) = a to the last bit below it
_HUGE = 7.378697629483821e19  # 2**66: atan(a) = pi/2 to the last bit above it


@njit(cache=True, inline="always")
def _poly(a: float) -> float:
    """a (s1 + s2): the polynomial part of atan(a) - a, |a| < 7/16."""
    z = a * a
    w = z * z
    s1 = z * (_T0 + w * (_T2 + w * (_T4 + w * (_T6 + w * (_T8 + w * _T10)))))
    s2 = w * (_T1 + w * (_T3 + w * (_T5 + w * (_T7 + w * _T9))))
    return a * (s1 + s2)


@njit(cache=True, inline="always")
def atan_nonneg(a: float) -> float:
    """atan(a) for a finite a >= 0 (fdlibm ``s_atan.c``; error < 1 ulp)."""
    if a < 0.4375:
        if a < _TINY:
            return a
        return a - _poly(a)
    if a >= _HUGE:
        return _HI3 + _LO3
    if a < 1.1875:
        if a < 0.6875:
            r = (2.0 * a - 1.0) / (2.0 + a)
            return _HI0 - ((_poly(r) - _LO0) - r)
        r = (a - 1.0) / (a + 1.0)
        return _HI1 - ((_poly(r) - _LO1) - r)
    if a < 2.4375:
        r = (a - 1.5) / (1.0 + 1.5 * a)
        return _HI2 - ((_poly(r) - _LO2) - r)
    r = -1.0 / a
    return _HI3 - ((_poly(r) - _LO3) - r)


@njit(cache=True, inline="always")
def atan2(y: float, x: float) -> float:
    """``math.atan2(y, x)`` to within 2 ulp (fdlibm ``e_atan2.c``'s quadrants on
    :func:`atan_nonneg` of |y/x|); ``math.atan2`` itself when x or y is zero or not finite."""
    if x > 0.0 and x < math.inf:
        if y > 0.0 and y < math.inf:
            return atan_nonneg(y / x)
        if y < 0.0 and y > -math.inf:
            return -atan_nonneg(-y / x)
    elif x < 0.0 and x > -math.inf:
        if y > 0.0 and y < math.inf:
            return _PI - (atan_nonneg(-y / x) - _PI_LO)
        if y < 0.0 and y > -math.inf:
            return (atan_nonneg(y / x) - _PI_LO) - _PI
    return math.atan2(y, x)


@njit(cache=True, inline="always")
def atan2_over_y(y2: float, x: float) -> float:
    """atan2(y, x) / y for y = sqrt(y2) >= 0 (1 at y = 0, x > 0): the angle between two unit
    vectors over the sine, from the squared sine and the cosine. Where x > 0 and y < 7/16 x
    (fdlibm's first range: the angle under 23.6 deg) it is (1 - P(y^2/x^2)) / x with
    :func:`_poly`'s polynomial, no square root, arc tangent or second quotient; else
    ``math.atan2(y, x) / y`` (1.0 for y <= 1e-12)."""
    if x > 0.0 and y2 < 0.19140625 * x * x:  # (7/16)^2
        inv_x = 1.0 / x
        z = y2 * inv_x * inv_x
        w = z * z
        s1 = z * (_T0 + w * (_T2 + w * (_T4 + w * (_T6 + w * (_T8 + w * _T10)))))
        s2 = w * (_T1 + w * (_T3 + w * (_T5 + w * (_T7 + w * _T9))))
        return (1.0 - (s1 + s2)) * inv_x
    y = math.sqrt(y2)
    return math.atan2(y, x) / y if y > 1e-12 else 1.0
