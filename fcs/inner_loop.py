"""Inner loop: scheduled linear dynamic inversion (LDI) of roll phi, pitch theta, vertical
speed Zdot and yaw rate psidot with the four sticks (lat, lon, col, ped).

References: the paper, section II-B (inner-loop LDI, zero dynamics left to the outer loop);
uh60.md section 6.3 (Horn-style DI, J-GenHel ``DI_design.jl``: quasi-static 8-state model,
first-order command filters, PI feedback Kp = 2 zeta wn, Ki = wn^2, scheduled on airspeed).

Plant model for the inversion (``fcs.schedule``), at the current true airspeed V:

    xi = (u, v, w, p, q, r, phi, theta),  xidot = A(V) (xi - xi_trim(V)) + B(V) (u - u_trim(V))

with (u, v, w) the air-relative body velocity. The controlled variables and their model
derivatives are

    omegadot = A_pqr dxi + B_pqr du                         (rows p, q, r)
    Zddot    = R_3 (vdot_B + omega x v_B),  vdot_B = A_uvw dxi + B_uvw du

(R_3 the third row of body-to-NED, v_B the earth-relative body velocity). Euler-angle
accelerations follow from etadot = W(phi, theta) omega: etaddot = W omegadot + Wdot omega.
The law solves the 4 x 4 system

    [B_pqr; R_3 B_uvw] du = [W^-1 (etaddot_des - Wdot omega) - A_pqr dxi;
                             Zddot_des - R_3 (A_uvw dxi + omega x v_B)]

and applies u = u_trim + du, clipped to the stick travel 0-100 %.

Command models and feedback (parameters ``fcs.params.InnerLoopParams``, defaults in
``fcs/data/fcs.toml``):

============  =====================================  ============================================
channel       command model                          feedback (pseudo-control)
============  =====================================  ============================================
roll phi      2nd order, wn_c = 3 rad/s, zeta_c = 1  PID: Kp = wn^2, Kd = 2 zeta wn, Ki = wn^2 w_i;
                                                     wn = 3.5 rad/s, zeta = 1, w_i = 0.5 rad/s
pitch theta   same model                             same, wn = 4.5 rad/s
yaw psidot    1st order, tau = 0.5 s                 PI: Kp = 2 wn, Ki = wn^2, wn = 2 rad/s
vert. Zdot    integrator of the outer loop's Zddot_c PI: Kp = 2 wn, Ki = wn^2, wn = 1 rad/s;
              (feed-forward Zddot_c), kept within    |Zdot_m - Zdot| <= 3 m/s
              +-zdot_err_max of the measured Zdot
============  =====================================  ============================================

Vertical channel: the paper sends Zddot_c "directly" to the inner loop (section III-B). Here
it is both the feed-forward of the vertical pseudo-control and the derivative of the vertical
speed command Zdot_m (an explicit model-following integrator), so with a perfect inversion
Zddot = Zddot_c (eq. 12) and Zdot = Zdot_m, while the PI on Zdot_m - Zdot absorbs model error.

Heave compensator. The quasi-static model has the collective acting on Zddot at once; the
full plant does not: sine sweeps of Zddot_c on the full plant at 110 kt (attitude held by this
loop) show a lightly damped collective-heave mode (rotor coning with dynamic inflow, uh60.md
section 3.7), Zddot/Zddot_c peaking at 2.2 near 22 rad/s with -60 deg there. The paper's
outer gains K_pZ = 35, K_dZ = 8.8 (a 8.8 rad/s vertical-rate loop) plus this loop's PI then
cross over on that peak and limit-cycle at ~3.5 Hz (collective 20 <-> 80 %). The vertical
pseudo-control therefore passes through

    C(s) = (s^2 + 2 zeta_p w s + w^2) / (s^2 + 2 zeta_f w s + w^2),   w = 25 rad/s,
    zeta_p = 0.25 (the mode's, identified), zeta_f = 0.8

(unity at DC, Tustin pre-warped at w, ``heave_compensator``), which cancels the lightly damped
pair and puts a well-damped one in its place before the inversion; the other three channels
are solved with the compensated Zddot, so their collective cross-feeds stay consistent.
Without the compensator the probe-aware law limit-cycles (seed 0: delta_R 13 m/s^2 after the
start); with it the campaign is unchanged for a mode estimate anywhere in 20-32 rad/s.
``heave_col_eff`` scales the collective's heave effectiveness of the model (1: as modelled;
the measured low-frequency effectiveness is ~0.7 of the model's, left to the PI because the
factor does not hold above ~5 rad/s).

Measured on the full plant (110 kt, scenario ``paper`` without crosswind; sine sweeps of each
command with the others held, amplitude 1 deg, 1 deg/s, 0.5 m/s^2):

==========================  ===================  ===================================
channel                     -3 dB bandwidth      notes
==========================  ===================  ===================================
phi / phi_c                 1.9 rad/s            set by the 3 rad/s command model
theta / theta_c             2.1 rad/s            idem
psidot / psidot_c           2.1 rad/s            set by the 0.5 s command filter
Zddot / Zddot_c             19 rad/s             -45 deg at 10 rad/s; gain <= 1.1
Zdot step (K_dZ loop)       t63 = 0.14 s         16 % overshoot, no limit cycle
==========================  ===================  ===================================

Anti-windup: integrators (and nothing else) stop integrating on a step where any stick is at
its limit (conditional integration). Command-model states are advanced before the law is
evaluated (semi-implicit Euler), so a command step acts on the same step.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fcs.params import InnerLoopParams
from fcs.probe import euler_rate_matrix
from fcs.schedule import ScheduledModel

Vec = npt.NDArray[np.float64]

KT_TO_M_S = 0.514444  # 1 international knot = 1852 m / 3600 s
STICK_MIN_PCT = 0.0
STICK_MAX_PCT = 100.0


@dataclass(frozen=True, slots=True)
class InnerCommand:
    """Commands from the outer loop: attitude (rad), vertical acceleration (NED down, m/s^2),
    yaw rate psidot (rad/s)."""

    phi_rad: float
    theta_rad: float
    zddot_m_s2: float
    psidot_rad_s: float


@dataclass(frozen=True, slots=True)
class InnerState:
    """Command-model states and integrators of the inner loop."""

    phi_m: float = 0.0
    phi_m_dot: float = 0.0
    theta_m: float = 0.0
    theta_m_dot: float = 0.0
    psidot_m: float = 0.0
    zdot_m: float = 0.0
    int_phi: float = 0.0
    int_theta: float = 0.0
    int_psidot: float = 0.0
    int_zdot: float = 0.0
    heave_s1: float = 0.0  # heave compensator (biquad, transposed direct form II) states
    heave_s2: float = 0.0


@dataclass(frozen=True, slots=True)
class InnerOutput:
    """Sticks (percent: lat, lon, col, ped) and what the law asked for (diagnostics)."""

    u_pct: Vec  # (4,) after clipping
    u_unclipped_pct: Vec  # (4,)
    omega_dot_des_rad_s2: Vec  # (3,) desired body angular acceleration
    eta_ddot_des_rad_s2: Vec  # (3,) desired Euler accelerations (phi, theta, psi)
    zddot_des_m_s2: float
    saturated: bool


def inner_reset(
    euler_rad: npt.ArrayLike, omega_B_rad_s: npt.ArrayLike, v_N_m_s: npt.ArrayLike
) -> InnerState:
    """Start the command models at the measured state (bumpless engagement)."""
    e = np.asarray(euler_rad, dtype=float)
    ed = euler_rate_matrix(e) @ np.asarray(omega_B_rad_s, dtype=float)
    return InnerState(
        phi_m=float(e[0]), phi_m_dot=float(ed[0]), theta_m=float(e[1]), theta_m_dot=float(ed[1]),
        psidot_m=float(ed[2]), zdot_m=float(np.asarray(v_N_m_s, dtype=float)[2]),
    )  # fmt: skip


def airspeed_kt(v_air_B_m_s: npt.ArrayLike) -> float:
    """True airspeed (kt) from the air-relative body velocity: the schedule's variable."""
    a, b, c = _xyz(v_air_B_m_s)
    return math.sqrt(a * a + b * b + c * c) / KT_TO_M_S


def _xyz(v: Any) -> tuple[float, float, float]:
    """The three components of a 3-vector (tuple, list or array (3,)) as floats (typed Any:
    any sequence of three numbers, as the ArrayLike arguments it serves)."""
    a, b, c = v
    return float(a), float(b), float(c)


@functools.lru_cache(maxsize=16)
def _heave_coefficients(
    w: float, zn: float, zd: float, dt_s: float
) -> tuple[float, float, float, float, float]:
    """(b0, b1, b2, a1, a2) of the heave compensator's Tustin biquad (pre-warped at w),
    normalised by a0; cached: they depend on parameters and the step only."""
    K = w / math.tan(0.5 * w * dt_s)
    K2, w2 = K * K, w * w
    a0 = K2 + 2.0 * zd * w * K + w2
    b0 = (K2 + 2.0 * zn * w * K + w2) / a0
    b1 = (2.0 * w2 - 2.0 * K2) / a0
    b2 = (K2 - 2.0 * zn * w * K + w2) / a0
    a1 = b1
    a2 = (K2 - 2.0 * zd * w * K + w2) / a0
    return b0, b1, b2, a1, a2


def heave_compensator(
    x: float, s1: float, s2: float, p: InnerLoopParams, dt_s: float
) -> tuple[float, float, float]:
    """One step of the heave compensator C(s) = (s^2 + 2 zeta_p w s + w^2) /
    (s^2 + 2 zeta_f w s + w^2) (w = ``heave_mode_wn_rad_s``, zeta_p = ``heave_mode_zeta``,
    zeta_f = ``heave_comp_zeta``): Tustin, pre-warped at w, transposed direct form II.
    Returns (y, s1', s2'). Unity at DC; it cancels the plant's lightly damped collective-heave
    mode and puts a well-damped pair in its place (see the module doc). ``w = 0``: bypass."""
    w = p.heave_mode_wn_rad_s
    if w <= 0.0:
        return x, 0.0, 0.0
    b0, b1, b2, a1, a2 = _heave_coefficients(w, p.heave_mode_zeta, p.heave_comp_zeta, dt_s)
    y = b0 * x + s1
    return y, b1 * x - a1 * y + s2, b2 * x - a2 * y


def inner_step(
    state: InnerState,
    cmd: InnerCommand,
    euler_rad: npt.ArrayLike,
    omega_B_rad_s: npt.ArrayLike,
    v_air_B_m_s: npt.ArrayLike,
    v_N_m_s: npt.ArrayLike,
    model: ScheduledModel,
    p: InnerLoopParams,
    dt_s: float,
    stick_min_pct: float = STICK_MIN_PCT,
    stick_max_pct: float = STICK_MAX_PCT,
) -> tuple[InnerOutput, InnerState]:
    """One step of the inner loop (see module doc). Pure: returns the output and new state.

    The 3-vector algebra is written out in scalars (numpy costs ~1 us per call on 3-vectors,
    and this runs at 100 Hz in the closed loop and the SIL executive); W^-1 is taken in
    closed form (omega = W^-1 etadot, 3-2-1: [[1, 0, -st], [0, cf, sf ct], [0, -sf, cf ct]])."""
    phi, theta, psi = _xyz(euler_rad)
    p_, q_, r_ = _xyz(omega_B_rad_s)
    va0, va1, va2 = _xyz(v_air_B_m_s)
    vn0, vn1, vn2 = _xyz(v_N_m_s)

    # --- command models (advanced first: semi-implicit Euler)
    wc, zc = p.att_cmd_wn_rad_s, p.att_cmd_zeta
    a_phi = wc * wc * (cmd.phi_rad - state.phi_m) - 2.0 * zc * wc * state.phi_m_dot
    phi_m_dot = state.phi_m_dot + a_phi * dt_s
    phi_m = state.phi_m + phi_m_dot * dt_s
    a_phi = wc * wc * (cmd.phi_rad - phi_m) - 2.0 * zc * wc * phi_m_dot
    a_th = wc * wc * (cmd.theta_rad - state.theta_m) - 2.0 * zc * wc * state.theta_m_dot
    theta_m_dot = state.theta_m_dot + a_th * dt_s
    theta_m = state.theta_m + theta_m_dot * dt_s
    a_th = wc * wc * (cmd.theta_rad - theta_m) - 2.0 * zc * wc * theta_m_dot
    alpha = 1.0 - math.exp(-dt_s / p.yaw_cmd_tau_s)
    psidot_m = state.psidot_m + alpha * (cmd.psidot_rad_s - state.psidot_m)
    psidot_m_dot = (cmd.psidot_rad_s - psidot_m) / p.yaw_cmd_tau_s
    zdot = vn2
    emax = p.zdot_err_max_m_s
    zdot_m = min(max(state.zdot_m + cmd.zddot_m_s2 * dt_s, zdot - emax), zdot + emax)

    # --- measured outputs: etadot = W omega, Wdot (probe.euler_rate_matrix[_dot])
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st, tt = math.cos(theta), math.sin(theta), math.tan(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    ed0 = p_ + sf * tt * q_ + cf * tt * r_
    ed1 = cf * q_ - sf * r_
    ed2 = sf / ct * q_ + cf / ct * r_
    sec2 = 1.0 / (ct * ct)
    wd01 = cf * tt * ed0 + sf * sec2 * ed1
    wd02 = -sf * tt * ed0 + cf * sec2 * ed1
    wd11 = -sf * ed0
    wd12 = -cf * ed0
    wd21 = cf / ct * ed0 + sf * st * sec2 * ed1
    wd22 = -sf / ct * ed0 + cf * st * sec2 * ed1

    # --- pseudo-controls
    e_phi = phi_m - phi
    e_th = theta_m - theta
    e_r = psidot_m - ed2
    e_z = zdot_m - zdot
    zf = p.att_zeta
    wr, wq = p.roll_wn_rad_s, p.pitch_wn_rad_s
    phi_dd = (
        a_phi + 2.0 * zf * wr * (phi_m_dot - ed0) + wr * wr * e_phi
        + wr * wr * p.att_int_rad_s * state.int_phi
    )  # fmt: skip
    th_dd = (
        a_th + 2.0 * zf * wq * (theta_m_dot - ed1) + wq * wq * e_th
        + wq * wq * p.att_int_rad_s * state.int_theta
    )  # fmt: skip
    wy = p.yaw_wn_rad_s
    psi_dd = psidot_m_dot + 2.0 * wy * e_r + wy * wy * state.int_psidot
    wz = p.zdot_wn_rad_s
    z_dd_raw = cmd.zddot_m_s2 + 2.0 * wz * e_z + wz * wz * state.int_zdot
    z_dd, h1, h2 = heave_compensator(z_dd_raw, state.heave_s1, state.heave_s2, p, dt_s)

    # omega_dot_des = W^-1 (eta_dd - Wdot omega)
    g0 = phi_dd - (wd01 * q_ + wd02 * r_)
    g1 = th_dd - (wd11 * q_ + wd12 * r_)
    g2 = psi_dd - (wd21 * q_ + wd22 * r_)
    od0 = g0 - st * g2
    od1 = cf * g1 + sf * ct * g2
    od2 = -sf * g1 + cf * ct * g2

    # --- inversion of the quasi-static model
    dxi = np.array((va0, va1, va2, p_, q_, r_, phi, theta)) - model.x_trim
    A, B = model.A, model.B
    fv0, fv1, fv2, fw0, fw1, fw2 = (A[0:6] @ dxi).tolist()  # rows u v w p q r of A dxi
    # R = body-to-NED (probe.rot_body_to_ned); R3 its third row; v_B = R^T v_N
    r30, r31, r32 = -st, sf * ct, cf * ct
    vb0 = ct * cp * vn0 + ct * sp * vn1 + r30 * vn2
    vb1 = (sf * st * cp - cf * sp) * vn0 + (sf * st * sp + cf * cp) * vn1 + r31 * vn2
    vb2 = (cf * st * cp + sf * sp) * vn0 + (cf * st * sp - sf * cp) * vn1 + r32 * vn2
    f_z = (r30 * (fv0 + (q_ * vb2 - r_ * vb1)) + r31 * (fv1 + (r_ * vb0 - p_ * vb2))
           + r32 * (fv2 + (p_ * vb1 - q_ * vb0)))  # fmt: skip
    G = np.empty((4, 4))
    G[0:3] = B[3:6]
    G[3] = np.array((r30, r31, r32)) @ B[0:3]
    G[3, 2] *= p.heave_col_eff
    rhs = np.array((od0 - fw0, od1 - fw1, od2 - fw2, z_dd - f_z))
    du = np.linalg.solve(G, rhs)
    u_raw = model.u_trim_pct + du
    raw = u_raw.tolist()
    clipped = [min(max(v, stick_min_pct), stick_max_pct) for v in raw]
    saturated = clipped != raw
    u = np.array(clipped) if saturated else u_raw.copy()
    omega_dot_des = np.array((od0, od1, od2))
    eta_dd = np.array((phi_dd, th_dd, psi_dd))

    if saturated:
        ip, it, ir, iz = state.int_phi, state.int_theta, state.int_psidot, state.int_zdot
    else:
        ip = state.int_phi + e_phi * dt_s
        it = state.int_theta + e_th * dt_s
        ir = state.int_psidot + e_r * dt_s
        iz = state.int_zdot + e_z * dt_s
    new = InnerState(
        phi_m=phi_m, phi_m_dot=phi_m_dot, theta_m=theta_m, theta_m_dot=theta_m_dot,
        psidot_m=psidot_m, zdot_m=zdot_m, int_phi=ip, int_theta=it, int_psidot=ir, int_zdot=iz,
        heave_s1=h1, heave_s2=h2,
    )  # fmt: skip
    out = InnerOutput(u, u_raw, omega_dot_des, eta_dd, z_dd, saturated)
    return out, new
