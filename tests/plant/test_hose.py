"""Hose-drogue model: validation against published and reference figures, closed forms.

Sources:
* docs/drogue.md §9 A — the RflySim/RflySimAAR Ro–Kamman-type case (15 m hose, 10 links with a
  2 m first link, 120 m/s, 3000 m): drogue (-14.35, 0, +5.12) m from the hose exit
  (``TILC_*_longlat.m``), lowest modes 1.44 rad/s lateral and 1.64 rad/s vertical
  (Wei, Dai, Quan, Cai 2016 transfer functions, docs/drogue.md §3.11).
* docs/drogue.md §9 B — KC-130J + UH-60 estimates at 110 kt / 1000 m (static solver and
  lumped-mass linearisation of the reference author), three cases, and the crosswind
  sensitivity 0.40 m per m/s (§5.4).
* Closed forms: a hanging discrete chain (lumped-mass catenary) and energy conservation.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from plant_sim import hose as hm
from plant_sim.equilibrium import node_masses, solve_scenario, static_equilibrium
from plant_sim.scenario import KT, load_scenario


def _no_wake(s):
    return dataclasses.replace(
        s, wind=dataclasses.replace(s.wind, wake=dataclasses.replace(s.wind.wake, enabled=False))
    )


@pytest.fixture(scope="module")
def rfly():
    return solve_scenario(load_scenario("rflysim-15m"))


@pytest.fixture(scope="module")
def kc():
    return solve_scenario(_no_wake(load_scenario("kc130j-110kt")))


@pytest.mark.validation
def test_rflysim_equilibrium(rfly):
    # docs/drogue.md §9 A: (14.35 aft, 0, 5.12 down), RflySimAAR's stored state of its own
    # dynamic model. A static march with its drag conventions lands 0.25-0.3 m short of it
    # (docs/drogue.md §3.10: 14.1 / 5.0): that is the convention gap, not a model error.
    # Measured here: 14.09 aft (0.26 m short), 5.04 down (0.08 m short); the bands are the
    # convention gap plus 0.05 m.
    aft, right, down = rfly.drogue_track_m
    assert abs(aft - 14.35) < 0.35
    assert abs(down - 5.12) < 0.15
    assert abs(right) < 1e-6  # symmetric problem
    # docs/drogue.md §9 A: tension at the pod 1.6-1.9 kN, drogue drag 1.53 kN (~ last-link tension)
    assert 1600.0 < rfly.eq.tension_n[0] < 1900.0
    assert abs(rfly.eq.tension_n[-1] - 1530.0) < 0.05 * 1530.0


@pytest.mark.validation
def test_rflysim_modes(rfly):
    # docs/drogue.md §9 A / §3.11: 1.44 rad/s lateral, 1.64 rad/s vertical, zeta 0.08-0.10:
    # second-order transfer functions identified (Wei, Dai, Quan, Cai 2016) from the
    # response of the reference's own model, not its eigenvalues. Measured here 1.512 rad/s
    # (+5.0 %) and 1.600 rad/s (-2.4 %), zeta 0.083 and 0.093; the 8 % band is the lateral
    # gap plus 3 %, the damping band the identified range widened by 0.02 either side.
    m = rfly.modes
    lat = min(w for w, p in zip(m.omega_rad_s, m.plane, strict=True) if p == "lateral")
    ver = min(w for w, p in zip(m.omega_rad_s, m.plane, strict=True) if p == "vertical")
    assert abs(lat / 1.44 - 1.0) < 0.08
    assert abs(ver / 1.64 - 1.0) < 0.08
    assert np.all((m.damping[:2] > 0.06) & (m.damping[:2] < 0.12))


@pytest.mark.parametrize(
    "case, drogue_d, drogue_m, cd, rho_lin, ref_aft, ref_down, ref_t",
    [
        ("24in", 0.61, 29.5, 0.83, 4.1, 22.5, 13.1, 1120.0),
        ("1.0m", 1.0, 22.7, 0.80, 4.1, 23.8, 10.2, 1630.0),
        ("dry", 0.61, 29.5, 0.83, 2.5, 23.5, 11.1, 870.0),
    ],
)
def test_kc130j_reference_cases(case, drogue_d, drogue_m, cd, rho_lin, ref_aft, ref_down, ref_t):
    # docs/drogue.md §9 B table, with its inputs: L = 26 m, 20 links, C_n 1.2, C_f 0.01, no wake.
    # Tolerance 0.5 m / 5 %: the reference numbers are given to 0.1 m / 10 N, from a
    # different (lumped-mass) implementation of the same statics.
    s0 = _no_wake(load_scenario("kc130j-110kt"))
    s = dataclasses.replace(
        s0,
        hose=dataclasses.replace(
            s0.hose, length_m=26.0, cf=0.01, linear_density_kg_m=rho_lin, ei_n_m2=0.0
        ),
        drogue=dataclasses.replace(s0.drogue, diameter_m=drogue_d, mass_kg=drogue_m, cd=cd),
    )
    r = solve_scenario(s, n_modes=2)
    aft, right, down = r.drogue_track_m
    assert abs(aft - ref_aft) < 0.5
    assert abs(down - ref_down) < 0.5
    assert abs(r.eq.tension_n[0] / ref_t - 1.0) < 0.05
    if case == "24in":
        # §9 B: lowest modes 1.05 and 1.46 rad/s (24 in drogue); 10 %: a different method
        assert abs(r.modes.omega_rad_s[0] / 1.05 - 1.0) < 0.10
        assert abs(r.modes.omega_rad_s[1] / 1.46 - 1.0) < 0.10


def test_kc130j_baseline_inside_reference_ranges(kc):
    # docs/drogue.md §9 B envelope over its three cases, scaled to 24.4 m by 0.94 as §9 B says:
    # aft 21.2-22.4 m, down 9.6-12.3 m, pod tension 0.82-1.53 kN. The baseline uses
    # C_f = 0.005 (§4.3) where §9 B used 0.01: less tangential drag, so the hose trails
    # ~0.2 m less far aft; the ranges are widened by 0.5 m (positions) and 10 % (tension).
    aft, right, down = kc.drogue_track_m
    assert 21.2 - 0.5 < aft < 22.4 + 0.5
    assert 9.6 - 0.5 < down < 12.3 + 0.5
    assert 0.82e3 * 0.9 < kc.eq.tension_n[0] < 1.53e3 * 1.1
    assert kc.eq.tension_n.min() > 0.0
    # all modes of the linearised hose stable (no positive real part beyond FD noise)
    assert np.max(np.linalg.eigvals(kc.modes.A).real) < 1e-6


def test_crosswind_sensitivity(kc):
    # docs/drogue.md §5.4 / §9 B: 0.40 m per m/s sideways (sanity rule L v/V = 0.43 m per m/s).
    # 25 % band: the reference is a different implementation and an estimate.
    s = _no_wake(load_scenario("kc130j-110kt")).with_overrides(crosswind_kt=5.0)
    r = solve_scenario(s, n_modes=1)
    per = r.drogue_track_m[1] / (5.0 * KT)
    assert 0.30 < per < 0.50
    # the tanker crabs: the hose trails along the air-relative flow, so the drogue moves
    # downwind (to the right for a wind to the right) and hardly changes its aft distance
    assert abs(r.drogue_track_m[0] - kc.drogue_track_m[0]) < 0.1


def _chain_state(lengths, th):
    n = len(lengths)
    x = np.zeros(hm.n_state(n))
    x[:n] = th
    x[4 * n] = lengths[0]
    return x


def test_no_airflow_hangs_as_discrete_catenary():
    # Closed form: still air, tow point at rest, a horizontal force F on the drogue. Each
    # link carries the horizontal force F and the weight below it, W_i = g sum_{j>=i} m_j, so
    # it hangs at tan(angle from vertical) = F / W_i with tension sqrt(F^2 + W_i^2) (the
    # lumped-mass catenary; F = 0 gives a straight vertical line). Bending off (EI = 0).
    # Tolerance 1e-9 rad/s^2 and 1e-9 relative: only round-off separates the closed form
    # from the model's accelerations and tensions.
    s = load_scenario("kc130j-110kt")
    lengths = s.hose.lengths()
    hp = s.hose_hp()
    hp[hm.HP_EI] = 0.0
    m = node_masses(lengths, hp)
    g = hp[hm.HP_G]
    w_below = g * np.cumsum(m[1:][::-1])[::-1]
    for f_h in (0.0, 300.0):
        phi = np.arctan2(f_h, w_below)  # from the vertical, drogue pushed aft (-x)
        th = np.pi / 2 - phi  # elevation of e (pointing up/forward)
        x = _chain_state(lengths, th)
        xd = np.zeros_like(x)
        diag = np.zeros(hm.n_diag(len(lengths)))
        packed = hm.pack(lengths, hp)
        hm.hose_deriv(
            x,
            np.zeros(3),
            np.zeros(3),
            np.zeros(3),
            np.zeros((len(lengths), 3)),
            np.zeros(3),
            np.array([-f_h, 0.0, 0.0]),
            1.1,
            1.5e-5,
            xd,
            diag,
            *packed,
        )
        n = len(lengths)
        assert np.max(np.abs(xd[2 * n : 4 * n])) < 1e-9
        t_ref = np.hypot(f_h, w_below)
        np.testing.assert_allclose(diag[hm.DG_T : hm.DG_T + n], t_ref, rtol=1e-9)
    # the equilibrium solver finds the straight line in still air (F = 0): drogue at L below
    eq = static_equilibrium(lengths, hp, 1.1, 1.5e-5, np.zeros(3))
    np.testing.assert_allclose(eq.drogue_T_m, [0.0, 0.0, lengths.sum()], atol=1e-6)


def _energy(x, packed, g):
    lengths, hp = packed[0], packed[1]
    n = len(lengths)
    p = np.zeros((n + 1, 3))
    v = np.zeros((n + 1, 3))
    hm.hose_nodes(x, np.zeros(3), np.zeros(3), p, v, *packed)
    m = node_masses(lengths, hp)
    ke = 0.5 * np.sum(m[1:] * np.sum(v[1:] ** 2, axis=1))
    pe = -np.sum(m[1:] * g * p[1:, 2])
    e = p[:-1] - p[1:]
    e /= np.linalg.norm(e, axis=1)[:, None]
    beta = np.arccos(np.clip(np.sum(e[:-1] * e[1:], axis=1), -1, 1))
    kb = hp[hm.HP_EI] / (0.5 * (lengths[:-1] + lengths[1:]))
    return ke + pe + np.sum(0.5 * kb * beta**2)


def test_energy_conserved_in_vacuum():
    # No air (rho = 0), no damping, tow point fixed: gravity + bending springs are
    # conservative, so KE + PE must stay constant. RK4 at 1 ms over 3 s of a 3D swing:
    # the integration error is O(dt^4); 1e-6 of the energy scale (m g L) is far above it
    # and far below any modelling error (a wrong bending force shows up at 1e-2 or more).
    s = load_scenario("kc130j-110kt")
    lengths = np.full(6, 1.0)
    hp = s.hose_hp()
    hp[hm.HP_EI] = 50.0
    hp[hm.HP_CB] = 0.0
    packed = hm.pack(lengths, hp)
    n = 6
    x = _chain_state(lengths, np.radians([60, 50, 40, 70, 80, 30]))
    x[n : 2 * n] = np.radians([5, -5, 10, 0, -10, 5])
    x[2 * n : 3 * n] = 0.3
    g = hp[hm.HP_G]
    e0 = _energy(x, packed, g)
    zero3 = np.zeros(3)
    wm = np.zeros((n, 3))
    diag = np.zeros(hm.n_diag(n))

    def f(xx):
        out = np.zeros_like(xx)
        hm.hose_deriv(xx, zero3, zero3, zero3, wm, zero3, zero3, 0.0, 1.5e-5, out, diag, *packed)
        return out

    dt = 1e-3
    for _ in range(3000):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    scale = (hp[hm.HP_DR_MASS] + hp[hm.HP_RHO_LIN] * lengths.sum()) * g * lengths.sum()
    assert abs(_energy(x, packed, g) - e0) < 1e-6 * scale


def test_reel_takes_hose_in_when_its_force_exceeds_the_tension(kc):
    # docs/drogue.md §3.7: m_reel l1'' = T_1 - T_reel - k_d l1'. With T_0 twice the static pod
    # tension the reel must pull hose in (l1'' < 0) and report the law's acceleration.
    s = _no_wake(load_scenario("kc130j-110kt"))
    hp = s.hose_hp()
    lengths = s.hose.lengths()
    t1 = kc.eq.tension_n[0]
    hp[hm.HP_REEL_ON] = 1.0
    hp[hm.HP_REEL_T0] = 2.0 * t1
    x = kc.eq.xh.copy()
    n = len(lengths)
    xd = np.zeros_like(x)
    diag = np.zeros(hm.n_diag(n))
    rho, nu = s.air()
    v = np.array([s.tanker.tas_m_s, 0.0, 0.0])
    hm.hose_deriv(
        x,
        np.zeros(3),
        v,
        np.zeros(3),
        np.zeros((n, 3)),
        np.zeros(3),
        np.zeros(3),
        rho,
        nu,
        xd,
        diag,
        *hm.pack(lengths, hp),
    )
    assert xd[4 * n + 1] < 0.0
    # consistency with the law: l1'' = (T_1 - T_reel) / m_reel at l1' = 0 (1e-9 relative)
    assert abs(xd[4 * n + 1] - (diag[hm.DG_T] - 2.0 * t1) / hp[hm.HP_REEL_M]) < 1e-9 * t1
    # and locked when the reel force is below the tension: no pay-out beyond l_1,0
    hp[hm.HP_REEL_T0] = 0.5 * t1
    hm.hose_deriv(
        x,
        np.zeros(3),
        v,
        np.zeros(3),
        np.zeros((n, 3)),
        np.zeros(3),
        np.zeros(3),
        rho,
        nu,
        xd,
        diag,
        *hm.pack(lengths, hp),
    )
    assert xd[4 * n] == 0.0 and xd[4 * n + 1] == 0.0


def test_turbulent_run_stays_taut_and_bounded():
    # 30 s of light Dryden turbulence + wake at 200 Hz RK4 (the benchmark's set-up): the
    # drogue RMS must be of the order docs/drogue.md §9 B gives for light turbulence with the
    # tanker fixed (0.65 / 1.1 / 1.1 m, "upper-bound-style"): between 0.05 and 3 m per axis.
    from tools.bench_hose import fly, setup

    s = setup(duration_s=30.0, seed=3)
    n = 6000
    log = np.zeros((n, 3))
    x = s["x"]
    fly(s, x, 0.005, n, log)
    assert np.all(np.isfinite(log))
    rms = log.std(axis=0)
    assert np.all((rms > 0.05) & (rms < 3.0))


def _deriv(x, hp, lengths, tow_v, tow_a, wind, rho=1.1):
    n = len(lengths)
    xd = np.zeros_like(x)
    diag = np.zeros(hm.n_diag(n))
    wm = np.tile(wind, (n, 1))
    hm.hose_deriv(
        x, np.zeros(3), np.asarray(tow_v, float), np.asarray(tow_a, float), wm,
        np.asarray(wind, float), np.zeros(3), rho, 1.5e-5, xd, diag, *hm.pack(lengths, hp),
    )  # fmt: skip
    return xd, diag


def test_galilean_and_equivalence_invariance():
    # (1) only the air velocity relative to the hose matters: tow point at V in still air ==
    # tow point at rest in a wind -V. (2) in vacuum, a tow point accelerating upward at a is
    # gravity g + a (Einstein's elevator): this checks the tow-acceleration terms of the
    # tension solve (§3.2 row 1). Both identities hold to round-off (1e-9 relative).
    s = load_scenario("kc130j-110kt")
    lengths = s.hose.lengths()
    hp = s.hose_hp()
    hp[hm.HP_DR_AXMODE] = 0.0  # a fixed axis would not be Galilean-rotated; use the last link
    n = len(lengths)
    rng = np.random.default_rng(11)
    x = _chain_state(lengths, np.radians(30.0) + 0.1 * rng.standard_normal(n))
    x[n : 2 * n] = 0.05 * rng.standard_normal(n)
    x[2 * n : 4 * n] = 0.2 * rng.standard_normal(2 * n)
    v = np.array([56.6, 3.0, -1.0])
    a, _ = _deriv(x, hp, lengths, v, np.zeros(3), np.zeros(3))
    b, _ = _deriv(x, hp, lengths, np.zeros(3), np.zeros(3), -v)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    up = 2.5
    c, dc = _deriv(x, hp, lengths, np.zeros(3), np.array([0.0, 0.0, -up]), np.zeros(3), rho=0.0)
    hp2 = hp.copy()
    hp2[hm.HP_G] += up
    d, dd = _deriv(x, hp2, lengths, np.zeros(3), np.zeros(3), np.zeros(3), rho=0.0)
    np.testing.assert_allclose(c[: 4 * n], d[: 4 * n], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(dc[hm.DG_T :], dd[hm.DG_T :], rtol=1e-9)


def test_deriv_after_nodes_matches_deriv():
    # hose_deriv_after_nodes reuses hose_nodes' kinematics: bit-identical results expected
    s = load_scenario("kc130j-110kt")
    lengths = s.hose.lengths()
    n = len(lengths)
    packed = hm.pack(lengths, s.hose_hp())
    rng = np.random.default_rng(5)
    x = _chain_state(lengths, np.radians(30.0) + 0.1 * rng.standard_normal(n))
    x[2 * n : 4 * n] = 0.1 * rng.standard_normal(2 * n)
    tp, tv, ta = np.array([1.0, 2.0, -990.0]), np.array([56.6, 0.0, 0.0]), np.zeros(3)
    wm = rng.standard_normal((n, 3))
    wd = rng.standard_normal(3)
    fc = np.array([10.0, -5.0, 3.0])
    out1, out2 = np.zeros_like(x), np.zeros_like(x)
    d1, d2 = np.zeros(hm.n_diag(n)), np.zeros(hm.n_diag(n))
    hm.hose_deriv(x, tp, tv, ta, wm, wd, fc, 1.1, 1.5e-5, out1, d1, *packed)
    p, v = np.zeros((n + 1, 3)), np.zeros((n + 1, 3))
    hm.hose_nodes(x, tp, tv, p, v, *packed)
    hm.hose_deriv_after_nodes(x, tp, tv, ta, wm, wd, fc, 1.1, 1.5e-5, out2, d2, *packed)
    assert np.array_equal(out1, out2) and np.array_equal(d1, d2)
