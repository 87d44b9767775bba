"""Tanker wake: horseshoe vortex (bound vortex + two trailing tip vortices) with a
Hallock–Burnham core; the trailing pair gives the vortex-pair flow and, with the bound
vortex, the downwash behind the wing.

References: docs/drogue.md §5.5. Strength (elliptic loading) Gamma_0 = W g / (rho V b_0),
b_0 = (pi/4) b; core r_c = 0.05 b_0 [MEM]; descent of the pair Gamma_0 / (2 pi b_0) (the
trailing legs are tilted down by that rate over V). Hallock–Burnham regularised Biot–Savart
segment (docs/drogue.md §5.5, Dogan et al. 2005 form):

    v = Gamma/(4 pi) (r1 x r2) / (|r1 x r2|^2 + r_c^2 |r0|^2) * r0.(r1/|r1| - r2/|r2|)

and for a semi-infinite leg from A along the unit vector d:

    v = Gamma/(4 pi) (d x r1) / (|d x r1|^2 + r_c^2) * (1 + d.r1/|r1|)

The bound vortex gets its own core, of the order of the mean chord (ESTIMATE: a line vortex
at the quarter chord would give about 14 deg of downwash 3 m behind it, where the pod's hose
exits; spreading it over the 4.0 m mean chord, 162.1 m^2 / 40.41 m from docs/drogue.md §4.2,
gives about 8 deg there, within the 5-9 deg of docs/drogue.md §5.5).

Axes of the model: the tanker body axes (FRD, level flight), origin at the wing
quarter-chord reference point; the far-wake downwash on the centreline is
2 Gamma_0 / (pi b_0) (about 6 deg at 60 t, docs/drogue.md §5.5 range 5-9 deg).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.hose import G0

_INV_4PI = 1.0 / (4.0 * math.pi)


def wake_strength(mass_kg: float, rho: float, v: float, span_m: float) -> tuple[float, float]:
    """(Gamma_0 m^2/s, b_0 m) for elliptic loading (docs/drogue.md §5.5)."""
    b0 = math.pi / 4.0 * span_m
    return mass_kg * G0 / (rho * v * b0), b0


@njit(cache=True)
def segment_sc(
    px: float,
    py: float,
    pz: float,
    ax: float,
    ay: float,
    az: float,
    bx: float,
    by: float,
    bz: float,
    gam: float,
    rc: float,
    o0: float,
    o1: float,
    o2: float,
) -> tuple[float, ...]:
    """(o0, o1, o2) plus the velocity induced at P by the vortex segment A->B (circulation
    gam), as scalars (no array: the caller's loop keeps them in registers). The formula of
    the module docstring with r0 . (r1/|r1| - r2/|r2|) as (r0.r1)/|r1| - (r0.r2)/|r2| and
    gam / (4 pi) as a product: three divisions instead of eight (the same numbers to a few
    units of the last place)."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    r0x, r0y, r0z = bx - ax, by - ay, bz - az
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    r0s = r0x * r0x + r0y * r0y + r0z * r0z
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    if n1 < 1e-12 or n2 < 1e-12:
        return o0, o1, o2
    dot = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2
    k = gam * _INV_4PI * dot / (c2 + rc * rc * r0s)
    return o0 + k * cx, o1 + k * cy, o2 + k * cz


@njit(cache=True)
def semi_infinite_sc(
    px: float,
    py: float,
    pz: float,
    ax: float,
    ay: float,
    az: float,
    dx: float,
    dy: float,
    dz: float,
    gam: float,
    rc: float,
    o0: float,
    o1: float,
    o2: float,
) -> tuple[float, ...]:
    """(o0, o1, o2) plus the velocity induced at P by a semi-infinite vortex from A along
    unit d, as scalars."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    if n1 < 1e-12:
        return o0, o1, o2
    cx = dy * r1z - dz * r1y
    cy = dz * r1x - dx * r1z
    cz = dx * r1y - dy * r1x
    c2 = cx * cx + cy * cy + cz * cz
    k = gam * _INV_4PI * (1.0 + (dx * r1x + dy * r1y + dz * r1z) / n1) / (c2 + rc * rc)
    return o0 + k * cx, o1 + k * cy, o2 + k * cz


@njit(cache=True)
def horseshoe_sc(
    px: float,
    py: float,
    pz: float,
    gam: float,
    span: float,
    rc: float,
    rc_bound: float,
    dx: float,
    dy: float,
    dz: float,
    o0: float,
    o1: float,
    o2: float,
) -> tuple[float, ...]:
    """(o0, o1, o2) plus the horseshoe's velocity at P (see :func:`horseshoe_velocity`), as
    scalars."""
    h = 0.5 * span
    o0, o1, o2 = segment_sc(px, py, pz, 0.0, -h, 0.0, 0.0, h, 0.0, gam, rc_bound, o0, o1, o2)
    o0, o1, o2 = semi_infinite_sc(px, py, pz, 0.0, h, 0.0, dx, dy, dz, gam, rc, o0, o1, o2)
    return semi_infinite_sc(px, py, pz, 0.0, -h, 0.0, dx, dy, dz, -gam, rc, o0, o1, o2)


@njit(cache=True)
def horseshoe_velocity(
    px: float,
    py: float,
    pz: float,
    gam: float,
    span: float,
    rc: float,
    rc_bound: float,
    dx: float,
    dy: float,
    dz: float,
    out: np.ndarray,
) -> None:
    """Velocity (body axes, added to out) at body point P of a horseshoe: bound vortex from
    (0, -span/2, 0) to (0, +span/2, 0) (lift up for gam > 0 in a flow from ahead), trailing
    legs from the tips along the unit d (aft, possibly tilted). rc: core of the trailing legs;
    rc_bound: core of the bound vortex (the chordwise spread of the loading)."""
    out[0], out[1], out[2] = horseshoe_sc(
        px, py, pz, gam, span, rc, rc_bound, dx, dy, dz, out[0], out[1], out[2]
    )
