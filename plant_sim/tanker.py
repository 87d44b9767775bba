"""KC-130J tanker: straight, level ground track at constant true airspeed; wing-pod tow point.

In a steady wind the tanker holds its ground track and crabs into the wind, so its
air-relative velocity lies along its body x axis (DESIGN.md, "The paper's scenario"):

    crab = asin(w_cross / V),  heading = track - crab,
    ground speed V_g = V cos(crab) + w_along

(w_cross: wind component to the right of the track, w_along: along the track; V = TAS).
The tanker's reference point (wing quarter-chord at the centreline, the origin of the wake
model) is at ``p0_N + V_g t * track_hat`` with ``p0_N = (0, 0, -alt)``; the tow point is fixed
in body axes (FRD, level flight: rotation by the heading only).

Tow point position: ESTIMATE (drogue.md §4.2: pod spanwise station about +-12-13 m, outboard
of the outboard engine; no published station). Default [-3.0, +12.5, +1.5] m from the wing
reference point (right pod, 3 m aft of and 1.5 m below the quarter chord).

``tp`` parameter vector (see :func:`tanker_params`):

===  ===========================================
idx  meaning
===  ===========================================
0-2  reference point at t = 0, NED (m)
3    ground track (rad)
4    true airspeed (m/s)
5-7  tow point in body axes (FRD, m)
===  ===========================================
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TP_P0, TP_TRACK, TP_TAS, TP_TOW = 0, 3, 4, 5
N_TP = 8


def tanker_params(scenario) -> np.ndarray:  # noqa: ANN001
    """The ``tp`` vector of a :class:`plant_sim.scenario.Scenario`."""
    t = scenario.tanker
    tp = np.zeros(N_TP)
    tp[TP_P0 : TP_P0 + 3] = (0.0, 0.0, -t.alt_m)
    tp[TP_TRACK] = math.radians(t.track_deg)
    tp[TP_TAS] = t.tas_m_s
    tp[TP_TOW : TP_TOW + 3] = t.tow_point_B_m
    return tp


def steady_wind_N(scenario) -> np.ndarray:  # noqa: ANN001
    """Steady wind (NED, m/s): the crosswind, perpendicular to the track (+ = to the right)."""
    from plant_sim.scenario import KT

    chi = math.radians(scenario.tanker.track_deg)
    wc = scenario.wind.crosswind_kt * KT
    return np.array([-math.sin(chi) * wc, math.cos(chi) * wc, 0.0])


@njit(cache=True)
def heading_and_ground_speed(tp, wind_N) -> tuple[float, float]:
    """(heading rad, ground speed m/s) holding the track in the steady wind."""
    chi = tp[TP_TRACK]
    c, s = math.cos(chi), math.sin(chi)
    w_along = wind_N[0] * c + wind_N[1] * s
    w_cross = -wind_N[0] * s + wind_N[1] * c
    v = tp[TP_TAS]
    crab = math.asin(max(-0.99, min(0.99, w_cross / v)))
    return chi - crab, v * math.cos(crab) + w_along


@njit(cache=True)
def tanker_state_into(t, tp, wind_N, p_ref_out, v_out) -> float:
    """Reference-point position and velocity (NED) at time t; returns the heading (rad)."""
    psi, vg = heading_and_ground_speed(tp, wind_N)
    c, s = math.cos(tp[TP_TRACK]), math.sin(tp[TP_TRACK])
    v_out[0] = vg * c
    v_out[1] = vg * s
    v_out[2] = 0.0
    for k in range(3):
        p_ref_out[k] = tp[TP_P0 + k] + v_out[k] * t
    return psi


@njit(cache=True)
def tow_point_into(t, tp, wind_N, p_out, v_out, a_out) -> float:
    """Tow point position, velocity and acceleration (NED) into the out arrays; returns the
    heading (rad). No allocation."""
    psi = tanker_state_into(t, tp, wind_N, p_out, v_out)
    ch, sh = math.cos(psi), math.sin(psi)
    bx, by, bz = tp[TP_TOW], tp[TP_TOW + 1], tp[TP_TOW + 2]
    p_out[0] += ch * bx - sh * by
    p_out[1] += sh * bx + ch * by
    p_out[2] += bz
    for k in range(3):
        a_out[k] = 0.0
    return psi


@njit(cache=True)
def tow_point(t, tp, wind_N):  # noqa: ANN201
    """(p, v, a) of the tow point, NED (m, m/s, m/s^2). Allocates three arrays: use
    :func:`tow_point_into` in a hot loop."""
    p = np.zeros(3)
    v = np.zeros(3)
    a = np.zeros(3)
    tow_point_into(t, tp, wind_N, p, v, a)
    return p, v, a
