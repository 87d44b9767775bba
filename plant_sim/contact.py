"""Docking judgement: the instant the probe tip reaches the drogue plane.

Reference: docs/design.md ("The paper's scenario"): the docking instant is when the probe tip
reaches the drogue plane, i.e. the along-track relative position s = (p_P - p_D) . x_track
crosses zero from behind (s < 0 before, s >= 0 after); docking error ||x_P - x_D|| at that
instant; success: error <= 0.2 m (a near miss is a miss). docs/drogue.md §8: closure
0.5-2.6 m/s at contact; basket (canopy) radius ~0.3 m.

The instant is interpolated linearly inside the integration step between the previous and
the current sample (positions and velocities both), so the result does not depend on the
step size to first order.

No probe-drogue coupling is modelled: the run ENDS at contact (the first crossing); what
happens after it (latching, hose reaction, reel take-up) is outside this model.

Frames: NED positions (m) and velocities (m/s); ``track_N`` is the unit along-track vector
(the tanker's ground track, horizontal). Recorded figures:
  error_N_m = p_P - p_D (NED) at the instant; error_norm_m = its norm;
  closure_rate_m_s = (v_P - v_D) . track (positive when closing);
  lateral_rel_vel_m_s = (v_P - v_D) . right-of-track; vertical_rel_vel_m_s = (v_P - v_D)_down;
  inside_basket = radial error (perpendicular to the track) <= basket radius;
  docked = error_norm_m <= success radius.
"""

from __future__ import annotations

import math

import numpy as np

from link.messages import DockingEvent


def along_track(p_probe_N: np.ndarray, p_drogue_N: np.ndarray, track_N: np.ndarray) -> float:
    """Along-track position of the probe tip relative to the drogue (m); < 0 behind it."""
    return float(np.dot(np.asarray(p_probe_N) - np.asarray(p_drogue_N), track_N))


def track_unit(track_rad: float) -> np.ndarray:
    return np.array([math.cos(track_rad), math.sin(track_rad), 0.0])


def detect_docking(
    t_prev_s: float,
    p_probe_prev_N: np.ndarray,
    v_probe_prev_N: np.ndarray,
    p_drogue_prev_N: np.ndarray,
    v_drogue_prev_N: np.ndarray,
    t_s: float,
    p_probe_N: np.ndarray,
    v_probe_N: np.ndarray,
    p_drogue_N: np.ndarray,
    v_drogue_N: np.ndarray,
    track_N: np.ndarray,
    basket_radius_m: float = 0.305,
    success_radius_m: float = 0.2,
) -> DockingEvent | None:
    """The docking event if the probe tip crossed the drogue plane between the previous
    sample (t_prev_s) and the current one (t_s), else None. Pure function."""
    track_N = np.asarray(track_N, dtype=float)
    s0 = along_track(p_probe_prev_N, p_drogue_prev_N, track_N)
    s1 = along_track(p_probe_N, p_drogue_N, track_N)
    if not (s0 < 0.0 <= s1):
        return None
    f = s0 / (s0 - s1)  # in (0, 1]

    def lerp(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return (1.0 - f) * np.asarray(a, dtype=float) + f * np.asarray(b, dtype=float)

    t = (1.0 - f) * t_prev_s + f * t_s
    err = lerp(p_probe_prev_N, p_probe_N) - lerp(p_drogue_prev_N, p_drogue_N)
    dv = lerp(v_probe_prev_N, v_probe_N) - lerp(v_drogue_prev_N, v_drogue_N)
    right = np.array([-track_N[1], track_N[0], 0.0])
    radial = err - np.dot(err, track_N) * track_N
    norm = float(np.linalg.norm(err))
    return DockingEvent(
        time_us=int(round(t * 1e6)),
        docked=norm <= success_radius_m,
        error_N_m=(float(err[0]), float(err[1]), float(err[2])),
        error_norm_m=norm,
        closure_rate_m_s=float(np.dot(dv, track_N)),
        lateral_rel_vel_m_s=float(np.dot(dv, right)),
        vertical_rel_vel_m_s=float(dv[2]),
        inside_basket=bool(np.linalg.norm(radial) <= basket_radius_m),
    )
