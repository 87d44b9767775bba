"""The air: one njit entry point summing the switched-on wind components at any points.

Components (each switchable in the scenario, ``[wind.*]`` tables):
  steady crosswind (docs/design.md; docs/drogue.md §5.4), Dryden frozen turbulence (dryden.py,
  docs/drogue.md §5.1), tanker wake (wake.py, §5.5), helicopter bow wave (bow_wave.py, §5.6).

    wind_at(points_N (M, 3), t, out (M, 3), heli_state (N_HELI,), wp, grid, scratch)
    wind_at_held(points_N, t, out, heli_state, hold (M + 1, 6), wp, grid, scratch)

write the inertial air velocity (NED, m/s) at each point into ``out`` (the second holds
the slow components, wake and bow wave, for one plant step: see its docstring); ``packed`` =
``(wp, grid, scratch)`` from :func:`pack_wind`. ``heli_state`` is the layout of
``plant_sim.wind.bow_wave`` (valid flag 0 switches the bow wave off for that call, as for the
helicopter's own sample points). No allocation.

Frozen turbulence: air-mass coordinate xi = (p - W t) . h_hat, with W the steady wind and
h_hat the tanker heading (the flight direction through the air); gusts u along h_hat, v to
its right, w down. The tanker's reference point sits at xi = V t.

``wp`` layout: :mod:`plant_sim.wind.layout` (its ``W_*`` indices).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from plant_sim.wind.bow_wave import bow_wave_frame, bow_wave_sc
from plant_sim.wind.dryden import gust_at
from plant_sim.wind.layout import (
    N_WP,
    W_B0,
    W_BOW_ON,
    W_BSCALE,
    W_DESC,
    W_DX,
    W_GAM,
    W_HC,
    W_HOLD,
    W_HUB,
    W_NOSE,
    W_RC,
    W_RCB,
    W_RCORE,
    W_REQ,
    W_RHO,
    W_RR,
    W_STEADY,
    W_TAS,
    W_TDEV,
    W_TP0,
    W_TURB_ON,
    W_TV,
    W_WAKE_ON,
    W_XI0,
)
from plant_sim.wind.wake import horseshoe_sc

if TYPE_CHECKING:
    from plant_sim.scenario import Scenario

SLOW_HOLD_S = 0.01  # hold of the slow components in wind_at_held: two 200 Hz plant steps
N_SCRATCH = 12  # 0-2: the gust; the rest unused (kept: callers size it)


@njit(cache=True)
def _frame(t: float, heli_state: np.ndarray, wp: np.ndarray) -> tuple[Any, ...]:
    """What every point of one call shares: the tanker reference point now, the wake's
    trailing direction, the bow wave's :func:`bow_wave_frame`."""
    trx = wp[W_TP0] + wp[W_TV] * t + wp[W_TDEV]
    try_ = wp[W_TP0 + 1] + wp[W_TV + 1] * t + wp[W_TDEV + 1]
    trz = wp[W_TP0 + 2] + wp[W_TV + 2] * t + wp[W_TDEV + 2]
    vd = wp[W_DESC]
    vt = wp[W_TAS]
    dn = math.sqrt(vt * vt + vd * vd) if vt > 0.0 else 1.0
    fr = bow_wave_frame(heli_state, wp[W_STEADY : W_STEADY + 3], wp[W_RHO], wp[W_REQ], wp[W_RR])
    bow_on = wp[W_BOW_ON] > 0.5 and heli_state[9] > 0.5 and fr[0]
    return trx, try_, trz, -vt / dn, vd / dn, bow_on, fr


@njit(cache=True)
def _wake_N(
    px: float,
    py: float,
    pz: float,
    trx: float,
    try_: float,
    trz: float,
    wdx: float,
    wdz: float,
    wp: np.ndarray,
) -> tuple[float, ...]:
    """The tanker wake at a point, NED (m/s)."""
    ch, sh = wp[W_HC], wp[W_HC + 1]
    dx = px - trx
    dy = py - try_
    dz = pz - trz
    bx = ch * dx + sh * dy
    by = -sh * dx + ch * dy
    a0, a1, a2 = horseshoe_sc(bx, by, dz, wp[W_GAM], wp[W_B0], wp[W_RC], wp[W_RCB], wdx, 0.0,
                              wdz, 0.0, 0.0, 0.0)  # fmt: skip
    return ch * a0 - sh * a1, sh * a0 + ch * a1, a2


@njit(cache=True)
def _bow_N(
    px: float, py: float, pz: float, fr: tuple[Any, ...], wp: np.ndarray
) -> tuple[float, ...]:
    """The helicopter's bow wave at a point, NED (m/s)."""
    return bow_wave_sc(px, py, pz, fr, wp[W_REQ], wp[W_NOSE], wp[W_HUB : W_HUB + 3],
                       wp[W_RCORE], wp[W_BSCALE])  # fmt: skip


@njit(cache=True)
def wind_at(
    points_N: np.ndarray,
    t: float,
    out: np.ndarray,
    heli_state: np.ndarray,
    wp: np.ndarray,
    grid: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Air velocity (NED, m/s) at each row of ``points_N`` into ``out`` (see module doc).

    What the points share (the tanker's position, the helicopter's heading, airspeed and
    rotor circulation for the bow wave) is computed once per call and the components are
    scalar functions, so the loop over points runs in registers; the same operations in the
    same order as one point at a time, so the same numbers bit for bit."""
    m = points_N.shape[0]
    ch, sh = wp[W_HC], wp[W_HC + 1]
    turb_on = wp[W_TURB_ON] > 0.5
    wake_on = wp[W_WAKE_ON] > 0.5
    g = scratch[0:3]
    trx, try_, trz, wdx, wdz, bow_on, fr = _frame(t, heli_state, wp)
    wn, we = wp[W_STEADY], wp[W_STEADY + 1]
    for j in range(m):
        px, py, pz = points_N[j, 0], points_N[j, 1], points_N[j, 2]
        ox = wn
        oy = we
        oz = wp[W_STEADY + 2]
        if turb_on:
            xi = (px - wn * t) * ch + (py - we * t) * sh
            gust_at(xi, grid, wp[W_XI0], wp[W_DX], g)
            ox += ch * g[0] - sh * g[1]
            oy += sh * g[0] + ch * g[1]
            oz += g[2]
        if wake_on:
            a0, a1, a2 = _wake_N(px, py, pz, trx, try_, trz, wdx, wdz, wp)
            ox += a0
            oy += a1
            oz += a2
        if bow_on:
            a0, a1, a2 = _bow_N(px, py, pz, fr, wp)
            ox += a0
            oy += a1
            oz += a2
        out[j, 0] = ox
        out[j, 1] = oy
        out[j, 2] = oz


def make_hold(n_points: int) -> np.ndarray:
    """The cache of :func:`wind_at_held` for ``n_points`` points: (n_points + 1, 15), empty
    (its times NaN)."""
    return np.full((n_points + 1, 15), np.nan)


@njit(cache=True)
def wind_at_held(
    points_N: np.ndarray,
    t: float,
    out: np.ndarray,
    heli_state: np.ndarray,
    hold: np.ndarray,
    wp: np.ndarray,
    grid: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """:func:`wind_at` with the slow components (tanker wake and bow wave) evaluated at most
    once per ``wp[W_HOLD]`` seconds and extrapolated linearly in time in between; steady
    wind and turbulence are evaluated at every call.

    A call whose time has advanced by the hold since the last evaluation (or gone back, or
    with the cache empty) evaluates the wake and bow wave at its points, and their rate of
    change from the previous evaluation (when that one was at most two holds earlier, else
    zero); the calls that follow use value + rate (t - t_eval). The turbulence is looked up
    at every call but one at the same time as the call before it (RK4's second and third
    stages, its last stage and the next step's first), which reuses it: the points have
    moved by micrometres in between (a gust change of order 1e-6 m/s). ``hold`` (M + 1, 15)
    from :func:`make_hold`: rows 0..M-1 the wake (0-2) and bow wave (3-5) NED at each point,
    their rates (6-11) and the turbulence (12-14); row M: the time of the slow evaluation,
    whether the bow wave was on, the time of the turbulence.

    With the plant's RK4 at 200 Hz and the default hold (:data:`SLOW_HOLD_S`, two steps),
    the slow part is evaluated at the last stage (t + dt) of every second step and
    extrapolated over the stages in between (up to 7.5 ms ahead); a hold <= 0 evaluates
    everything at every call and gives exactly :func:`wind_at`'s numbers. Why it is enough:
    the wake is fixed in the tanker's frame and the bow wave moves with the helicopter, so
    at a hose point they change only as the point moves relative to those bodies (cm/s, up
    to the closure's ~1 m/s), smoothly; the error of the extrapolation is second order in
    the hold. The turbulence the hose flies through at the tanker's airspeed (~0.3 m of
    frozen field per step) is not held. Measured against a hold of 0
    (``tests/plant/test_wind_hold.py``; runs 0-3 of seed 0, both laws): docking errors
    within 0.013 mm in the paper scenario and 0.28 mm in light turbulence (kc130j-110kt),
    the same runs docked, docking times within 0.2 ms."""
    m = points_N.shape[0]
    ch, sh = wp[W_HC], wp[W_HC + 1]
    turb_on = wp[W_TURB_ON] > 0.5
    wake_on = wp[W_WAKE_ON] > 0.5
    g = scratch[0:3]
    h = wp[W_HOLD]
    th = hold[m, 0]
    refresh = h <= 0.0 or math.isnan(th) or t > th + h * (1.0 - 1e-6) or t < th - 0.5 * h
    if refresh:
        trx, try_, trz, wdx, wdz, bow_on, fr = _frame(t, heli_state, wp)
        # a rate from the previous evaluation if it is recent and of the same kind
        dt_prev = t - th
        rated = h > 0.0 and not math.isnan(th) and 0.0 < dt_prev <= 2.0 * h
        rated = rated and (hold[m, 1] > 0.5) == bow_on
        inv = 1.0 / dt_prev if rated else 0.0
        for j in range(m):
            px, py, pz = points_N[j, 0], points_N[j, 1], points_N[j, 2]
            a0, a1, a2 = 0.0, 0.0, 0.0
            if wake_on:
                a0, a1, a2 = _wake_N(px, py, pz, trx, try_, trz, wdx, wdz, wp)
            b0, b1, b2 = 0.0, 0.0, 0.0
            if bow_on:
                b0, b1, b2 = _bow_N(px, py, pz, fr, wp)
            if rated:
                hold[j, 6] = (a0 - hold[j, 0]) * inv
                hold[j, 7] = (a1 - hold[j, 1]) * inv
                hold[j, 8] = (a2 - hold[j, 2]) * inv
                hold[j, 9] = (b0 - hold[j, 3]) * inv
                hold[j, 10] = (b1 - hold[j, 4]) * inv
                hold[j, 11] = (b2 - hold[j, 5]) * inv
            else:
                for k in range(6, 12):
                    hold[j, k] = 0.0
            hold[j, 0] = a0
            hold[j, 1] = a1
            hold[j, 2] = a2
            hold[j, 3] = b0
            hold[j, 4] = b1
            hold[j, 5] = b2
        hold[m, 0] = t
        hold[m, 1] = 1.0 if bow_on else 0.0
    bow_on = hold[m, 1] > 0.5
    tau = t - hold[m, 0]
    extrapolate = tau != 0.0
    tt = hold[m, 2]
    turb_fresh = turb_on and (h <= 0.0 or not (abs(t - tt) <= 1e-6 * h))
    if turb_on:
        hold[m, 2] = t
    wn, we = wp[W_STEADY], wp[W_STEADY + 1]
    for j in range(m):
        px, py = points_N[j, 0], points_N[j, 1]
        ox = wn
        oy = we
        oz = wp[W_STEADY + 2]
        if turb_fresh:
            xi = (px - wn * t) * ch + (py - we * t) * sh
            gust_at(xi, grid, wp[W_XI0], wp[W_DX], g)
            hold[j, 12] = ch * g[0] - sh * g[1]
            hold[j, 13] = sh * g[0] + ch * g[1]
            hold[j, 14] = g[2]
        if turb_on:
            ox += hold[j, 12]
            oy += hold[j, 13]
            oz += hold[j, 14]
        # the same sums, in the same order, as wind_at's (exactly its numbers when fresh)
        if wake_on:
            if extrapolate:
                ox += hold[j, 0] + hold[j, 6] * tau
                oy += hold[j, 1] + hold[j, 7] * tau
                oz += hold[j, 2] + hold[j, 8] * tau
            else:
                ox += hold[j, 0]
                oy += hold[j, 1]
                oz += hold[j, 2]
        if bow_on:
            if extrapolate:
                ox += hold[j, 3] + hold[j, 9] * tau
                oy += hold[j, 4] + hold[j, 10] * tau
                oz += hold[j, 5] + hold[j, 11] * tau
            else:
                ox += hold[j, 3]
                oy += hold[j, 4]
                oz += hold[j, 5]
        out[j, 0] = ox
        out[j, 1] = oy
        out[j, 2] = oz


def pack_wind(
    scenario: Scenario,
    rng: np.random.Generator | None = None,
    duration_s: float | None = None,
    hold_s: float = SLOW_HOLD_S,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(wp, grid, scratch)`` for :func:`wind_at` from a Scenario. The Dryden field (if on)
    is drawn from ``rng`` (required then) over the scenario's ``turbulence.length_m`` (or
    ``duration_s`` of flight plus margins, whichever is longer). ``hold_s``: how long
    :func:`wind_at_held` holds the wake and bow wave (0: not at all)."""
    from plant_sim import tanker as tk
    from plant_sim.wind.dryden import frozen_field, sigma_and_scale
    from plant_sim.wind.wake import wake_strength

    w = scenario.wind
    rho, _nu = scenario.air()
    tp = tk.tanker_params(scenario)
    wind = tk.steady_wind_N(scenario)
    psi, vg = tk.heading_and_ground_speed(tp, wind)
    chi = tp[tk.TP_TRACK]
    v = scenario.tanker.tas_m_s
    wp = np.zeros(N_WP)
    wp[W_STEADY : W_STEADY + 3] = wind
    wp[W_HC : W_HC + 2] = (math.cos(psi), math.sin(psi))
    grid = np.zeros((2, 3))
    wp[W_DX] = 1.0
    if w.turbulence.enabled:
        if rng is None:
            raise ValueError("turbulence is on: pass a seeded numpy.random.Generator")
        sigma, L = sigma_and_scale(scenario.tanker.alt_m, w.turbulence.severity)
        if w.turbulence.sigma_m_s is not None:  # a continuous intensity overrides the table
            sigma = np.full(3, w.turbulence.sigma_m_s)
        length = w.turbulence.length_m
        if duration_s is not None:
            length = max(length, v * duration_s + 2000.0)
        dx = w.turbulence.dx_m
        margin = 500.0  # m behind the tanker at t = 0 (hose, helicopter: < 100 m)
        n = int(math.ceil((length + margin) / dx)) + 2
        grid = frozen_field(rng, sigma, L, dx, n)
        p0 = tp[tk.TP_P0 : tk.TP_P0 + 3]
        wp[W_TURB_ON] = 1.0
        wp[W_XI0] = p0[0] * math.cos(psi) + p0[1] * math.sin(psi) - margin
        wp[W_DX] = dx
    if w.wake.enabled:
        gam, b0 = wake_strength(scenario.tanker.mass_kg, rho, v, scenario.tanker.span_m)
        wp[W_WAKE_ON] = 1.0
        wp[W_TP0 : W_TP0 + 3] = tp[tk.TP_P0 : tk.TP_P0 + 3]
        wp[W_TV : W_TV + 3] = (vg * math.cos(chi), vg * math.sin(chi), 0.0)
        wp[W_GAM] = gam * w.wake.scale
        wp[W_B0] = b0
        wp[W_RC] = w.wake.core_frac * b0
        wp[W_DESC] = gam / (2.0 * math.pi * b0)
        wp[W_RCB] = w.wake.bound_core_m
    wp[W_TAS] = v
    b = w.bow_wave
    if b.enabled:
        wp[W_BOW_ON] = 1.0
        wp[W_REQ] = b.r_eq_m
        wp[W_NOSE] = b.nose_B_m
        wp[W_HUB : W_HUB + 3] = b.hub_B_m
        wp[W_RR] = b.rotor_radius_m
        wp[W_RCORE] = b.rotor_core_m
        wp[W_BSCALE] = b.scale
    wp[W_RHO] = rho
    wp[W_HOLD] = hold_s
    return wp, np.ascontiguousarray(grid), np.zeros(N_SCRATCH)


def no_helicopter() -> np.ndarray:
    """A heli_state with the valid flag off (no bow wave)."""
    from plant_sim.wind.bow_wave import N_HELI

    return np.zeros(N_HELI)
