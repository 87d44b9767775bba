"""The ``predictive`` law's pieces beyond the paper: a drogue estimator, a disturbance
observer, the miss predictor and the terminal guidance profile. Pure functions on tuples of
floats (the FCS step's form, ``fcs.core``), no clocks.

**Drogue estimator.** Per NED axis a Kalman filter on x = (p, v, a) with a white-jerk process
model (the drogue's motion in turbulence is dominated by the hose's lowest modes, about 1 rad/s,
plus the slow drift of the tanker: over one 20 ms telemetry interval a constant-acceleration
prediction is exact to third order) and measurements of all three (the tanker's stream:
relative GPS plus vision, docs/drogue.md §8)::

    F(h) = [[1, h, h^2/2], [0, 1, h], [0, 0, 1]],
    Q(h) = q [[h^5/20, h^4/8, h^3/6], [h^4/8, h^3/3, h^2/2], [h^3/6, h^2/2, h]],
    R = diag(sigma_p^2, sigma_v^2, sigma_a^2),

with the steady-state gain of the nominal 50 Hz stream (docs/design.md "Time"; discrete algebraic
Riccati equation, scipy) applied at every sample. A sample is stamped with its measurement time,
so its latency is taken out by the prediction from that stamp to the FCS step's time.

**Disturbance observer.** The horizontal acceleration the helicopter actually achieves
(own-ship a_N, measured) minus what the inner loop would achieve for the commanded
acceleration (the commanded acceleration through the inner loop's attitude command model: a
second-order filter at its wn and zeta) is the gust's push on the airframe, low-pass filtered
at ``dob_tau_s`` and subtracted from the next command (the classical DOB structure of Ohnishi;
e.g. Chen et al., "Disturbance-observer-based control and related methods", IEEE Trans. Ind.
Electron. 63(2), 2016).

**Miss prediction.** Where the probe tip will be relative to the drogue when it reaches the
drogue plane: with t_go = -c_x / max(closure rate, v_min), the lateral and vertical miss is
c_yz + cdot_yz t_go - a_D,yz t_go^2 / 2 (the probe-drogue offset, its rate, and the drogue's
estimated acceleration that the receiver has not yet followed).

**Terminal guidance** (``fcs.core`` modes): transfer to a pre-contact point ``precontact_m``
behind the drogue, hold there until the offset and its prediction are small (commit), close at
``final_rate_m_s`` and, while the probe is still farther than the braking distance from the
plane, abort when the predicted miss exceeds ``abort_m``: a brake segment first stops the
closure at ``brake_m_s2`` (min-jerk from the closure rate to rest), then a transfer back to the
pre-contact point, and a new attempt while attempts remain (``modes.max_attempts``).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Final

import numpy as np
import scipy.linalg as sla

Vec3 = tuple[float, float, float]
KfState = tuple[int, tuple[float, ...]]  # (time_us of the estimate, (p, v, a) x 3 axes)

NOMINAL_SAMPLE_S = 0.02  # 50 Hz drogue telemetry (docs/design.md "Time")
_R_FLOOR = (1e-4, 1e-3, 1e-2)  # m, m/s, m/s^2: a noise-free stream still gives a regular R


@lru_cache(maxsize=64)
def kf_gain(
    q_jerk: float, sigma_p: float, sigma_v: float, sigma_a: float, h: float = NOMINAL_SAMPLE_S
) -> tuple[tuple[float, float, float], ...]:
    """Steady-state Kalman gain K (3 x 3, rows p, v, a; columns the p, v, a innovations) of
    the per-axis filter (module doc) at sample interval ``h``. Cached (a tuple of floats: the
    Riccati solve was a thirtieth of a light-turbulence run, the same in every run)."""
    F = np.array([[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    Q = q_jerk * np.array(
        [
            [h**5 / 20.0, h**4 / 8.0, h**3 / 6.0],
            [h**4 / 8.0, h**3 / 3.0, h**2 / 2.0],
            [h**3 / 6.0, h**2 / 2.0, h],
        ]
    )
    sig = [max(s, f) for s, f in zip((sigma_p, sigma_v, sigma_a), _R_FLOOR, strict=True)]
    R = np.diag(np.square(sig))
    P = sla.solve_discrete_are(F.T, np.eye(3), Q, R)  # prior covariance
    K = P @ np.linalg.inv(P + R)
    r0, r1, r2 = ((float(row[0]), float(row[1]), float(row[2])) for row in K)
    return r0, r1, r2


# the filter's state layout: per axis (N, E, D) the position, velocity and acceleration,
# axis k at 3 k + KF_P, 3 k + KF_V, 3 k + KF_A
KF_P: Final = 0
KF_V: Final = 1
KF_A: Final = 2
KF_AXIS: Final = 3  # slots per axis


def kf_predict(x: tuple[float, ...], h: float) -> tuple[float, ...]:
    """The estimate ``x`` (p, v, a per axis) carried ``h`` seconds ahead."""
    out: list[float] = []
    hh = 0.5 * h * h
    for k in range(3):
        o = KF_AXIS * k
        p, v, a = x[o + KF_P], x[o + KF_V], x[o + KF_A]
        out += [p + v * h + a * hh, v + a * h, a]
    return tuple(out)


def kf_update(
    kf: KfState | None,
    t_us: int,
    p: Vec3,
    v: Vec3,
    a: Vec3,
    K: tuple[tuple[float, float, float], ...],
) -> KfState:
    """The filter after a sample (p, v, a) stamped ``t_us`` (the first sample initialises
    it; a sample not newer than the estimate is ignored)."""
    if kf is None:
        return t_us, (p[0], v[0], a[0], p[1], v[1], a[1], p[2], v[2], a[2])
    t0, x0 = kf
    if t_us <= t0:
        return kf
    xp = kf_predict(x0, (t_us - t0) * 1e-6)
    out: list[float] = []
    (k00, k01, k02), (k10, k11, k12), (k20, k21, k22) = K
    for k in range(3):
        o = KF_AXIS * k
        ip = p[k] - xp[o + KF_P]
        iv = v[k] - xp[o + KF_V]
        ia = a[k] - xp[o + KF_A]
        out += [
            xp[o + KF_P] + k00 * ip + k01 * iv + k02 * ia,
            xp[o + KF_V] + k10 * ip + k11 * iv + k12 * ia,
            xp[o + KF_A] + k20 * ip + k21 * iv + k22 * ia,
        ]
    return t_us, tuple(out)


def kf_at(kf: KfState, t_us: int) -> tuple[Vec3, Vec3, Vec3]:
    """(p, v, a) of the drogue estimate at ``t_us`` (constant acceleration from the
    estimate's time)."""
    t0, x0 = kf
    x = kf_predict(x0, (t_us - t0) * 1e-6)
    p = (x[KF_P], x[KF_AXIS + KF_P], x[2 * KF_AXIS + KF_P])
    v = (x[KF_V], x[KF_AXIS + KF_V], x[2 * KF_AXIS + KF_V])
    a = (x[KF_A], x[KF_AXIS + KF_A], x[2 * KF_AXIS + KF_A])
    return p, v, a


# --------------------------------------------------------------------------- DOB
# The DobState layout, slot by slot: the disturbance observer's inner-loop model x, xdot
# north and east, its disturbance estimate d (N, E); the pitch feed-forward's command model
# theta, thetadot and the last pitch command (:func:`pitch_ff_step`); the roll
# feed-forward's phi, phidot and the last roll command (:func:`roll_ff_step`). A flat tuple
# (the FCS step's state is plain floats), read by these names.
DOB_M_N: Final = 0  # disturbance observer's model: x, xdot north, east
DOB_MD_N: Final = 1
DOB_M_E: Final = 2
DOB_MD_E: Final = 3
DOB_D_N: Final = 4  # disturbance estimate north, east
DOB_D_E: Final = 5
DOB_TH: Final = 6  # pitch command model: theta, thetadot, last command
DOB_THD: Final = 7
DOB_TH_C: Final = 8
DOB_PH: Final = 9  # roll command model: phi, phidot, last command
DOB_PHD: Final = 10
DOB_PH_C: Final = 11
N_DOB: Final = 12
DobState = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
DOB_ZERO: DobState = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.nan, 0.0, 0.0, math.nan)


def dob_step(
    s: DobState,
    a_cmd_N: tuple[float, float],
    a_meas_N: tuple[float, float],
    wn: float,
    zeta: float,
    tau_s: float,
    dt: float,
) -> DobState:
    """One step of the disturbance observer (module doc): the inner-loop model driven by
    the last command, the filtered difference of the measured acceleration from it."""
    m0, md0, m1, md1, d0, d1 = s[DOB_M_N : DOB_D_E + 1]
    w2 = wn * wn
    c = 2.0 * zeta * wn
    mdd0 = w2 * (a_cmd_N[0] - m0) - c * md0
    mdd1 = w2 * (a_cmd_N[1] - m1) - c * md1
    md0 += dt * mdd0
    md1 += dt * mdd1
    m0 += dt * md0
    m1 += dt * md1
    k = 1.0 - math.exp(-dt / tau_s) if tau_s > 0.0 else 0.0
    d0 += k * ((a_meas_N[0] - m0) - d0)
    d1 += k * ((a_meas_N[1] - m1) - d1)
    return (m0, md0, m1, md1, d0, d1, *s[DOB_TH:])


def _model_accel(x: float, xd: float, xc: float, wn: float, zeta: float) -> float:
    """Angular acceleration of a second-order command model at (x, xd) driven by ``xc``."""
    if xc != xc:  # NaN: no command yet
        return 0.0
    return wn * wn * (xc - x) - 2.0 * zeta * wn * xd


def _model_step(
    x: float, xd: float, xc: float, x_c_new: float, wn: float, zeta: float, dt: float
) -> tuple[float, float, float]:
    """The command model one step on (explicit Euler, as the inner loop's), then the new
    command stored."""
    if xc != xc:
        return x_c_new, 0.0, x_c_new
    xd += dt * (wn * wn * (xc - x) - 2.0 * zeta * wn * xd)
    return x + dt * xd, xd, x_c_new


def pitch_ff_accel(s: DobState, wn: float, zeta: float) -> float:
    """Pitch acceleration (rad/s^2) of the inner loop's command model driven by the last pitch
    command: the probe tip, ``xbar_x`` ahead of the CG, accelerates by -xbar_x times it
    vertically, which the vertical channel feeds forward (the tip stays on its line while the
    along-track loop pitches the aircraft)."""
    return _model_accel(s[DOB_TH], s[DOB_THD], s[DOB_TH_C], wn, zeta)


def pitch_ff_step(s: DobState, theta_c: float, wn: float, zeta: float, dt: float) -> DobState:
    """Advance the pitch command model one step and store the new command ``theta_c``."""
    return (
        *s[:DOB_TH],
        *_model_step(s[DOB_TH], s[DOB_THD], s[DOB_TH_C], theta_c, wn, zeta, dt),
        *s[DOB_PH:],
    )


def roll_ff_accel(s: DobState, wn: float, zeta: float) -> float:
    """Roll acceleration (rad/s^2) of the roll command model: the probe tip, ``xbar_y`` right
    of the CG, accelerates down by xbar_y times it, which the vertical channel feeds forward
    (measured: 7 deg rms of bank in light turbulence moved the tip 0.08-0.13 m rms
    vertically)."""
    return _model_accel(s[DOB_PH], s[DOB_PHD], s[DOB_PH_C], wn, zeta)


def roll_ff_step(s: DobState, phi_c: float, wn: float, zeta: float, dt: float) -> DobState:
    """Advance the roll command model one step and store the new command ``phi_c``."""
    return (*s[:DOB_PH], *_model_step(s[DOB_PH], s[DOB_PHD], s[DOB_PH_C], phi_c, wn, zeta, dt))


# --------------------------------------------------------------------------- guidance
def predicted_miss(
    c: Vec3, c_dot: Vec3, a_D: Vec3, v_min_m_s: float = 0.3
) -> tuple[float, float, float]:
    """(lateral miss, vertical miss, t_go) at the drogue plane (module doc); ``c`` the probe
    minus drogue offset (x along track, negative behind), ``c_dot`` its rate (+x closing)."""
    t_go = max(0.0, -c[0]) / max(c_dot[0], v_min_m_s)
    hh = 0.5 * t_go * t_go
    return (c[1] + c_dot[1] * t_go - a_D[1] * hh, c[2] + c_dot[2] * t_go - a_D[2] * hh, t_go)


def brake_distance_m(v_m_s: float, brake_m_s2: float) -> float:
    """Distance a min-jerk stop from ``v_m_s`` covers when its peak deceleration is
    ``brake_m_s2`` (quintic velocity profile: peak = 1.875 v / T, distance v T / 2)."""
    v = max(v_m_s, 0.0)
    return 0.5 * v * brake_time_s(v, brake_m_s2)


def brake_time_s(v_m_s: float, brake_m_s2: float) -> float:
    return max(0.2, 1.875 * max(v_m_s, 0.0) / brake_m_s2)
