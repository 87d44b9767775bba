"""UH-60A main rotor: individual-blade blade element, rigid flap, Pitt-Peters inflow.

References: docs/uh60.md sections 1, 2.3, 3.1, 3.2 (GenHel, Howlett NASA CR-166309, through
J-GenHel [JGH], Saetti & Horn AIAA 2022-2354); Pitt & Peters, Vertica 5 (1981); Peters &
HaQuang, JAHS 33(4) (1988); Chen, NASA TM-102219. Data: ``rotor_data.load_rotor``.

Frames and conventions (SI):

- Shaft axes S: origin at the hub, x forward, y right, z down along the shaft. The rotor
  turns counter-clockwise seen from above, i.e. its angular velocity is -Omega z_S.
- Azimuth psi of a blade: 0 pointing aft (-x_S), 90 deg pointing right (advancing side).
  Blade i (0..3): psi_i = psi1 + i pi/2; radial unit vector e_r = (-cos psi, sin psi, 0),
  direction of motion e_t = (sin psi, cos psi, 0).
- Flap beta positive up (tip towards -z_S), about a hinge at e from the shaft:
  e_b = cos(beta) e_r - sin(beta) z_S (span), e_n = -sin(beta) e_r - cos(beta) z_S (blade
  normal, up). MBC: beta_i = beta0 + beta1c cos psi_i + beta1s sin psi_i + betad (-1)^i.
  beta1c > 0: disc tilted forward (blade high over the tail); a1f = -beta1c.
- Blade pitch: theta_i(r) = theta0 + theta1c cos(psi_i + dsp) + theta1s sin(psi_i + dsp)
  - tan(delta3) beta_i + twist(r), twist tabulated on r/R from the shaft. theta1s < 0 tilts
  the disc forward.
- Inflow lambda = lambda0 + (lambda1c cos psi + lambda1s sin psi) x/R, x the in-plane
  distance of the element from the shaft; lambda positive down through the disc, normalised
  by Omega R. lambda1c > 0: more downwash over the tail (Glauert, forward flight).

Inputs of ``main_rotor_kernel`` (float64, arrays 1-D):

=========  =====  ===================================================================
name       shape  meaning
=========  =====  ===================================================================
beta       (4,)   flap MBC [beta0, beta1c, beta1s, betad] (rad)
beta_dot   (4,)   their rates (rad/s)
lam        (3,)   Pitt-Peters [lambda0, lambda1s, lambda1c] (shaft axes, of Omega R)
psi1              azimuth of blade 1 (rad)
omega             rotor speed relative to the airframe (rad/s); omega_dot (rad/s^2)
v_S        (3,)   hub velocity relative to the air, S axes (m/s)
w_S        (3,)   airframe angular velocity, S axes (rad/s); wdot_S its derivative
acc_S      (3,)   inertial acceleration of the hub minus gravity, S axes (m/s^2)
theta0..   -      swashplate blade pitch before the phase angle (rad)
rho, a_sound      air density (kg/m^3), speed of sound (m/s)
out        (24,)  filled, see below
packed...         ``RotorData.packed`` (geom, seg_r, seg_dr, seg_twist, seg_dt_mode,
                  tables, seg_lift)
=========  =====  ===================================================================

``out`` (24,):

- 0-2 F_S: force of the rotor on the airframe at the hub (N, S axes): aerodynamic plus the
  blades' inertial and gravity shears; in hover about (0, 0, -T + blade weight).
- 3-5 M_S: moment on the airframe about the hub (N m, S axes): hinge-offset shear moments
  and the in-plane (lag) moments the rigid lag hinge carries; M_S[2] is the rotor-torque
  reaction (> 0 = nose right) including the blades' inertial reaction J_b (Omega_dot -
  wdot_S[2]), so the rigid body must carry neither the blades' mass nor their polar inertia.
- 6 Q_aero: aerodynamic torque the drive must supply (N m, > 0 in flight).
- 7-10 MBC flap accelerations [beta0, beta1c, beta1s, betad] (rad/s^2).
- 11-13 [lambda0, lambda1s, lambda1c] rates (1/s).
- 14 CT, 15 CL = L_aero/(rho pi Omega^2 R^5), 16 CM = M_aero/(rho pi Omega^2 R^5): the
  aerodynamic thrust and hub roll and pitch moments (S axes); the inflow forcing is
  [CT, -CL, -CM].
- 17 wake skew chi (rad), 18 mu, 19 mu_z = v_S[2]/(Omega R), 20 aerodynamic thrust T (N,
  along -z_S), 21 aerodynamic power Q_aero Omega (W), 22 a1f = -beta1c (rad, disc tilted
  aft > 0), 23 spare (0).

Blade element (per blade, per segment, docs/uh60.md §3.1): the element velocity relative to the
air, V = v_S + w_S x p + (e + rho cos beta) Omega e_t + rho beta_dot e_n, and the induced
velocity lambda Omega R z_S give U_T (along e_t, > 0 for forward flow onto the leading
edge), U_P (along e_n, > 0 for up-flow) and U_R (along e_b, outward). The yawed-flow angle of
attack and the GenHel alpha transformation with ACL1..4 (stall delay in yawed flow) select
CL from the small-alpha table (|alpha| <= 32 deg, bilinear in alpha and Mach) or the +-180
deg table; CD likewise on the yawed-flow alpha, plus delta CD. Segment loads follow GenHel's
yawed-flow form (normal, in-plane drag, radial).

Elastic ("dynamic") twist, GenHel as in [JGH] (docs/uh60.md §2.3, optional there; switch
``dynamic_twist`` in the TOML, off by default): segment pitch += K(Veq) F_b mode(r),
K = clamp(1.4e-4 - 4.4e-6 Veq[kt], -5.2e-4, -3e-4) deg/lb, Veq = |v_S| sqrt(rho/1.225),
mode 0.28 + 0.72 sin(pi/2 (r - e)/R). [JGH] filters the blade load F_b with a 0.05 s lag
state; having no state for it, the kernel takes F_b = T_inflow/NB, the thrust the
Pitt-Peters state is in equilibrium with (equal to the thrust in steady flight, lagged by
the inflow time constant, 0.04-0.09 s, in manoeuvres) [EST].

Flap (rigid blade, offset hinge, no spring or damper): I_beta beta_ddot = M_aero -
int rho e_n . (acc_S + wdot x p + w x (w x p) + 2 w x v_rel + a_rel) dm, the relative terms
holding the centrifugal, Coriolis and Omega_dot terms; the blade mass is the two-point
model of ``rotor_data`` (exact for these integrands). Blade loads on the hub: aerodynamic
plus -int (a - g) dm, with the moment of both about the hub.

Pitt-Peters (docs/uh60.md §3.2): in wind axes (rotated from S by the hub sideslip atan2(v_y,
v_x)), lambda_dot = Omega M^-1 ([CT, -CL, -CM] - V Lt^-1 lambda) with M = diag(128/(75 pi),
16/(45 pi), 16/(45 pi)), V = diag(V_T, V_m, V_m), X = tan(chi/2) clamped to [0, 1] and
Lt = [[1/2, 0, -15 pi X/64], [0, 2 (1 + X^2), 0], [15 pi X/64, 0, 2 (1 - X^2)]]. In these
axes the forcing [CT, -CL, -CM] is the work conjugate of [lambda0, lambda1s, lambda1c];
Lt31 > 0 gives Glauert's lambda1c = (15 pi/32) tan(chi/2) lambda0 at zero pitch moment,
Lt13 < 0 keeps det(Lt) > 0 (J-GenHel's signs). V_T = sqrt(mu^2 + (lambda0 - mu_z)^2),
V_m = (mu^2 + (lambda0 - mu_z)(2 lambda0 - mu_z))/V_T and chi = atan2(mu, lambda0 - mu_z)
use the lambda0 state (J-GenHel iterates a quasi-steady lambda0 from CT for them; the two
agree in trim). The rate of the wind-axes rotation is omitted (the kernel has no dv/dt; it
is zero in steady flight).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.borrow import borrowed, keep
from plant_sim.trig import atan2
from plant_sim.uh60.interp import (
    bilinear,
    interp1_uniform,
    interp2_uniform,
    scaled1_cell,
    scaled2_cell,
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
    G_C,
    G_DCD,
    G_DSP,
    G_DT_K0,
    G_DT_K1,
    G_DT_KMAX,
    G_DT_KMIN,
    G_DT_ON,
    G_DT_RHO0,
    G_E,
    G_IB,
    G_M1,
    G_M2,
    G_MS0,
    G_MSD,
    G_R,
    G_RHO1,
    G_RHO2,
    G_TD3,
    KT_M_S,
    RotorData,
)

N_OUT = 24
O_F, O_M, O_Q, O_BDD, O_LDOT = 0, 3, 6, 7, 11
O_CT, O_CL, O_CM, O_CHI, O_MU, O_MUZ, O_T, O_P, O_A1F = 14, 15, 16, 17, 18, 19, 20, 21, 22

_K_PP = 15.0 * math.pi / 64.0
_MINV0 = 75.0 * math.pi / 128.0
_MINV1 = 45.0 * math.pi / 16.0
_D2R = math.pi / 180.0
_R2D = 180.0 / math.pi


@njit(cache=True, fastmath=False, inline="always")
def yawed_alpha_transform(
    alpha_deg: float, cg: float, a1: float, a2: float, a3: float, a4: float
) -> float:
    """GenHel's yawed-flow alpha transformation (deg) for the lift lookup.

    ``alpha_deg`` is the yawed-flow angle of attack in (-180, 180], ``cg`` = cos of the
    yaw angle of the flow to the blade-normal plane. Inside [a3, a1] the linear range is
    scaled by cg; outside, the stalled range is stretched so that +-90 and +-180 deg map
    to themselves (docs/uh60.md §2.3, ACL1..4 = 11, 172, -5, -172 deg).
    """
    if alpha_deg >= 90.0:
        ah = 180.0 + (alpha_deg - 180.0) * cg
        if ah < a2:
            return ((1.0 - a2 / 90.0) * ah + a2 * (1.0 - cg)) / (2.0 - a2 / 90.0 - cg)
        return ah
    if alpha_deg < -90.0:
        al = (alpha_deg + 180.0) * cg - 180.0
        if al > a4:
            return ((1.0 + a4 / 90.0) * al + a4 * (1.0 - cg)) / (2.0 + a4 / 90.0 - cg)
        return al
    a0 = cg * alpha_deg
    if a0 > a1:
        return ((1.0 - a1 / 90.0) * a0 - a1 * (1.0 - cg)) / (cg - a1 / 90.0)
    if a0 < a3:
        return ((1.0 + a3 / 90.0) * a0 - a3 * (1.0 - cg)) / (cg + a3 / 90.0)
    return a0


@njit(cache=True, fastmath=False, inline="always")
def _coeffs(alpha_y: float, cg: float, mach: float, a1: float, a2: float, a3: float,
            a4: float, amax: float, ms0: float, msd: float, as0: float, asd: float,
            af0: float, afd: float, dcd: float, cl_s: np.ndarray, cd_s: np.ndarray,
            cl_f: np.ndarray, cd_f: np.ndarray) -> tuple[float, float]:  # fmt: skip
    at = yawed_alpha_transform(alpha_y, cg, a1, a2, a3, a4)
    m = min(max(mach, 0.0), 1.0)
    if abs(at) <= amax:
        cl = interp2_uniform(ms0, msd, as0, asd, cl_s, m, at)
    else:
        cl = interp1_uniform(af0, afd, cl_f, at)
    if abs(alpha_y) <= amax:
        cd = interp2_uniform(ms0, msd, as0, asd, cd_s, m, alpha_y)
    else:
        cd = interp1_uniform(af0, afd, cd_f, alpha_y)
    return cl, cd + dcd


@njit(cache=True, fastmath=False)
def section_coeffs(
    alpha_y_deg: float,
    cg: float,
    mach: float,
    geom: np.ndarray,
    cl_s: np.ndarray,
    cd_s: np.ndarray,
    cl_f: np.ndarray,
    cd_f: np.ndarray,
) -> tuple[float, float]:
    """(CL, CD) of the main-rotor section at yawed-flow alpha (deg), cos(yaw) and Mach.

    CL from the small-alpha table (bilinear in Mach and alpha, both clamped) at the
    yawed-flow-transformed alpha when that is within +-32 deg, else from the +-180 deg table;
    CD likewise at the untransformed yawed-flow alpha, plus delta CD (GenHel, [JGH])."""
    return _coeffs(alpha_y_deg, cg, mach, geom[G_ACL1], geom[G_ACL2], geom[G_ACL3],
                   geom[G_ACL4], geom[G_AMAX], geom[G_MS0], geom[G_MSD], geom[G_AS0],
                   geom[G_ASD], geom[G_AF0], geom[G_AFD], geom[G_DCD],
                   cl_s, cd_s, cl_f, cd_f)  # fmt: skip


@njit(cache=True, fastmath=False, inline="always")
def _section_cl_cd_inv(alpha_y: float, cg: float, mach: float, a1: float, a2: float, a3: float,
                       a4: float, amax: float, ms0: float, inv_msd: float, as0: float,
                       inv_asd: float, af0: float, inv_afd: float, dcd: float, ncl0: int,
                       ncl1: int, ncd0: int, ncd1: int, nclf: int, ncdf: int,
                       cl_s: np.ndarray, cd_s: np.ndarray, cl_f: np.ndarray,
                       cd_f: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(CL, CD + delta CD) as :func:`section_coeffs`, the blade-element loop's form (which the
    loop writes out itself, :func:`main_rotor_loads`): the table cells and interpolation
    written out, the table sizes passed in, the grid steps as their reciprocals (a product per
    table coordinate instead of a quotient). Equal to rounding to
    the quotient form (``tests/plant/kernel_reference.py`` ``_section_cl_cd``, itself equal to
    the bit to ``section_coeffs``; ``tests/plant/test_kernel_speedups.py``)."""
    at = yawed_alpha_transform(alpha_y, cg, a1, a2, a3, a4)
    m = min(max(mach, 0.0), 1.0)
    sm = (m - ms0) * inv_msd
    if abs(at) <= amax:
        i0, i1, tx, ty = scaled2_cell(sm, ncl0, (at - as0) * inv_asd, ncl1)
        cl = bilinear(cl_s[i0, i1], cl_s[i0, i1 + 1], cl_s[i0 + 1, i1],
                      cl_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
    else:
        cl = _lin1(cl_f, nclf, (at - af0) * inv_afd)
    if abs(alpha_y) <= amax:
        i0, i1, tx, ty = scaled2_cell(sm, ncd0, (alpha_y - as0) * inv_asd, ncd1)
        cd = bilinear(cd_s[i0, i1], cd_s[i0, i1 + 1], cd_s[i0 + 1, i1],
                      cd_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
    else:
        cd = _lin1(cd_f, ncdf, (alpha_y - af0) * inv_afd)
    return cl, cd + dcd


@njit(cache=True, inline="always")
def _lin1(ys: np.ndarray, n: int, s: float) -> float:
    """``interp1_uniform`` on the scaled coordinate s = (x - x0)/dx."""
    i, t, side = scaled1_cell(s, n)
    if side < 0:
        return float(ys[0])
    if side > 0:
        return float(ys[n - 1])
    return float(ys[i] + t * (ys[i + 1] - ys[i]))


@njit(cache=True, fastmath=False)
def main_rotor_kernel(beta: np.ndarray, beta_dot: np.ndarray, lam: np.ndarray, psi1: float,
                      omega: float, omega_dot: float, v_S: np.ndarray, w_S: np.ndarray,
                      wdot_S: np.ndarray, acc_S: np.ndarray, theta0: float, theta1c: float,
                      theta1s: float, rho: float, a_sound: float, out: np.ndarray,
                      geom: np.ndarray, seg_r: np.ndarray, seg_dr: np.ndarray,
                      seg_twist: np.ndarray, seg_dt_mode: np.ndarray, cl_s: np.ndarray,
                      cd_s: np.ndarray, cl_f: np.ndarray, cd_f: np.ndarray,
                      seg_lift: np.ndarray) -> None:  # fmt: skip
    """Main-rotor loads, flap accelerations and inflow rates (module docstring)."""
    r = main_rotor_loads(beta[0], beta[1], beta[2], beta[3],
                         beta_dot[0], beta_dot[1], beta_dot[2], beta_dot[3],
                         lam[0], lam[1], lam[2], psi1, omega, omega_dot,
                         v_S[0], v_S[1], v_S[2], w_S[0], w_S[1], w_S[2],
                         wdot_S[0], wdot_S[1], wdot_S[2], acc_S[0], acc_S[1], acc_S[2],
                         theta0, theta1c, theta1s, rho, a_sound,
                         geom, seg_r, seg_dr, seg_twist, seg_dt_mode,
                         cl_s, cd_s, cl_f, cd_f, seg_lift)  # fmt: skip
    for i in range(N_OUT - 1):
        out[i] = r[i]
    out[N_OUT - 1] = 0.0


@njit(cache=True, fastmath=False, error_model="numpy")
def main_rotor_loads(b0: float, b1c: float, b1s: float, bd: float, db0: float, db1c: float,
                     db1s: float, dbd: float, l0: float, l1s: float, l1c: float, psi1: float,
                     omega: float, omega_dot: float, vx: float, vy: float, vz: float,
                     wx: float, wy: float, wz: float, dwx: float, dwy: float, dwz: float,
                     ax: float, ay: float, az: float, theta0: float, theta1c: float,
                     theta1s: float, rho: float, a_sound: float,
                     geom: np.ndarray, seg_r: np.ndarray, seg_dr: np.ndarray,
                     seg_twist: np.ndarray, seg_dt_mode: np.ndarray, cl_s: np.ndarray,
                     cd_s: np.ndarray, cl_f: np.ndarray, cd_f: np.ndarray,
                     seg_lift: np.ndarray) -> tuple[float, ...]:  # fmt: skip
    """The kernel on scalars (no arrays in or out, for the plant's derivative): the
    entries of beta, beta_dot, lam, v_S, w_S, wdot_S, acc_S in order; returns ``out[0:23]``
    as a tuple (``main_rotor_kernel`` is this, unpacked into ``out``)."""
    R = geom[G_R]
    chord = geom[G_C]
    e = geom[G_E]
    i_beta = geom[G_IB]
    rho1 = geom[G_RHO1]
    rho2 = geom[G_RHO2]
    m1 = geom[G_M1]
    m2 = geom[G_M2]
    dsp = geom[G_DSP]
    td3 = geom[G_TD3]
    a1 = geom[G_ACL1]
    a2 = geom[G_ACL2]
    a3 = geom[G_ACL3]
    a4 = geom[G_ACL4]
    amax = geom[G_AMAX]
    ms0 = geom[G_MS0]
    msd = geom[G_MSD]
    as0 = geom[G_AS0]
    asd = geom[G_ASD]
    af0 = geom[G_AF0]
    afd = geom[G_AFD]
    dcd = geom[G_DCD]
    nseg = seg_r.shape[0]
    ncl0, ncl1 = cl_s.shape
    ncd0, ncd1 = cd_s.shape
    nclf = cl_f.shape[0]
    ncdf = cd_f.shape[0]

    OR = omega * R
    if OR < 1e-3:
        OR = 1e-3
    inv_or = 1.0 / OR
    om2 = omega * omega

    # totals: aerodynamic (FA, MA) and all (F, M) loads on the airframe, about the hub
    FAx = 0.0
    FAy = 0.0
    FAz = 0.0
    MAx = 0.0
    MAy = 0.0
    MAz = 0.0
    Fx = 0.0
    Fy = 0.0
    Fz = 0.0
    Mx = 0.0
    My = 0.0
    Mz = 0.0
    # MBC flap accelerations
    q0 = 0.0
    q1c = 0.0
    q1s = 0.0
    qd = 0.0
    # --- Pitt-Peters geometry in wind axes (inputs only) ---
    mux = vx * inv_or
    muy = vy * inv_or
    muz = vz * inv_or
    mu = math.sqrt(mux * mux + muy * muy)
    if mu > 1e-9:
        cw = mux / mu
        sw = muy / mu
    else:
        cw = 1.0
        sw = 0.0
    ln = l0 - muz
    vt = math.sqrt(mu * mu + ln * ln)
    if vt < 1e-6:
        vt = 1e-6
    vm = (mu * mu + ln * (ln + l0)) / vt
    if vm < 1e-6:
        vm = 1e-6
    chi = math.atan2(mu, ln)
    X = math.tan(0.5 * min(chi, 0.5 * math.pi))
    if mu <= 1e-9:
        # no in-plane flow: the wind direction is undefined, so drop the O(mu) skew coupling
        # too (X ~ mu/lambda < 1e-7) and the inflow stays exactly axisymmetric
        X = 0.0
    # shaft -> wind: [l0, l1s, l1c] and the forcing [CT, -CL, -CM]
    l1s_w = l1s * cw + l1c * sw
    l1c_w = l1c * cw - l1s * sw
    # Lt^-1 for the (0, 2) block [[1/2, -kX], [kX, 2(1-X^2)]] and the (1, 1) entry
    kx = _K_PP * X
    det = (1.0 - X * X) + kx * kx
    i00 = 2.0 * (1.0 - X * X) / det
    i02 = kx / det
    i20 = -kx / det
    i22 = 0.5 / det
    i11 = 1.0 / (2.0 * (1.0 + X * X))
    # thrust in equilibrium with the inflow state (the steady Pitt-Peters relation)
    g0 = vt * (i00 * l0 + i02 * l1c_w)
    area_q = rho * math.pi * R * R * OR * OR
    if area_q < 1e-12:
        area_q = 1e-12

    # --- elastic (dynamic) twist, GenHel: tip twist = K(Veq) x blade load, the load taken
    # from the inflow state (filtered by the inflow dynamics, as GenHel filters it) ---
    th_dt_tip = 0.0
    if geom[G_DT_ON] > 0.0:
        veq_kt = math.sqrt(vx * vx + vy * vy + vz * vz) * math.sqrt(rho / geom[G_DT_RHO0]) / KT_M_S
        kdt = geom[G_DT_K0] + geom[G_DT_K1] * veq_kt
        kdt = min(max(kdt, geom[G_DT_KMIN]), geom[G_DT_KMAX])  # rad per N
        th_dt_tip = kdt * g0 * area_q / 4.0

    half_rho_c = 0.5 * rho * chord * OR * OR * R  # x (nondim velocity)^2 x d(r/R) -> N
    or_a = OR / a_sound  # Mach number per unit nondimensional speed
    inv_msd = 1.0 / msd
    inv_asd = 1.0 / asd
    inv_afd = 1.0 / afd

    # segment pitch theta_b + c_j, c_j = twist + elastic twist (the same on every blade):
    # tan(theta_b + c_j) = (tan theta_b + tan c_j) / (1 - tan theta_b tan c_j), so one tan
    # per segment and one per blade instead of one per element
    # work rows: tan c_j, then per element of the blade in hand: |(U_T, U_R)|, its reciprocal,
    # cos of the yaw angle, |U|, the yawed-flow alpha (deg), the Mach number, CL, CD
    # (borrowed views, plant_sim.borrow: wk is kept to the end)
    wk = np.empty((9, nseg))
    tan_c, w_utr, w_inv_utr, w_cg, w_utot, w_alpha, w_mach, w_cl, w_cd = borrowed(
        (wk[0], wk[1], wk[2], wk[3], wk[4], wk[5], wk[6], wk[7], wk[8])
    )
    for j in range(nseg):
        tan_c[j] = math.tan(seg_twist[j] + th_dt_tip * seg_dt_mode[j])

    # blade azimuths psi1 + i pi/2 by exact quarter-turn rotations; swashplate phase likewise
    cps_next = math.cos(psi1)
    sps_next = math.sin(psi1)
    cdsp = math.cos(dsp)
    sdsp = math.sin(dsp)
    for ib in range(4):
        cps = cps_next
        sps = sps_next
        cps_next = -sps
        sps_next = cps
        sgn = 1.0 if ib % 2 == 0 else -1.0
        bet = b0 + b1c * cps + b1s * sps + bd * sgn
        dbet = db0 + db1c * cps + db1s * sps + dbd * sgn + omega * (-b1c * sps + b1s * cps)
        cb = math.cos(bet)
        sb = math.sin(bet)
        # unit vectors in S
        erx = -cps
        ery = sps
        etx = sps
        ety = cps
        ebx = cb * erx
        eby = cb * ery
        ebz = -sb
        enx = -sb * erx
        eny = -sb * ery
        enz = -cb
        cpd = cps * cdsp - sps * sdsp  # cos(psi + dsp)
        spd = sps * cdsp + cps * sdsp  # sin(psi + dsp)
        theta_b = theta0 + theta1c * cpd + theta1s * spd - td3 * bet
        lam_h = (l1c * cps + l1s * sps) / R  # harmonic inflow per metre of in-plane radius
        tan_b = math.tan(theta_b)

        # --- aerodynamics over the segments ---
        # An element at rh from the hinge sits at p = e e_r + rh e_b (x_in = e + rh cos beta
        # from the shaft), so its velocity relative to the air, V = v + w x p + x_in Omega e_t
        # + rh beta_dot e_n, and the inflow lam_loc = (l0 + lam_h x_in) Omega R are affine in
        # rh: U_T, U_P, U_R = (value at the hinge) + rh (slope), the terms grouped per blade.
        # Likewise the loads: sum over the elements of p x dF = e e_r x F + e_b x sum(rh dF).
        w_erx = -wz * ery  # w x e_r (e_r has no z component)
        w_ery = wz * erx
        w_erz = wx * ery - wy * erx
        v0x = vx + e * w_erx + e * omega * etx
        v0y = vy + e * w_ery + e * omega * ety
        v0z = vz + e * w_erz
        v1x = (wy * ebz - wz * eby) + cb * omega * etx + dbet * enx
        v1y = (wz * ebx - wx * ebz) + cb * omega * ety + dbet * eny
        v1z = (wx * eby - wy * ebx) + dbet * enz
        lam0_or = (l0 + lam_h * e) * OR
        lam1_or = lam_h * cb * OR
        # W = lam_loc z - V in blade components, of Omega R: U_T = -W.e_t, U_P = W.e_n, U_R = W.e_b
        ut0 = (v0x * etx + v0y * ety) * inv_or
        ut1 = (v1x * etx + v1y * ety) * inv_or
        up0 = (-v0x * enx - v0y * eny + (lam0_or - v0z) * enz) * inv_or
        up1 = (-v1x * enx - v1y * eny + (lam1_or - v1z) * enz) * inv_or
        ur0 = (-v0x * ebx - v0y * eby + (lam0_or - v0z) * ebz) * inv_or
        ur1 = (-v1x * ebx - v1y * eby + (lam1_or - v1z) * ebz) * inv_or
        sum_n = 0.0  # sums of the element loads along e_n, -e_t, e_b
        sum_d = 0.0
        sum_r = 0.0
        m_flap_a = 0.0  # sum of rh times the loads along e_n (the aerodynamic flap moment)
        mom_d = 0.0  # and along -e_t (along e_b: no moment about the hinge)
        # Three passes over the elements: the flow and angle of attack of each (square roots,
        # quotients, the arc tangent: long chains of dependent operations, independent from
        # one element to the next), the section tables, then the loads. Split, the processor
        # overlaps the chains of several elements; in one loop body it held about one
        # element at a time (docs/performance.md, "Plant step"). The same operations on the
        # same values as one pass.
        for j in range(nseg):
            rh = seg_r[j] * R - e  # distance from the hinge along the blade
            ut = ut0 + rh * ut1
            up = up0 + rh * up1
            ur = ur0 + rh * ur1
            utr2 = ut * ut + ur * ur
            utr = math.sqrt(utr2)
            if utr < 1e-9:
                utr = 1e-9
            inv_utr = 1.0 / utr
            cg = abs(ut) * inv_utr
            tth = (tan_b + tan_c[j]) / (1.0 - tan_b * tan_c[j])  # tan(segment pitch)
            w_utr[j] = utr
            w_inv_utr[j] = inv_utr
            w_cg[j] = cg
            w_utot[j] = math.sqrt(utr2 + up * up)
            w_alpha[j] = _R2D * atan2((ut * tth + up) * cg, ut - up * tth * cg * cg)
            w_mach[j] = math.sqrt(ut * ut + up * up) * or_a
        for j in range(nseg):
            cg = w_cg[j]
            alpha_y = w_alpha[j]
            mach = w_mach[j]
            # section coefficients: _section_cl_cd_inv written out here, the tables read in
            # this loop only. Inlined at numba's IR level, a helper's table arguments become
            # copies of the tables' references, each taken and dropped per element (an
            # atomic reference-count increment and decrement, three of each per element,
            # about a third of the loop's time; docs/performance.md, "Plant step")
            at = yawed_alpha_transform(alpha_y, cg, a1, a2, a3, a4)
            sm = (min(max(mach, 0.0), 1.0) - ms0) * inv_msd
            if abs(at) <= amax:
                i0, i1, tx, ty = scaled2_cell(sm, ncl0, (at - as0) * inv_asd, ncl1)
                cl = bilinear(cl_s[i0, i1], cl_s[i0, i1 + 1], cl_s[i0 + 1, i1],
                              cl_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
            else:
                i0, tx, side = scaled1_cell((at - af0) * inv_afd, nclf)
                if side < 0:
                    cl = cl_f[0]
                elif side > 0:
                    cl = cl_f[nclf - 1]
                else:
                    cl = cl_f[i0] + tx * (cl_f[i0 + 1] - cl_f[i0])
            if abs(alpha_y) <= amax:
                i0, i1, tx, ty = scaled2_cell(sm, ncd0, (alpha_y - as0) * inv_asd, ncd1)
                cd = bilinear(cd_s[i0, i1], cd_s[i0, i1 + 1], cd_s[i0 + 1, i1],
                              cd_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
            else:
                i0, tx, side = scaled1_cell((alpha_y - af0) * inv_afd, ncdf)
                if side < 0:
                    cd = cd_f[0]
                elif side > 0:
                    cd = cd_f[ncdf - 1]
                else:
                    cd = cd_f[i0] + tx * (cd_f[i0 + 1] - cd_f[i0])
            w_cd[j] = cd + dcd
            w_cl[j] = cl * seg_lift[j]  # tip loss: no lift outboard of B R (rotor_data)
        for j in range(nseg):
            rh = seg_r[j] * R - e
            ut = ut0 + rh * ut1
            up = up0 + rh * up1
            ur = ur0 + rh * ur1
            utr = w_utr[j]
            inv_utr = w_inv_utr[j]
            cg = w_cg[j]
            utot = w_utot[j]
            cl = w_cl[j]
            cd = w_cd[j]
            k = half_rho_c * seg_dr[j] * utot
            sgn_ut = 1.0 if ut >= 0.0 else -1.0
            f_n = k * (cl * sgn_ut * utr + cd * up)  # along e_n (up)
            f_d = k * (cd * ut - cl * up * cg)  # in-plane drag, along -e_t
            f_r = k * (cd - cl * up * sgn_ut * inv_utr) * ur  # along e_b
            sum_n += f_n
            sum_d += f_d
            sum_r += f_r
            m_flap_a += rh * f_n
            mom_d += rh * f_d
        dFx = sum_n * enx - sum_d * etx + sum_r * ebx
        dFy = sum_n * eny - sum_d * ety + sum_r * eby
        dFz = sum_n * enz + sum_r * ebz
        FAx += dFx
        FAy += dFy
        FAz += dFz
        # e e_r x F + e_b x (m_flap_a e_n - mom_d e_t)
        gx = m_flap_a * enx - mom_d * etx
        gy = m_flap_a * eny - mom_d * ety
        gz = m_flap_a * enz
        MAx += e * (ery * dFz) + (eby * gz - ebz * gy)
        MAy += e * (-erx * dFz) + (ebz * gx - ebx * gz)
        MAz += e * (erx * dFy - ery * dFx) + (ebx * gy - eby * gx)

        # --- inertia: two lumped masses (exact for the moments m_b, S_beta, I_beta) ---
        m_flap_i = 0.0
        # accelerations without the beta_ddot term, per mass (a' = acc_S + ...)
        a1x = 0.0
        a1y = 0.0
        a1z = 0.0
        a2x = 0.0
        a2y = 0.0
        a2z = 0.0
        for kk in range(2):
            rk = rho1 if kk == 0 else rho2
            mk = m1 if kk == 0 else m2
            xin = e + rk * cb
            px = e * erx + rk * ebx
            py = e * ery + rk * eby
            pz = rk * ebz
            # relative velocity (rotating with the airframe)
            vrx = xin * omega * etx + rk * dbet * enx
            vry = xin * omega * ety + rk * dbet * eny
            vrz = rk * dbet * enz
            # relative acceleration without beta_ddot
            c_t = xin * omega_dot - 2.0 * rk * sb * dbet * omega
            arx = -xin * om2 * erx + c_t * etx - rk * dbet * dbet * ebx
            ary = -xin * om2 * ery + c_t * ety - rk * dbet * dbet * eby
            arz = -rk * dbet * dbet * ebz
            # w x p, w x (w x p), wdot x p, 2 w x v_rel
            wpx = wy * pz - wz * py
            wpy = wz * px - wx * pz
            wpz = wx * py - wy * px
            cx = (
                ax
                + (dwy * pz - dwz * py)
                + (wy * wpz - wz * wpy)
                + 2.0 * (wy * vrz - wz * vry)
                + arx
            )
            cy = (
                ay
                + (dwz * px - dwx * pz)
                + (wz * wpx - wx * wpz)
                + 2.0 * (wz * vrx - wx * vrz)
                + ary
            )
            cz = (
                az
                + (dwx * py - dwy * px)
                + (wx * wpy - wy * wpx)
                + 2.0 * (wx * vry - wy * vrx)
                + arz
            )
            m_flap_i -= mk * rk * (cx * enx + cy * eny + cz * enz)
            if kk == 0:
                a1x = cx
                a1y = cy
                a1z = cz
            else:
                a2x = cx
                a2y = cy
                a2z = cz
        bdd = (m_flap_a + m_flap_i) / i_beta

        # inertial loads on the hub: -m (a' + rho beta_ddot e_n), moments about the hub
        for kk in range(2):
            rk = rho1 if kk == 0 else rho2
            mk = m1 if kk == 0 else m2
            px = e * erx + rk * ebx
            py = e * ery + rk * eby
            pz = rk * ebz
            if kk == 0:
                cx = a1x
                cy = a1y
                cz = a1z
            else:
                cx = a2x
                cy = a2y
                cz = a2z
            dFx = -mk * (cx + rk * bdd * enx)
            dFy = -mk * (cy + rk * bdd * eny)
            dFz = -mk * (cz + rk * bdd * enz)
            Fx += dFx
            Fy += dFy
            Fz += dFz
            Mx += py * dFz - pz * dFy
            My += pz * dFx - px * dFz
            Mz += px * dFy - py * dFx

        # MBC: remove the azimuth-derivative terms, then the 4-blade inverse transform
        bdd_c = (
            bdd
            - 2.0 * omega * (-db1c * sps + db1s * cps)
            + om2 * (b1c * cps + b1s * sps)
            - omega_dot * (-b1c * sps + b1s * cps)
        )
        q0 += 0.25 * bdd_c
        q1c += 0.5 * bdd_c * cps
        q1s += 0.5 * bdd_c * sps
        qd += 0.25 * bdd_c * sgn

    keep(wk)
    Fx += FAx
    Fy += FAy
    Fz += FAz
    Mx += MAx
    My += MAy
    Mz += MAz

    # --- rotor coefficients (aerodynamic loads only) ---
    thrust = -FAz
    ct = thrust / area_q
    c_l = MAx / (area_q * R)
    c_m = MAy / (area_q * R)
    q_aero = MAz

    # --- Pitt-Peters rates: forcing [CT, -CL, -CM] rotated to wind axes ---
    fs = -c_l
    fc = -c_m
    fs_w = fs * cw + fc * sw
    fc_w = fc * cw - fs * sw
    g1 = vm * i11 * l1s_w
    g2 = vm * (i20 * l0 + i22 * l1c_w)
    ld0 = omega * _MINV0 * (ct - g0)
    ld1s_w = omega * _MINV1 * (fs_w - g1)
    ld1c_w = omega * _MINV1 * (fc_w - g2)
    # wind -> shaft
    ld1s = ld1s_w * cw - ld1c_w * sw
    ld1c = ld1c_w * cw + ld1s_w * sw

    return (Fx, Fy, Fz, Mx, My, Mz, q_aero, q0, q1c, q1s, qd, ld0, ld1s, ld1c, ct, c_l,
            c_m, chi, mu, muz, thrust, q_aero * omega, -b1c)  # fmt: skip


def rotor_loads(
    rotor: RotorData,
    beta: np.ndarray,
    beta_dot: np.ndarray,
    lam: np.ndarray,
    psi1: float,
    omega: float,
    v_S: np.ndarray,
    theta: tuple[float, float, float],
    *,
    omega_dot: float = 0.0,
    w_S: np.ndarray | None = None,
    wdot_S: np.ndarray | None = None,
    acc_S: np.ndarray | None = None,
    rho: float = 1.225,
    a_sound: float = 340.294,
) -> np.ndarray:
    """Thin wrapper for tests and tools: returns the kernel's ``out`` (24,).

    ``theta`` = (theta0, theta1c, theta1s) in rad; ``acc_S`` defaults to (0, 0, -g0)
    (hub at rest in a level shaft frame).
    """
    z3 = np.zeros(3)
    out = np.zeros(N_OUT)
    main_rotor_kernel(
        np.asarray(beta, dtype=np.float64),
        np.asarray(beta_dot, dtype=np.float64),
        np.asarray(lam, dtype=np.float64),
        float(psi1),
        float(omega),
        float(omega_dot),
        np.asarray(v_S, dtype=np.float64),
        z3 if w_S is None else np.asarray(w_S, dtype=np.float64),
        z3 if wdot_S is None else np.asarray(wdot_S, dtype=np.float64),
        np.array([0.0, 0.0, -9.80665]) if acc_S is None else np.asarray(acc_S, np.float64),
        float(theta[0]),
        float(theta[1]),
        float(theta[2]),
        float(rho),
        float(a_sound),
        out,
        *rotor.packed,
    )
    return out
