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

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fcs.params import InnerLoopParams
from fcs.probe import cross3, euler_rate_matrix, euler_rate_matrix_dot, rot_body_to_ned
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
    return float(np.linalg.norm(np.asarray(v_air_B_m_s, dtype=float))) / KT_TO_M_S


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
    K = w / math.tan(0.5 * w * dt_s)
    K2, w2 = K * K, w * w
    zn, zd = p.heave_mode_zeta, p.heave_comp_zeta
    a0 = K2 + 2.0 * zd * w * K + w2
    b0 = (K2 + 2.0 * zn * w * K + w2) / a0
    b1 = (2.0 * w2 - 2.0 * K2) / a0
    b2 = (K2 - 2.0 * zn * w * K + w2) / a0
    a1 = b1
    a2 = (K2 - 2.0 * zd * w * K + w2) / a0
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
    """One step of the inner loop (see module doc). Pure: returns the output and new state."""
    eta = np.asarray(euler_rad, dtype=float)
    omega = np.asarray(omega_B_rad_s, dtype=float)
    v_air = np.asarray(v_air_B_m_s, dtype=float)
    v_N = np.asarray(v_N_m_s, dtype=float)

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
    zdot = float(v_N[2])
    emax = p.zdot_err_max_m_s
    zdot_m = min(max(state.zdot_m + cmd.zddot_m_s2 * dt_s, zdot - emax), zdot + emax)

    # --- measured outputs
    W = euler_rate_matrix(eta)
    eta_dot = W @ omega
    Wdot = euler_rate_matrix_dot(eta, eta_dot)

    # --- pseudo-controls
    e_phi = phi_m - float(eta[0])
    e_th = theta_m - float(eta[1])
    e_r = psidot_m - float(eta_dot[2])
    e_z = zdot_m - zdot
    zf = p.att_zeta
    wr, wq = p.roll_wn_rad_s, p.pitch_wn_rad_s
    phi_dd = (
        a_phi + 2.0 * zf * wr * (phi_m_dot - float(eta_dot[0])) + wr * wr * e_phi
        + wr * wr * p.att_int_rad_s * state.int_phi
    )  # fmt: skip
    th_dd = (
        a_th + 2.0 * zf * wq * (theta_m_dot - float(eta_dot[1])) + wq * wq * e_th
        + wq * wq * p.att_int_rad_s * state.int_theta
    )  # fmt: skip
    wy = p.yaw_wn_rad_s
    psi_dd = psidot_m_dot + 2.0 * wy * e_r + wy * wy * state.int_psidot
    wz = p.zdot_wn_rad_s
    z_dd_raw = cmd.zddot_m_s2 + 2.0 * wz * e_z + wz * wz * state.int_zdot
    z_dd, h1, h2 = heave_compensator(z_dd_raw, state.heave_s1, state.heave_s2, p, dt_s)

    eta_dd = np.array([phi_dd, th_dd, psi_dd])
    omega_dot_des = np.linalg.solve(W, eta_dd - Wdot @ omega)

    # --- inversion of the quasi-static model
    xi = np.concatenate((v_air, omega, eta[:2]))
    dxi = xi - model.x_trim
    R = rot_body_to_ned(eta)
    R3 = R[2]
    v_B = R.T @ v_N
    f_w = model.A[3:6] @ dxi
    f_z = float(R3 @ (model.A[0:3] @ dxi + cross3(omega, v_B)))
    G = np.empty((4, 4))
    G[0:3] = model.B[3:6]
    G[3] = R3 @ model.B[0:3]
    G[3, 2] *= p.heave_col_eff
    rhs = np.empty(4)
    rhs[0:3] = omega_dot_des - f_w
    rhs[3] = z_dd - f_z
    du = np.linalg.solve(G, rhs)
    u_raw = model.u_trim_pct + du
    u = np.clip(u_raw, stick_min_pct, stick_max_pct)
    saturated = bool(np.any(u != u_raw))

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
