"""Physical checks of the UH-60A main-rotor kernel (blade element, rigid flap, Pitt-Peters).

Sources of the expected values: docs/uh60.md §4.4 (flap frequency about 1.035/rev, Lock
number about 8.1-8.2, hover inflow against momentum theory), section 2.3 (the [JGH] blade
data and the derived nu_beta, polar inertia), section 3.2 (Glauert's
lambda1c/lambda0 = (15 pi/32) tan(chi/2), Pitt & Peters 1981, Peters & HaQuang 1988), and the
closed forms of rigid-blade flapping (Johnson, Helicopter Theory, ch. 5 and 9): vacuum
flap frequencies nu Omega and Omega (nu -+ 1) in multiblade coordinates, hub moment
(NB/2) e Omega^2 S_beta beta_1 of an articulated rotor with hinge offset.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kernel_reference import _section_cl_cd
from scipy.optimize import fsolve

from link.params import ParamError
from plant_sim.atmosphere import isa
from plant_sim.uh60.main_rotor import (
    N_OUT,
    O_A1F,
    O_BDD,
    O_CHI,
    O_CT,
    O_F,
    O_LDOT,
    O_M,
    O_Q,
    O_T,
    main_rotor_kernel,
    rotor_loads,
    section_coeffs,
    yawed_alpha_transform,
)
from plant_sim.uh60.rotor_data import (
    G_ACL1,
    G_ACL2,
    G_ACL3,
    G_ACL4,
    G_AF0,
    G_AFD,
    G_AMAX,
    G_AS0,
    G_ASD,
    G_DCD,
    G_MS0,
    G_MSD,
    load_rotor,
)

G0 = 9.80665
W_16K_N = 16000.0 * 0.45359237 * G0  # design gross weight, docs/uh60.md §2.1 [JGH]
KT = 0.514444


@pytest.fixture(scope="module")
def rotor():
    return load_rotor()


def _hover_trim(rotor, rho, a_sound=340.294, thrust=W_16K_N):
    """theta0, beta0, lambda0 with beta0_ddot = 0, lambda0_dot = 0, T_aero = thrust."""
    om = rotor.omega_nominal_rad_s

    def res(x):
        o = rotor_loads(
            rotor,
            [x[1], 0, 0, 0],
            np.zeros(4),
            [x[2], 0, 0],
            0.0,
            om,
            np.zeros(3),
            (x[0], 0.0, 0.0),
            rho=rho,
            a_sound=a_sound,
        )
        return [o[O_BDD] / om**2, o[O_LDOT] / om, (o[O_T] - thrust) / thrust]

    x, _, ier, msg = fsolve(res, [0.3, 0.05, 0.05], full_output=True, xtol=1e-12)
    assert ier == 1, msg
    return x


def _settle(rotor, v_S, theta, *, w_S=(0.0, 0.0, 0.0), rho=1.225, t_end=2.5, dt=0.0025):
    """Fly the flap and inflow states (RK4, hub conditions held) to their periodic steady
    state; return the mean over the last revolution of [beta(4), beta_dot(4), lam(3), out]."""
    om = rotor.omega_nominal_rad_s
    y = np.zeros(11)
    y[0] = 0.06
    y[8] = 0.04
    out = np.zeros(N_OUT)
    v = np.asarray(v_S, float)
    w = np.asarray(w_S, float)
    z3 = np.zeros(3)
    acc = np.array([0.0, 0.0, -G0])
    dy = np.zeros(11)

    def f(yy, psi):
        main_rotor_kernel(
            yy[0:4],
            yy[4:8],
            yy[8:11],
            psi,
            om,
            0.0,
            v,
            w,
            z3,
            acc,
            theta[0],
            theta[1],
            theta[2],
            rho,
            340.294,
            out,
            *rotor.packed,
        )
        dy[0:4] = yy[4:8]
        dy[4:8] = out[O_BDD : O_BDD + 4]
        dy[8:11] = out[O_LDOT : O_LDOT + 3]
        return dy.copy()

    n = int(round(t_end / dt))
    n_rev = int(round(2.0 * math.pi / om / dt))
    psi = 0.0
    acc_mean = np.zeros(11 + N_OUT)
    for i in range(n):
        k1 = f(y, psi)
        k2 = f(y + 0.5 * dt * k1, psi + 0.5 * dt * om)
        k3 = f(y + 0.5 * dt * k2, psi + 0.5 * dt * om)
        k4 = f(y + dt * k3, psi + dt * om)
        y = y + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        psi += dt * om
        if i >= n - n_rev:
            f(y, psi)
            acc_mean[:11] += y
            acc_mean[11:] += out
    return acc_mean / n_rev


# --- parameters -------------------------------------------------------------------------


def test_derived_parameters(rotor):
    # nu_beta = sqrt(1 + e S_beta / I_beta) = 1.0352 from the [JGH] blade (docs/uh60.md §2.3);
    # 0.002 is the rounding of the quoted 1.035.
    assert rotor.flap_frequency_per_rev == pytest.approx(1.035, abs=0.002)
    # rho0 a c R^4 / I_beta = 8.07 with a = 5.73 (docs/uh60.md §2.3); TM-85890 quotes 8.19 with its
    # own inertia, so the band is 8.0-8.25 (docs/uh60.md §4.4: "about 8.1-8.2").
    assert 8.0 <= rotor.lock_number <= 8.25
    # sigma = 4c/(pi R) = 0.0821 (TM-85890), to the quoted digits
    assert rotor.solidity == pytest.approx(0.0821, abs=5e-5)
    # NB (I_beta + 2 e S_beta + e^2 m_b) = 9,446 kg m^2 (docs/uh60.md §2.8, [EST] from [JGH]);
    # 0.1 % covers the unit-conversion digits of the quoted value
    assert rotor.polar_inertia_blades == pytest.approx(9446.0, rel=1e-3)
    assert rotor.radius_m == pytest.approx(8.178, abs=1e-3)


def test_lumped_blade_mass_reproduces_the_moments(rotor):
    from plant_sim.uh60.rotor_data import G_M1, G_M2, G_RHO1, G_RHO2

    g = rotor.geom
    m = np.array([g[G_M1], g[G_M2]])
    r = np.array([g[G_RHO1], g[G_RHO2]])
    # exact by construction: only floating-point rounding is allowed
    assert m.sum() == pytest.approx(rotor.blade_mass_kg, rel=1e-12)
    assert (m * r).sum() == pytest.approx(rotor.s_beta_kg_m, rel=1e-12)
    assert (m * r * r).sum() == pytest.approx(rotor.blade_flap_inertia, rel=1e-12)


def test_segments_have_equal_annulus_area(rotor):
    seg_r, seg_dr = rotor.packed[1], rotor.packed[2]
    p = rotor.params
    assert seg_r.size >= 10
    r_root = (p.hinge_offset_ft + p.spar_ft) / p.radius_ft  # 0.13 R (docs/uh60.md §2.3)
    edges = np.concatenate([[r_root], r_root + np.cumsum(seg_dr)])
    areas = np.diff(edges**2)
    # equal areas, a span ending at the tip, mid points inside their segments: rounding only
    assert np.allclose(areas, areas[0], rtol=1e-9)
    assert edges[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all((seg_r > edges[:-1]) & (seg_r < edges[1:]))


def test_unknown_key_is_a_param_error(tmp_path: Path):
    bad = tmp_path / "rotor.toml"
    bad.write_text("[main_rotor]\nradius_ft = 26.83\nblade_colour = 'red'\n")
    with pytest.raises(ParamError) as ei:
        load_rotor(bad)
    assert ei.value.field == "main_rotor.blade_colour"
    neg = tmp_path / "neg.toml"
    neg.write_text("[main_rotor]\nblade_weight_lb = -3.0\n")
    with pytest.raises(ParamError) as ei:
        load_rotor(neg)
    assert ei.value.field == "main_rotor.blade_weight_lb"


# --- aerofoil ---------------------------------------------------------------------------


def test_yawed_flow_transform_is_identity_unyawed_and_continuous():
    a1, a2, a3, a4 = 11.0, 172.0, -5.0, -172.0
    alphas = np.linspace(-179.0, 179.0, 359)
    # cos(yaw) = 1: no correction anywhere (to rounding)
    for a in alphas:
        assert yawed_alpha_transform(a, 1.0, a1, a2, a3, a4) == pytest.approx(a, abs=1e-9)
    # for moderate yaw the map is continuous at its breaks and keeps +-90 fixed
    for cg in (0.5, 0.8, 0.95):
        for b in (a1 / cg, a3 / cg):
            lo = yawed_alpha_transform(b - 1e-7, cg, a1, a2, a3, a4)
            hi = yawed_alpha_transform(b + 1e-7, cg, a1, a2, a3, a4)
            assert lo == pytest.approx(hi, abs=1e-5)
        assert yawed_alpha_transform(89.999999, cg, a1, a2, a3, a4) == pytest.approx(90.0, abs=1e-4)


def test_section_coefficients_follow_the_tables(rotor):
    geom, *_rest = rotor.packed
    cl_s, cd_s, cl_f, cd_f = rotor.packed[5:9]
    # a table node (alpha 4 deg = column 18, Mach 0.3 = row 3): exact, plus delta CD on CD
    cl, cd = section_coeffs(4.0, 1.0, 0.3, geom, cl_s, cd_s, cl_f, cd_f)
    assert cl == pytest.approx(cl_s[3, 18], abs=1e-12)
    assert cd == pytest.approx(cd_s[3, 18] + 0.002, abs=1e-12)
    # beyond 32 deg the +-180 deg table (alpha 40 deg = entry 110)
    cl, cd = section_coeffs(40.0, 1.0, 0.3, geom, cl_s, cd_s, cl_f, cd_f)
    assert cl == pytest.approx(cl_f[110], abs=1e-12)


# --- flap dynamics ----------------------------------------------------------------------


def _mbc_jacobian_vacuum(rotor, psi1=0.37):
    """8x8 Jacobian of [beta, beta_dot] -> rates, no air (rho = 0), free fall (acc = 0)."""
    om = rotor.omega_nominal_rad_s
    h = 1e-6

    def f(x):
        o = rotor_loads(
            rotor,
            x[:4],
            x[4:],
            np.zeros(3),
            psi1,
            om,
            np.zeros(3),
            (0.0, 0.0, 0.0),
            rho=0.0,
            acc_S=np.zeros(3),
        )
        return np.concatenate([x[4:], o[O_BDD : O_BDD + 4]])

    J = np.zeros((8, 8))
    for k in range(8):
        dx = np.zeros(8)
        dx[k] = h
        J[:, k] = (f(dx) - f(-dx)) / (2 * h)
    return J


def test_flap_frequency_measured_from_the_kernel(rotor):
    om = rotor.omega_nominal_rad_s
    nu = rotor.flap_frequency_per_rev
    # small coning perturbation in vacuum: beta_ddot0 = -nu^2 Omega^2 beta0 (1 + O(beta^2));
    # with beta0 = 1e-4 the sin/cos non-linearity is below 1e-8
    o = rotor_loads(
        rotor,
        [1e-4, 0, 0, 0],
        np.zeros(4),
        np.zeros(3),
        0.2,
        om,
        np.zeros(3),
        (0.0, 0.0, 0.0),
        rho=0.0,
        acc_S=np.zeros(3),
    )
    nu_meas = math.sqrt(-o[O_BDD] / 1e-4) / om
    assert nu_meas == pytest.approx(1.035, abs=0.002)  # docs/uh60.md §4.4, quoted to 3 digits
    assert nu_meas == pytest.approx(nu, rel=1e-6)  # the kernel agrees with the closed form
    # the MBC system in vacuum is time invariant; its frequencies are nu Omega (collective,
    # differential) and Omega (nu -+ 1) (cyclic, regressing and progressing in the fixed
    # frame). Central differences with h = 1e-6 rad give ~1e-9 relative error.
    w = np.sort(np.abs(np.linalg.eigvals(_mbc_jacobian_vacuum(rotor)).imag)) / om
    expected = np.sort(np.array([nu, nu, nu, nu, nu - 1, nu - 1, nu + 1, nu + 1]))
    assert np.allclose(w, expected, atol=1e-6)


def test_spin_up_reaction_is_the_blade_polar_inertia(rotor):
    # vacuum, beta = 0: dH/dt of the blades about the shaft is J Omega_dot (J = NB (I_beta +
    # 2 e S_beta + e^2 m_b)); the reaction on the airframe is +J Omega_dot about +z_S for a
    # rotor turning about -z_S. Exact for the two-point blade: rounding only.
    om_dot = 3.0
    o = rotor_loads(
        rotor,
        np.zeros(4),
        np.zeros(4),
        np.zeros(3),
        0.1,
        27.0,
        np.zeros(3),
        (0.0, 0.0, 0.0),
        omega_dot=om_dot,
        rho=0.0,
        acc_S=np.zeros(3),
    )
    assert o[O_M + 2] == pytest.approx(rotor.polar_inertia_blades * om_dot, rel=1e-9)
    assert np.allclose(o[O_F : O_F + 3], 0.0, atol=1e-6)  # the four blades balance
    assert o[O_Q] == 0.0  # no air, no aerodynamic torque


def test_gyroscopic_moment_of_the_precessing_disc(rotor):
    # vacuum, free fall, steady nose-up pitch rate q: with the flap at its steady state the
    # disc precesses with the shaft and the airframe feels dH/dt reacted, +J Omega q about
    # +x_S (right roll) for a rotor whose angular momentum points up (-z_S). The disc tilt
    # (~0.6 deg at q = 0.01 rad/s) makes the error O(beta^2) ~ 1e-4: 0.1 %.
    om, q = rotor.omega_nominal_rad_s, 0.01
    kw = dict(rho=0.0, acc_S=np.zeros(3), w_S=np.array([0.0, q, 0.0]))

    def res(b):
        o = rotor_loads(
            rotor, b, np.zeros(4), np.zeros(3), 0.3, om, np.zeros(3), (0.0, 0.0, 0.0), **kw
        )
        return o[O_BDD : O_BDD + 4]

    b = fsolve(res, np.zeros(4), xtol=1e-14)
    o = rotor_loads(rotor, b, np.zeros(4), np.zeros(3), 0.3, om, np.zeros(3), (0.0, 0.0, 0.0), **kw)
    assert o[O_M + 0] == pytest.approx(rotor.polar_inertia_blades * om * q, rel=1e-3)
    # the disc tilts right relative to the shaft (beta1s < 0) to carry it through the hinge
    # offset: M_x = -(NB/2) e Omega^2 S_beta beta1s, to the same O(beta^2)
    m_ref = -0.5 * 4 * rotor.hinge_offset_m * om**2 * rotor.s_beta_kg_m * b[2]
    assert o[O_M + 0] == pytest.approx(m_ref, rel=0.1)  # 10 %: first-order in e/R as well


def test_vertical_acceleration_sees_the_hinged_blade_mass(rotor):
    # vacuum, beta = 0: a hinged blade under vertical acceleration pivots, so the hub feels
    # the reduced mass m_b - S_beta^2 / I_beta per blade (the implicit mass-matrix term the
    # linearizer needs). Central difference of a linear function: rounding only.
    def fz(az):
        o = rotor_loads(
            rotor,
            np.zeros(4),
            np.zeros(4),
            np.zeros(3),
            0.3,
            27.0,
            np.zeros(3),
            (0.0, 0.0, 0.0),
            rho=0.0,
            acc_S=np.array([0.0, 0.0, az]),
        )
        return o[O_F + 2]

    h = 0.01
    slope = (fz(h) - fz(-h)) / (2 * h)
    m_eff = 4 * (rotor.blade_mass_kg - rotor.s_beta_kg_m**2 / rotor.blade_flap_inertia)
    assert slope == pytest.approx(-m_eff, rel=1e-9)


@pytest.mark.parametrize(
    "v_S",
    [(120.0, 0.0, 0.0), (0.0, 0.0, 30.0), (0.0, 0.0, -30.0), (-20.0, 15.0, 3.0)],
    ids=["fast-reverse-flow", "climb", "descent-windmill", "rearward-sideward"],
)
def test_finite_outputs_far_from_trim(rotor, v_S):
    # reverse flow, the +-180 deg table, windmill-brake inflow, large collective: no NaN
    for th0 in (0.0, 0.7):
        o = rotor_loads(
            rotor,
            [0.1, 0.05, -0.05, 0.01],
            [0.5, 0.2, -0.3, 0.1],
            [0.02, 0.01, -0.01],
            0.77,
            27.0,
            np.array(v_S),
            (th0, 0.1, -0.1),
        )
        assert np.all(np.isfinite(o))
    o = rotor_loads(
        rotor, [0.1, 0, 0, 0], np.zeros(4), np.zeros(3), 0.0, 0.0, np.zeros(3), (0.3, 0.0, 0.0)
    )
    assert np.all(np.isfinite(o))  # rotor stopped, no inflow


# --- hover ------------------------------------------------------------------------------


def test_hover_inflow_against_momentum_theory(rotor):
    for alt_m, lam_ref in ((0.0, None), (1000.0, 0.056)):
        rho, _, _, a, _ = isa(alt_m)
        th0, b0, l0 = _hover_trim(rotor, rho, a)
        o = rotor_loads(
            rotor,
            [b0, 0, 0, 0],
            np.zeros(4),
            [l0, 0, 0],
            0.0,
            27.0,
            np.zeros(3),
            (th0, 0.0, 0.0),
            rho=rho,
            a_sound=a,
        )
        ct = o[O_CT]
        # momentum theory, lambda0 = sqrt(CT/2) (docs/uh60.md §4.4): Pitt-Peters' steady state
        # in hover is exactly the momentum result, so only the trim solve's tolerance
        # separates them (measured 2e-16 at sea level, 0 at 1000 m); 1e-6 leaves the solver
        # its convergence tolerance.
        assert l0 == pytest.approx(math.sqrt(ct / 2.0), rel=1e-6)
        if lam_ref is not None:
            # docs/uh60.md §4.4: hover lambda0 about 0.056 at 1000 m, 16 klb, quoted to two
            # digits (+-0.0005, +-0.9 %); measured 0.05590 (-0.17 %)
            assert l0 == pytest.approx(lam_ref, rel=0.01)
        # collective near 17-19 deg at the root (docs/uh60.md §4.1, the [JGH] chain gives 19.0
        # deg at hover with fuselage download and 16.4 klb, which this isolated rotor lacks);
        # 15.5-20 deg allows for that
        assert 15.5 <= math.degrees(th0) <= 20.0
        # coning of a few degrees: Lock-number estimate gamma/8 (theta_75 - 4/3 lambda)
        # - weight term, about 3 deg
        assert 2.0 <= math.degrees(b0) <= 4.5


def test_elastic_twist_option_raises_the_hover_collective(rotor, tmp_path: Path):
    # GenHel's elastic twist (docs/uh60.md §2.3 [JGH]): tip twist K F_b with K = -3e-4 deg/lb in
    # hover and F_b = W/4 = 4000 lb, i.e. -1.2 deg at the tip; thrust-weighted over the mode
    # shape (0.28 + 0.72 sin, ~0.9 outboard) the collective rises by about 1.1 deg. The band
    # 0.8-1.4 deg allows for the mode weighting (r^2 versus the actual lift distribution).
    # (on by default since the validation changes (docs/validation.md): the rotor without it is the
    # modified copy)
    text = (resources.files("plant_sim") / "data" / "uh60_rotor.toml").read_text()
    toml = tmp_path / "rotor_no_dt.toml"
    toml.write_text(text.replace("dynamic_twist = true", "dynamic_twist = false"))
    rotor_off = load_rotor(toml)
    assert rotor.params.dynamic_twist and not rotor_off.params.dynamic_twist
    th_off = _hover_trim(rotor_off, 1.225)[0]
    th_on = _hover_trim(rotor, 1.225)[0]
    assert 0.8 <= math.degrees(th_on - th_off) <= 1.4


def test_twist_reference_option_reads_the_table_from_the_hinge(rotor, tmp_path: Path):
    # J-GenHel (GenHel.jl, twist = itp(RSEG)) and the Penn State GenHel port read the twist
    # table at the hinge-relative radius (r - e)/R; the default reads it from the shaft.
    text = (resources.files("plant_sim") / "data" / "uh60_rotor.toml").read_text()
    toml = tmp_path / "rotor_hinge.toml"
    toml.write_text(text.replace("twist_from_hinge = false", "twist_from_hinge = true"))
    rotor_h = load_rotor(toml)
    seg_r = rotor.packed[1]
    e_r = rotor.hinge_offset_m / rotor.radius_m
    tw = json.loads((resources.files("plant_sim") / "data" / "genhel_tables.json").read_text())
    tw = tw["blade_twist"]
    expect = np.radians(np.interp(seg_r - e_r, tw["r_over_R"], tw["twist_deg"]))
    assert np.allclose(rotor_h.packed[3], expect, rtol=0.0, atol=1e-12)
    # between 0.5 and 0.9 R the table falls about 17-18 deg per R, so the shift by e/R =
    # 0.047 gives 0.55-0.9 deg more pitch (kinks of the table make it uneven; since the root
    # cut-out moved to 0.189 R (docs/validation.md) a segment sits on the kink at 0.85 R: 0.5498
    # deg, hence the lower bound 0.5); at the tip
    # segment the table turns (wash-in from 0.95 to 1.0 R) and the shift takes pitch away
    d_tw = np.degrees(rotor_h.packed[3] - rotor.packed[3])
    mid = (seg_r > 0.5) & (seg_r < 0.9)
    assert np.all((d_tw[mid] > 0.5) & (d_tw[mid] < 0.9))
    assert d_tw[-1] < 0.0
    # so the isolated hover rotor needs less collective: about 0.55 deg at the root (the
    # full-plant trim: 16.94 -> 16.38 deg); 0.4-0.75 deg allows for the thrust weighting
    d_th = math.degrees(_hover_trim(rotor, 1.225)[0] - _hover_trim(rotor_h, 1.225)[0])
    assert 0.4 <= d_th <= 0.75


def test_airfoil_tables_are_mach_by_alpha_as_an_independent_copy(rotor):
    # The small-alpha tables are indexed [Mach row, alpha column]. An independent copy of
    # the same GenHel tables (the Penn State GenHel port's CLR0BTAB/CDR0BTAB, 11 x 33 in
    # Mach x alpha) gives at alpha = 0 deg, Mach 0..1, and at alpha = -32 deg:
    cl0 = [0.0293, 0.0293, 0.0293, 0.0293, 0.0477, 0.048, 0.0722, 0.07, 0.07, -0.15, -0.05]
    cd0 = [0.0075, 0.0075, 0.0075, 0.0075, 0.008, 0.0075, 0.008, 0.008, 0.017, 0.05, 0.09]
    cl_m32 = [-0.9675] * 4 + [-0.946, -0.962, -0.954, -0.956, -0.9687, -0.978, -0.982]
    cl_s, cd_s = rotor.packed[5], rotor.packed[6]
    # the copies agree to their printed digits
    assert np.allclose(cl_s[:, 16], cl0, atol=1e-9)
    assert np.allclose(cd_s[:, 16], cd0, atol=1e-9)
    assert np.allclose(cl_s[:, 0], cl_m32, atol=1e-9)
    # and the lift slope at low Mach is per degree, about 6.15 /rad (docs/uh60.md §2.3)
    slope = (cl_s[0, 17] - cl_s[0, 16]) / math.radians(2.0)
    assert slope == pytest.approx(6.15, rel=0.01)


def test_hover_signs_and_magnitudes(rotor):
    th0, b0, l0 = _hover_trim(rotor, 1.225)
    o = rotor_loads(
        rotor, [b0, 0, 0, 0], np.zeros(4), [l0, 0, 0], 0.0, 27.0, np.zeros(3), (th0, 0.0, 0.0)
    )
    # force on the airframe: up (-z) by the thrust less the blade weight, no in-plane force
    t = o[O_T]
    assert o[O_F + 2] == pytest.approx(-t + 4 * rotor.blade_mass_kg * G0, rel=1e-6)
    assert np.allclose(o[O_F : O_F + 2], 0.0, atol=1e-6 * t)
    # torque: aerodynamic torque > 0, and its reaction yaws the nose right (+z_S) for a
    # rotor turning counter-clockwise seen from above (docs/uh60.md §3.5)
    assert o[O_Q] > 0.0
    assert o[O_M + 2] == pytest.approx(o[O_Q], rel=1e-9)
    # power about 1.1 MW: FM = T^1.5 / sqrt(2 rho A) / P in 0.6-0.8 (typical of a hovering
    # rotor; docs/uh60.md gives 1.1-1.6 kshp for the aircraft)
    fm = t**1.5 / math.sqrt(2 * 1.225 * rotor.disc_area_m2) / (o[O_Q] * 27.0)
    assert 0.6 <= fm <= 0.8


def test_thrust_increases_with_collective(rotor):
    th0, b0, l0 = _hover_trim(rotor, 1.225)
    thrusts = []
    for dth in (-2.0, -1.0, 0.0, 1.0, 2.0):
        o = rotor_loads(
            rotor,
            [b0, 0, 0, 0],
            np.zeros(4),
            [l0, 0, 0],
            0.0,
            27.0,
            np.zeros(3),
            (th0 + math.radians(dth), 0.0, 0.0),
        )
        thrusts.append(o[O_T])
    assert np.all(np.diff(thrusts) > 0.0)
    # blade-element slope at fixed inflow: dT/dtheta ~ (sigma a / 6) rho A (Omega R)^2,
    # about 1.1e4 N/deg with a = 5.7-6.5; a factor 0.7-1.4 allows the table's lift slope
    dtdth = (thrusts[-1] - thrusts[0]) / 4.0
    sigma_a6 = rotor.solidity * 6.1 / 6.0
    ref = sigma_a6 * 1.225 * rotor.disc_area_m2 * (27.0 * rotor.radius_m) ** 2 * math.radians(1)
    assert 0.7 * ref <= dtdth <= 1.4 * ref


def test_cyclic_tilts_the_disc_and_the_hub_moment(rotor):
    th0, b0, l0 = _hover_trim(rotor, 1.225)
    nb, e, om, sb = 4, rotor.hinge_offset_m, 27.0, rotor.s_beta_kg_m
    # forward cyclic (theta1s < 0): disc forward (beta1c > 0), force forward, nose down
    m = _settle(rotor, np.zeros(3), (th0, 0.0, math.radians(-2.0)), t_end=1.5)
    beta, out = m[0:4], m[11:]
    assert beta[1] > math.radians(1.5)
    assert out[O_F + 0] > 0.0
    assert out[O_M + 1] < 0.0
    # hub moment of the hinge offset: (NB/2) e Omega^2 S_beta beta_1 (Johnson 9.3); the
    # aerodynamic moment of the offset lift and the weight change it by ~1 %, so 5 %
    m_ref = 0.5 * nb * e * om**2 * sb * beta[1]
    assert -out[O_M + 1] == pytest.approx(m_ref, rel=0.05)
    # a1f (GenHel's longitudinal tilt, aft positive) is -beta1c
    assert out[O_A1F] == pytest.approx(-beta[1], abs=1e-12)
    # right cyclic (theta1c < 0 before the phase): disc right (beta1s < 0), roll right
    m = _settle(rotor, np.zeros(3), (th0, math.radians(-2.0), 0.0), t_end=1.5)
    assert m[2] < -math.radians(1.5)
    assert m[11 + O_M + 0] > 0.0


def test_pitch_rate_disc_lags_and_damps(rotor):
    th0, _, _ = _hover_trim(rotor, 1.225)
    m = _settle(rotor, np.zeros(3), (th0, 0.0, 0.0), w_S=(0.0, 0.1, 0.0), t_end=1.5)
    # nose-up pitch rate: the disc lags (tilts forward relative to the shaft) and the hub
    # moment opposes the rate (pitch damping)
    assert m[1] > 0.0
    assert m[11 + O_M + 1] < 0.0


# --- forward flight ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def forward_flight(rotor):
    th0, _, _ = _hover_trim(rotor, 1.225)
    res = {}
    tilt = math.radians(-5.0)  # disc tilted 5 deg forward: air comes down through it
    for kt in (0.0, 40.0, 80.0, 110.0):
        v = kt * KT
        res[kt] = _settle(rotor, [v * math.cos(tilt), 0.0, v * math.sin(tilt)], (th0, 0.0, 0.0))
    return res


def test_flap_back_with_forward_speed(forward_flight):
    # fixed controls: the advancing-side lift excess, lagged ~90 deg, tilts the disc aft,
    # more so with speed: beta1c < 0 (blade high over the nose) and decreasing
    b1c = [forward_flight[kt][1] for kt in (0.0, 40.0, 80.0, 110.0)]
    assert abs(b1c[0]) < 1e-6
    assert np.all(np.diff(b1c) < 0.0)
    assert b1c[-1] < math.radians(-2.0)
    # coning of a CCW rotor in forward flight tilts the disc right: beta1s < 0
    assert forward_flight[110.0][2] < 0.0


def test_glauert_limit_of_the_inflow(forward_flight):
    for kt in (80.0, 110.0):
        m = forward_flight[kt]
        l0, l1c = m[8], m[10]
        chi = m[11 + O_CHI]
        ratio = l1c / l0
        glauert = 15.0 * math.pi / 32.0 * math.tan(0.5 * chi)
        # exact at zero aerodynamic pitching moment; the hub pitching moment of the flapped
        # disc (CM/CT ~ 1e-2) shifts the ratio by a few per cent: 10 %
        assert ratio == pytest.approx(glauert, rel=0.10)
        assert l1c > 0.0  # more downwash over the tail (psi = 0 aft)
        assert math.radians(70.0) < chi < math.radians(90.0)  # wake skew in cruise


# --- frame invariance -------------------------------------------------------------------


def _rot_vec(v, d):
    """Turn the in-plane part of an S-axes vector by d in the direction of rotation."""
    c, s = math.cos(d), math.sin(d)
    return np.array([v[0] * c + v[1] * s, -v[0] * s + v[1] * c, v[2]])


def _rot_harm(cos_part, sin_part, d):
    """Harmonics a cos(psi) + b sin(psi) of a pattern turned by d (psi -> psi + d)."""
    c, s = math.cos(d), math.sin(d)
    return cos_part * c - sin_part * s, sin_part * c + cos_part * s


@settings(max_examples=25, deadline=None)
@given(
    d=st.floats(-math.pi, math.pi),
    psi1=st.floats(0.0, 2.0 * math.pi),
    vx=st.floats(-60.0, 80.0),
    vy=st.floats(-30.0, 30.0),
)
def test_turning_the_whole_case_about_the_shaft_turns_the_answer(rotor, d, psi1, vx, vy):
    # The rotor is axisymmetric: turning flight condition, blade azimuths, cyclic flap,
    # cyclic pitch and cyclic inflow by the same angle about the shaft must turn the loads
    # and the MBC/inflow rates by that angle and leave CT, chi, mu, power unchanged. This
    # checks the wind-axes rotation of Pitt-Peters (hub sideslip) against the blade-element
    # geometry. Only rounding differs: 1e-9 relative to the largest component.
    beta = np.array([0.05, 0.02, -0.03, 0.004])
    bdot = np.array([0.1, -0.2, 0.3, 0.05])
    lam = np.array([0.03, 0.004, 0.012])  # [l0, l1s, l1c]
    th = (0.3, 0.02, -0.05)
    v = np.array([vx, vy, -2.0])
    w = np.array([0.05, -0.03, 0.02])
    wd = np.array([0.2, 0.1, -0.1])
    acc = np.array([0.5, -0.7, -9.6])
    kw = dict(w_S=w, wdot_S=wd, acc_S=acc, rho=1.1, a_sound=336.0, omega_dot=0.4)
    o1 = rotor_loads(rotor, beta, bdot, lam, psi1, 27.0, v, th, **kw)

    b2 = beta.copy()
    b2[1], b2[2] = _rot_harm(beta[1], beta[2], d)
    bd2 = bdot.copy()
    bd2[1], bd2[2] = _rot_harm(bdot[1], bdot[2], d)
    l2 = lam.copy()
    l2[2], l2[1] = _rot_harm(lam[2], lam[1], d)
    t1c, t1s = _rot_harm(th[1], th[2], d)
    kw2 = dict(w_S=_rot_vec(w, d), wdot_S=_rot_vec(wd, d), acc_S=_rot_vec(acc, d), rho=1.1,
               a_sound=336.0, omega_dot=0.4)  # fmt: skip
    o2 = rotor_loads(rotor, b2, bd2, l2, psi1 + d, 27.0, _rot_vec(v, d), (th[0], t1c, t1s),
                     **kw2)  # fmt: skip

    exp = o1.copy()
    exp[O_F : O_F + 3] = _rot_vec(o1[O_F : O_F + 3], d)
    exp[O_M : O_M + 3] = _rot_vec(o1[O_M : O_M + 3], d)
    exp[O_BDD + 1], exp[O_BDD + 2] = _rot_harm(o1[O_BDD + 1], o1[O_BDD + 2], d)
    exp[O_LDOT + 2], exp[O_LDOT + 1] = _rot_harm(o1[O_LDOT + 2], o1[O_LDOT + 1], d)
    cl_cm = _rot_vec(np.array([o1[O_CT + 1], o1[O_CT + 2], 0.0]), d)
    exp[O_CT + 1], exp[O_CT + 2] = cl_cm[0], cl_cm[1]
    exp[O_A1F] = -b2[1]
    for lo, hi in ((0, 3), (3, 7), (7, 11), (11, 14), (14, 17), (17, 24)):
        scale = max(np.abs(exp[lo:hi]).max(), 1e-12)
        assert np.allclose(o2[lo:hi], exp[lo:hi], rtol=0.0, atol=1e-9 * scale), (lo, hi)


@settings(max_examples=300, deadline=None)
@given(
    alpha=st.floats(-180.0, 180.0, allow_nan=False),
    cg=st.floats(0.05, 1.0),
    mach=st.floats(-0.1, 1.2, allow_nan=False),
)
def test_blade_element_lookup_is_section_coeffs(rotor, alpha, cg, mach):
    """The blade-element lookup in its quotient form (``_section_cl_cd``,
    tests/plant/kernel_reference.py; the loop's reciprocal form ``_section_cl_cd_inv`` is held
    to it in tests/plant/test_kernel_speedups.py) is :func:`section_coeffs`, bit for bit, over
    the whole alpha range (both tables), any yaw and Mach beyond the table's ends."""
    geom = rotor.packed[0]
    cl_s, cd_s, cl_f, cd_f = rotor.packed[5:9]
    want = section_coeffs(alpha, cg, mach, geom, cl_s, cd_s, cl_f, cd_f)
    got = _section_cl_cd(
        alpha, cg, mach, geom[G_ACL1], geom[G_ACL2], geom[G_ACL3], geom[G_ACL4],
        geom[G_AMAX], geom[G_MS0], geom[G_MSD], geom[G_AS0], geom[G_ASD], geom[G_AF0],
        geom[G_AFD], geom[G_DCD], cl_s.shape[0], cl_s.shape[1], cd_s.shape[0], cd_s.shape[1],
        cl_f.shape[0], cd_f.shape[0], cl_s, cd_s, cl_f, cd_f,
    )  # fmt: skip
    assert got == want
