"""KC-130J tanker: its nominal flight (straight, level ground track at constant true airspeed),
its response to the gusts of the air it shares with the hose and the receiver, and the
wing-pod tow point.

In a steady wind the tanker holds its ground track and crabs into the wind, so its
air-relative velocity lies along its body x axis (docs/design.md, "The paper's scenario"):

    crab = asin(w_cross / V),  heading = track - crab,
    ground speed V_g = V cos(crab) + w_along

(w_cross: wind component to the right of the track, w_along: along the track; V = TAS).
The tanker's reference point (wing quarter-chord at the centreline, the origin of the wake
model) is at ``p0_N + V_g t * track_hat`` with ``p0_N = (0, 0, -alt)``; the tow point is fixed
in body axes (FRD, level flight: rotation by the heading only).

Tow point position: ESTIMATE (docs/drogue.md §4.2: pod spanwise station about +-12-13 m, outboard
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
8    dynamic tanker on (1/0): the trajectory table applies
9    trajectory table step (s)
===  ===========================================

Dynamic tanker (``[tanker] dynamic = true``): the tanker flies in the same frozen gust field as
the hose and the helicopter (docs/design.md, "The paper's scenario"), so gusts of long wavelength
move tanker, hose and receiver together. Model: a point mass with attitude, linearised about
the nominal flight above, in the nominal heading frame (x forward, y right, z down), driven by
the Dryden gust (u_g, v_g, w_g) at its reference point (module :mod:`plant_sim.wind.dryden`;
the steady crosswind is part of the nominal crab). Air-relative velocity deviations
u_a = du - u_g, v_a = dv - v_g, w_a = dw - w_g; angle of attack and sideslip changes
da = dtheta + w_a / V, beta = v_a / V - dpsi; per unit mass, with q S the dynamic pressure
times the wing area, C_L0 = m g / (q S) and L/D the cruise lift-to-drag ratio::

    du' = dT - (g / (L/D)) (2 u_a / V + 2 f_i (C_La / C_L0) da) + g w_a / V
    dw' = -g (2 u_a / V + (C_La / C_L0) da) - (g / (L/D)) (dtheta + w_a / V)
    dv' = g dphi + (q S C_Yb / m) beta
    dpsi' = (g / V) dphi + beta / tau_beta          (coordinated turn + weathercock lag)

(lift perpendicular to the air-relative velocity and banked by phi, drag along it, thrust
along the body axis; f_i the induced share of the cruise drag). The autopilot, of the
bandwidths a transport autopilot has in refuelling formation (heading hold, altitude hold and
autothrottle; MIL-F-9490D §3.1.3 gives the performance a heading/altitude hold must meet, the
loop structures are those of Blakelock, *Automatic Control of Aircraft and Missiles*, 2nd ed.
1991, ch. 2-3, and Stevens & Lewis, *Aircraft Control and Simulation*, 3rd ed. 2016, §4.7)::

    dphi'   = (clip(K_psi (psi_ref - dpsi), +-phi_max) - dphi) / tau_phi,
              K_psi = w_psi V / g,  psi_ref = -w_track dy / V    (heading hold, slow track loop)
    dtheta' = (K_h dz + K_hd dw - dtheta) / tau_theta,  K_h = w_h / V   (altitude hold)
    dT'     = (-w_V u_a - dT) / tau_T                        (airspeed hold, engine lag)

Bandwidths (``[tanker]`` keys, defaults ESTIMATES for a KC-130J class autopilot): roll
attitude loop tau_phi 1 s, heading w_psi 0.3 rad/s, track w_track 0.05 rad/s, altitude
w_h 0.2 rad/s, airspeed w_V 0.1 rad/s, engine and propeller tau_T 1.5 s, pitch attitude loop
tau_theta 1 s, weathercock lag tau_beta 1 s (a yaw-damped Dutch roll near 1.2 rad/s). The
resulting tanker follows the air mass between about 0.05 and 0.5 rad/s and holds its track
and altitude below (linear model eigenvalues from -1.08 to -0.06 1/s). Airframe: wing area
162.1 m^2 and span 40.41 m (docs/drogue.md §4.2), lift slope C_La from Helmbold's
high-aspect-ratio formula 2 pi A / (2 + sqrt(A^2 + 4)) = 5.16 /rad at A = 10.1, C_Yb -0.9 /rad
and L/D 12 (ESTIMATES for a four-engine high-wing transport), f_i = 0.5.

The whole trajectory depends only on the gust field (a 60 t tanker does not feel the 1-2 kN
hose tension): :func:`tanker_trajectory` integrates it once per run (RK4 on a grid of half the
plant step, so every RK4 stage time of the plant is a grid point) and the plant looks the
deviations up (:func:`tow_point_into`): reference point, and tow point position, velocity and
acceleration including the rotation of the tow-point lever by the attitude deviations
(omega x r and omegadot x r). Without turbulence the deviations are exactly zero: a dynamic
tanker in steady air flies the nominal path bit for bit.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from plant_sim.wind.dryden import gust_at

if TYPE_CHECKING:
    from plant_sim.scenario import Scenario

TP_P0, TP_TRACK, TP_TAS, TP_TOW, TP_DYN, TP_HT = 0, 3, 4, 5, 8, 9
N_TP = 10
G0 = 9.80665  # m/s^2, standard gravity (ICAO Doc 7488)

# trajectory table columns: reference-point deviation (3), tow-point deviation p, v, a (3 each)
TJ_REF, TJ_P, TJ_V, TJ_A = 0, 3, 6, 9
N_TJ = 12
# linear model state (tanker_trajectory)
_X, _Y, _Z, _U, _V, _W, _TH, _PH, _PS, _T = range(10)
N_TK = 10
# model constants (ap) layout
(AP_V, AP_Z_ALPHA_RATIO, AP_LD, AP_FI, AP_YB, AP_TAU_B, AP_TAU_PHI, AP_KPSI, AP_WTRACK,
 AP_PHI_MAX, AP_TAU_TH, AP_KH, AP_KHD, AP_WV, AP_TAU_T) = range(15)  # fmt: skip
N_AP = 15


def tanker_params(scenario: Scenario) -> np.ndarray:
    """The ``tp`` vector of a :class:`plant_sim.scenario.Scenario`."""
    t = scenario.tanker
    tp = np.zeros(N_TP)
    tp[TP_P0 : TP_P0 + 3] = (0.0, 0.0, -t.alt_m)
    tp[TP_TRACK] = math.radians(t.track_deg)
    tp[TP_TAS] = t.tas_m_s
    tp[TP_TOW : TP_TOW + 3] = t.tow_point_B_m
    tp[TP_DYN] = 0.0  # set by the plant when it has integrated a trajectory
    tp[TP_HT] = 1.0
    return tp


def autopilot_params(scenario: Scenario) -> np.ndarray:
    """The ``ap`` vector of :func:`tanker_trajectory` (module doc) from a Scenario."""
    t = scenario.tanker
    rho, _nu = scenario.air()
    v = t.tas_m_s
    q_s = 0.5 * rho * v * v * t.wing_area_m2
    ar = t.span_m**2 / t.wing_area_m2
    cla = 2.0 * math.pi * ar / (2.0 + math.sqrt(ar * ar + 4.0))  # Helmbold
    cl0 = t.mass_kg * G0 / q_s
    ap = np.zeros(N_AP)
    ap[AP_V] = v
    ap[AP_Z_ALPHA_RATIO] = cla / cl0
    ap[AP_LD] = t.lift_to_drag
    ap[AP_FI] = 0.5
    ap[AP_YB] = q_s * t.cy_beta_per_rad / t.mass_kg
    ap[AP_TAU_B] = t.weathercock_tau_s
    ap[AP_TAU_PHI] = t.roll_tau_s
    ap[AP_KPSI] = t.heading_bw_rad_s * v / G0
    ap[AP_WTRACK] = t.track_bw_rad_s
    ap[AP_PHI_MAX] = math.radians(t.max_bank_deg)
    ap[AP_TAU_TH] = t.pitch_tau_s
    ap[AP_KH] = t.alt_bw_rad_s / v
    ap[AP_KHD] = t.alt_bw_rad_s / v
    ap[AP_WV] = t.speed_bw_rad_s
    ap[AP_TAU_T] = t.engine_tau_s
    return ap


@njit(cache=True)
def _tk_deriv(s: np.ndarray, gust: np.ndarray, ap: np.ndarray, out: np.ndarray) -> None:
    """Derivative of the linear tanker model (module doc) at state ``s`` in gust ``gust``
    (u, v, w in the nominal heading frame)."""
    g = G0
    v = ap[AP_V]
    ua = s[_U] - gust[0]
    va = s[_V] - gust[1]
    wa = s[_W] - gust[2]
    da = s[_TH] + wa / v
    beta = va / v - s[_PS]
    gld = g / ap[AP_LD]
    r = ap[AP_Z_ALPHA_RATIO]
    out[_X] = s[_U]
    out[_Y] = s[_V]
    out[_Z] = s[_W]
    out[_U] = s[_T] - gld * (2.0 * ua / v + 2.0 * ap[AP_FI] * r * da) + g * wa / v
    out[_W] = -g * (2.0 * ua / v + r * da) - gld * (s[_TH] + wa / v)
    out[_V] = g * s[_PH] + ap[AP_YB] * beta
    out[_PS] = g / v * s[_PH] + beta / ap[AP_TAU_B]
    pm = ap[AP_PHI_MAX]
    phi_c = ap[AP_KPSI] * (-ap[AP_WTRACK] * s[_Y] / v - s[_PS])
    phi_c = min(max(phi_c, -pm), pm)
    out[_PH] = (phi_c - s[_PH]) / ap[AP_TAU_PHI]
    out[_TH] = (ap[AP_KH] * s[_Z] + ap[AP_KHD] * s[_W] - s[_TH]) / ap[AP_TAU_TH]
    out[_T] = (-ap[AP_WV] * ua - s[_T]) / ap[AP_TAU_T]


@njit(cache=True)
def _gust_tanker(
    t: float,
    s: np.ndarray,
    tp: np.ndarray,
    wp_xi0: float,
    wp_dx: float,
    grid: np.ndarray,
    out: np.ndarray,
) -> None:
    """Dryden gust at the tanker's reference point (frozen field: xi = V t + dx)."""
    gust_at(tp[TP_TAS] * t + s[_X], grid, wp_xi0, wp_dx, out)


@njit(cache=True)
def _tanker_states(
    n: int,
    h: float,
    tp: np.ndarray,
    ap: np.ndarray,
    grid: np.ndarray,
    xi0: float,
    dx: float,
    states: np.ndarray,
    derivs: np.ndarray,
) -> None:
    """RK4 of the tanker model from rest over n steps of h: the state and its derivative at
    each grid point into ``states``, ``derivs`` (n + 1, N_TK) (``plant_sim.integrator``'s
    ``rk4_reference``, bit for bit: tests/plant/test_rk4.py)."""
    s = np.zeros(N_TK)
    k1 = np.zeros(N_TK)
    k2 = np.zeros(N_TK)
    k3 = np.zeros(N_TK)
    k4 = np.zeros(N_TK)
    tmp = np.zeros(N_TK)
    gst = np.zeros(3)
    for k in range(n + 1):
        t = k * h
        _gust_tanker(t, s, tp, xi0, dx, grid, gst)
        _tk_deriv(s, gst, ap, k1)
        states[k] = s
        derivs[k] = k1
        if k == n:
            break
        for i in range(N_TK):
            tmp[i] = s[i] + 0.5 * h * k1[i]
        _gust_tanker(t + 0.5 * h, tmp, tp, xi0, dx, grid, gst)
        _tk_deriv(tmp, gst, ap, k2)
        for i in range(N_TK):
            tmp[i] = s[i] + 0.5 * h * k2[i]
        _gust_tanker(t + 0.5 * h, tmp, tp, xi0, dx, grid, gst)
        _tk_deriv(tmp, gst, ap, k3)
        for i in range(N_TK):
            tmp[i] = s[i] + h * k3[i]
        _gust_tanker(t + h, tmp, tp, xi0, dx, grid, gst)
        _tk_deriv(tmp, gst, ap, k4)
        for i in range(N_TK):
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def _integrate(
    n: int,
    h: float,
    tp: np.ndarray,
    psi: float,
    ap: np.ndarray,
    grid: np.ndarray,
    xi0: float,
    dx: float,
    traj: np.ndarray,
) -> None:
    """RK4 of the tanker model over n steps of h (:func:`_tanker_states`); fills traj
    (n + 1, N_TJ)."""
    rates = np.zeros((n + 1, 3))  # dphi', dtheta', dpsi' at the grid points
    states = np.zeros((n + 1, N_TK))
    derivs = np.zeros((n + 1, N_TK))
    _tanker_states(n, h, tp, ap, grid, xi0, dx, states, derivs)
    for k in range(n + 1):
        rates[k, 0] = derivs[k, _PH]
        rates[k, 1] = derivs[k, _TH]
        rates[k, 2] = derivs[k, _PS]
    # heading frame -> NED: rotation by the nominal heading psi
    ch, sh = math.cos(psi), math.sin(psi)
    bx, by, bz = tp[TP_TOW], tp[TP_TOW + 1], tp[TP_TOW + 2]
    # tow lever in the heading frame (level nominal flight: the body axes are the heading frame)
    for k in range(n + 1):
        st = states[k]
        dr = derivs[k]
        # angular rate and acceleration (heading frame; small angles: body rates = Euler rates)
        w0, w1, w2 = rates[k, 0], rates[k, 1], rates[k, 2]
        if 0 < k < n:
            wd0 = (rates[k + 1, 0] - rates[k - 1, 0]) / (2.0 * h)
            wd1 = (rates[k + 1, 1] - rates[k - 1, 1]) / (2.0 * h)
            wd2 = (rates[k + 1, 2] - rates[k - 1, 2]) / (2.0 * h)
        else:
            wd0 = wd1 = wd2 = 0.0
        a0, a1, a2 = st[_PH], st[_TH], st[_PS]
        # position: d(ref) + dTheta x r ; velocity: d(v_ref) + w x r ; accel: d(a_ref) + wd x r
        pr = (st[_X], st[_Y], st[_Z])
        pt = (pr[0] + (a1 * bz - a2 * by), pr[1] + (a2 * bx - a0 * bz), pr[2] + (a0 * by - a1 * bx))
        vt = (st[_U] + (w1 * bz - w2 * by), st[_V] + (w2 * bx - w0 * bz),
              st[_W] + (w0 * by - w1 * bx))  # fmt: skip
        at = (dr[_U] + (wd1 * bz - wd2 * by), dr[_V] + (wd2 * bx - wd0 * bz),
              dr[_W] + (wd0 * by - wd1 * bx))  # fmt: skip
        for j, vec in ((TJ_REF, pr), (TJ_P, pt), (TJ_V, vt), (TJ_A, at)):
            traj[k, j] = ch * vec[0] - sh * vec[1]
            traj[k, j + 1] = sh * vec[0] + ch * vec[1]
            traj[k, j + 2] = vec[2]


def tanker_trajectory(
    scenario: Scenario, wind_packed: tuple[np.ndarray, ...], duration_s: float, step_s: float
) -> np.ndarray:
    """Deviations of the dynamic tanker from its nominal flight (module doc), (n + 1, N_TJ)
    rows at t = k step_s covering ``duration_s``; zeros without turbulence."""
    from plant_sim.wind.layout import W_DX, W_TURB_ON, W_XI0

    wp, grid, _scratch = wind_packed
    n = int(math.ceil(duration_s / step_s)) + 2
    traj = np.zeros((n + 1, N_TJ))
    if wp[W_TURB_ON] < 0.5:
        return traj
    tp = tanker_params(scenario)
    psi, _vg = heading_and_ground_speed(tp, steady_wind_N(scenario))
    _integrate(n, step_s, tp, psi, autopilot_params(scenario), grid, wp[W_XI0], wp[W_DX], traj)
    return traj


def no_trajectory() -> np.ndarray:
    """The table of a kinematic tanker (one zero row; ``tp[TP_DYN]`` = 0)."""
    return np.zeros((1, N_TJ))


def steady_wind_N(scenario: Scenario) -> np.ndarray:
    """Steady wind (NED, m/s): the crosswind, perpendicular to the track (+ = to the right)."""
    from plant_sim.scenario import KT

    chi = math.radians(scenario.tanker.track_deg)
    wc = scenario.wind.crosswind_kt * KT
    return np.array([-math.sin(chi) * wc, math.cos(chi) * wc, 0.0])


@njit(cache=True)
def heading_and_ground_speed(tp: np.ndarray, wind_N: np.ndarray) -> tuple[float, float]:
    """(heading rad, ground speed m/s) holding the track in the steady wind."""
    chi = tp[TP_TRACK]
    c, s = math.cos(chi), math.sin(chi)
    w_along = wind_N[0] * c + wind_N[1] * s
    w_cross = -wind_N[0] * s + wind_N[1] * c
    v = tp[TP_TAS]
    crab = math.asin(max(-0.99, min(0.99, w_cross / v)))
    return chi - crab, v * math.cos(crab) + w_along


@njit(cache=True)
def tanker_state_into(
    t: float, tp: np.ndarray, wind_N: np.ndarray, p_ref_out: np.ndarray, v_out: np.ndarray
) -> float:
    """Reference-point position and velocity (NED) at time t; returns the heading (rad)."""
    psi, vg = heading_and_ground_speed(tp, wind_N)
    c, s = math.cos(tp[TP_TRACK]), math.sin(tp[TP_TRACK])
    v_out[0] = vg * c
    v_out[1] = vg * s
    v_out[2] = 0.0
    for k in range(3):
        p_ref_out[k] = tp[TP_P0 + k] + v_out[k] * t
    return psi


@njit(cache=True, inline="always")
def traj_row(t: float, tp: np.ndarray, traj: np.ndarray) -> tuple[int, float]:
    """(row i, weight f) of time t in the trajectory table (linear interpolation between rows
    i and i + 1; exact at the grid points, where the plant's RK4 stages fall)."""
    s = t / tp[TP_HT]
    n = traj.shape[0]
    if s <= 0.0:
        return 0, 0.0
    if s >= n - 1:
        return n - 2, 1.0
    i = int(s)
    f = s - i
    if f < 1e-9:  # a stage time a rounding below a grid point
        f = 0.0
    elif f > 1.0 - 1e-9:
        i += 1
        f = 0.0
        if i >= n - 1:
            return n - 2, 1.0
    return i, f


@njit(cache=True)
def tanker_ref_deviation_into(t: float, tp: np.ndarray, traj: np.ndarray, out: np.ndarray) -> None:
    """Reference-point deviation from the nominal path (NED) into ``out`` (zeros for a
    kinematic tanker)."""
    if tp[TP_DYN] < 0.5:
        out[0] = out[1] = out[2] = 0.0
        return
    i, f = traj_row(t, tp, traj)
    for k in range(3):
        out[k] = (1.0 - f) * traj[i, TJ_REF + k] + f * traj[i + 1, TJ_REF + k]


@njit(cache=True)
def tow_point_into(
    t: float,
    tp: np.ndarray,
    wind_N: np.ndarray,
    traj: np.ndarray,
    p_out: np.ndarray,
    v_out: np.ndarray,
    a_out: np.ndarray,
) -> float:
    """Tow point position, velocity and acceleration (NED) into the out arrays; returns the
    nominal heading (rad). A dynamic tanker (``tp[TP_DYN]``) adds its deviations from the
    table ``traj`` (:func:`tanker_trajectory`). No allocation."""
    psi = tanker_state_into(t, tp, wind_N, p_out, v_out)
    ch, sh = math.cos(psi), math.sin(psi)
    bx, by, bz = tp[TP_TOW], tp[TP_TOW + 1], tp[TP_TOW + 2]
    p_out[0] += ch * bx - sh * by
    p_out[1] += sh * bx + ch * by
    p_out[2] += bz
    for k in range(3):
        a_out[k] = 0.0
    if tp[TP_DYN] > 0.5:
        i, f = traj_row(t, tp, traj)
        for k in range(3):
            p_out[k] += (1.0 - f) * traj[i, TJ_P + k] + f * traj[i + 1, TJ_P + k]
            v_out[k] += (1.0 - f) * traj[i, TJ_V + k] + f * traj[i + 1, TJ_V + k]
            a_out[k] += (1.0 - f) * traj[i, TJ_A + k] + f * traj[i + 1, TJ_A + k]
    return psi


def tow_point(
    t: float, tp: np.ndarray, wind_N: np.ndarray, traj: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, v, a) of the tow point, NED (m, m/s, m/s^2). Allocates three arrays: use
    :func:`tow_point_into` in a hot loop."""
    p = np.zeros(3)
    v = np.zeros(3)
    a = np.zeros(3)
    tow_point_into(float(t), tp, wind_N, no_trajectory() if traj is None else traj, p, v, a)
    return p, v, a
