"""Bow wave of the approaching helicopter: forebody source plus rotor upwash.

References: docs/drogue.md §5.6. No published helicopter model exists [NF]; this is the
recommended physics there, all parameters ESTIMATES:

1. Forebody: a 3-D Rankine source Q = pi R_eq^2 V (V = helicopter airspeed) placed R_eq/2
   behind the nose (so the stagnation point is at the nose); induced velocity
   dv = Q r / (4 pi |r|^3) (core-regularised at R_eq/2): about V R_eq^2 / (4 r^2) ahead of the
   nose, i.e. 0.9-1.6 m/s outward 3-4 m ahead (docs/drogue.md §5.6).
2. Rotor: the disc as a lifting line through the hub with elliptic loading (horseshoe of span
   pi R / 2, Gamma_r = T / (rho V b_r)), trailing legs along the wake skew
   (-V, 0, v_i) / |.| in heading axes; ahead of the disc this gives upwash of order
   0.1-0.3 v_i (docs/drogue.md §5.6 item 2). v_i: the induced velocity the plant passes, or
   T / (2 rho pi R^2 V) (Glauert, high speed) if it passes 0.

Heading axes: x forward along the helicopter heading, y right, z down (attitude other than
heading is neglected: level flight at 110 kt). The superposition on the tanker wake is
linear (docs/drogue.md §5.6 item 3).

``heli_state`` layout (float64, N_HELI): 0-2 CG position NED (m), 3-5 CG velocity NED (m/s),
6 heading (rad), 7 main-rotor thrust (N), 8 rotor induced velocity (m/s, <= 0: momentum
estimate), 9 valid flag (1.0: apply the bow wave; 0.0: none, e.g. for the helicopter's own
sample points).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from plant_sim.wind.wake import horseshoe_sc

HS_P, HS_V, HS_PSI, HS_THRUST, HS_VI, HS_VALID = 0, 3, 6, 7, 8, 9
N_HELI = 10


@njit(cache=True)
def bow_wave_frame(
    heli: np.ndarray, wind_N: np.ndarray, rho: float, r_eq: float, rotor_r: float
) -> tuple[Any, ...]:
    """What the bow wave at any point shares (one helicopter state), as a tuple for
    :func:`bow_wave_sc`: (on, cos psi, sin psi, CG NED (3), source strength Q, rotor on,
    rotor circulation, vortex spacing b_r, trailing direction x and z). ``on`` False: no
    bow wave (flag off, or airspeed below 1 m/s)."""
    vax = heli[HS_V] - wind_N[0]
    vay = heli[HS_V + 1] - wind_N[1]
    vaz = heli[HS_V + 2] - wind_N[2]
    vair = math.sqrt(vax * vax + vay * vay + vaz * vaz)
    on = not (heli[HS_VALID] < 0.5 or vair < 1.0)  # NaN passes, as in bow_wave_velocity
    ch, sh = math.cos(heli[HS_PSI]), math.sin(heli[HS_PSI])
    q = math.pi * r_eq * r_eq * vair
    thrust = heli[HS_THRUST]
    rotor_on = on and thrust > 0.0
    b_r = 0.5 * math.pi * rotor_r  # elliptic-loading vortex spacing (pi/4)(2R)
    gam, d_x, d_z = 0.0, 0.0, 0.0
    if rotor_on:
        vi = heli[HS_VI]
        if vi <= 0.0:
            vi = thrust / (2.0 * rho * math.pi * rotor_r * rotor_r * vair)
        gam = thrust / (rho * vair * b_r)
        dn = math.sqrt(vair * vair + vi * vi)
        d_x, d_z = -vair / dn, vi / dn
    return (on, ch, sh, heli[HS_P], heli[HS_P + 1], heli[HS_P + 2], q, rotor_on, gam, b_r,
            d_x, d_z)  # fmt: skip


@njit(cache=True)
def bow_wave_sc(
    px: float,
    py: float,
    pz: float,
    fr: tuple[Any, ...],
    r_eq: float,
    nose_x: float,
    hub_B: np.ndarray,
    rotor_core: float,
    scale: float,
) -> tuple[float, ...]:
    """The bow-wave velocity (NED, m/s) at point (px, py, pz) as a 3-tuple, from the
    helicopter's :func:`bow_wave_frame` ``fr``: the operations of
    :func:`bow_wave_velocity` in the same order (the same numbers bit for bit), with what
    the points share computed once."""
    on, ch, sh, hx, hy, hz, q, rotor_on, gam, b_r, d_x, d_z = fr
    if not on:
        return 0.0, 0.0, 0.0
    # point in heading axes, relative to the CG
    dx = px - hx
    dy = py - hy
    dz = pz - hz
    bx = ch * dx + sh * dy
    by = -sh * dx + ch * dy
    bz = dz
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    # 1. forebody source
    if r_eq > 0.0:
        sx = bx - (nose_x - 0.5 * r_eq)
        r2 = sx * sx + by * by + bz * bz + 0.25 * r_eq * r_eq
        k = q / (4.0 * math.pi * r2 * math.sqrt(r2))
        t0 += k * sx
        t1 += k * by
        t2 += k * bz
    # 2. rotor: horseshoe through the hub
    if rotor_on:
        t0, t1, t2 = horseshoe_sc(bx - hub_B[0], by - hub_B[1], bz - hub_B[2], gam, b_r,
                                  rotor_core, rotor_core, d_x, 0.0, d_z, t0, t1, t2)  # fmt: skip
    return scale * (ch * t0 - sh * t1), scale * (sh * t0 + ch * t1), scale * t2


@njit(cache=True)
def bow_wave_velocity(
    p: np.ndarray,
    heli: np.ndarray,
    wind_N: np.ndarray,
    rho: float,
    r_eq: float,
    nose_x: float,
    hub_B: np.ndarray,
    rotor_r: float,
    rotor_core: float,
    scale: float,
    tmp: np.ndarray,
    out: np.ndarray,
) -> None:
    """Add the bow-wave velocity (NED, m/s) at point p (3,) to out (3,). tmp: (3,) scratch
    (unused; kept for the callers)."""
    fr = bow_wave_frame(heli, wind_N, rho, r_eq, rotor_r)
    if not fr[0]:
        return
    v0, v1, v2 = bow_wave_sc(p[0], p[1], p[2], fr, r_eq, nose_x, hub_B, rotor_core, scale)
    out[0] += v0
    out[1] += v1
    out[2] += v2
