"""Wind field: Dryden statistics, frozen-field transport, tanker wake and bow wave.

Sources:
* MIL-F-8785C §3.7 Dryden spectra and the POE sigma table (Fig. 7, as in JSBSim
  FGWinds.cpp), scale length 1750 ft above 2000 ft — docs/drogue.md §5.1: at 1000 m,
  sigma = 2.22 / 3.16 / 6.62 m/s (light / moderate / severe), L = 533.4 m.
* Tanker wake: docs/drogue.md §5.5 (KC-130J, Gamma_0 ~ 295 m^2/s at 60 t; at the drogue 3.4-5.0
  m/s, mostly outboard sidewash + downwash; equilibrium shift ~1-2 m, "add 1-2 m extra
  drop").
* Bow wave: docs/drogue.md §5.6 (forebody source: outward, ~V R^2/(4 r^2); drogue drag change of a
  few per cent, down; rotor upwash 0.1-0.3 v_i ~ 0.3-1 m/s ahead of the disc).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import curve_fit
from scipy.signal import welch

from plant_sim import tanker as tk
from plant_sim.equilibrium import solve_scenario, static_equilibrium
from plant_sim.scenario import load_scenario
from plant_sim.wind import no_helicopter, pack_wind, wind_at
from plant_sim.wind.dryden import frozen_field, gust_at, sigma_and_scale


def _switch(s, turb=None, wake=None, bow=None):
    w = s.wind
    return dataclasses.replace(
        s,
        wind=dataclasses.replace(
            w,
            turbulence=dataclasses.replace(
                w.turbulence, enabled=w.turbulence.enabled if turb is None else turb
            ),
            wake=dataclasses.replace(w.wake, enabled=w.wake.enabled if wake is None else wake),
            bow_wave=dataclasses.replace(
                w.bow_wave, enabled=w.bow_wave.enabled if bow is None else bow
            ),
        ),
    )


@pytest.mark.validation
def test_sigma_and_scale_table():
    # docs/drogue.md §5.1 interpolations at 3281 ft (rounded there to 0.01 m/s)
    for sev, ref in (("light", 2.22), ("moderate", 3.16), ("severe", 6.62)):
        sig, L = sigma_and_scale(1000.0, sev)
        np.testing.assert_allclose(sig, ref, atol=0.006)
        np.testing.assert_allclose(L, 533.4, atol=0.05)
    # low altitude: L_w = h, sigma_w = 0.1 W20 (15 kt light) at 100 ft, sigma_u > sigma_w
    sig, L = sigma_and_scale(100 * 0.3048, "light")
    assert abs(L[2] - 100 * 0.3048) < 1e-9
    assert abs(sig[2] - 0.1 * 15 * 0.514444) < 1e-9
    assert sig[0] > sig[2] and L[0] > L[2]


@pytest.fixture(scope="module")
def long_field():
    # 2000 scale lengths at dx = 2 m: the sample variance of sigma is ~ sqrt(L/X) ~ 2 %
    sig, L = sigma_and_scale(1000.0, "light")
    dx = 2.0
    n = int(2000 * L[0] / dx)
    return frozen_field(np.random.default_rng(20261213), sig, L, dx, n), sig, L, dx


@pytest.mark.validation
def test_dryden_sigma_per_axis(long_field):
    f, sig, _L, _dx = long_field
    # MIL-F-8785C sigma (docs/drogue.md §5.1). Over X = 2000 scale lengths the sample
    # variance of a first-order field has a relative spread sqrt(2 L / X) = 3.2 %, so its
    # std ~1.6 %: 5 % is three of those (measured 0.6-1.8 % on the three axes). The sample
    # mean spreads by sigma sqrt(2 L / X) = 3.2 % sigma: 10 % is three (measured 0.3-2.7 %).
    np.testing.assert_allclose(f.std(axis=0), sig, rtol=0.05)
    assert np.all(np.abs(f.mean(axis=0)) < 0.1 * sig)


def test_dryden_spectrum_break(long_field):
    # Welch PSD (one-sided, per cycle/m) against the MIL spectra: P_u(f) = 4 s^2 L/(1+(2 pi f
    # L)^2), P_v(f) = 2 s^2 L (1+3 k^2)/(1+k^2)^2 with k = 2 pi f L. Fitting (sigma, L) on
    # log-PSD puts the break at 1/L rad/m (V/L = 0.106 rad/s at 110 kt); 15 % on L: 16
    # Welch segments leave ~25 % scatter per bin, averaged over ~300 bins by the fit.
    f, sig, L, dx = long_field

    def pu(fr, s2, ll):
        return np.log(s2 * 4 * ll / (1 + (2 * np.pi * fr * ll) ** 2))

    def pv(fr, s2, ll):
        k = 2 * np.pi * fr * ll
        return np.log(s2 * 2 * ll * (1 + 3 * k**2) / (1 + k**2) ** 2)

    for col, model in ((0, pu), (1, pv), (2, pv)):
        fr, P = welch(f[:, col], fs=1.0 / dx, nperseg=2**15)
        k = (fr > 0) & (fr < 0.01)  # up to ~30 / L: the spectrum's shape, no aliasing yet
        (s2, ll), _ = curve_fit(model, fr[k], np.log(P[k]), p0=[4.0, 300.0])
        assert abs(ll / L[col] - 1.0) < 0.15
        assert abs(np.sqrt(s2) / sig[col] - 1.0) < 0.10


def test_frozen_field_is_carried_by_the_air():
    # Taylor's hypothesis: a point drifting with the mean wind sees a constant gust; the
    # gust at a point equals the grid interpolated at xi = (p - W t) . h_hat (1e-12: same
    # arithmetic). With a 5 kt crosswind the tanker crabs, h_hat is its heading.
    s = load_scenario("kc130j-110kt").with_overrides(crosswind_kt=5.0)
    s = _switch(s, wake=False, bow=False)
    wp, grid, sc = pack_wind(s, np.random.default_rng(7), duration_s=60.0)
    hs = no_helicopter()
    w_steady = tk.steady_wind_N(s)
    p0 = np.array([[120.0, 30.0, -990.0]])
    out0 = np.zeros((1, 3))
    wind_at(p0, 0.0, out0, hs, wp, grid, sc)
    for t in (1.0, 7.5, 33.0):
        out = np.zeros((1, 3))
        wind_at(p0 + w_steady * t, t, out, hs, wp, grid, sc)
        np.testing.assert_allclose(out, out0, atol=1e-12)
    g = np.zeros(3)
    ch, sh = wp[6], wp[7]
    gust_at(120.0 * ch + 30.0 * sh, grid, wp[4], wp[5], g)
    expect = w_steady + np.array([ch * g[0] - sh * g[1], sh * g[0] + ch * g[1], g[2]])
    np.testing.assert_allclose(out0[0], expect, atol=1e-12)


def test_wake_pushes_the_drogue_down_and_outboard():
    s = load_scenario("kc130j-110kt")
    off = solve_scenario(_switch(s, wake=False), n_modes=1)
    on = solve_scenario(_switch(s, wake=True), n_modes=1)
    # velocity the wake induces at the drogue: 2-6 m/s (docs/drogue.md §5.5: 3.4-5.0 m/s),
    # outboard (right pod: +y) and down
    s_w = _switch(s, turb=False, wake=True, bow=False)
    wp, grid, sc = pack_wind(s_w)
    p_tow, _v, _a = tk.tow_point(0.0, tk.tanker_params(s_w), tk.steady_wind_N(s_w))
    out = np.zeros((1, 3))
    wind_at((p_tow + off.eq.drogue_T_m)[None, :], 0.0, out, no_helicopter(), wp, grid, sc)
    assert 2.0 < np.linalg.norm(out) < 6.0
    assert out[0, 1] > 1.0 and out[0, 2] > 1.0
    # equilibrium shift: docs/drogue.md "1-2 m extra drop", "shifts by ~1-2 m": accept 0.5-3 m
    d = on.drogue_track_m - off.drogue_track_m
    assert 0.5 < d[2] < 3.0
    assert 0.3 < d[1] < 3.0


def test_bow_wave_pushes_the_drogue_off_the_probe():
    # UH-60 (16,000 lb, docs/uh60.md §2.1) trailing the drogue with its probe tip 1 m behind it,
    # level at the tanker's speed (docs/drogue.md §5.6 geometry; probe at [9.4, 0.8, -0.1] m).
    s = _switch(load_scenario("kc130j-110kt"), turb=False, wake=False, bow=True)
    base = solve_scenario(s, n_modes=1)
    tp = tk.tanker_params(s)
    wind = tk.steady_wind_N(s)
    p_tow, v_tow, _a = tk.tow_point(0.0, tp, wind)
    p_dr = p_tow + base.eq.drogue_T_m
    hs = no_helicopter()
    hs[0:3] = p_dr - np.array([9.4 + 1.0, 0.8, -0.1])
    hs[3:6] = v_tow
    hs[7] = 7257.0 * 9.80665
    hs[9] = 1.0
    wp, grid, sc = pack_wind(s)
    out = np.zeros((1, 3))
    wind_at(p_dr[None, :], 0.0, out, hs, wp, grid, sc)
    dv = out[0]
    # forebody source: forward (against the relative wind: less drag) and outward (+y, the
    # probe is right of the fuselage axis); 0.2-2 m/s (docs/drogue.md: 0.9-1.6 m/s 3-4 m ahead of
    # the nose; here 4.6 m); rotor upwash 0.1-1.5 m/s (docs/drogue.md: 0.3-1 m/s)
    assert 0.2 < dv[0] < 2.0
    assert dv[1] > 0.0
    assert -1.5 < dv[2] < -0.1
    # no bow wave when the helicopter is absent (valid flag 0)
    out2 = np.zeros((1, 3))
    wind_at(p_dr[None, :], 0.0, out2, no_helicopter(), wp, grid, sc)
    np.testing.assert_allclose(out2[0], wind, atol=1e-12)

    # the drogue's equilibrium in that field: drag down by 1-10 % (docs/drogue.md: 2 dV/V ~ 4-6 %
    # at contact), drogue moves up (upwash) and outward, by centimetres (< 0.3 m)
    rho, nu = s.air()

    def wf(pts):
        o = np.zeros_like(pts)
        wind_at(np.ascontiguousarray(pts + p_tow), 0.0, o, hs, wp, grid, sc)
        return o

    axis = np.array([np.cos(base.heading_rad), np.sin(base.heading_rad), 0.0])
    eq = static_equilibrium(s.hose.lengths(), s.hose_hp(axis), rho, nu, v_tow, wf)
    drop = 1.0 - eq.tension_n[-1] / base.eq.tension_n[-1]
    assert 0.01 < drop < 0.10
    d = eq.drogue_T_m - base.eq.drogue_T_m
    assert d[2] < 0.0 and d[1] > 0.0
    assert np.linalg.norm(d) < 0.3


def test_tanker_crabs_and_holds_its_track():
    # docs/design.md: in a crosswind the tanker holds its ground track and crabs, so its
    # air-relative velocity lies along its body axis: heading = track - asin(w_c / V),
    # ground speed V cos(crab). 1e-12: closed form, same arithmetic.
    s = load_scenario("kc130j-110kt").with_overrides(crosswind_kt=5.0)
    tp = tk.tanker_params(s)
    wind = tk.steady_wind_N(s)
    assert wind[1] > 0.0 and abs(wind[0]) < 1e-12  # north track: crosswind to the right = east
    v = s.tanker.tas_m_s
    crab = np.arcsin(wind[1] / v)
    p, vel, a = tk.tow_point(10.0, tp, wind)
    psi, vg = tk.heading_and_ground_speed(tp, wind)
    assert abs(psi - (0.0 - crab)) < 1e-12
    np.testing.assert_allclose(vel, [v * np.cos(crab), 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=0.0)
    air = vel - wind
    np.testing.assert_allclose(
        air / np.linalg.norm(air), [np.cos(psi), np.sin(psi), 0.0], atol=1e-12
    )
    # tow point = reference point + body offset rotated by the heading; altitude from the TOML
    bx, by, bz = s.tanker.tow_point_B_m
    ref = np.array([vg * 10.0, 0.0, -s.tanker.alt_m])
    off = np.array([np.cos(psi) * bx - np.sin(psi) * by, np.sin(psi) * bx + np.cos(psi) * by, bz])
    np.testing.assert_allclose(p, ref + off, atol=1e-9)
