"""The FCS step: planner -> outer loop -> inner loop, with the refuelling modes.

``FcsCore(params, schedule).step(own, drogue, dt_s) -> (ActuatorCommand, FcsTelemetry)``.
The core holds its whole state in one ``FcsState`` (``core.state``) and reads time only from
the messages (``own.time_us``), so the same object runs in-process, in lockstep SIL and in
real-time SIL: no clocks, sockets or globals. Commands ``arm()``, ``approach()`` and
``breakaway()`` are latched and act on the next step.

Phases (``link.messages.RefuelPhase``) and what the loops do:

===============  ======================================================================
STANDBY          not armed: attitude hold at the trim attitude, vertical speed damped to
                 zero (Zddot_c = -K_dZ Zdot), yaw rate 0. Arm -> STATION_KEEP.
STATION_KEEP     outer loop on a constant closure c_hold (the nominal start, 5 m behind,
                 or the measured offset: ``planner.closure_from_measured``).
APPROACH         outer loop on the approach profile (``fcs.planner``); the probe reaching
                 the drogue plane (along-track closure >= 0) -> CONTACT, the docking error
                 estimate ||x_P - x_D|| is latched at that instant (interpolated between
                 the two steps that straddle the plane).
CONTACT          the profile continues to the seat depth and holds (the predictive law
                 still flies the probe tip).
BREAKAWAY        minimum-jerk back-off to c_hold, then STATION_KEEP. Forced when the drogue
                 telemetry is older than ``modes.drogue_timeout_s``; with no drogue at all the
                 loops fall back to the STANDBY hold.
===============  ======================================================================

Autonomous default (``modes.auto_arm``, ``modes.auto_approach``): arm on the first step with
drogue telemetry and approach after ``modes.approach_delay_s`` (0: from t = 0); each happens
once per core.

Drogue telemetry arrives at its own rate (docs/design.md: 50 Hz against 100 Hz): between samples
the last one is extrapolated at constant acceleration to the own-ship time.

Trim attitude theta_bar, phi_bar of eq. 2: captured as the attitude at engagement and, with
``outer.trim_adapt``, refined by a first-order filter (``outer.trim_tau_s``) of the value that
makes eq. 2 hold for the measured acceleration: theta_bar = theta + atan(a_fwd / g),
phi_bar = phi - atan(a_lat cos(theta - theta_bar) / g). On the full helicopter eq. 2 is only
approximate (the measured forward acceleration in the approach is ~0.7 g tan(theta -
theta_0); the trim bank moves with power through the tail-rotor side force), so the estimate
acts as an integral of the acceleration error that absorbs the model error; the default
tau = 1 s (``fcs/data/fcs.toml``) follows the 6 s approach, 5 s did not and left a lateral
error at contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numba as nb
import numpy as np

from fcs.inner_loop import (
    KT_TO_M_S,
    STICK_MAX_PCT,
    STICK_MIN_PCT,
    InnerState,
    inner_law,
    inner_reset,
)
from fcs.outer_loop import (
    G_M_S2,
    OuterCommand,
    attitude_from_acceleration,
    closure_error_t,
    outer_command_xyz,
)
from fcs.params import FcsParams, InnerLoopParams, load_params
from fcs.planner import (
    ApproachSegment,
    BackoffSegment,
    DroguePlan,
    HoldSegment,
    Segment,
    backoff_duration_s,
)
from fcs.predictive import (
    DOB_D_E,
    DOB_D_N,
    DOB_ZERO,
    DobState,
    KfState,
    brake_distance_m,
    brake_time_s,
    dob_step,
    kf_at,
    kf_gain,
    kf_update,
    pitch_ff_accel,
    pitch_ff_step,
    predicted_miss,
    roll_ff_accel,
    roll_ff_step,
)
from fcs.probe import rot_body_to_ned
from fcs.schedule import Schedule
from fcs.servo_comp import Coeffs, CompState, comp_coeffs, comp_rest, comp_step
from link.messages import ActuatorCommand, DrogueState, OwnShipState, RefuelPhase

Vec3 = tuple[float, float, float]
_ZERO3: Vec3 = (0.0, 0.0, 0.0)
# terminal guidance [EST]: the longest time to go over which a miss is predicted (s), and
# the depth of the abort-decision window before the last point that can still stop (m)
ABORT_T_GO_S = 0.6
ABORT_WINDOW_M = 0.5
# the shortest pre-contact hold before a commit, and the closure ramp of the final run-in (s)
COMMIT_MIN_HOLD_S = 0.5
# a re-attempt after an abort starts once the point the loops hold (the CG plus the probe
# lever, below: not the tip, which the attitudes swing by +-0.5 m) has stayed at the retreat
# point across the track within 0.5 m and 0.5 m/s for 1 s (along it the paper's slow loop
# wanders +-1 m); after 1 s of hold whatever the offset, a re-attempt in light turbulence
# started 3-6 m off and ended 11 m off the drogue. Judged on the tip, and for 2 s, it almost
# never started: light turbulence with aborts forced (PR_ABORT_M 0.5), seeds 7 / 11 / 13, 100
# runs each, docked within three attempts 44 / 47 / 37 % (first pass 43 / 47 / 37 %); on
# the held point for 1 s and with the lever below 78 / 77 / 68 % (docs/turbulence.md, "Making
# the re-attempt happen")
RETRY_SETTLE_M = 0.5
RETRY_SETTLE_M_S = 0.5
RETRY_SETTLE_S = 1.0
# after a stop, the probe lever the loops fly eases from the one latched when the closing
# ended to the probe's at the planned attitude with this time constant. Latched for good,
# the 10 deg of heading the yaw steering had left at an abort put the tip 1.7 m across the
# track from the retreat point for the whole hold (moderate, seed 7, run 0, an abort forced
# with PR_ABORT_M 1). The same light-turbulence runs as above, the lever latched / eased at
# 1 s / 4 s: 68 / 71 / 65 %, 78 / 77 / 68 %, 75 / 77 / 65 %
LEVER_EASE_S = 1.0
# the separation guard (every law with terminal guidance): a probe more than this far across
# the track from the drogue (radially, measured) while tracking has lost it. The FCS breaks
# away and the episode is over; no re-attempt. Measured (moderate, 100 runs of seed 7, the
# predictive law at 1.0 m/s closure): the runs that docked never exceeded 2.7 m vertically,
# the four that lost the drogue (the tanker climbing or sinking at 4-5 m/s while the
# aircraft chased the hose; rotor drooping to 71-81 %) went 20-84 m off and one diverged
SEPARATION_LOST_M = 5.0
# ... and gives up when it has not within 15 s of the retreat (the paper's laws, 1.5 m rms of
# lateral station-keeping error in light turbulence, never do)
RETRY_SETTLE_TMO_S = 15.0
TURN_COORD_MAX_RAD = math.radians(4.0)
# the yaw steering of the probe tip at most ``[predictive] yaw_steer_max_deg`` off the planned
# heading (fcs.toml: why 12 deg), with full authority up to 2 deg short of it, tapered to none
# at it (a taper from 0 deg took half the steering away 4 deg off: moderate turbulence
# 22/30 -> 24/30 with the late taper)
STEER_TAPER_RAD = math.radians(2.0)
# the predictive law's bank at most 25 deg (docs/turbulence.md: in moderate turbulence the
# trim estimate plus the 20 deg tilt asked 30 deg, 15 % more thrust than level flight)
MAX_BANK_RAD = math.radians(25.0)
COMMIT_RAMP_S = 0.5


def _t3(a: Any) -> Vec3:
    """Any sequence of three numbers (tuple, array (3,)) as a tuple of floats."""
    x, y, z = a
    return (float(x), float(y), float(z))


def predictive_command(
    a_ref: Vec3,
    e: Vec3,
    e_dot: Vec3,
    kp: Vec3,
    kd: Vec3,
    psi_c: float,
    theta_bar: float,
    phi_bar: float,
    max_tilt: float,
    max_zddot: float,
    fwd_max: float = 0.0,
) -> OuterCommand:
    """The outer loop of the predictive law: the PD of eq. 8 as ``outer_command_xyz``, but the
    tilt limit shared with the along-track axis first (heading axes), so a lateral demand at
    the limit cannot take the authority a stop needs. ``fwd_max`` (m/s^2, 0: the tilt limit's)
    bounds the forward acceleration alone: a stop keeps the whole tilt."""
    a0 = a_ref[0] + kd[0] * e_dot[0] + kp[0] * e[0]
    a1 = a_ref[1] + kd[1] * e_dot[1] + kp[1] * e[1]
    a2 = a_ref[2] + kd[2] * e_dot[2] + kp[2] * e[2]
    a_max = G_M_S2 * math.tan(max_tilt)
    c, s = math.cos(psi_c), math.sin(psi_c)
    fwd = a0 * c + a1 * s
    lat = -a0 * s + a1 * c
    fwd = min(max(fwd, -a_max), min(fwd_max, a_max) if fwd_max > 0.0 else a_max)
    lat_max = math.sqrt(max(a_max * a_max - fwd * fwd, 0.0))
    lat = min(max(lat, -lat_max), lat_max)
    a0, a1 = fwd * c - lat * s, fwd * s + lat * c
    a2 = min(max(a2, -max_zddot), max_zddot)
    theta_c, phi_c = attitude_from_acceleration(a0, a1, psi_c, theta_bar, phi_bar, G_M_S2)
    # the bank itself limited, not only its share above the trim estimate (which follows the
    # gusts with a 1 s filter): 30 deg of bank in moderate turbulence asked 15 % more thrust
    # than level flight, the collective hit its stop, the rotor drooped and the aircraft sank
    phi_c = min(max(phi_c, -MAX_BANK_RAD), MAX_BANK_RAD)
    return OuterCommand(phi_c, theta_c, a2, 0.0, (a0, a1, a2))


def _rdd_xbar(R: np.ndarray, w: Vec3, wd: Vec3, xbar: Vec3) -> Vec3:
    """R'' xbar = R ([wd]x + [w]x [w]x) xbar (fcs.probe.rot_ddot), in scalars (the step's
    kernel code, on a rotation matrix R (3, 3))."""
    r0, r1, r2 = R.tolist()
    out: Vec3 = _rdd_xbar_rows((tuple(r0), tuple(r1), tuple(r2)), w, wd, xbar)
    return out


_V3 = "UniTuple(float64, 3)"


@nb.njit(f"{_V3}(UniTuple({_V3}, 3), {_V3}, {_V3}, {_V3})", cache=True)
def _rdd_xbar_rows(r: tuple[Vec3, Vec3, Vec3], w: Vec3, wd: Vec3, xbar: Vec3) -> Vec3:
    """``_rdd_xbar`` with R given by its rows ``r[i][j]``."""
    w0, w1, w2 = w
    d0, d1, d2 = wd
    b0, b1, b2 = xbar
    c0, c1, c2 = w1 * b2 - w2 * b1, w2 * b0 - w0 * b2, w0 * b1 - w1 * b0
    v0 = (d1 * b2 - d2 * b1) + (w1 * c2 - w2 * c1)
    v1 = (d2 * b0 - d0 * b2) + (w2 * c0 - w0 * c2)
    v2 = (d0 * b1 - d1 * b0) + (w0 * c1 - w1 * c0)
    return (
        r[0][0] * v0 + r[0][1] * v1 + r[0][2] * v2,
        r[1][0] * v0 + r[1][1] * v1 + r[1][2] * v2,
        r[2][0] * v0 + r[2][1] * v1 + r[2][2] * v2,
    )


_GEOMETRY_SIG = (
    f"Tuple(({_V3}, {_V3}, {_V3}, {_V3}, {_V3}, {_V3}, float64, float64, float64))("
    f"{_V3}, {_V3}, {_V3}, {_V3}, {_V3},"  # euler, omega_B, p_N, v_N, v_air_B
    f"{_V3}, {_V3}, {_V3}, {_V3}, float64, boolean,"  # xbar; drogue p, v, a, age, present
    f"{_V3}, float64)"  # previous omega_B, time since it (0: none)
)


@nb.njit(_GEOMETRY_SIG, cache=True)
def _geometry(
    euler: Vec3,
    omega: Vec3,
    p_N: Vec3,
    v_N: Vec3,
    v_air: Vec3,
    xbar: Vec3,
    d_p: Vec3,
    d_v: Vec3,
    d_a: Vec3,
    age_s: float,
    has_drogue: bool,
    omega_prev: Vec3,
    h_s: float,
) -> tuple[Vec3, Vec3, Vec3, Vec3, Vec3, Vec3, float, float, float]:
    """The step's measured geometry, compiled (numba, ``cache=True``, explicit signature:
    loaded when the module is imported): probe tip x_P = x + R xbar and xdot_P = xdot +
    R (omega x xbar) (eq. 7; ``fcs.probe``), the last drogue sample extrapolated at
    constant acceleration by ``age_s`` (when > 0), R'' xbar with omegadot the backward
    difference over ``h_s`` (0 when h_s <= 0), probe minus drogue, its along-track rate and
    norm, the true airspeed (kt, ``inner_loop.airspeed_kt``). Without a drogue the drogue
    terms are zeros. Returns (x_P, xdot_P, x_D, xdot_D, R'' xbar, x_P - x_D, closure rate,
    ||x_P - x_D||, airspeed_kt)."""
    phi, theta, psi = euler
    w0, w1, w2 = omega
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    R = (
        (ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp),
        (ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp),
        (-st, sf * ct, cf * ct),
    )
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    b0, b1, b2 = xbar
    p_P = (
        p_N[0] + (r00 * b0 + r01 * b1 + r02 * b2),
        p_N[1] + (r10 * b0 + r11 * b1 + r12 * b2),
        p_N[2] + (r20 * b0 + r21 * b1 + r22 * b2),
    )
    c0, c1, c2 = w1 * b2 - w2 * b1, w2 * b0 - w0 * b2, w0 * b1 - w1 * b0
    v_P = (
        v_N[0] + (r00 * c0 + r01 * c1 + r02 * c2),
        v_N[1] + (r10 * c0 + r11 * c1 + r12 * c2),
        v_N[2] + (r20 * c0 + r21 * c1 + r22 * c2),
    )
    if h_s > 0:
        wd = ((w0 - omega_prev[0]) / h_s, (w1 - omega_prev[1]) / h_s, (w2 - omega_prev[2]) / h_s)
    else:
        wd = (0.0, 0.0, 0.0)
    rdd = _rdd_xbar_rows(R, omega, wd, xbar)
    if has_drogue:
        p0, p1, p2 = d_p
        v0, v1, v2 = d_v
        if age_s > 0.0:
            a0, a1, a2 = d_a
            p0 = p0 + v0 * age_s + 0.5 * a0 * age_s * age_s
            p1 = p1 + v1 * age_s + 0.5 * a1 * age_s * age_s
            p2 = p2 + v2 * age_s + 0.5 * a2 * age_s * age_s
            v0, v1, v2 = v0 + a0 * age_s, v1 + a1 * age_s, v2 + a2 * age_s
        e0, e1, e2 = p_P[0] - p0, p_P[1] - p1, p_P[2] - p2
        closure = v_P[0] - v0
    else:
        p0 = p1 = p2 = v0 = v1 = v2 = 0.0
        e0 = e1 = e2 = 0.0
        closure = 0.0
    va0, va1, va2 = v_air
    v_kt = math.sqrt(va0 * va0 + va1 * va1 + va2 * va2) / KT_TO_M_S
    return (
        p_P, v_P, (p0, p1, p2), (v0, v1, v2), rdd, (e0, e1, e2), closure,
        math.sqrt(e0 * e0 + e1 * e1 + e2 * e2), v_kt,
    )  # fmt: skip


@dataclass(frozen=True, slots=True)
class _Consts:
    """What the step needs of one parameter set, converted once."""

    params: FcsParams
    xbar: Vec3
    kp: Vec3
    kd: Vec3
    kd_z: float
    tilt_rad: float
    max_zddot: float
    drogue_timeout_s: float
    probe_law: bool  # outer.controller == "probe" or "predictive" (the probe-aware geometry)
    predictive: bool  # outer.controller == "predictive"
    terminal: bool  # terminal guidance on (the predictive law, or attempts > 1)
    kf_K: tuple[tuple[float, float, float], ...]
    pkp: Vec3
    pkd: Vec3
    pff: Vec3
    turn_coord: float
    k_psi: float
    pitch_ff: float
    roll_ff: float
    tip_vz_wn: float  # rad/s, 0: the tip's rotational vertical rate unfiltered
    steer_max: float  # rad: the yaw steering's heading limit
    fwd_max: float  # m/s^2: the predictive law's forward acceleration limit (0: the tilt's)
    servo_abt: tuple[float, float, float] | None  # servo compensation (a, b, tau); None: off
    inner: InnerLoopParams  # the inner loop's parameters (the predictive law's faster ones)


@dataclass(frozen=True, slots=True)
class FcsTelemetry:
    """What the FCS reports each step (ground station, logs, campaign histories).

    e_N_m / e_dot_N_m_s: the paper's error e = (x_P* - x_D*) - (x_P - x_D) (eq. 10) and its
    rate, for either controller; e_law_N_m: the error the active law feeds back (the CG's
    for the standard law). p_PD_N_m: probe tip minus drogue (NED, the FCS's estimate);
    closure_rate_m_s: its along-track rate (+ = closing). rdd_xbar_N_m_s2: R'' xbar from the
    measured rates and a backward-difference omegadot (for delta_R).
    """

    time_us: int
    phase: RefuelPhase
    controller: str
    docking_error_m: float  # ||x_P - x_D|| now (0 when no drogue)
    contact_error_m: float | None  # latched at the CONTACT transition
    p_PD_N_m: Vec3
    closure_rate_m_s: float
    e_N_m: Vec3
    e_dot_N_m_s: Vec3
    e_law_N_m: Vec3
    c_ref_N_m: Vec3
    phi_c_rad: float
    theta_c_rad: float
    zddot_c_m_s2: float
    psidot_c_rad_s: float
    a_c_N_m_s2: Vec3
    theta_bar_rad: float
    phi_bar_rad: float
    rdd_xbar_N_m_s2: Vec3
    airspeed_kt: float
    stick_saturated: bool
    drogue_age_s: float | None
    t_dock_planned_s: float | None
    attempt: int = 0  # approaches started (the current one included)
    predicted_miss_m: float | None = None  # predictive law: miss at the plane, as predicted


@dataclass(frozen=True, slots=True)
class FcsState:
    """Everything the FCS remembers between steps."""

    phase: RefuelPhase = RefuelPhase.STANDBY
    engaged: bool = False  # inner loop initialised
    inner: InnerState = field(default_factory=InnerState)
    theta_bar_rad: float = 0.0
    phi_bar_rad: float = 0.0
    euler_ref_rad: Vec3 = _ZERO3  # planned attitude Psi* (captured at arm)
    segment: Segment | None = None
    drogue_plan: DroguePlan | None = None
    c_hold_N_m: Vec3 = _ZERO3
    drogue: DrogueState | None = None
    t_arm_s: float | None = None
    auto_armed: bool = False
    auto_approached: bool = False
    contact_error_m: float | None = None
    last_omega_B_rad_s: Vec3 | None = None
    last_time_us: int | None = None
    last_c_PD_N_m: Vec3 | None = None  # probe minus drogue at the previous step
    pending: tuple[str, ...] = ()
    # attempts and terminal guidance (fcs.predictive module doc)
    attempts: int = 0
    final: bool = False  # committed: closing from the pre-contact point
    t_hold_s: float | None = None  # pre-contact hold (or post-abort station keeping) since
    abort_stage: int = 0  # breakaway: 0 none, 1 braking, 2 retreating, 3 holding (no drogue)
    retreat_N_m: Vec3 = _ZERO3  # where a breakaway retreats to (the standoff or pre-contact)
    aborted: bool = False  # the breakaway was the terminal guidance's abort (re-attempt)
    t_settle_s: float | None = None  # post-abort hold: settled at the retreat point since
    separation_lost: bool = False  # the separation guard tripped: broken away, no re-attempt
    lever_N_m: Vec3 | None = None  # predictive law, not closing: the probe's latched lever
    kf: KfState | None = None  # drogue estimate (predictive law)
    dob: DobState = DOB_ZERO  # disturbance observer (predictive law)
    tip_vz_f_m_s: float | None = None  # predictive: the tip's rotational vz, low-passed
    servo_comp: CompState | None = None  # servo compensation's filter (fcs.servo_comp)


def _advance(
    st: FcsState,
    inner: InnerState,
    drogue: DrogueState | None,
    theta_bar_rad: float,
    phi_bar_rad: float,
    last_c_PD_N_m: Vec3 | None,
    last_omega_B_rad_s: Vec3,
    last_time_us: int,
    kf: KfState | None,
    dob: DobState,
    tip_vz_f_m_s: float | None,
    servo_comp: CompState | None,
) -> FcsState:
    """``replace(st, ...)`` of the fields every step changes, as one constructor call with
    every field named (cheaper than ``dataclasses.replace``, docs/performance.md; the
    equivalence test checks that it carries every other field over)."""
    return FcsState(
        phase=st.phase,
        engaged=st.engaged,
        inner=inner,
        theta_bar_rad=theta_bar_rad,
        phi_bar_rad=phi_bar_rad,
        euler_ref_rad=st.euler_ref_rad,
        segment=st.segment,
        drogue_plan=st.drogue_plan,
        c_hold_N_m=st.c_hold_N_m,
        drogue=drogue,
        t_arm_s=st.t_arm_s,
        auto_armed=st.auto_armed,
        auto_approached=st.auto_approached,
        contact_error_m=st.contact_error_m,
        last_omega_B_rad_s=last_omega_B_rad_s,
        last_time_us=last_time_us,
        last_c_PD_N_m=last_c_PD_N_m,
        pending=st.pending,
        attempts=st.attempts,
        final=st.final,
        t_hold_s=st.t_hold_s,
        abort_stage=st.abort_stage,
        retreat_N_m=st.retreat_N_m,
        aborted=st.aborted,
        t_settle_s=st.t_settle_s,
        separation_lost=st.separation_lost,
        lever_N_m=st.lever_N_m,
        kf=kf,
        dob=dob,
        tip_vz_f_m_s=tip_vz_f_m_s,
        servo_comp=servo_comp,
    )


@dataclass(frozen=True, slots=True)
class _Drogue:
    p: Vec3
    v: Vec3
    age_s: float


class FcsCore:
    """The FCS as a pure step function over an explicit ``FcsState`` (see module doc)."""

    def __init__(
        self,
        params: FcsParams | None = None,
        schedule: Schedule | None = None,
        state: FcsState | None = None,
    ) -> None:
        self.params = load_params() if params is None else params
        self.schedule = Schedule.load() if schedule is None else schedule
        self.state = FcsState() if state is None else state
        self._kc: _Consts | None = None
        self._miss: float | None = None  # the last step's predicted miss (telemetry)
        self._xbar_ref: tuple[tuple[Vec3, Vec3], Vec3] | None = None
        self._servo_c: tuple[tuple[tuple[float, float, float], float], Coeffs] | None = None

    @property
    def episode_over(self) -> bool:
        """Every attempt has been aborted, or the aircraft has not settled at the retreat
        point within RETRY_SETTLE_TMO_S of an abort: the FCS holds there and will not approach
        again by itself; or the separation guard has tripped (``SEPARATION_LOST_M``)."""
        st = self.state
        if st.separation_lost:
            return True
        if st.phase != RefuelPhase.STATION_KEEP or st.t_hold_s is None:
            return False
        if st.attempts >= self.params.modes.max_attempts:
            return True
        # or the aircraft could not settle at the retreat point: no re-attempt from there
        t_now = None if st.last_time_us is None else st.last_time_us * 1e-6
        return (
            st.t_settle_s is None and t_now is not None and t_now - st.t_hold_s > RETRY_SETTLE_TMO_S
        )

    # ------------------------------------------------------------------ commands
    def arm(self) -> bool:
        """Request STATION_KEEP (from STANDBY). Returns False when not applicable."""
        if self.state.phase != RefuelPhase.STANDBY:
            return False
        self._latch("arm")
        return True

    def approach(self) -> bool:
        """Request APPROACH (from STATION_KEEP, or together with a pending arm)."""
        if self.state.phase != RefuelPhase.STATION_KEEP and "arm" not in self.state.pending:
            return False
        self._latch("approach")
        return True

    def breakaway(self) -> bool:
        """Request BREAKAWAY (from STATION_KEEP, APPROACH or CONTACT)."""
        if self.state.phase not in (
            RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH, RefuelPhase.CONTACT
        ):  # fmt: skip
            return False
        self._latch("breakaway")
        return True

    def set_param(self, param_id: str, value: float) -> float:
        """Ground-station PARAM_SET: bounds enforced (ParamError); returns the stored value."""
        self.params = self.params.set(param_id, value)
        return self.params.get(param_id)

    def _latch(self, cmd: str) -> None:
        self.state = replace(self.state, pending=(*self.state.pending, cmd))

    # ------------------------------------------------------------------ the step
    def step(
        self, own: OwnShipState, drogue: DrogueState | None, dt_s: float
    ) -> tuple[ActuatorCommand, FcsTelemetry]:
        """One FCS cycle at ``own.time_us`` (see module doc).

        Hot path (100 Hz in every loop that flies the FCS): two compiled kernels (numba,
        loaded at import: ``_geometry`` for the measured geometry, ``inner_law`` for the
        inner loop: schedule interpolation, inversion, 4 x 4 solve), the rest Python floats
        and tuples (a numpy call on a 3-vector costs more than the arithmetic; the
        planner's ``at_tuple`` gives the numbers of its ``at``), the state rebuilt once per
        step (``_advance``), the gains converted once per parameter set. The step's cost
        and its parts: ``aar bench loop``, docs/performance.md. Elementwise sums give
        numpy's numbers bit for bit; the 3 x 3 and 6 x 8 products and the 4 x 4 solve
        agree with numpy's BLAS and LAPACK to rounding only (measured on three dockings:
        sticks within 5e-13 % replayed on the same inputs, 4e-11 % in closed loop,
        docking errors within 3e-13 m)."""
        st = self.state
        prm = self.params
        kc = self._consts()
        t_s = own.time_us * 1e-6
        phi, theta, psi = _t3(own.euler_rad)

        if not st.engaged:
            st = replace(
                st,
                engaged=True,
                inner=inner_reset((phi, theta, psi), own.omega_B_rad_s, own.v_N_m_s),
                theta_bar_rad=theta,
                phi_bar_rad=phi,
                euler_ref_rad=(phi, theta, psi),
            )

        # ---- measured geometry (_geometry): probe tip, drogue estimate (the last sample
        # extrapolated at constant acceleration), R'' xbar, probe minus drogue, airspeed
        drogue_last = st.drogue if drogue is None else drogue
        wprev, t_prev = st.last_omega_B_rad_s, st.last_time_us
        h = 0.0 if wprev is None or t_prev is None else (own.time_us - t_prev) * 1e-6
        w_own = own.omega_B_rad_s
        if drogue_last is None:
            age = 0.0
            d_p = d_v = d_a = _ZERO3
        else:
            age = (own.time_us - drogue_last.time_us) * 1e-6
            d_p, d_v, d_a = drogue_last.p_N_m, drogue_last.v_N_m_s, drogue_last.a_N_m_s2
        p_P, v_P, dp, dv, rdd, p_PD_t, closure, dock_err, V_kt = _geometry(
            own.euler_rad, w_own, own.p_N_m, own.v_N_m_s, own.v_air_B_m_s, kc.xbar, d_p, d_v,
            d_a, age, drogue_last is not None, _ZERO3 if wprev is None else wprev, h,
        )  # fmt: skip
        dr = None if drogue_last is None else _Drogue(dp, dv, age)
        drogue_ok = dr is not None and age <= kc.drogue_timeout_s
        # a lost drogue, dead-reckoned at its last velocity: what a breakaway backs off from
        dr_dead = None
        if drogue_last is not None and not drogue_ok:
            p0, v0 = drogue_last.p_N_m, drogue_last.v_N_m_s
            dr_dead = _Drogue(
                (p0[0] + v0[0] * age, p0[1] + v0[1] * age, p0[2] + v0[2] * age), _t3(v0), age
            )
        # the tip's rotational vertical rate (omega x lever, NED down), low-passed (predictive)
        tip_vz = 0.0
        tip_vz_f = None
        if kc.predictive and kc.tip_vz_wn > 0.0:
            tip_vz = v_P[2] - float(own.v_N_m_s[2])
            f0 = st.tip_vz_f_m_s
            tip_vz_f = tip_vz if f0 is None else f0 + (tip_vz - f0) * min(dt_s * kc.tip_vz_wn, 1.0)
        kf = st.kf
        a_D_est = _ZERO3
        if kc.predictive and drogue_last is not None:
            # drogue estimator (fcs.predictive): the new sample, then the estimate now
            if drogue is not None:
                kf = kf_update(kf, drogue.time_us, drogue.p_N_m, drogue.v_N_m_s,
                               drogue.a_N_m_s2, kc.kf_K)  # fmt: skip
            assert kf is not None
            dp, dv, a_D_est = kf_at(kf, own.time_us)
            dr = _Drogue(dp, dv, age)

        # ---- modes
        st, last_c = self._modes(
            st, t_s, (phi, theta, psi), p_P, v_P, dr if drogue_ok else None, a_D_est, dr_dead,
            (own.p_N_m, own.v_N_m_s),
        )  # fmt: skip
        if not drogue_ok and st.phase == RefuelPhase.BREAKAWAY and dr_dead is not None:
            dr, drogue_ok = dr_dead, True  # the back-off flies on the dead-reckoned drogue
            a_D_est = _ZERO3

        # ---- trim-attitude estimate for eq. 2
        theta_bar, phi_bar = self._trim_estimate(
            st, phi, theta, psi, own.a_N_m_s2, dt_s,
            prm.predictive.trim_tau_s if kc.predictive else prm.outer.trim_tau_s,
        )  # fmt: skip

        # ---- planner + outer loop
        e_probe = e_probe_dot = e_law = c_ref = _ZERO3
        seg, plan = st.segment, st.drogue_plan
        oc: OuterCommand
        if (
            st.phase != RefuelPhase.STANDBY
            and seg is not None
            and plan is not None
            and dr is not None
            and drogue_ok
        ):
            # planner.reference(t_s, seg, plan, psi*) as tuples; psidot* = 0
            c_ref, c_dot, c_ddot = seg.at_tuple(t_s)
            _pD, _vD, a_D = plan.at_tuple(t_s)
            dp0 = dr.p[0]  # along track: the distance to the plane (steering, final gain)
            # the closure error of the probe tip (eq. 10): e = c* - (x_P - x_D), and its rate
            e_probe, e_probe_dot = closure_error_t(c_ref, c_dot, p_P, v_P, dr.p, dr.v)
            # - Rddot* xbar = 0 (constant Psi*)
            a_ref = (c_ddot[0] + a_D[0], c_ddot[1] + a_D[1], c_ddot[2] + a_D[2])
            kp, kd = kc.kp, kc.kd
            # the tip steering (below): closing on the drogue and on through the FCS's
            # contact, not while stopping, retreating or holding (a brake's pitch-up lifted
            # the tip 2.9 m above the drogue and the steering's dive that followed lost 40 m
            # of height). The FCS's contact is its estimate crossing the plane, which can
            # come before the true crossing: dropping the steering there let the nose fall
            # 7 deg with the probe 1 cm short, and it met the plane 0.68 m off
            # (tests/fcs/test_contact_keeps_steering.py)
            steering = (
                kc.predictive
                and st.phase in (RefuelPhase.APPROACH, RefuelPhase.CONTACT)
                and -(p_P[0] - dp0) < prm.predictive.steer_m
            )
            if kc.predictive:
                # the drogue's estimated acceleration fed forward, the gust's push on the
                # airframe (disturbance observer) taken out
                d0, d1 = st.dob[DOB_D_N], st.dob[DOB_D_E]
                f0, f1, f2 = kc.pff
                ip = kc.inner
                a_pitch = pitch_ff_accel(st.dob, ip.att_cmd_wn_rad_s, ip.att_cmd_zeta)
                a_roll = roll_ff_accel(st.dob, ip.att_cmd_wn_rad_s, ip.att_cmd_zeta)
                if not steering:
                    # stopping, retreating or holding: the vertical channel holds the probe
                    # at the planned attitude (below), so no tip motion to feed forward
                    a_pitch = a_roll = 0.0
                a_ref = (
                    c_ddot[0] + f0 * a_D_est[0] - d0,
                    c_ddot[1] + f1 * a_D_est[1] - d1,
                    c_ddot[2]
                    + f2 * a_D_est[2]
                    + kc.pitch_ff * kc.xbar[0] * a_pitch
                    - kc.roll_ff * kc.xbar[1] * a_roll,
                )
                kp, kd = kc.pkp, kc.pkd
                fg = prm.predictive.final_gain
                if fg != 1.0 and -(p_P[0] - dp0) < prm.predictive.final_gain_m:
                    # the last metres: the offset then is the miss (lateral and vertical)
                    kp = (kp[0], fg * kp[1], kp[2])
                    kd = (kd[0], math.sqrt(fg) * kd[1], kd[2])
            if kc.probe_law:
                e, e_dot = e_probe, e_probe_dot
                if tip_vz_f is not None:
                    # the vertical rate with the tip's rotational part low-passed: its 2-5 Hz
                    # jitter in turbulence is the attitude loops', which the collective
                    # cannot follow (fcs.toml [predictive] tip_vz_wn_rad_s)
                    e_dot = (e_dot[0], e_dot[1], e_dot[2] + (tip_vz - tip_vz_f))
                if kc.predictive and not steering:
                    # stopping, retreating or holding: the loops fly the CG, the probe on a
                    # lever latched when the closing ended (the tip's offset from the CG
                    # then), not the tip. A brake's 6-10 deg pitch-up lifts the 9.4 m probe's
                    # tip 1-1.6 m and moves it aft, the retreat's pitch-down the other way, and
                    # chasing that with the aircraft ran the collective from stop to stop,
                    # drooped the rotor to 83 % and swung the pitch from +16 to -20 deg: in
                    # calm air the aircraft sank 5-20 m below the drogue after a breakaway
                    # (docs/turbulence.md, "Breaking away")
                    lever = st.lever_N_m
                    if lever is None:
                        po = own.p_N_m
                        lever = (p_P[0] - po[0], p_P[1] - po[1], p_P[2] - po[2])
                        lever = (float(lever[0]), float(lever[1]), float(lever[2]))
                        st = replace(st, lever_N_m=lever)
                    elif st.abort_stage != 1:
                        # once the closure is stopped, the lever eases to the probe's at the
                        # planned attitude (LEVER_EASE_S): latched as it was, the heading a
                        # closing tip's yaw steering had left held the tip off the track
                        lp = self._xbar_N_at(st.euler_ref_rad, kc.xbar)
                        f = min(dt_s / LEVER_EASE_S, 1.0)
                        lever = (
                            lever[0] + f * (lp[0] - lever[0]),
                            lever[1] + f * (lp[1] - lever[1]),
                            lever[2] + f * (lp[2] - lever[2]),
                        )
                        st = replace(st, lever_N_m=lever)
                    px, py, pz = _t3(own.p_N_m)
                    vx, vy, vz = _t3(own.v_N_m_s)
                    e, e_dot = closure_error_t(
                        (c_ref[0] - lever[0], c_ref[1] - lever[1], c_ref[2] - lever[2]),
                        c_dot, (px, py, pz), (vx, vy, vz), dr.p, dr.v,
                    )  # fmt: skip
                elif st.lever_N_m is not None:
                    st = replace(st, lever_N_m=None)
            else:
                # standard law (eq. 3): the CG's planned closure, probe at the planned attitude
                x0, x1, x2 = self._xbar_N_at(st.euler_ref_rad, kc.xbar)
                g0, g1, g2 = c_ref[0] - x0, c_ref[1] - x1, c_ref[2] - x2
                px, py, pz = _t3(own.p_N_m)
                vx, vy, vz = _t3(own.v_N_m_s)
                e, e_dot = closure_error_t(
                    (g0, g1, g2), c_dot, (px, py, pz), (vx, vy, vz), dr.p, dr.v
                )
            e_law = e
            if kc.predictive:
                if st.abort_stage:  # stopping the closure: the along-track loop stiffer
                    kp = (prm.predictive.brake_kp_x, kp[1], kp[2])
                    kd = (prm.predictive.brake_kd_x, kd[1], kd[2])
                oc = predictive_command(
                    a_ref, e, e_dot, kp, kd, float(st.euler_ref_rad[2]), theta_bar, phi_bar,
                    kc.tilt_rad, kc.max_zddot, kc.fwd_max,
                )  # fmt: skip
            else:
                oc = outer_command_xyz(
                    a_ref, e, e_dot, kp, kd, float(st.euler_ref_rad[2]), 0.0,
                    theta_bar, phi_bar, kc.tilt_rad, kc.max_zddot, G_M_S2,
                )  # fmt: skip
            if kc.predictive and (kc.turn_coord > 0.0 or kc.k_psi > 0.0):
                # coordinated turn (psidot = a_lat / V) and a weak hold of the planned heading
                psi_r = float(st.euler_ref_rad[2])
                cr, sr = math.cos(psi_r), math.sin(psi_r)
                a_lat = -oc.a_c_N_m_s2[0] * sr + oc.a_c_N_m_s2[1] * cr
                v_g = max(math.hypot(float(own.v_N_m_s[0]), float(own.v_N_m_s[1])), 10.0)
                dpsi = (psi_r - psi + math.pi) % (2.0 * math.pi) - math.pi
                r_tc = kc.turn_coord * a_lat / v_g
                if r_tc * dpsi < 0.0:
                    # the turn may take the nose at most TURN_COORD_MAX_RAD off the planned
                    # heading: beyond, the sideslip's drag and side force cost the power the
                    # vertical channel needs (measured: 14 deg off, a 15 m sink)
                    r_tc *= max(0.0, 1.0 - abs(dpsi) / TURN_COORD_MAX_RAD)
                r_yaw = r_tc + kc.k_psi * dpsi
                ky = prm.predictive.yaw_steer_1_s
                if ky > 0.0 and steering:
                    # steer the probe tip with the nose: a yaw of e / xbar_x moves the tip by
                    # e, through the yaw loop's faster response. The error is the one across
                    # the tanker's track (north, the drogue plane's axis): across the planned
                    # heading, the along-track plan error leaked into it at a crab angle
                    # (12 deg: 0.4 m of a 2 m along-track lag)
                    r_st = (ky * e[1] + prm.predictive.yaw_steer_d * e_dot[1]) / (
                        kc.xbar[0] * max(math.cos(psi), 0.5)
                    )
                    if r_st * dpsi < 0.0:
                        # at most yaw_steer_max_deg off the planned heading: the steering is
                        # for the tip's last decimetres, a gross offset is the lateral loop's
                        r_st *= min(max((kc.steer_max - abs(dpsi)) / STEER_TAPER_RAD, 0.0), 1.0)
                    r_yaw += r_st
                oc = replace(oc, psidot_c_rad_s=r_yaw)
            theta_ff_c = oc.theta_c_rad
            ksp = prm.predictive.pitch_steer
            if kc.predictive and ksp > 0.0 and steering:
                # steer the probe tip vertically with the pitch attitude (a nose-down pitch
                # of e_z / xbar_x moves the tip down by e_z); the tip's pitch feed-forward to
                # the vertical channel sees only the along-track loop's pitch
                lim = math.radians(prm.predictive.pitch_steer_max_deg)
                d_th = -(ksp * e[2] + prm.predictive.pitch_steer_d * e_dot[2]) / kc.xbar[0]
                d_th = min(max(d_th, -lim), lim)
                oc = replace(oc, theta_c_rad=oc.theta_c_rad + d_th)
        else:
            zdd = min(max(-kc.kd_z * float(own.v_N_m_s[2]), -kc.max_zddot), kc.max_zddot)
            oc = OuterCommand(phi_bar, theta_bar, zdd, 0.0, (0.0, 0.0, zdd))
            theta_ff_c = oc.theta_c_rad

        dob = st.dob
        if kc.predictive:
            ip = kc.inner
            dob = pitch_ff_step(dob, theta_ff_c, ip.att_cmd_wn_rad_s, ip.att_cmd_zeta, dt_s)
            dob = roll_ff_step(dob, oc.phi_c_rad, ip.att_cmd_wn_rad_s, ip.att_cmd_zeta, dt_s)
            dob = dob_step(
                dob, (oc.a_c_N_m_s2[0], oc.a_c_N_m_s2[1]),
                (float(own.a_N_m_s2[0]), float(own.a_N_m_s2[1])), ip.att_cmd_wn_rad_s,
                ip.att_cmd_zeta, prm.predictive.dob_tau_s, dt_s,
            )  # fmt: skip

        # ---- inner loop
        speeds, table = self.schedule.packed_table()
        u, _raw, _od, _edd, _zdd, saturated, inner = inner_law(
            st.inner, (oc.phi_c_rad, oc.theta_c_rad, oc.zddot_c_m_s2, oc.psidot_c_rad_s),
            (*own.euler_rad, *w_own, *own.v_air_B_m_s, *own.v_N_m_s), speeds, table, V_kt,
            kc.inner, dt_s,
        )  # fmt: skip

        sc = st.servo_comp
        if kc.servo_abt is not None:
            # the inverse of the plant's primary servos ahead of them (fcs.servo_comp)
            cf = self._servo_coeffs(kc.servo_abt, dt_s)
            if sc is None:
                sc = comp_rest(cf, u)
            (c0, c1, c2), sc = comp_step(cf, sc, u)
            lo, hi = STICK_MIN_PCT, STICK_MAX_PCT
            u = (min(max(c0, lo), hi), min(max(c1, lo), hi), min(max(c2, lo), hi), u[3])

        # ---- telemetry
        t_dock = seg.t_dock_s if isinstance(seg, ApproachSegment) else None
        self.state = _advance(
            st, inner, drogue_last, theta_bar, phi_bar, last_c, _t3(w_own), own.time_us, kf, dob,
            tip_vz_f, sc,
        )  # fmt: skip
        cmd = ActuatorCommand(
            time_us=own.time_us, step=own.step, lat_pct=u[0], lon_pct=u[1],
            col_pct=u[2], ped_pct=u[3], throttle_pct=100.0,
        )  # fmt: skip
        tel = FcsTelemetry(
            time_us=own.time_us,
            phase=st.phase,
            controller=prm.outer.controller,
            docking_error_m=dock_err,
            contact_error_m=st.contact_error_m,
            p_PD_N_m=p_PD_t,
            closure_rate_m_s=closure,
            e_N_m=e_probe,
            e_dot_N_m_s=e_probe_dot,
            e_law_N_m=e_law,
            c_ref_N_m=c_ref,
            phi_c_rad=oc.phi_c_rad,
            theta_c_rad=oc.theta_c_rad,
            zddot_c_m_s2=oc.zddot_c_m_s2,
            psidot_c_rad_s=oc.psidot_c_rad_s,
            a_c_N_m_s2=oc.a_c_N_m_s2,
            theta_bar_rad=theta_bar,
            phi_bar_rad=phi_bar,
            rdd_xbar_N_m_s2=rdd,
            airspeed_kt=V_kt,
            stick_saturated=saturated,
            drogue_age_s=None if dr is None else age,
            t_dock_planned_s=t_dock,
            attempt=st.attempts,
            predicted_miss_m=self._miss,
        )
        return cmd, tel

    def _consts(self) -> _Consts:
        """Per-parameter-set constants of the step (recomputed when ``params`` changes)."""
        prm = self.params
        kc = self._kc
        if kc is None or kc.params is not prm:
            kc = _Consts(
                params=prm,
                xbar=_t3(prm.probe.xbar_B_m),
                kp=_t3(prm.outer.kp),
                kd=_t3(prm.outer.kd),
                kd_z=float(prm.outer.kd[2]),
                tilt_rad=math.radians(prm.outer.max_tilt_deg),
                max_zddot=prm.outer.max_zddot_m_s2,
                drogue_timeout_s=prm.modes.drogue_timeout_s,
                probe_law=prm.outer.controller in ("probe", "predictive"),
                predictive=prm.outer.controller == "predictive",
                terminal=prm.outer.controller == "predictive" or prm.modes.max_attempts > 1,
                kf_K=(  # the drogue filter's gain (a Riccati solve): the predictive law only
                    kf_gain(
                        prm.predictive.kf_jerk,
                        prm.predictive.kf_pos_noise_m,
                        prm.predictive.kf_vel_noise_m_s,
                        prm.predictive.kf_acc_noise_m_s2,
                    )
                    if prm.outer.controller == "predictive"
                    else (_ZERO3, _ZERO3, _ZERO3)
                ),
                pkp=_t3(prm.predictive.kp),
                pff=_t3(prm.predictive.ff),
                turn_coord=prm.predictive.turn_coord,
                pitch_ff=prm.predictive.pitch_ff,
                roll_ff=prm.predictive.roll_ff,
                tip_vz_wn=prm.predictive.tip_vz_wn_rad_s,
                steer_max=math.radians(prm.predictive.yaw_steer_max_deg),
                fwd_max=prm.predictive.fwd_accel_max_m_s2,
                servo_abt=(
                    (prm.inner.servo_a_s2, prm.inner.servo_b_s, prm.inner.servo_comp_tau_s)
                    if prm.inner.servo_comp_tau_s > 0.0
                    else None
                ),
                inner=(
                    replace(
                        prm.inner,
                        att_cmd_wn_rad_s=prm.predictive.att_cmd_wn_rad_s,
                        roll_wn_rad_s=prm.predictive.roll_wn_rad_s,
                        yaw_cmd_tau_s=prm.predictive.yaw_cmd_tau_s,
                        yaw_wn_rad_s=prm.predictive.yaw_wn_rad_s,
                    )
                    if prm.outer.controller == "predictive"
                    else prm.inner
                ),
                k_psi=prm.predictive.heading_gain_1_s,
                pkd=_t3(prm.predictive.kd),
            )
            self._kc = kc
        return kc

    def _servo_coeffs(self, abt: tuple[float, float, float], dt_s: float) -> Coeffs:
        """The servo compensator's biquad at this period, cached."""
        key = (abt, dt_s)
        c = self._servo_c
        if c is None or c[0] != key:
            c = (key, comp_coeffs(abt[0], abt[1], abt[2], dt_s))
            self._servo_c = c
        return c[1]

    def _xbar_N_at(self, euler_ref: Vec3, xbar: Vec3) -> Vec3:
        """R(euler_ref) xbar, cached: the planned attitude is fixed per engagement."""
        key = (euler_ref, xbar)
        c = self._xbar_ref
        if c is None or c[0] != key:
            c = (key, _t3(rot_body_to_ned(euler_ref) @ np.array(xbar)))
            self._xbar_ref = c
        return c[1]

    # ------------------------------------------------------------------ helpers
    def _trim_estimate(
        self,
        st: FcsState,
        phi: float,
        theta: float,
        psi: float,
        a_N: Vec3,
        dt_s: float,
        tau_s: float,
    ) -> tuple[float, float]:
        """(theta_bar, phi_bar) after this step's update (module doc)."""
        if not self.params.outer.trim_adapt:
            return st.theta_bar_rad, st.phi_bar_rad
        c, s = math.cos(psi), math.sin(psi)
        a0, a1 = float(a_N[0]), float(a_N[1])
        a_fwd = a0 * c + a1 * s
        a_lat = -a0 * s + a1 * c
        th_obs = theta + math.atan(a_fwd / G_M_S2)
        ph_obs = phi - math.atan(a_lat * math.cos(theta - th_obs) / G_M_S2)
        k = 1.0 - math.exp(-dt_s / tau_s)
        return (
            st.theta_bar_rad + k * (th_obs - st.theta_bar_rad),
            st.phi_bar_rad + k * (ph_obs - st.phi_bar_rad),
        )

    def _modes(
        self,
        st: FcsState,
        t_s: float,
        euler: Vec3,
        p_P: Vec3,
        v_P: Vec3,
        dr: _Drogue | None,
        a_D: Vec3 = _ZERO3,
        dr_dead: _Drogue | None = None,
        cg: tuple[Any, Any] | None = None,
    ) -> tuple[FcsState, Vec3 | None]:
        """The mode logic; returns the new state and the probe-drogue offset measured now
        (the next step's ``last_c_PD_N_m``, stored by the caller). ``a_D``: the drogue's
        estimated acceleration (predictive law; zeros otherwise); ``cg``: the aircraft's
        position and velocity (NED), for the point the loops hold on a latched lever."""
        prm = self.params
        self._miss = None
        pending = list(st.pending)
        if prm.modes.auto_arm and not st.auto_armed and st.phase == RefuelPhase.STANDBY and dr:
            pending.insert(0, "arm")
            st = replace(st, auto_armed=True)
        measured_c: Vec3 | None = None
        measured_c_dot: Vec3 | None = None
        if dr is not None:
            measured_c = (p_P[0] - dr.p[0], p_P[1] - dr.p[1], p_P[2] - dr.p[2])
        if pending and dr is not None:
            measured_c_dot = (v_P[0] - dr.v[0], v_P[1] - dr.v[1], v_P[2] - dr.v[2])
        for cmd in pending:
            if cmd == "arm" and st.phase == RefuelPhase.STANDBY and dr is not None:
                assert measured_c is not None
                if prm.planner.closure_from_measured:
                    c_hold = measured_c
                else:
                    c_hold = prm.planner.initial_closure_N_m
                st = replace(
                    st,
                    phase=RefuelPhase.STATION_KEEP,
                    t_arm_s=t_s,
                    euler_ref_rad=euler,
                    drogue_plan=DroguePlan(t_s, dr.p, prm.planner.tanker_speed_m_s),
                    c_hold_N_m=c_hold,
                    segment=HoldSegment(c_hold),
                )
            elif cmd == "approach" and st.phase == RefuelPhase.STATION_KEEP:
                st = self._start_approach(st, t_s)
            elif cmd == "breakaway" and st.phase in (
                RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH, RefuelPhase.CONTACT
            ):  # fmt: skip
                st = self._start_backoff(st, t_s, measured_c, measured_c_dot)
        if st.pending:
            st = replace(st, pending=())

        if (
            prm.modes.auto_approach
            and not st.auto_approached
            and st.phase == RefuelPhase.STATION_KEEP
            and st.t_arm_s is not None
            and t_s - st.t_arm_s >= prm.modes.approach_delay_s - 1e-9
        ):
            st = replace(self._start_approach(st, t_s), auto_approached=True)
        kc = self._consts()
        if kc.terminal and dr is not None and measured_c is not None:
            mcd = (v_P[0] - dr.v[0], v_P[1] - dr.v[1], v_P[2] - dr.v[2])
            if (
                not st.separation_lost
                and st.phase
                in (RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH, RefuelPhase.BREAKAWAY)
                and math.hypot(measured_c[1], measured_c[2]) > SEPARATION_LOST_M
            ):
                # the separation guard: the drogue is lost; break away (or go on breaking
                # away) and end the episode
                if st.phase != RefuelPhase.BREAKAWAY:
                    st = self._start_backoff(st, t_s, measured_c, mcd)
                st = replace(st, separation_lost=True)
            else:
                hp, hp_dot = measured_c, mcd
                lv = st.lever_N_m
                if lv is not None and cg is not None:
                    # the loops fly the CG on the lever (stopping, retreating, holding)
                    (q0, q1, q2), (w0, w1, w2) = _t3(cg[0]), _t3(cg[1])
                    hp = (q0 + lv[0] - dr.p[0], q1 + lv[1] - dr.p[1], q2 + lv[2] - dr.p[2])
                    hp_dot = (w0 - dr.v[0], w1 - dr.v[1], w2 - dr.v[2])
                st = self._terminal(st, t_s, measured_c, mcd, a_D, hp, hp_dot)

        # stale or missing drogue telemetry while tracking: break away, backing off from the
        # drogue dead-reckoned at its last velocity (own state only from here on)
        if dr is None and st.phase in (
            RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH, RefuelPhase.CONTACT
        ):  # fmt: skip
            if dr_dead is not None:
                mc = (p_P[0] - dr_dead.p[0], p_P[1] - dr_dead.p[1], p_P[2] - dr_dead.p[2])
                mcd = (v_P[0] - dr_dead.v[0], v_P[1] - dr_dead.v[1], v_P[2] - dr_dead.v[2])
                st = self._start_backoff(st, t_s, mc, mcd)
            else:
                st = replace(st, phase=RefuelPhase.BREAKAWAY, segment=None)

        if st.phase == RefuelPhase.APPROACH and measured_c is not None and measured_c[0] >= 0.0:
            # the docking instant lies between the last step and this one: interpolate the
            # probe-drogue offset linearly to the drogue plane (x = 0), as the plant judges it
            c_now = measured_c
            prev = st.last_c_PD_N_m
            if prev is not None and prev[0] < 0.0:
                f = -prev[0] / (c_now[0] - prev[0])
                c_now = (
                    prev[0] + f * (c_now[0] - prev[0]),
                    prev[1] + f * (c_now[1] - prev[1]),
                    prev[2] + f * (c_now[2] - prev[2]),
                )
            # numpy's norm (once per docking): the value the array code always gave
            st = replace(
                st, phase=RefuelPhase.CONTACT, contact_error_m=float(np.linalg.norm(c_now))
            )
        last_c = measured_c
        if st.phase == RefuelPhase.BREAKAWAY:
            if st.segment is None and dr is not None and measured_c is not None:
                c_dot = (v_P[0] - dr.v[0], v_P[1] - dr.v[1], v_P[2] - dr.v[2])
                st = self._start_backoff(st, t_s, measured_c, c_dot)
            seg = st.segment
            if st.abort_stage == 3 and dr is not None:  # the drogue is back: station keeping
                st = replace(st, phase=RefuelPhase.STATION_KEEP, abort_stage=0)
            elif isinstance(seg, BackoffSegment) and seg.done(t_s):
                if st.abort_stage == 1:  # stopped: back to the standoff (or pre-contact) point
                    c, cd, cdd = seg.at_tuple(t_s)
                    r = st.retreat_N_m
                    T = backoff_duration_s(float(c[0]), r[0], prm.planner.closure_rate_m_s)
                    st = replace(st, segment=BackoffSegment(t_s, c, cd, cdd, r, T), abort_stage=2)
                elif dr is None:  # retreated without a drogue: hold there on own state
                    st = replace(st, segment=HoldSegment(st.retreat_N_m), abort_stage=3)
                else:
                    st = replace(
                        st,
                        phase=RefuelPhase.STATION_KEEP,
                        segment=HoldSegment(st.retreat_N_m if st.abort_stage else st.c_hold_N_m),
                        abort_stage=0,
                        t_hold_s=t_s if st.aborted else None,
                        aborted=False,
                    )
        return st, last_c

    # ------------------------------------------------------------------ terminal guidance
    def _precontact(self) -> Vec3:
        return (-self.params.predictive.precontact_m, 0.0, 0.0)

    def _terminal(
        self,
        st: FcsState,
        t_s: float,
        c: Vec3,
        c_dot: Vec3,
        a_D: Vec3,
        hp: Vec3,
        hp_dot: Vec3,
    ) -> FcsState:
        """Pre-contact hold, commit, abort and re-attempt (fcs.predictive module doc). ``c``,
        ``c_dot``: the probe tip minus the drogue; ``hp``, ``hp_dot``: the same for the
        point the loops hold (the tip itself unless they fly the CG on a latched lever)."""
        prm = self.params
        pp = prm.predictive
        if st.phase == RefuelPhase.STATION_KEEP and st.attempts > 0 and st.t_hold_s is not None:
            # after an abort: a new attempt once the held point has settled at the retreat
            # point (within RETRY_SETTLE_M and RETRY_SETTLE_M_S of it for RETRY_SETTLE_S),
            # while attempts remain; the settling clock restarts whenever it has not
            seg = st.segment
            t_settle = st.t_settle_s
            if isinstance(seg, HoldSegment):
                h = seg.c_N_m
                off = math.hypot(hp[1] - h[1], hp[2] - h[2])
                if off > RETRY_SETTLE_M or math.hypot(hp_dot[1], hp_dot[2]) > RETRY_SETTLE_M_S:
                    t_settle = None
                elif t_settle is None:
                    t_settle = t_s
            if (
                st.attempts < prm.modes.max_attempts
                and not st.separation_lost
                and t_settle is not None
                and t_s - t_settle >= RETRY_SETTLE_S
                and t_s - st.t_hold_s <= RETRY_SETTLE_TMO_S
            ):
                return self._start_approach(st, t_s)
            return st if t_settle == st.t_settle_s else replace(st, t_settle_s=t_settle)
        if st.phase != RefuelPhase.APPROACH:
            return st
        seg = st.segment
        if not st.final:
            # to the pre-contact point, hold there, commit when the offset is small and still
            assert seg is not None
            if isinstance(seg, BackoffSegment):
                if not seg.done(t_s):
                    return st
                seg = HoldSegment(self._precontact())
                st = replace(st, segment=seg, t_hold_s=t_s)
            assert st.t_hold_s is not None
            held = t_s - st.t_hold_s
            still = (
                math.hypot(c[1], c[2]) <= pp.commit_m
                and math.hypot(c_dot[1], c_dot[2]) <= pp.commit_rate_m_s
            )
            if (still and held >= COMMIT_MIN_HOLD_S) or held >= pp.commit_timeout_s:
                c0 = _t3(seg.at_tuple(t_s)[0])
                seg = ApproachSegment(
                    t_s, c0, pp.final_rate_m_s, COMMIT_RAMP_S, COMMIT_RAMP_S,
                    prm.planner.seat_depth_m,
                )  # fmt: skip
                st = replace(st, segment=seg, final=True)
            return st
        # closing: the abort decision is taken in a window just before the last point from
        # which the probe can still stop short of the plane (braking distance plus margin);
        # the miss is predicted over the time to go, at most ABORT_T_GO_S ahead (further
        # ahead the loops still remove what a prediction would see)
        d = -c[0]
        v = max(c_dot[0], 0.0)
        d_min = brake_distance_m(v, pp.brake_m_s2) + pp.abort_margin_m
        t_go = min(d / max(v, 0.3), ABORT_T_GO_S)
        ly, lz, _t = predicted_miss((-t_go, c[1], c[2]), (1.0, c_dot[1], c_dot[2]), a_D)
        self._miss = math.hypot(ly, lz)
        if (
            d_min <= d <= d_min + ABORT_WINDOW_M
            and v <= pp.abort_max_closure_m_s
            and self._miss > pp.abort_m
        ):
            # brake along track from where the probe is and how fast it closes (the plan may
            # lag it); across the track the plan goes on (the measured offset is the miss)
            assert seg is not None
            cp, cpd, _cpdd = seg.at_tuple(t_s)
            Tb = brake_time_s(v, pp.brake_m_s2)
            c_stop = (c[0] + 0.5 * v * Tb, cp[1], cp[2])
            return replace(
                st,
                phase=RefuelPhase.BREAKAWAY,
                segment=BackoffSegment(
                    t_s, (c[0], cp[1], cp[2]), (v, cpd[1], cpd[2]), _ZERO3, c_stop, Tb
                ),
                abort_stage=1,
                retreat_N_m=self._precontact(),
                aborted=True,
                final=False,
            )
        return st

    def _start_approach(self, st: FcsState, t_s: float) -> FcsState:
        pl = self.params.planner
        assert st.segment is not None and st.drogue_plan is not None
        c0 = _t3(st.segment.at_tuple(t_s)[0])
        pp = self.params.predictive
        hold = self._consts().predictive and pp.commit_m > 0.0
        seg: Segment
        if hold:
            # transfer to the pre-contact point at about the planner's pace (min-jerk)
            c_pre = self._precontact()
            T = max(pl.align_s, 2.0 * abs(c_pre[0] - c0[0]) / pl.closure_rate_m_s)
            seg = BackoffSegment(t_s, c0, _ZERO3, _ZERO3, c_pre, T)
        else:
            rate = pp.final_rate_m_s if self._consts().predictive else pl.closure_rate_m_s
            seg = ApproachSegment(t_s, c0, rate, pl.closure_ramp_s, pl.align_s, pl.seat_depth_m)
        return replace(
            st,
            phase=RefuelPhase.APPROACH,
            segment=seg,
            attempts=st.attempts + 1,
            final=not hold,
            t_hold_s=None,
            t_settle_s=None,
        )

    def _start_backoff(
        self,
        st: FcsState,
        t_s: float,
        measured_c: Vec3 | None,
        measured_c_dot: Vec3 | None,
    ) -> FcsState:
        """A breakaway that separates: first stop the closure where the probe is (measured
        along track, the plan across it) with a min-jerk brake of peak ``brake_m_s2``, then
        retreat to the standoff (``c_hold``) and hold there (``_modes``); without any
        measurement, the old min-jerk back-off from the plan."""
        if measured_c is not None and measured_c_dot is not None:
            v = max(measured_c_dot[0], 0.0)
            if st.segment is not None:
                cp, cpd, _cpdd = st.segment.at_tuple(t_s)
            else:
                cp, cpd = measured_c, measured_c_dot
            Tb = brake_time_s(v, self.params.predictive.brake_m_s2)
            c0 = (measured_c[0], cp[1], cp[2])
            seg = BackoffSegment(
                t_s, _t3(c0), (v, cpd[1], cpd[2]), _ZERO3,
                (c0[0] + 0.5 * v * Tb, cp[1], cp[2]), Tb,
            )  # fmt: skip
            return replace(
                st,
                phase=RefuelPhase.BREAKAWAY,
                segment=seg,
                abort_stage=1,
                retreat_N_m=st.c_hold_N_m,
                aborted=False,
                final=False,
            )
        if st.segment is not None:
            c, cd, cdd = st.segment.at_tuple(t_s)
        else:
            return replace(st, phase=RefuelPhase.BREAKAWAY, segment=None)
        T = backoff_duration_s(float(c[0]), st.c_hold_N_m[0], self.params.planner.closure_rate_m_s)
        seg = BackoffSegment(t_s, _t3(c), _t3(cd), _t3(cdd), st.c_hold_N_m, T)
        return replace(st, phase=RefuelPhase.BREAKAWAY, segment=seg)
