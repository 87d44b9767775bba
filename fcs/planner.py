"""Trajectory planner: the planned drogue x_D*, the desired probe closure c* = x_P* - x_D*,
and the heading reference (paper section III, Fig. 3; docs/design.md scenario).

Planned drogue (docs/design.md): x_D*(t) = [X_D0 + v_T (t - t_c), Y_D0, Z_D0], velocity
[v_T, 0, 0], acceleration 0 (tanker on a straight, level, north-bound track; X_D0 etc. the
drogue position received at capture time t_c).

Desired closure c*(t) (NED, probe tip minus drogue; the x axis is along track because the
tanker holds a north ground track). Profiles are built from smooth pieces so that c*, its rate
and its acceleration are continuous (no acceleration steps reach the outer loop):

* **hold** (station keeping): c* constant.
* **approach** from c0 (c0_x < 0, the probe behind the drogue):
  - along track, a velocity smoothstep from rest to the closure rate v_c over T1:
    cdot_x = v_c h(t/T1), h(s) = 10 s^3 - 15 s^4 + 6 s^5 (zero slope and curvature at both
    ends, so c*_x is C3), covering v_c T1 / 2; then constant v_c until c*_x = 0 (the docking
    instant T_dock = T1 + (|c0_x| - v_c T1/2) / v_c); then a mirror smoothstep from v_c to 0
    over the seat depth d (time 2 d / v_c); then hold at +d. If |c0_x| < v_c T1 / 2 the ramp
    is shortened to T1 = 2 |c0_x| / v_c so that contact still happens at v_c.
    The closure rate at contact is therefore exactly v_c, which the parameters bound to
    0.5-2.6 m/s (docs/drogue.md §8).
  - across track and vertically, a minimum-jerk quintic from c0_y, c0_z to 0 over
    min(T_align, T_dock) (zero when the start is the nominal, already aligned, closure).
* **backoff** (breakaway): a minimum-jerk quintic per axis from the current reference
  (position, rate, acceleration) to the station-keeping closure, over 2 |dx| / v_c (at least
  1 s), then hold.

All times are simulation seconds (from ``time_us``); the planner holds no clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

Vec = npt.NDArray[np.float64]
Vec3 = tuple[float, float, float]
Triple = tuple[Vec3, Vec3, Vec3]  # (value, rate, acceleration) of a 3-vector
_ZERO3: Vec3 = (0.0, 0.0, 0.0)


def _arrays(t: Triple) -> tuple[Vec, Vec, Vec]:
    return np.array(t[0]), np.array(t[1]), np.array(t[2])


def smoothstep5(s: float) -> tuple[float, float, float, float]:
    """h, h', h'' and H = int_0^s h for h(s) = 10 s^3 - 15 s^4 + 6 s^5, s clipped to [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    s2, s3 = s * s, s * s * s
    h = s3 * (10.0 - 15.0 * s + 6.0 * s2)
    dh = 30.0 * s2 * (1.0 - s) ** 2
    ddh = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    H = s3 * s * (2.5 - 3.0 * s + s2)
    return h, dh, ddh, H


def quintic(
    t: float,
    T: float,
    x0: float,
    v0: float,
    a0: float,
    x1: float,
    v1: float = 0.0,
    a1: float = 0.0,
) -> tuple[float, float, float]:
    """Minimum-jerk quintic through (x0, v0, a0) at 0 and (x1, v1, a1) at T; held after T."""
    if T <= 0.0 or t >= T:
        return x1 + v1 * max(t - T, 0.0), v1, 0.0
    t = max(t, 0.0)
    T2, T3 = T * T, T * T * T
    c0, c1, c2 = x0, v0, 0.5 * a0
    dx = x1 - x0 - v0 * T - 0.5 * a0 * T2
    dv = v1 - v0 - a0 * T
    da = a1 - a0
    c3 = (10.0 * dx - 4.0 * dv * T + 0.5 * da * T2) / T3
    c4 = (-15.0 * dx + 7.0 * dv * T - da * T2) / (T3 * T)
    c5 = (6.0 * dx - 3.0 * dv * T + 0.5 * da * T2) / (T3 * T2)
    x = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    v = c1 + t * (2 * c2 + t * (3 * c3 + t * (4 * c4 + t * 5 * c5)))
    a = 2 * c2 + t * (6 * c3 + t * (12 * c4 + t * 20 * c5))
    return x, v, a


@dataclass(frozen=True, slots=True)
class Reference:
    """The planner's output at one instant (NED, SI)."""

    c_N_m: Vec  # desired closure x_P* - x_D* (3,)
    c_dot_N_m_s: Vec  # its rate (3,)
    c_ddot_N_m_s2: Vec  # its acceleration (3,)
    p_D_N_m: Vec  # planned drogue x_D* (3,)
    v_D_N_m_s: Vec  # (3,)
    a_D_N_m_s2: Vec  # (3,), zero for the straight, level tanker track
    psi_rad: float  # heading reference psi*
    psidot_rad_s: float  # psidot* (eq. 5)


@dataclass(frozen=True, slots=True)
class DroguePlan:
    """x_D*(t) = p0 + [v_T (t - t0), 0, 0]."""

    t0_s: float
    p0_N_m: tuple[float, float, float]
    v_T_m_s: float

    def at(self, t_s: float) -> tuple[Vec, Vec, Vec]:
        return _arrays(self.at_tuple(t_s))

    def at_tuple(self, t_s: float) -> Triple:
        """``at`` as tuples (the FCS step's form; the same numbers)."""
        dt = t_s - self.t0_s
        p0 = self.p0_N_m
        return (p0[0] + self.v_T_m_s * dt, p0[1], p0[2]), (self.v_T_m_s, 0.0, 0.0), _ZERO3


@dataclass(frozen=True, slots=True)
class HoldSegment:
    c_N_m: tuple[float, float, float]

    def at(self, t_s: float) -> tuple[Vec, Vec, Vec]:
        return _arrays(self.at_tuple(t_s))

    def at_tuple(self, t_s: float) -> Triple:
        """``at`` as tuples (the FCS step's form; the same numbers)."""
        c = self.c_N_m
        return (float(c[0]), float(c[1]), float(c[2])), _ZERO3, _ZERO3


@dataclass(frozen=True, slots=True)
class ApproachSegment:
    """Approach from ``c0_N_m`` at ``t0_s`` (see module doc)."""

    t0_s: float
    c0_N_m: tuple[float, float, float]
    rate_m_s: float
    ramp_s: float
    align_s: float
    seat_m: float
    # derived once (``at_tuple`` runs every FCS step): ramp_eff_s, t_dock_s
    _ramp_eff_s: float = field(init=False, repr=False, compare=False)
    _t_dock_s: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        d0 = -self.c0_N_m[0]
        T1 = min(self.ramp_s, 2.0 * d0 / self.rate_m_s)
        object.__setattr__(self, "_ramp_eff_s", T1)
        t_dock = self.t0_s + T1 + (d0 - 0.5 * self.rate_m_s * T1) / self.rate_m_s
        object.__setattr__(self, "_t_dock_s", t_dock)

    @property
    def ramp_eff_s(self) -> float:
        return self._ramp_eff_s

    @property
    def t_dock_s(self) -> float:
        """Planned docking instant (absolute sim time): c*_x reaches 0."""
        return self._t_dock_s

    def at(self, t_s: float) -> tuple[Vec, Vec, Vec]:
        return _arrays(self.at_tuple(t_s))

    def at_tuple(self, t_s: float) -> Triple:
        """``at`` as tuples (the FCS step's form; the same numbers)."""
        v = self.rate_m_s
        T1 = self.ramp_eff_s
        tau = t_s - self.t0_s
        t_dock = self.t_dock_s - self.t0_s
        x0 = self.c0_N_m[0]
        if tau <= 0.0:
            x, xd, xdd = x0, 0.0, 0.0
        elif tau < T1:
            h, dh, _, H = smoothstep5(tau / T1)
            x, xd, xdd = x0 + v * T1 * H, v * h, v * dh / T1
        elif tau < t_dock:
            x, xd, xdd = x0 + 0.5 * v * T1 + v * (tau - T1), v, 0.0
        else:
            T3 = 2.0 * self.seat_m / v
            if T3 <= 0.0:
                x, xd, xdd = 0.0, 0.0, 0.0
            else:
                s = (tau - t_dock) / T3
                h, dh, _, H = smoothstep5(s)
                # cdot = v (1 - h): position = v T3 (s - H(s)), held at seat_m after s = 1
                x = v * T3 * (min(s, 1.0) - H)
                xd = v * (1.0 - h)
                xdd = -v * dh / T3
        Ta = min(self.align_s, t_dock)
        y, yd, ydd = quintic(tau, Ta, self.c0_N_m[1], 0.0, 0.0, 0.0)
        z, zd, zdd = quintic(tau, Ta, self.c0_N_m[2], 0.0, 0.0, 0.0)
        return (x, y, z), (xd, yd, zd), (xdd, ydd, zdd)


@dataclass(frozen=True, slots=True)
class BackoffSegment:
    """Minimum-jerk per axis from (c, cdot, cddot) at t0 to the hold closure ``c1_N_m``."""

    t0_s: float
    c_N_m: tuple[float, float, float]
    c_dot_N_m_s: tuple[float, float, float]
    c_ddot_N_m_s2: tuple[float, float, float]
    c1_N_m: tuple[float, float, float]
    duration_s: float

    def at(self, t_s: float) -> tuple[Vec, Vec, Vec]:
        return _arrays(self.at_tuple(t_s))

    def at_tuple(self, t_s: float) -> Triple:
        """``at`` as tuples (the FCS step's form; the same numbers)."""
        tau = t_s - self.t0_s
        c, cd, cdd, c1 = self.c_N_m, self.c_dot_N_m_s, self.c_ddot_N_m_s2, self.c1_N_m
        T = self.duration_s
        x0, v0, a0 = quintic(tau, T, c[0], cd[0], cdd[0], c1[0])
        x1, v1, a1 = quintic(tau, T, c[1], cd[1], cdd[1], c1[1])
        x2, v2, a2 = quintic(tau, T, c[2], cd[2], cdd[2], c1[2])
        return (x0, x1, x2), (v0, v1, v2), (a0, a1, a2)

    def done(self, t_s: float) -> bool:
        return t_s - self.t0_s >= self.duration_s


Segment = HoldSegment | ApproachSegment | BackoffSegment


# the peak acceleration of a back-off (m/s^2): a minimum-jerk move over d in T peaks at
# 10 d / (sqrt(3) T^2) = 5.77 d / T^2, so a 0.8 m retreat in the old 1 s floor asked 4.6 m/s^2,
# 22 deg of pitch, and swung the aircraft from +18 to -20 deg (docs/turbulence.md, "Breaking
# away"); 1 m/s^2 is about 6 deg of pitch at the 110 kt formation speed [EST]
BACKOFF_ACCEL_MAX_M_S2 = 1.0
_MINJERK_PEAK = 10.0 / math.sqrt(3.0)


def backoff_duration_s(c_from_x: float, c_to_x: float, rate_m_s: float) -> float:
    """Time of a back-off over d = ``|c_to - c_from|``: at mean speed rate/2, and no shorter
    than its peak acceleration allows (``BACKOFF_ACCEL_MAX_M_S2``), at least 1 s."""
    d = abs(c_to_x - c_from_x)
    return max(1.0, 2.0 * d / rate_m_s, math.sqrt(_MINJERK_PEAK * d / BACKOFF_ACCEL_MAX_M_S2))


def reference(
    t_s: float, segment: Segment, drogue_plan: DroguePlan, psi_ref_rad: float
) -> Reference:
    """The planner's output at ``t_s`` for the active segment (psidot* = 0: straight track)."""
    c, cd, cdd = segment.at(t_s)
    pD, vD, aD = drogue_plan.at(t_s)
    return Reference(c, cd, cdd, pD, vD, aD, float(psi_ref_rad), 0.0)
