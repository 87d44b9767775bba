"""Typed, timestamped messages: the only things that cross a package seam.

Frozen dataclasses, ``time_us`` (simulation time, integer microseconds) first; SI units,
frames in the names (N = local NED, B = body FRD). Codecs in ``link`` turn these into
bytes (MAVLink 2, zenoh payloads) and back; nothing else does.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class OwnShipState:
    """What the flight computer knows of its own aircraft (truth in SIL; the plant sends it).

    p_N_m: CG position NED (m); v_N_m_s: CG velocity NED (m/s); a_N_m_s2: CG acceleration
    NED (m/s^2); euler_rad: roll, pitch, yaw (3-2-1); omega_B_rad_s: body rates p, q, r;
    v_air_B_m_s: air-relative velocity in body axes (u, v, w minus wind), for the schedule;
    rotor_speed_rad_s: main-rotor speed; step: the plant's step counter (lockstep).
    """

    time_us: int
    step: int
    p_N_m: tuple[float, float, float]
    v_N_m_s: tuple[float, float, float]
    a_N_m_s2: tuple[float, float, float]
    euler_rad: tuple[float, float, float]
    omega_B_rad_s: tuple[float, float, float]
    v_air_B_m_s: tuple[float, float, float]
    rotor_speed_rad_s: float


@dataclass(frozen=True, slots=True)
class DrogueState:
    """The drogue as the tanker publishes it: NED position, velocity, acceleration (SI)."""

    time_us: int
    p_N_m: tuple[float, float, float]
    v_N_m_s: tuple[float, float, float]
    a_N_m_s2: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class ActuatorCommand:
    """Stick positions in percent of travel (docs/uh60.md §2.7 convention; collective
    0 = full down) and throttle in percent (100 = governor reference). ``step`` echoes the
    plant step the command answers (lockstep)."""

    time_us: int
    step: int
    lat_pct: float
    lon_pct: float
    col_pct: float
    ped_pct: float
    throttle_pct: float


class RefuelPhase(enum.IntEnum):
    """Refuelling phases of the FCS (reported to the ground station)."""

    STANDBY = 0
    STATION_KEEP = 1
    APPROACH = 2
    CONTACT = 3
    BREAKAWAY = 4


@dataclass(frozen=True, slots=True)
class DockingEvent:
    """The plant's judgement of a docking: at the instant the probe tip reaches the drogue
    plane. error_N_m = probe tip minus drogue centre, NED."""

    time_us: int
    docked: bool
    error_N_m: tuple[float, float, float]
    error_norm_m: float
    closure_rate_m_s: float
    lateral_rel_vel_m_s: float
    vertical_rel_vel_m_s: float
    inside_basket: bool
