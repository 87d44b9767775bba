"""Inner loop: scheduled linear dynamic inversion (LDI) of roll phi, pitch theta, vertical
speed Zdot and yaw rate psidot with the four sticks (lat, lon, col, ped).

References: the paper, section II-B (inner-loop LDI, zero dynamics left to the outer loop);
docs/uh60.md §6.3 (Horn-style DI, J-GenHel ``DI_design.jl``: quasi-static 8-state model,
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
loop) show a lightly damped collective-heave mode (rotor coning with dynamic inflow, docs/uh60.md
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

Implementation: the law is one numba kernel (``_law``, ``cache=True``, explicit signature:
importing the module compiles it or loads it from the cache (docs/performance.md), so no
step waits for a compile) on plain floats and the schedule's packed table; ``inner_law`` is the
FCS step's entry, ``inner_step`` the array form. The 4 x 4 solve is :func:`solve4`
(Gaussian elimination with partial pivoting, numpy's LAPACK numbers to rounding).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
import numpy.typing as npt

from fcs.params import InnerLoopParams
from fcs.probe import euler_rate_matrix
from fcs.schedule import PACKED_A, PACKED_B, PACKED_U, PACKED_X, ScheduledModel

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

    :func:`inner_law` (the form the FCS step calls, on the packed schedule) on the one
    model ``model``, its results as the arrays of ``InnerOutput``."""
    meas = (*_xyz(euler_rad), *_xyz(omega_B_rad_s), *_xyz(v_air_B_m_s), *_xyz(v_N_m_s))
    cmds = (
        float(cmd.phi_rad), float(cmd.theta_rad), float(cmd.zddot_m_s2), float(cmd.psidot_rad_s)
    )  # fmt: skip
    table = np.array([pack_model(model)])
    law = inner_law(
        state, cmds, meas, np.array([float(model.speed_kt)]), table, float(model.speed_kt),
        p, dt_s, float(stick_min_pct), float(stick_max_pct),
    )  # fmt: skip
    u, u_raw, od, eta_dd, z_dd, saturated, new = law
    out = InnerOutput(np.array(u), np.array(u_raw), np.array(od), np.array(eta_dd), z_dd, saturated)
    return out, new


# The law's parameter products (``_gains``), formed once per (params, dt) in the order the
# law's expressions associate them, so that the results are those of the written-out
# formulas bit for bit. Indices into the tuple:
(_WC2, _KC, _KP_R, _WR2, _KI_R, _KP_Q, _WQ2, _KI_Q, _ALPHA_YAW, _TAU_YAW, _KP_Y, _KI_Y,
 _KP_Z, _KI_Z, _EMAX, _COL_EFF, _HEAVE_ON, _HB0, _HB1, _HB2, _HA1, _HA2) = range(22)  # fmt: skip
N_GAINS = 22

_gains_cache: list[tuple[InnerLoopParams, float, tuple[float, ...]]] = []


def _gains(p: InnerLoopParams, dt_s: float) -> tuple[float, ...]:
    """The law's parameter products (layout above), cached on the identity of ``p`` and
    on ``dt_s``."""
    if _gains_cache:
        cp, cdt, g = _gains_cache[0]
        if cp is p and cdt == dt_s:
            return g
    wc, zc = p.att_cmd_wn_rad_s, p.att_cmd_zeta
    zf = p.att_zeta
    wr, wq = p.roll_wn_rad_s, p.pitch_wn_rad_s
    wy, wz = p.yaw_wn_rad_s, p.zdot_wn_rad_s
    w = p.heave_mode_wn_rad_s
    heave = (
        (1.0, *_heave_coefficients(w, p.heave_mode_zeta, p.heave_comp_zeta, dt_s))
        if w > 0.0
        else (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # heave_compensator's bypass
    )
    g = tuple(
        float(v)
        for v in (
            wc * wc,  # command model: wc^2, 2 zeta_c wc
            2.0 * zc * wc,
            2.0 * zf * wr,  # roll PID: 2 zeta wr, wr^2, wr^2 w_i
            wr * wr,
            wr * wr * p.att_int_rad_s,
            2.0 * zf * wq,  # pitch: the same
            wq * wq,
            wq * wq * p.att_int_rad_s,
            1.0 - math.exp(-dt_s / p.yaw_cmd_tau_s),  # yaw command filter
            p.yaw_cmd_tau_s,
            2.0 * wy,  # yaw-rate PI
            wy * wy,
            2.0 * wz,  # vertical-speed PI
            wz * wz,
            p.zdot_err_max_m_s,
            p.heave_col_eff,
            *heave,  # on (1/0), b0, b1, b2, a1, a2
        )
    )
    _gains_cache[:] = [(p, dt_s, g)]
    return g


def pack_model(model: ScheduledModel) -> list[float]:
    """The part of ``model`` the law uses, flat (``fcs.schedule.PACKED_*`` layout)."""
    out: list[float] = (
        model.A[0:6].ravel().tolist()
        + model.B[0:6].ravel().tolist()
        + model.x_trim.tolist()
        + model.u_trim_pct.tolist()
    )
    return out


# Kernel signatures, as numba's type strings (explicit: compiled, or loaded from the cache,
# when the module is imported, so no step waits for a compile).
_T = "UniTuple(float64, {})"


@nb.njit(f"{_T.format(4)}(UniTuple({_T.format(5)}, 4))", cache=True)
def solve4(a: tuple[tuple[float, ...], ...]) -> tuple[float, float, float, float]:
    """x with G x = b for the augmented rows ``a`` = [G | b] (4 rows of 5 numbers).

    Gaussian elimination with partial pivoting (the first largest pivot, as LAPACK's dgesv,
    which ``numpy.linalg.solve`` calls, picks it; multipliers by the pivot's reciprocal),
    written out for 4 x 4. Agrees with ``numpy.linalg.solve`` to rounding, not bit for bit
    (LAPACK's kernels order the sums otherwise). A zero pivot raises
    ``numpy.linalg.LinAlgError`` as numpy does."""
    r0, r1, r2, r3 = a
    # column 0: pivot, then eliminate it from rows 1-3
    m0, m1, m2, m3 = abs(r0[0]), abs(r1[0]), abs(r2[0]), abs(r3[0])
    if m1 > m0 and m1 >= m2 and m1 >= m3:
        r0, r1 = r1, r0
    elif m2 > m0 and m2 > m1 and m2 >= m3:
        r0, r2 = r2, r0
    elif m3 > m0 and m3 > m1 and m3 > m2:
        r0, r3 = r3, r0
    a00 = r0[0]
    if a00 == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    inv = 1.0 / a00
    a01, a02, a03, b0 = r0[1], r0[2], r0[3], r0[4]
    f = r1[0] * inv
    a11, a12, a13, b1 = r1[1] - f * a01, r1[2] - f * a02, r1[3] - f * a03, r1[4] - f * b0
    f = r2[0] * inv
    a21, a22, a23, b2 = r2[1] - f * a01, r2[2] - f * a02, r2[3] - f * a03, r2[4] - f * b0
    f = r3[0] * inv
    a31, a32, a33, b3 = r3[1] - f * a01, r3[2] - f * a02, r3[3] - f * a03, r3[4] - f * b0
    # column 1
    m1, m2, m3 = abs(a11), abs(a21), abs(a31)
    if m2 > m1 and m2 >= m3:
        a11, a12, a13, b1, a21, a22, a23, b2 = a21, a22, a23, b2, a11, a12, a13, b1
    elif m3 > m1 and m3 > m2:
        a11, a12, a13, b1, a31, a32, a33, b3 = a31, a32, a33, b3, a11, a12, a13, b1
    if a11 == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    inv = 1.0 / a11
    f = a21 * inv
    a22, a23, b2 = a22 - f * a12, a23 - f * a13, b2 - f * b1
    f = a31 * inv
    a32, a33, b3 = a32 - f * a12, a33 - f * a13, b3 - f * b1
    # column 2
    if abs(a32) > abs(a22):
        a22, a23, b2, a32, a33, b3 = a32, a33, b3, a22, a23, b2
    if a22 == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    f = a32 * (1.0 / a22)
    a33, b3 = a33 - f * a23, b3 - f * b2
    if a33 == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    # back substitution
    x3 = b3 / a33
    x2 = (b2 - a23 * x3) / a22
    x1 = (b1 - a12 * x2 - a13 * x3) / a11
    x0 = (b0 - a01 * x1 - a02 * x2 - a03 * x3) / a00
    return x0, x1, x2, x3


_RO = "Array(float64, {}, 'C', readonly=True)"
_LAW_SIG = (
    f"Tuple(({_T.format(12)}, {_T.format(4)}, {_T.format(4)}, {_T.format(3)}, {_T.format(3)},"
    " float64, boolean))("
    f"{_T.format(12)},"  # InnerState's fields, in order
    f"{_T.format(4)},"  # phi_c, theta_c, Zddot_c, psidot_c
    f"{_T.format(12)},"  # euler, omega_B, v_air_B, v_N
    f"{_T.format(N_GAINS)},"  # _gains
    f"{_RO.format(1)},"  # schedule speeds (kt)
    f"{_RO.format(2)},"  # packed schedule (PACKED_*), a row a speed
    "float64, float64, float64, float64)"  # airspeed (kt), dt_s, stick_min_pct, stick_max_pct
)


@nb.njit(_LAW_SIG, cache=True)
def _law(
    x: tuple[float, ...],
    c: tuple[float, float, float, float],
    y: tuple[float, ...],
    k: tuple[float, ...],
    speeds: npt.NDArray[np.float64],
    packed: npt.NDArray[np.float64],
    speed_kt: float,
    dt_s: float,
    lo: float,
    hi: float,
) -> tuple[
    tuple[float, ...],
    tuple[float, float, float, float],
    tuple[float, float, float, float],
    tuple[float, float, float],
    tuple[float, float, float],
    float,
    bool,
]:
    """The law (module doc) on plain numbers: see :func:`inner_law`. Compiled ahead (an
    explicit signature, ``cache=True``: importing the module loads it, the first step pays
    no compile); ``_law.py_func`` is the same code in Python (the equivalence test's
    reference)."""
    (phi_m0, phi_m_dot0, theta_m0, theta_m_dot0, psidot_m0, zdot_m0, int_phi, int_theta,
     int_psidot, int_zdot, heave_s1, heave_s2) = x  # fmt: skip
    phi_c, theta_c, zddot_c, psidot_c = c
    phi, theta, psi, p_, q_, r_, va0, va1, va2, vn0, vn1, vn2 = y

    # --- command models (advanced first: semi-implicit Euler)
    wc2, kc = k[_WC2], k[_KC]
    a_phi = wc2 * (phi_c - phi_m0) - kc * phi_m_dot0
    phi_m_dot = phi_m_dot0 + a_phi * dt_s
    phi_m = phi_m0 + phi_m_dot * dt_s
    a_phi = wc2 * (phi_c - phi_m) - kc * phi_m_dot
    a_th = wc2 * (theta_c - theta_m0) - kc * theta_m_dot0
    theta_m_dot = theta_m_dot0 + a_th * dt_s
    theta_m = theta_m0 + theta_m_dot * dt_s
    a_th = wc2 * (theta_c - theta_m) - kc * theta_m_dot
    psidot_m = psidot_m0 + k[_ALPHA_YAW] * (psidot_c - psidot_m0)
    psidot_m_dot = (psidot_c - psidot_m) / k[_TAU_YAW]
    zdot = vn2
    emax = k[_EMAX]
    zdot_m = min(max(zdot_m0 + zddot_c * dt_s, zdot - emax), zdot + emax)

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
    phi_dd = a_phi + k[_KP_R] * (phi_m_dot - ed0) + k[_WR2] * e_phi + k[_KI_R] * int_phi
    th_dd = a_th + k[_KP_Q] * (theta_m_dot - ed1) + k[_WQ2] * e_th + k[_KI_Q] * int_theta
    psi_dd = psidot_m_dot + k[_KP_Y] * e_r + k[_KI_Y] * int_psidot
    z_dd_raw = zddot_c + k[_KP_Z] * e_z + k[_KI_Z] * int_zdot
    # heave_compensator, transposed direct form II (tied by tests/fcs/test_fast_equivalence.py)
    if k[_HEAVE_ON] != 0.0:
        z_dd = k[_HB0] * z_dd_raw + heave_s1
        h1 = k[_HB1] * z_dd_raw - k[_HA1] * z_dd + heave_s2
        h2 = k[_HB2] * z_dd_raw - k[_HA2] * z_dd
    else:
        z_dd, h1, h2 = z_dd_raw, 0.0, 0.0

    # omega_dot_des = W^-1 (eta_dd - Wdot omega)
    g0 = phi_dd - (wd01 * q_ + wd02 * r_)
    g1 = th_dd - (wd11 * q_ + wd12 * r_)
    g2 = psi_dd - (wd21 * q_ + wd22 * r_)
    od0 = g0 - st * g2
    od1 = cf * g1 + sf * ct * g2
    od2 = -sf * g1 + cf * ct * g2

    # --- the model at this airspeed: Schedule.at's interpolation, elementwise
    n = speeds.shape[0]
    if n == 1:
        m = packed[0].copy()
    else:
        v = speed_kt
        if v <= speeds[0]:
            i, f = 0, 0.0
        elif v >= speeds[n - 1]:
            i, f = n - 2, 1.0
        else:
            i = 0
            while speeds[i + 1] <= v:  # the last speed <= v (bisect_right - 1)
                i += 1
            f = (v - speeds[i]) / (speeds[i + 1] - speeds[i])
        m = (1.0 - f) * packed[i] + f * packed[i + 1]

    # --- inversion of the quasi-static model: rows u v w p q r of A dxi
    xt = PACKED_X
    d0, d1, d2, d3 = va0 - m[xt], va1 - m[xt + 1], va2 - m[xt + 2], p_ - m[xt + 3]
    d4, d5, d6, d7 = q_ - m[xt + 4], r_ - m[xt + 5], phi - m[xt + 6], theta - m[xt + 7]
    fr = np.empty(6)
    for j in range(6):
        o = PACKED_A + 8 * j
        fr[j] = (m[o] * d0 + m[o + 1] * d1 + m[o + 2] * d2 + m[o + 3] * d3
                 + m[o + 4] * d4 + m[o + 5] * d5 + m[o + 6] * d6 + m[o + 7] * d7)  # fmt: skip
    fv0, fv1, fv2, fw0, fw1, fw2 = fr[0], fr[1], fr[2], fr[3], fr[4], fr[5]
    # R = body-to-NED (probe.rot_body_to_ned); R3 its third row; v_B = R^T v_N
    r30, r31, r32 = -st, sf * ct, cf * ct
    vb0 = ct * cp * vn0 + ct * sp * vn1 + r30 * vn2
    vb1 = (sf * st * cp - cf * sp) * vn0 + (sf * st * sp + cf * cp) * vn1 + r31 * vn2
    vb2 = (cf * st * cp + sf * sp) * vn0 + (cf * st * sp - sf * cp) * vn1 + r32 * vn2
    f_z = (r30 * (fv0 + (q_ * vb2 - r_ * vb1)) + r31 * (fv1 + (r_ * vb0 - p_ * vb2))
           + r32 * (fv2 + (p_ * vb1 - q_ * vb0)))  # fmt: skip
    # [B_pqr; R3 B_uvw] du = rhs, the collective's heave column scaled by heave_col_eff
    b = PACKED_B
    du0, du1, du2, du3 = solve4(
        (
            (m[b + 12], m[b + 13], m[b + 14], m[b + 15], od0 - fw0),
            (m[b + 16], m[b + 17], m[b + 18], m[b + 19], od1 - fw1),
            (m[b + 20], m[b + 21], m[b + 22], m[b + 23], od2 - fw2),
            (
                r30 * m[b] + r31 * m[b + 4] + r32 * m[b + 8],
                r30 * m[b + 1] + r31 * m[b + 5] + r32 * m[b + 9],
                (r30 * m[b + 2] + r31 * m[b + 6] + r32 * m[b + 10]) * k[_COL_EFF],
                r30 * m[b + 3] + r31 * m[b + 7] + r32 * m[b + 11],
                z_dd - f_z,
            ),
        )
    )
    t = PACKED_U
    raw = (m[t] + du0, m[t + 1] + du1, m[t + 2] + du2, m[t + 3] + du3)
    u = (
        min(max(raw[0], lo), hi),
        min(max(raw[1], lo), hi),
        min(max(raw[2], lo), hi),
        min(max(raw[3], lo), hi),
    )
    saturated = u[0] != raw[0] or u[1] != raw[1] or u[2] != raw[2] or u[3] != raw[3]

    if not saturated:
        int_phi = int_phi + e_phi * dt_s
        int_theta = int_theta + e_th * dt_s
        int_psidot = int_psidot + e_r * dt_s
        int_zdot = int_zdot + e_z * dt_s
    new = (phi_m, phi_m_dot, theta_m, theta_m_dot, psidot_m, zdot_m, int_phi, int_theta,
           int_psidot, int_zdot, h1, h2)  # fmt: skip
    return new, u, raw, (od0, od1, od2), (phi_dd, th_dd, psi_dd), z_dd, saturated


InnerLaw = tuple[
    tuple[float, float, float, float],  # sticks after clipping (lat, lon, col, ped), %
    tuple[float, float, float, float],  # before clipping
    tuple[float, float, float],  # omega_dot_des, rad/s^2
    tuple[float, float, float],  # eta_ddot_des, rad/s^2
    float,  # Zddot_des (after the heave compensator), m/s^2
    bool,  # saturated
    InnerState,
]


def inner_law(
    state: InnerState,
    cmd: tuple[float, float, float, float],
    meas: tuple[float, ...],
    speeds_kt: npt.NDArray[np.float64],
    packed: npt.NDArray[np.float64],
    speed_kt: float,
    p: InnerLoopParams,
    dt_s: float,
    stick_min_pct: float = STICK_MIN_PCT,
    stick_max_pct: float = STICK_MAX_PCT,
) -> InnerLaw:
    """The law of :func:`inner_step` on plain numbers (the FCS step's form).

    ``cmd`` = (phi_c, theta_c, Zddot_c, psidot_c) (rad, m/s^2 NED down, rad/s); ``meas`` the
    12 floats euler (phi, theta, psi), omega_B (p, q, r), v_air_B, v_N; ``speeds_kt``,
    ``packed`` a schedule's table (``Schedule.packed_table``), interpolated at ``speed_kt``
    as ``Schedule.at`` does. Runs the compiled kernel ``_law``: the 3-vector algebra written
    out (W^-1 in closed form, omega = W^-1 etadot, 3-2-1: [[1, 0, -st], [0, cf, sf ct],
    [0, -sf, cf ct]]), the 6 x 8 product and the 4 x 4 solve (:func:`solve4`) in plain
    loops."""
    s = state
    new, u, raw, od, edd, z_dd, saturated = _law(
        (s.phi_m, s.phi_m_dot, s.theta_m, s.theta_m_dot, s.psidot_m, s.zdot_m, s.int_phi,
         s.int_theta, s.int_psidot, s.int_zdot, s.heave_s1, s.heave_s2),
        cmd, meas, _gains(p, dt_s), speeds_kt, packed, speed_kt, dt_s, stick_min_pct,
        stick_max_pct,
    )  # fmt: skip
    return u, raw, od, edd, z_dd, saturated, InnerState(*new)
