"""Bow wave of the approaching helicopter: forebody source plus rotor upwash.

References: drogue.md §5.6. No published helicopter model exists [NF]; this is the
recommended physics there, all parameters ESTIMATES:

1. Forebody: a 3-D Rankine source Q = pi R_eq^2 V (V = helicopter airspeed) placed R_eq/2
   behind the nose (so the stagnation point is at the nose); induced velocity
   dv = Q r / (4 pi |r|^3) (core-regularised at R_eq/2): about V R_eq^2 / (4 r^2) ahead of the
   nose, i.e. 0.9-1.6 m/s outward 3-4 m ahead (drogue.md §5.6).
2. Rotor: the disc as a lifting line through the hub with elliptic loading (horseshoe of span
   pi R / 2, Gamma_r = T / (rho V b_r)), trailing legs along the wake skew
   (-V, 0, v_i) / |.| in heading axes; ahead of the disc this gives upwash of order
   0.1-0.3 v_i (drogue.md §5.6 item 2). v_i: the induced velocity the plant passes, or
   T / (2 rho pi R^2 V) (Glauert, high speed) if it passes 0.

Heading axes: x forward along the helicopter heading, y right, z down (attitude other than
heading is neglected: level flight at 110 kt). The superposition on the tanker wake is
linear (drogue.md §5.6 item 3).

``heli_state`` layout (float64, N_HELI): 0-2 CG position NED (m), 3-5 CG velocity NED (m/s),
6 heading (rad), 7 main-rotor thrust (N), 8 rotor induced velocity (m/s, <= 0: momentum
estimate), 9 valid flag (1.0: apply the bow wave; 0.0: none, e.g. for the helicopter's own
sample points).
"""

from __future__ import annotations

import math

from numba import njit

from plant_sim.wind.wake import horseshoe_velocity

HS_P, HS_V, HS_PSI, HS_THRUST, HS_VI, HS_VALID = 0, 3, 6, 7, 8, 9
N_HELI = 10


@njit(cache=True)
def bow_wave_velocity(
    p, heli, wind_N, rho, r_eq, nose_x, hub_B, rotor_r, rotor_core, scale, tmp, out
) -> None:
    """Add the bow-wave velocity (NED, m/s) at point p (3,) to out (3,). tmp: (3,) scratch."""
    if heli[HS_VALID] < 0.5:
        return
    vax = heli[HS_V] - wind_N[0]
    vay = heli[HS_V + 1] - wind_N[1]
    vaz = heli[HS_V + 2] - wind_N[2]
    vair = math.sqrt(vax * vax + vay * vay + vaz * vaz)
    if vair < 1.0:
        return
    ch, sh = math.cos(heli[HS_PSI]), math.sin(heli[HS_PSI])
    # point in heading axes, relative to the CG
    dx = p[0] - heli[HS_P]
    dy = p[1] - heli[HS_P + 1]
    dz = p[2] - heli[HS_P + 2]
    bx = ch * dx + sh * dy
    by = -sh * dx + ch * dy
    bz = dz
    tmp[0] = 0.0
    tmp[1] = 0.0
    tmp[2] = 0.0
    # 1. forebody source
    if r_eq > 0.0:
        q = math.pi * r_eq * r_eq * vair
        sx = bx - (nose_x - 0.5 * r_eq)
        r2 = sx * sx + by * by + bz * bz + 0.25 * r_eq * r_eq
        k = q / (4.0 * math.pi * r2 * math.sqrt(r2))
        tmp[0] += k * sx
        tmp[1] += k * by
        tmp[2] += k * bz
    # 2. rotor: horseshoe through the hub
    thrust = heli[HS_THRUST]
    if thrust > 0.0:
        b_r = 0.5 * math.pi * rotor_r  # elliptic-loading vortex spacing (pi/4)(2R)
        vi = heli[HS_VI]
        if vi <= 0.0:
            vi = thrust / (2.0 * rho * math.pi * rotor_r * rotor_r * vair)
        gam = thrust / (rho * vair * b_r)
        dn = math.sqrt(vair * vair + vi * vi)
        horseshoe_velocity(
            bx - hub_B[0],
            by - hub_B[1],
            bz - hub_B[2],
            gam,
            b_r,
            rotor_core,
            rotor_core,
            -vair / dn,
            0.0,
            vi / dn,
            tmp,
        )
    out[0] += scale * (ch * tmp[0] - sh * tmp[1])
    out[1] += scale * (sh * tmp[0] + ch * tmp[1])
    out[2] += scale * tmp[2]
