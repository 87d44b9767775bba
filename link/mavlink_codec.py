"""MAVLink 2 codecs (common dialect): pure ``message <-> bytes`` functions and a robust
stream decoder. The only place MAVLink wire scaling lives (docs/frames.md, Units).

References: MAVLink common.xml (message and enum definitions, as shipped in pymavlink
2.4.x); docs/mavlink_zenoh.md §1.1 (PX4 HIL lockstep convention), §1.5 (heartbeat, params,
FTP fallback), §1.8 (ground station). Field-by-field layout, units and precision: docs/ICD.md
(generated from :mod:`link.registry`).

Own-ship state (plant -> FCS), one UDP datagram = two frames with the same ``time_usec``:

=====================  =========================================================  ===========
ODOMETRY (331)         field: content                                              precision
=====================  =========================================================  ===========
time_usec              ``OwnShipState.time_us`` (sim time, us)                       exact
frame_id / child       MAV_FRAME_LOCAL_NED / MAV_FRAME_LOCAL_NED (velocity in NED)   -
x, y, z                p_N_m - origin_N_m (float32, origin from the settings)       |p|*2^-24
q                      attitude quaternion w,x,y,z from euler_rad (3-2-1), float32   ~1e-7 rad
vx, vy, vz             v_N_m_s (float32)                                             |v|*2^-24
roll/pitch/yawspeed    omega_B_rad_s p, q, r (float32)                               |w|*2^-24
covariances            NaN in element 0 = unknown (common.xml convention)            -
estimator_type         MAV_ESTIMATOR_TYPE_MOCAP (truth), quality 100                 -
=====================  =========================================================  ===========

DEBUG_FLOAT_ARRAY (350), ``name = "aar_own"``, ``array_id = OWNSHIP_EXTRAS_VERSION``:
``data[0]`` = step & 0xFFFF, ``data[1]`` = step >> 16 (both exact in float32, step < 2^32),
``data[2:5]`` = a_N_m_s2, ``data[5:8]`` = v_air_B_m_s, ``data[8]`` = rotor_speed_rad_s
(float32, relative precision 2^-24).

Position error from float32: at most half an ulp, |p - origin| * 2^-24: 0.06 mm below 2 km,
0.5 mm below 16.7 km from the origin (the scenario flies < 10 km), so quantization cannot move
a docking result by 1 mm. ``quantize_own_ship`` applies exactly the wire round trip, so an
in-process run can see bit-identical numbers. Euler angles come back with yaw wrapped to
(-pi, pi] and are exact only away from pitch = +-90 deg (gimbal lock; the helicopter never
flies there).

Actuators (FCS -> plant): HIL_ACTUATOR_CONTROLS (93), ``time_usec`` = sim time of the state
the command answers, ``controls`` (float32, normalised): [0] lat = (lat_pct-50)/50,
[1] lon = (lon_pct-50)/50, [2] col = col_pct/100, [3] ped = (ped_pct-50)/50,
[4] throttle = throttle_pct/100, [5:16] = 0; ``mode`` = CUSTOM_MODE_ENABLED | SAFETY_ARMED
(129) when armed, else CUSTOM_MODE_ENABLED (1); ``flags`` bit0 = lockstep (PX4's
HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP), bits 32..63 = ``ActuatorCommand.step`` (ours, exact).

Encoders live on :class:`MavlinkEncoder` (it holds only the system/component id and the
8-bit sequence counter); :class:`MavlinkDecoder` turns bytes into typed records and counts,
never raises on, garbage, bad CRC, truncated, malformed and unknown frames.
"""

from __future__ import annotations

import math
import os
import struct
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

# pymavlink reads these at import time (mavutil): MAVLink 2, common dialect (docs/mavlink_zenoh.md
# TL;DR). The codec itself imports the v20 common module directly.
os.environ["MAVLINK20"] = "1"
os.environ["MAVLINK_DIALECT"] = "common"

from pymavlink.dialects.v20 import common as mavlink

from link.messages import ActuatorCommand, DockingEvent, OwnShipState, RefuelPhase
from link.settings import GeoReference

Vec3 = tuple[float, float, float]

OWNSHIP_EXTRAS_NAME = "aar_own"
OWNSHIP_EXTRAS_VERSION = 1
LOCKSTEP_FLAG = 1  # HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP
MODE_ARMED = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED
MODE_DISARMED = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
#: NAMED_VALUE_FLOAT names of the refuelling figures (<= 10 chars).
NVF_DOCK_ERROR = "dock_err"
NVF_CLOSURE = "closure"
NVF_PHASE = "phase"
#: MAVLink-FTP (FILE_TRANSFER_PROTOCOL payload) opcodes and error codes we use.
# common.xml ids the shells use (numbers of the MAVLink standard, not settings)
MAV_CMD_DO_SET_MODE = 176
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_RESULT_ACCEPTED = 0
MAV_RESULT_TEMPORARILY_REJECTED = 1
MAV_RESULT_DENIED = 2
MAV_RESULT_UNSUPPORTED = 3
MAV_STATE_STANDBY = 3
MAV_STATE_ACTIVE = 4
MAV_STATE_CRITICAL = 5
MAV_SEVERITY_WARNING = 4
MAV_SEVERITY_NOTICE = 5
MAV_SEVERITY_INFO = 6
#: the plant's end-of-run STATUSTEXT prefix (docs/ICD.md, "End of a run")
RUN_END_TEXT = "RUN END"
#: the FCS's answer to each RUN END it receives (the plant repeats RUN END until it comes)
RUN_END_ACK_TEXT = "RUN END ACK"

FTP_OP_NAK = 129
FTP_OP_OPEN_FILE_RO = 4
FTP_ERR_UNKNOWN_COMMAND = 7
FTP_ERR_FILE_NOT_FOUND = 10
_FTP_HDR = struct.Struct("<HBBBBBBI")  # seq, session, opcode, size, req_opcode, burst, pad, offset
_NAN_COV = (math.nan,) + (0.0,) * 20
_ZEROS49 = (0.0,) * 49
_ZEROS11 = (0.0,) * 11
_ODO = mavlink.MAVLink_odometry_message
_DFA = mavlink.MAVLink_debug_float_array_message
_HAC = mavlink.MAVLink_hil_actuator_controls_message
_OWN_NAME = b"aar_own"
_HDR_V2 = struct.Struct("<BBBBBBBHB")
_CRC = struct.Struct("<H")
_V1, _V2 = 0xFE, 0xFD


def _crc(body: bytes | bytearray, crc_extra: int) -> int:
    """MAVLink CRC over everything after the magic, then crc_extra (pymavlink's x25crc)."""
    c = mavlink.x25crc(bytes(body[1:]))
    c.accumulate(bytes((crc_extra,)))
    return int(c.crc)


_F32 = struct.Struct("<f")
# WGS-84 (NIMA TR8350.2): semi-major axis and first eccentricity squared.
_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3

# --------------------------------------------------------------------------- records


@dataclass(frozen=True, slots=True)
class ActuatorFrame:
    """A decoded HIL_ACTUATOR_CONTROLS: the command plus the mode bits it carried."""

    cmd: ActuatorCommand
    armed: bool
    lockstep: bool


@dataclass(frozen=True, slots=True)
class Heartbeat:
    src_system: int
    src_component: int
    mav_type: int
    autopilot: int
    base_mode: int
    custom_mode: int
    system_status: int


@dataclass(frozen=True, slots=True)
class StatusText:
    src_system: int
    src_component: int
    severity: int
    text: str
    chunk_id: int
    chunk_seq: int


@dataclass(frozen=True, slots=True)
class NamedValueFloat:
    src_system: int
    src_component: int
    time_boot_ms: int
    name: str
    value: float


@dataclass(frozen=True, slots=True)
class ParamRequestList:
    src_system: int
    src_component: int
    target_system: int
    target_component: int


@dataclass(frozen=True, slots=True)
class ParamRequestRead:
    """By ``param_id`` when ``param_index`` is -1, else by index (common.xml)."""

    src_system: int
    src_component: int
    target_system: int
    target_component: int
    param_id: str
    param_index: int


@dataclass(frozen=True, slots=True)
class ParamSet:
    src_system: int
    src_component: int
    target_system: int
    target_component: int
    param_id: str
    value: float
    param_type: int


@dataclass(frozen=True, slots=True)
class ParamValue:
    src_system: int
    src_component: int
    param_id: str
    value: float
    param_type: int
    param_count: int
    param_index: int


@dataclass(frozen=True, slots=True)
class CommandLong:
    src_system: int
    src_component: int
    target_system: int
    target_component: int
    command: int
    confirmation: int
    params: tuple[float, float, float, float, float, float, float]


@dataclass(frozen=True, slots=True)
class CommandAck:
    src_system: int
    src_component: int
    command: int
    result: int
    target_system: int
    target_component: int


@dataclass(frozen=True, slots=True)
class FtpFrame:
    """A MAVLink-FTP frame (FILE_TRANSFER_PROTOCOL header fields); the FCS answers every
    request with :meth:`MavlinkEncoder.ftp_nak`."""

    src_system: int
    src_component: int
    target_network: int
    target_system: int
    target_component: int
    seq: int
    session: int
    opcode: int


@dataclass(frozen=True, slots=True)
class MissionRequestList:
    src_system: int
    src_component: int
    target_system: int
    target_component: int
    mission_type: int


@dataclass(frozen=True, slots=True)
class CommandInt:
    """COMMAND_INT; ``params`` = (param1..param4, x, y, z) with x, y as the integers sent
    (common.xml: lat/lon 1e7 deg or local position 1e4 m, by ``frame``)."""

    src_system: int
    src_component: int
    target_system: int
    target_component: int
    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]


@dataclass(frozen=True, slots=True)
class SetMode:
    """SET_MODE (deprecated in common.xml for MAV_CMD_DO_SET_MODE, still sent by some
    ground stations); no target component, so ``target_component`` is 0."""

    src_system: int
    src_component: int
    target_system: int
    base_mode: int
    custom_mode: int
    target_component: int = 0


@dataclass(frozen=True, slots=True)
class Timesync:
    """TIMESYNC: a request has ``tc1`` = 0; the answer carries the responder's time in
    ``tc1`` and the request's ``ts1`` (ns, each side's own clock)."""

    src_system: int
    src_component: int
    tc1: int
    ts1: int


@dataclass(frozen=True, slots=True)
class Ping:
    """PING: a request has target 0/0; the answer echoes ``seq`` and ``time_usec``."""

    src_system: int
    src_component: int
    time_usec: int
    seq: int
    target_system: int
    target_component: int


Decoded = (
    OwnShipState
    | ActuatorFrame
    | Heartbeat
    | StatusText
    | NamedValueFloat
    | ParamRequestList
    | ParamRequestRead
    | ParamSet
    | ParamValue
    | CommandLong
    | CommandAck
    | FtpFrame
    | MissionRequestList
    | CommandInt
    | SetMode
    | Timesync
    | Ping
)


def is_for(rec: object, system_id: int, component_id: int) -> bool:
    """True if a targeted request (``target_system``/``target_component``) addresses us;
    0 is the broadcast id (common.xml)."""
    ts = getattr(rec, "target_system", 0)
    tc = getattr(rec, "target_component", 0)
    return ts in (0, system_id) and tc in (0, component_id)


# --------------------------------------------------------------------------- helpers


def euler_to_quat(euler_rad: Sequence[float]) -> tuple[float, float, float, float]:
    """3-2-1 (yaw, pitch, roll) Euler angles -> unit quaternion (w, x, y, z), body to NED."""
    hr, hp, hy = 0.5 * euler_rad[0], 0.5 * euler_rad[1], 0.5 * euler_rad[2]
    cr, sr = math.cos(hr), math.sin(hr)
    cp, sp = math.cos(hp), math.sin(hp)
    cy, sy = math.cos(hy), math.sin(hy)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quat_to_euler(q: Sequence[float]) -> Vec3:
    """Quaternion (w, x, y, z), normalised here -> 3-2-1 Euler (roll, pitch, yaw in (-pi, pi])."""
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / n, x / n, y / n, z / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


def f32(x: float) -> float:
    """Round a float to the nearest float32 (what the wire carries)."""
    return float(_F32.unpack(_F32.pack(x))[0])


def ned_to_geodetic(p_N_m: Sequence[float], ref: GeoReference) -> tuple[float, float, float]:
    """Flat-earth NED offset -> (lat_deg, lon_deg, alt_m MSL) about ``ref`` using the WGS-84
    radii of curvature at the reference latitude (good to ~1e-6 relative within 10 km)."""
    lat0 = math.radians(ref.lat_deg)
    s2 = math.sin(lat0) ** 2
    r_n = _WGS84_A / math.sqrt(1.0 - _WGS84_E2 * s2)  # prime vertical
    r_m = r_n * (1.0 - _WGS84_E2) / (1.0 - _WGS84_E2 * s2)  # meridian
    lat = ref.lat_deg + math.degrees(p_N_m[0] / r_m)
    lon = ref.lon_deg + math.degrees(p_N_m[1] / (r_n * math.cos(lat0)))
    return lat, lon, ref.alt_m - p_N_m[2]


_INT_PARAM_FMT = {
    mavlink.MAV_PARAM_TYPE_UINT8: "<Bxxx",
    mavlink.MAV_PARAM_TYPE_INT8: "<bxxx",
    mavlink.MAV_PARAM_TYPE_UINT16: "<Hxx",
    mavlink.MAV_PARAM_TYPE_INT16: "<hxx",
    mavlink.MAV_PARAM_TYPE_UINT32: "<I",
    mavlink.MAV_PARAM_TYPE_INT32: "<i",
}


def int_param_to_wire(value: int, param_type: int) -> float:
    """An integer parameter as PARAM_VALUE/PARAM_SET carry it, bytewise: its little-endian
    bytes (zero-padded to 4) read as the float32 field (MAVLink parameter protocol)."""
    raw = struct.pack(_INT_PARAM_FMT[param_type], value)
    return float(_F32.unpack(raw)[0])


def int_param_from_wire(wire: float, param_type: int) -> int:
    """The inverse of :func:`int_param_to_wire`."""
    return int(struct.unpack(_INT_PARAM_FMT[param_type], _F32.pack(wire))[0])


_F32_MAX = 3.4028234663852886e38


def _f32safe(x: float) -> float:
    """A finite value beyond the float32 range becomes +-inf (struct would raise)."""
    return math.copysign(math.inf, x) if math.isfinite(x) and abs(x) > _F32_MAX else x


def _clamp_int(x: float, lo: int, hi: int) -> int:
    if not math.isfinite(x):
        return 0
    return max(lo, min(hi, int(round(x))))


def _finite(values: Iterable[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def _s(b: bytes | str) -> str:
    if isinstance(b, bytes):
        return b.split(b"\x00", 1)[0].decode("ascii", "replace")
    return b.split("\x00", 1)[0]


# --------------------------------------------------------------------------- encoder


class MavlinkEncoder:
    """Builds MAVLink 2 frames as ``bytes`` from typed values. Holds only the source ids and
    the 8-bit sequence counter (incremented per frame); no I/O."""

    def __init__(self, system_id: int, component_id: int) -> None:
        self._mav = mavlink.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self._chunk_id = 0

    @property
    def system_id(self) -> int:
        return int(self._mav.srcSystem)

    @property
    def component_id(self) -> int:
        return int(self._mav.srcComponent)

    def pack(self, msg: mavlink.MAVLink_message) -> bytes:
        """Frame one pymavlink message (for anything the typed helpers do not cover)."""
        b = msg.pack(self._mav)
        self._mav.seq = (self._mav.seq + 1) % 256
        return bytes(b)

    # -- HIL link -----------------------------------------------------------------------

    def _fast(self, cls: type[mavlink.MAVLink_message], payload: bytes) -> bytes:
        """MAVLink 2 framing done here for the hot HIL messages (same bytes as pymavlink's
        ``pack``: trailing zero bytes trimmed, CRC-16/MCRF4XX with the message's crc_extra;
        a test checks byte equality), at a quarter of the cost."""
        plen = len(payload)
        while plen > 1 and payload[plen - 1] == 0:
            plen -= 1
        mav = self._mav
        msg_id = cls.id
        body = (
            _HDR_V2.pack(
                _V2,
                plen,
                0,
                0,
                mav.seq,
                mav.srcSystem,
                mav.srcComponent,
                msg_id & 0xFFFF,
                msg_id >> 16,
            )
            + payload[:plen]
        )
        mav.seq = (mav.seq + 1) % 256
        return body + _CRC.pack(_crc(body, cls.crc_extra))

    def own_ship(self, s: OwnShipState, origin_N_m: Sequence[float] = (0.0, 0.0, 0.0)) -> bytes:
        """OwnShipState -> ODOMETRY + DEBUG_FLOAT_ARRAY (one datagram; see module doc)."""
        p, v, w = s.p_N_m, s.v_N_m_s, s.omega_B_rad_s
        odo = _ODO.unpacker.pack(  # wire order: common.xml fields sorted by type size
            s.time_us,
            p[0] - origin_N_m[0],
            p[1] - origin_N_m[1],
            p[2] - origin_N_m[2],
            *euler_to_quat(s.euler_rad),
            v[0],
            v[1],
            v[2],
            w[0],
            w[1],
            w[2],
            *_NAN_COV,
            *_NAN_COV,
            mavlink.MAV_FRAME_LOCAL_NED,
            mavlink.MAV_FRAME_LOCAL_NED,
            0,
            mavlink.MAV_ESTIMATOR_TYPE_MOCAP,
            100,
        )
        step = s.step & 0xFFFFFFFF
        extra = _DFA.unpacker.pack(
            s.time_us,
            OWNSHIP_EXTRAS_VERSION,
            _OWN_NAME,
            float(step & 0xFFFF),
            float(step >> 16),
            *s.a_N_m_s2,
            *s.v_air_B_m_s,
            s.rotor_speed_rad_s,
            *_ZEROS49,
        )
        return self._fast(_ODO, odo) + self._fast(_DFA, extra)

    def actuators(self, c: ActuatorCommand, *, armed: bool = True, lockstep: bool = True) -> bytes:
        """ActuatorCommand -> HIL_ACTUATOR_CONTROLS (channels and flags: module doc)."""
        flags = (LOCKSTEP_FLAG if lockstep else 0) | ((c.step & 0xFFFFFFFF) << 32)
        payload = _HAC.unpacker.pack(
            c.time_us,
            flags,
            (c.lat_pct - 50.0) / 50.0,
            (c.lon_pct - 50.0) / 50.0,
            c.col_pct / 100.0,
            (c.ped_pct - 50.0) / 50.0,
            c.throttle_pct / 100.0,
            *_ZEROS11,
            MODE_ARMED if armed else MODE_DISARMED,
        )
        return self._fast(_HAC, payload)

    def statustext(self, text: str, severity: int = mavlink.MAV_SEVERITY_INFO) -> bytes:
        """STATUSTEXT; text longer than 50 chars is sent in 50-char chunks sharing an id
        (common.xml chunking), each chunk one frame, concatenated."""
        raw = text.encode("ascii", "replace")
        if len(raw) <= 50:
            return self.pack(mavlink.MAVLink_statustext_message(severity, raw, 0, 0))
        self._chunk_id = self._chunk_id % 0xFFFF + 1  # any non-zero id, new per text
        parts = [raw[i : i + 50] for i in range(0, len(raw), 50)]
        return b"".join(
            self.pack(mavlink.MAVLink_statustext_message(severity, p, self._chunk_id, k))
            for k, p in enumerate(parts)
        )

    def named_value_float(self, time_boot_ms: int, name: str, value: float) -> bytes:
        """NAMED_VALUE_FLOAT (name <= 10 ASCII chars; float32 value)."""
        if len(name) > 10:
            raise ValueError(f"NAMED_VALUE_FLOAT name {name!r} is longer than 10 chars")
        msg = mavlink.MAVLink_named_value_float_message(
            time_boot_ms & 0xFFFFFFFF, name.encode(), _f32safe(value)
        )
        return self.pack(msg)

    def refuel_figures(
        self, time_boot_ms: int, docking_error_m: float, closure_m_s: float, phase: RefuelPhase
    ) -> bytes:
        """The refuelling figures as three NAMED_VALUE_FLOAT: dock_err (m), closure (m/s),
        phase (RefuelPhase value as a float)."""
        return (
            self.named_value_float(time_boot_ms, NVF_DOCK_ERROR, docking_error_m)
            + self.named_value_float(time_boot_ms, NVF_CLOSURE, closure_m_s)
            + self.named_value_float(time_boot_ms, NVF_PHASE, float(int(phase)))
        )

    def docking_statustext(self, ev: DockingEvent) -> bytes:
        """The plant's docking judgement as one STATUSTEXT line (<= 50 chars)."""
        word = "DOCKED" if ev.docked else "MISS"
        text = f"{word} err={ev.error_norm_m:.3f}m vc={ev.closure_rate_m_s:.2f}m/s"
        sev = mavlink.MAV_SEVERITY_NOTICE if ev.docked else mavlink.MAV_SEVERITY_WARNING
        return self.statustext(text, sev)

    # -- ground station -------------------------------------------------------------------

    def heartbeat(
        self,
        *,
        custom_mode: int,
        armed: bool,
        system_status: int = mavlink.MAV_STATE_ACTIVE,
        hil: bool = False,
        mav_type: int = mavlink.MAV_TYPE_HELICOPTER,
        autopilot: int = mavlink.MAV_AUTOPILOT_GENERIC,
    ) -> bytes:
        """HEARTBEAT (default MAV_TYPE_HELICOPTER / MAV_AUTOPILOT_GENERIC, mavlink_zenoh §1.5);
        base_mode = CUSTOM_MODE_ENABLED | SAFETY_ARMED if armed | HIL_ENABLED if hil (off by
        default: to PX4-minded tools HIL_ENABLED means "actuators blocked")."""
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if armed:
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        if hil:
            base |= mavlink.MAV_MODE_FLAG_HIL_ENABLED
        msg = mavlink.MAVLink_heartbeat_message(
            mav_type, autopilot, base, custom_mode & 0xFFFFFFFF, system_status, 3
        )
        return self.pack(msg)

    def sys_status(
        self,
        *,
        load_pct: float,
        errors_comm: int = 0,
        drop_rate_pct: float = 0.0,
        present: int | None = None,
        enabled: int | None = None,
        health: int | None = None,
    ) -> bytes:
        """SYS_STATUS: by default gyro, accel, attitude and position control present,
        enabled and healthy (``present``/``enabled``/``health``: MAV_SYS_STATUS_* bit sets
        instead); load in percent of the loop period (wire: d%); no battery (-1 /
        UINT16_MAX)."""
        sensors = (
            mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
            | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
            | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
            | mavlink.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
            | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
            | mavlink.MAV_SYS_STATUS_AHRS
        )
        msg = mavlink.MAVLink_sys_status_message(
            sensors if present is None else present,
            sensors if enabled is None else enabled,
            sensors if health is None else health,
            _clamp_int(load_pct * 10.0, 0, 1000),
            0xFFFF,
            -1,
            -1,
            _clamp_int(drop_rate_pct * 100.0, 0, 10000),
            _clamp_int(errors_comm, 0, 0xFFFF),
            0,
            0,
            0,
            0,
        )
        return self.pack(msg)

    def attitude(
        self, time_boot_ms: int, euler_rad: Sequence[float], omega_B_rad_s: Sequence[float]
    ) -> bytes:
        """ATTITUDE: roll, pitch, yaw (rad) and body rates p, q, r (rad/s), float32."""
        msg = mavlink.MAVLink_attitude_message(
            time_boot_ms & 0xFFFFFFFF, *euler_rad, *omega_B_rad_s
        )
        return self.pack(msg)

    def local_position_ned(
        self, time_boot_ms: int, p_N_m: Sequence[float], v_N_m_s: Sequence[float]
    ) -> bytes:
        """LOCAL_POSITION_NED: position (m) and velocity (m/s) NED, float32."""
        msg = mavlink.MAVLink_local_position_ned_message(
            time_boot_ms & 0xFFFFFFFF, *p_N_m, *v_N_m_s
        )
        return self.pack(msg)

    def global_position_int(
        self,
        time_boot_ms: int,
        p_N_m: Sequence[float],
        v_N_m_s: Sequence[float],
        yaw_rad: float,
        ref: GeoReference,
    ) -> bytes:
        """GLOBAL_POSITION_INT from NED about ``ref``: lat/lon 1e-7 deg, alt MSL and
        relative_alt (above the NED origin) in mm, velocity cm/s NED, heading cdeg."""
        lat, lon, alt = ned_to_geodetic(p_N_m, ref)
        hdg = math.degrees(yaw_rad) % 360.0
        msg = mavlink.MAVLink_global_position_int_message(
            time_boot_ms & 0xFFFFFFFF,
            _clamp_int(lat * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(lon * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(alt * 1000.0, -(2**31), 2**31 - 1),
            _clamp_int(-p_N_m[2] * 1000.0, -(2**31), 2**31 - 1),
            _clamp_int(v_N_m_s[0] * 100.0, -32768, 32767),
            _clamp_int(v_N_m_s[1] * 100.0, -32768, 32767),
            _clamp_int(v_N_m_s[2] * 100.0, -32768, 32767),
            _clamp_int(hdg * 100.0, 0, 35999),
        )
        return self.pack(msg)

    def vfr_hud(
        self,
        *,
        airspeed_m_s: float,
        groundspeed_m_s: float,
        heading_deg: float,
        throttle_pct: float,
        alt_m: float,
        climb_m_s: float,
    ) -> bytes:
        """VFR_HUD: speeds m/s, heading deg 0..359, throttle % 0..100, alt MSL m, climb m/s."""
        msg = mavlink.MAVLink_vfr_hud_message(
            airspeed_m_s,
            groundspeed_m_s,
            _clamp_int(heading_deg % 360.0, 0, 359),
            _clamp_int(throttle_pct, 0, 100),
            alt_m,
            climb_m_s,
        )
        return self.pack(msg)

    def gcs_telemetry(
        self, time_boot_ms: int, s: OwnShipState, throttle_pct: float, ref: GeoReference
    ) -> bytes:
        """The 10 Hz ground-station set from one own-ship state: ATTITUDE, LOCAL_POSITION_NED,
        GLOBAL_POSITION_INT, VFR_HUD (airspeed = |v_air_B|, climb = -v_N z)."""
        vx, vy, vz = s.v_N_m_s
        airspeed = math.sqrt(sum(v * v for v in s.v_air_B_m_s))
        _, _, alt = ned_to_geodetic(s.p_N_m, ref)
        return (
            self.attitude(time_boot_ms, s.euler_rad, s.omega_B_rad_s)
            + self.local_position_ned(time_boot_ms, s.p_N_m, s.v_N_m_s)
            + self.global_position_int(time_boot_ms, s.p_N_m, s.v_N_m_s, s.euler_rad[2], ref)
            + self.vfr_hud(
                airspeed_m_s=airspeed,
                groundspeed_m_s=math.hypot(vx, vy),
                heading_deg=math.degrees(s.euler_rad[2]),
                throttle_pct=throttle_pct,
                alt_m=alt,
                climb_m_s=-vz,
            )
        )

    def param_value(
        self,
        param_id: str,
        value: float,
        param_index: int,
        param_count: int,
        param_type: int = mavlink.MAV_PARAM_TYPE_REAL32,
    ) -> bytes:
        """PARAM_VALUE (param_id <= 16 chars, float32 value)."""
        if len(param_id) > 16:
            raise ValueError(f"param_id {param_id!r} is longer than 16 chars")
        msg = mavlink.MAVLink_param_value_message(
            param_id.encode(), _f32safe(value), param_type, param_count, param_index
        )
        return self.pack(msg)

    def command_ack(
        self, command: int, result: int, target_system: int = 0, target_component: int = 0
    ) -> bytes:
        """COMMAND_ACK (result: MAV_RESULT_*)."""
        msg = mavlink.MAVLink_command_ack_message(
            command, result, 0, 0, target_system, target_component
        )
        return self.pack(msg)

    def ftp_nak(self, req: FtpFrame) -> bytes:
        """Answer a MAVLink-FTP request with a NAK so MAVProxy falls back to
        PARAM_REQUEST_LIST at once (mavlink_zenoh §1.5): FileNotFound for OpenFileRO,
        UnknownCommand otherwise; seq = request seq + 1 (MAVLink FTP protocol)."""
        err = (
            FTP_ERR_FILE_NOT_FOUND if req.opcode == FTP_OP_OPEN_FILE_RO else FTP_ERR_UNKNOWN_COMMAND
        )
        hdr = _FTP_HDR.pack((req.seq + 1) & 0xFFFF, req.session, FTP_OP_NAK, 1, req.opcode, 0, 0, 0)
        payload = list(hdr + bytes([err]))
        payload.extend([0] * (251 - len(payload)))
        msg = mavlink.MAVLink_file_transfer_protocol_message(
            0, req.src_system, req.src_component, payload
        )
        return self.pack(msg)

    def mission_count(
        self, target_system: int, target_component: int, count: int = 0, mission_type: int = 0
    ) -> bytes:
        """MISSION_COUNT (answer MISSION_REQUEST_LIST with 0, mavlink_zenoh §1.5)."""
        msg = mavlink.MAVLink_mission_count_message(
            target_system, target_component, count, mission_type
        )
        return self.pack(msg)

    # -- ground-station services (gcs_link) ---------------------------------------------

    def command_ack_full(
        self,
        command: int,
        result: int,
        target_system: int,
        target_component: int,
        result_param2: int = 0,
    ) -> bytes:
        """COMMAND_ACK with ``result_param2`` (common.xml: command-specific detail)."""
        msg = mavlink.MAVLink_command_ack_message(
            command, result, 0, _clamp_int(result_param2, -(2**31), 2**31 - 1),
            target_system, target_component,
        )  # fmt: skip
        return self.pack(msg)

    def param_value_typed(
        self, param_id: str, value: float, param_type: int, param_index: int, param_count: int
    ) -> bytes:
        """PARAM_VALUE of any type: REAL32 as a float, integer types encoded bytewise (the
        integer's little-endian bytes in the float field, MAVLink parameter protocol,
        MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE: PX4 and MAVSDK's convention)."""
        wire = (
            value
            if param_type == mavlink.MAV_PARAM_TYPE_REAL32
            else int_param_to_wire(int(value), param_type)
        )
        return self.param_value(param_id, wire, param_index, param_count, param_type)

    def param_error(
        self, target_system: int, target_component: int, param_id: str, index: int, error: int
    ) -> bytes:
        """PARAM_ERROR (common.xml 345; error: MAV_PARAM_ERROR_*)."""
        msg = mavlink.MAVLink_param_error_message(
            target_system, target_component, param_id.encode()[:16], index, error
        )
        return self.pack(msg)

    def autopilot_version(
        self, capabilities: int, flight_sw_version: int, uid: int, custom: bytes = b""
    ) -> bytes:
        """AUTOPILOT_VERSION: capability bits (MAV_PROTOCOL_CAPABILITY_*), version as
        major<<24 | minor<<16 | patch<<8 | type (common.xml FIRMWARE_VERSION_TYPE), a uid,
        ``custom`` = up to 8 bytes (e.g. a git hash prefix) in flight_custom_version."""
        cv = list(custom[:8]) + [0] * (8 - len(custom[:8]))
        msg = mavlink.MAVLink_autopilot_version_message(
            capabilities, flight_sw_version, 0, 0, 0, cv, [0] * 8, [0] * 8, 0, 0,
            uid & 0xFFFFFFFFFFFFFFFF, [0] * 18,
        )  # fmt: skip
        return self.pack(msg)

    def extended_sys_state(self, landed_state: int) -> bytes:
        """EXTENDED_SYS_STATE: not a VTOL (MAV_VTOL_STATE_UNDEFINED), MAV_LANDED_STATE_*."""
        msg = mavlink.MAVLink_extended_sys_state_message(
            mavlink.MAV_VTOL_STATE_UNDEFINED, landed_state
        )
        return self.pack(msg)

    def home_position(self, time_usec: int, p_N_m: Sequence[float], ref: GeoReference) -> bytes:
        """HOME_POSITION at NED ``p_N_m`` about ``ref``: lat/lon 1e-7 deg, alt MSL mm, the
        local x/y/z (m) of the same point, identity attitude, approach vector 0."""
        lat, lon, alt = ned_to_geodetic(p_N_m, ref)
        msg = mavlink.MAVLink_home_position_message(
            _clamp_int(lat * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(lon * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(alt * 1000.0, -(2**31), 2**31 - 1),
            p_N_m[0], p_N_m[1], p_N_m[2], [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0,
            time_usec,
        )  # fmt: skip
        return self.pack(msg)

    def gps_raw_int(
        self, time_usec: int, p_N_m: Sequence[float], v_N_m_s: Sequence[float], ref: GeoReference
    ) -> bytes:
        """GPS_RAW_INT from the simulation's truth (no GPS is modelled: documented as such
        in docs/ICD.md): 3D fix, lat/lon 1e-7 deg, alt MSL mm, ground speed cm/s, course
        over ground cdeg, eph/epv 1 (0.01, the best dilution), 0 accuracies = unknown."""
        lat, lon, alt = ned_to_geodetic(p_N_m, ref)
        vn, ve = v_N_m_s[0], v_N_m_s[1]
        cog = math.degrees(math.atan2(ve, vn)) % 360.0
        msg = mavlink.MAVLink_gps_raw_int_message(
            time_usec,
            mavlink.GPS_FIX_TYPE_3D_FIX,
            _clamp_int(lat * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(lon * 1e7, -(2**31), 2**31 - 1),
            _clamp_int(alt * 1000.0, -(2**31), 2**31 - 1),
            1, 1,
            _clamp_int(math.hypot(vn, ve) * 100.0, 0, 65534),
            _clamp_int(cog * 100.0, 0, 35999),
            255,  # satellites unknown (common.xml)
        )  # fmt: skip
        return self.pack(msg)

    def timesync(self, tc1: int, ts1: int) -> bytes:
        """TIMESYNC (ns); a request has tc1 = 0, an answer our time in tc1."""
        return self.pack(mavlink.MAVLink_timesync_message(tc1, ts1))

    def ping(self, time_usec: int, seq: int, target_system: int, target_component: int) -> bytes:
        """PING (a request to everyone has target 0/0; an answer targets the requester)."""
        msg = mavlink.MAVLink_ping_message(
            time_usec, seq & 0xFFFFFFFF, target_system, target_component
        )
        return self.pack(msg)

    def set_mode(self, target_system: int, base_mode: int, custom_mode: int) -> bytes:
        """SET_MODE (client side, tests)."""
        return self.pack(mavlink.MAVLink_set_mode_message(target_system, base_mode, custom_mode))

    def message_interval(self, message_id: int, interval_us: int) -> bytes:
        """MESSAGE_INTERVAL (-1 = off, 0 = not available, else us)."""
        return self.pack(mavlink.MAVLink_message_interval_message(message_id, interval_us))

    def command_int(
        self,
        target_system: int,
        target_component: int,
        command: int,
        params: Sequence[float] = (0.0,) * 4,
        x: int = 0,
        y: int = 0,
        z: float = 0.0,
        frame: int = 0,
    ) -> bytes:
        """COMMAND_INT (client side, tests)."""
        p = list(params) + [0.0] * (4 - len(params))
        msg = mavlink.MAVLink_command_int_message(
            target_system, target_component, frame, command, 0, 0, *p[:4], x, y, z
        )
        return self.pack(msg)

    # -- ground-station side (test clients, the harness) ---------------------------------

    def param_request_list(self, target_system: int, target_component: int) -> bytes:
        return self.pack(
            mavlink.MAVLink_param_request_list_message(target_system, target_component)
        )

    def param_request_read(
        self, target_system: int, target_component: int, param_id: str, param_index: int = -1
    ) -> bytes:
        msg = mavlink.MAVLink_param_request_read_message(
            target_system, target_component, param_id.encode(), param_index
        )
        return self.pack(msg)

    def param_set(
        self,
        target_system: int,
        target_component: int,
        param_id: str,
        value: float,
        param_type: int = mavlink.MAV_PARAM_TYPE_REAL32,
    ) -> bytes:
        msg = mavlink.MAVLink_param_set_message(
            target_system, target_component, param_id.encode(), value, param_type
        )
        return self.pack(msg)

    def command_long(
        self,
        target_system: int,
        target_component: int,
        command: int,
        params: Sequence[float] = (0.0,) * 7,
        confirmation: int = 0,
    ) -> bytes:
        p = list(params) + [0.0] * (7 - len(params))
        msg = mavlink.MAVLink_command_long_message(
            target_system, target_component, command, confirmation, *p[:7]
        )
        return self.pack(msg)

    def ftp_request(
        self, target_system: int, target_component: int, seq: int, opcode: int, session: int = 0
    ) -> bytes:
        hdr = _FTP_HDR.pack(seq & 0xFFFF, session, opcode, 0, 0, 0, 0, 0)
        payload = list(hdr) + [0] * (251 - len(hdr))
        msg = mavlink.MAVLink_file_transfer_protocol_message(
            0, target_system, target_component, payload
        )
        return self.pack(msg)


# --------------------------------------------------------------------------- decoder


@dataclass(frozen=True, slots=True)
class DecoderCounts:
    """What a :class:`MavlinkDecoder` has seen. ``frames`` = CRC-valid frames of known type;
    ``records`` = typed records returned; the rest were dropped."""

    bytes_in: int
    frames: int
    records: int
    garbage_bytes: int
    bad_crc: int
    truncated: int
    malformed: int
    unknown_id: int
    unhandled: int
    unpaired: int
    seq_lost: int
    oversize: int = 0
    overload: int = 0

    @property
    def dropped(self) -> int:
        return (
            self.bad_crc
            + self.truncated
            + self.malformed
            + self.unknown_id
            + self.unpaired
            + self.oversize
            + self.overload
        )


_FAST_CLASSES: dict[int, Any] = {cls.id: cls for cls in (_ODO, _DFA, _HAC)}

#: a datagram is abandoned (the rest of it counted as garbage, ``overload``) after this many
#: rejected frame starts: each costs at most one frame's CRC (<= 280 bytes), so the work per
#: datagram is bounded whatever its content (a 64 KB datagram of 0xFE is 65,000 rejected
#: starts; its cost without the bound: docs/performance.md); a real datagram of ours has none.
MAX_REJECTS_PER_DATAGRAM = 16
#: the largest datagram decoded by default (bigger ones are counted ``oversize`` and dropped
#: unread): the largest of ours is the 10 Hz ground-station set, ~400 bytes
MAX_DATAGRAM_BYTES = 4096


class MavlinkDecoder:
    """Robust MAVLink 1/2 decoder: ``feed(bytes) -> list[Decoded]``.

    Frames are delimited here (magic, length, signature flag) and checked and unpacked by
    pymavlink; a frame that fails (bad CRC, bad length, bad incompat flags, non-finite
    numbers, unknown id) is counted and the scan resumes one byte after its magic, so a
    corrupt frame cannot swallow the good frame behind it. Nothing raises.

    ``feed`` keeps an incomplete tail for the next call (a byte stream);
    ``feed_datagram`` treats its input as self-contained (UDP: use this one, so a corrupt
    datagram can never delay the next good one): an incomplete tail is counted as truncated
    and dropped; ``flush()`` does the same for a stream's end. ``on_frame(raw)`` is called
    with the bytes of every CRC-valid frame of a known type (for a .tlog). Own-ship state
    needs both of its frames (ODOMETRY then DEBUG_FLOAT_ARRAY "aar_own" with the same
    time_usec from the same source).
    """

    def __init__(
        self,
        origin_N_m: Sequence[float] = (0.0, 0.0, 0.0),
        on_frame: Callable[[bytes], None] | None = None,
        *,
        max_datagram_bytes: int = MAX_DATAGRAM_BYTES,
        max_rejects: int = MAX_REJECTS_PER_DATAGRAM,
    ) -> None:
        self.max_datagram_bytes = max_datagram_bytes
        self.max_rejects = max_rejects
        self._origin = (float(origin_N_m[0]), float(origin_N_m[1]), float(origin_N_m[2]))
        self._mav = mavlink.MAVLink(None)
        self._buf = bytearray()
        self._on_frame = on_frame
        self._pending_odo: dict[tuple[int, int], tuple[Any, ...]] = {}
        self._next_seq: dict[tuple[int, int], int] = {}
        self._c = dict.fromkeys(DecoderCounts.__slots__, 0)
        self._fast: dict[int, Callable[[tuple[Any, ...], int, int], Decoded | None]] = {
            _ODO.id: self._odometry,
            _DFA.id: self._extras,
            _HAC.id: _actuators,
        }
        self._handlers: dict[int, Callable[[mavlink.MAVLink_message, int, int], Decoded | None]] = {
            mavlink.MAVLINK_MSG_ID_HEARTBEAT: _heartbeat,
            mavlink.MAVLINK_MSG_ID_STATUSTEXT: _statustext,
            mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: _named_value_float,
            mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_LIST: _param_request_list,
            mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_READ: _param_request_read,
            mavlink.MAVLINK_MSG_ID_PARAM_SET: _param_set,
            mavlink.MAVLINK_MSG_ID_PARAM_VALUE: _param_value,
            mavlink.MAVLINK_MSG_ID_COMMAND_LONG: _command_long,
            mavlink.MAVLINK_MSG_ID_COMMAND_ACK: _command_ack,
            mavlink.MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL: _ftp,
            mavlink.MAVLINK_MSG_ID_MISSION_REQUEST_LIST: _mission_request_list,
            mavlink.MAVLINK_MSG_ID_COMMAND_INT: _command_int,
            mavlink.MAVLINK_MSG_ID_SET_MODE: _set_mode,
            mavlink.MAVLINK_MSG_ID_TIMESYNC: _timesync,
            mavlink.MAVLINK_MSG_ID_PING: _ping,
        }

    @property
    def counts(self) -> DecoderCounts:
        return DecoderCounts(**self._c)

    def feed(self, data: bytes) -> list[Decoded]:
        """Decode a chunk of a byte stream; keeps an incomplete trailing frame."""
        return self._run(data, final=False)

    def feed_datagram(self, data: bytes) -> list[Decoded]:
        """Decode one self-contained datagram (an incomplete frame in it is dropped). Work is
        bounded: a datagram over ``max_datagram_bytes`` is counted ``oversize`` and not read;
        after ``max_rejects`` rejected frame starts the rest is abandoned (``overload``)."""
        if len(data) > self.max_datagram_bytes:
            self._c["bytes_in"] += len(data)
            self._c["oversize"] += 1
            return []
        return self._run(data, final=True)

    def flush(self) -> list[Decoded]:
        """End of stream: decode what is left, dropping an incomplete tail."""
        return self._run(b"", final=True)

    def _run(self, data: bytes, final: bool) -> list[Decoded]:
        c = self._c
        c["bytes_in"] += len(data)
        buf = self._buf
        buf.extend(data)
        out: list[Decoded] = []
        i, n = 0, len(buf)
        rejects = 0
        while i < n:
            if final and rejects >= self.max_rejects:
                c["overload"] += 1
                c["garbage_bytes"] += n - i
                i = n
                break
            b = buf[i]
            if b != _V2 and b != _V1:
                j2, j1 = buf.find(_V2, i), buf.find(_V1, i)
                j = min(x for x in (j2, j1, n) if x >= 0)
                c["garbage_bytes"] += j - i
                i = j
                continue
            if b == _V2:
                total = -1 if n - i < 3 else 12 + buf[i + 1] + (13 if buf[i + 2] & 1 else 0)
            else:
                total = 8 + buf[i + 1] if n - i >= 2 else -1
            if total < 0 or n - i < total:
                if not final:
                    break
                c["truncated"] += 1
                rejects += 1
                i += 1
                continue
            rec_ok = self._frame(buf[i : i + total], out)
            if rec_ok:
                i += total
            else:
                rejects += 1
                i += 1
        del buf[:i]
        if final:
            buf.clear()
        return out

    def _frame(self, frame: bytearray, out: list[Decoded]) -> bool:
        """Decode one delimited frame; False if it was rejected (caller resyncs)."""
        c = self._c
        v2 = frame[0] == _V2
        if v2 and frame[2] & ~1:
            c["malformed"] += 1
            return False
        msg_id = frame[7] | frame[8] << 8 | frame[9] << 16 if v2 else frame[5]
        fast = self._fast.get(msg_id)
        if fast is not None:
            return self._fast_frame(frame, v2, msg_id, fast, out)
        try:
            msg = self._mav.decode(frame)
        except mavlink.MAVError as exc:
            c["bad_crc" if "CRC" in str(exc.message) else "malformed"] += 1
            return False
        except Exception:
            c["malformed"] += 1
            return False
        if isinstance(msg, mavlink.MAVLink_unknown):
            c["unknown_id"] += 1
            return False
        hdr = msg.get_header()
        self._accept(frame, hdr.srcSystem, hdr.srcComponent, hdr.seq)
        handler = self._handlers.get(msg_id)
        if handler is None:
            c["unhandled"] += 1
            return True
        try:
            rec = handler(msg, hdr.srcSystem, hdr.srcComponent)
        except (ValueError, TypeError, IndexError, OverflowError):
            c["malformed"] += 1
            return True
        if rec is not None:
            c["records"] += 1
            out.append(rec)
        return True

    def _accept(self, frame: bytearray, sys: int, comp: int, seq: int) -> None:
        """Book-keeping of a CRC-valid frame: counts, sequence gaps, the raw-frame hook."""
        self._c["frames"] += 1
        src = (sys, comp)
        exp = self._next_seq.get(src)
        if exp is not None and seq != exp:
            self._c["seq_lost"] += (seq - exp) % 256
        self._next_seq[src] = (seq + 1) % 256
        if self._on_frame is not None:
            self._on_frame(bytes(frame))

    def _fast_frame(
        self,
        frame: bytearray,
        v2: bool,
        msg_id: int,
        handler: Callable[[tuple[Any, ...], int, int], Decoded | None],
        out: list[Decoded],
    ) -> bool:
        """The hot HIL messages: CRC check and ``struct`` unpack here, no message objects."""
        c = self._c
        cls = _FAST_CLASSES[msg_id]
        sig = 13 if v2 and frame[2] & 1 else 0
        end = len(frame) - 2 - sig
        if _CRC.unpack_from(frame, end)[0] != _crc(frame[:end], cls.crc_extra):
            c["bad_crc"] += 1
            return False
        hdr = 10 if v2 else 6
        payload = bytes(frame[hdr:end])
        size = cls.unpacker.size
        if len(payload) > size:
            c["malformed"] += 1
            return False
        if v2:
            seq, sys, comp = frame[4], frame[5], frame[6]
        else:
            seq, sys, comp = frame[2], frame[3], frame[4]
        self._accept(frame, sys, comp, seq)
        fields = cls.unpacker.unpack(payload + bytes(size - len(payload)))
        try:
            rec = handler(fields, sys, comp)
        except (ValueError, TypeError, IndexError, OverflowError):
            c["malformed"] += 1
            return True
        if rec is not None:
            c["records"] += 1
            out.append(rec)
        return True

    # own-ship pairing ------------------------------------------------------------------
    # ODOMETRY wire tuple: time_usec, x, y, z, q[4], vx, vy, vz, p, q, r, cov[21], cov[21],
    # frame_id, child_frame_id, reset_counter, estimator_type, quality.
    # DEBUG_FLOAT_ARRAY wire tuple: time_usec, array_id, name, data[58].
    def _odometry(self, f: tuple[Any, ...], sys: int, comp: int) -> None:
        if (sys, comp) in self._pending_odo:
            self._c["unpaired"] += 1
        self._pending_odo[(sys, comp)] = f
        return None

    def _extras(self, f: tuple[Any, ...], sys: int, comp: int) -> OwnShipState | None:
        if _s(f[2]) != OWNSHIP_EXTRAS_NAME:
            self._c["unhandled"] += 1
            return None
        odo = self._pending_odo.pop((sys, comp), None)
        if odo is None or odo[0] != f[0] or f[1] != OWNSHIP_EXTRAS_VERSION:
            self._c["unpaired"] += 1
            return None
        s = _own_ship(odo, f[3:12], self._origin)
        if s is None:
            self._c["malformed"] += 1
        return s


def _own_ship(
    odo: tuple[Any, ...], d: tuple[float, ...], origin: tuple[float, float, float]
) -> OwnShipState | None:
    """Assemble an OwnShipState from the two wire tuples (None if a number is not finite or
    the step halves are not integers); the origin is added back in float64."""
    nums = odo[1:14] + d
    if not _finite(nums):
        return None
    lo, hi = d[0], d[1]
    if lo != int(lo) or hi != int(hi) or not (0 <= lo < 65536 and 0 <= hi < 65536):
        return None
    return OwnShipState(
        time_us=int(odo[0]),
        step=int(lo) | (int(hi) << 16),
        p_N_m=(odo[1] + origin[0], odo[2] + origin[1], odo[3] + origin[2]),
        v_N_m_s=(odo[8], odo[9], odo[10]),
        a_N_m_s2=(d[2], d[3], d[4]),
        euler_rad=quat_to_euler(odo[4:8]),
        omega_B_rad_s=(odo[11], odo[12], odo[13]),
        v_air_B_m_s=(d[5], d[6], d[7]),
        rotor_speed_rad_s=d[8],
    )


_TLOG_T = struct.Struct(">Q")


def tlog_entry(frame: bytes, t_unix_us: int) -> bytes:
    """One .tlog record (the MAVProxy/QGC telemetry-log format pymavlink reads): the 8-byte
    big-endian wall-clock time in microseconds since 1970, then the raw frame. Feed it the
    frames of ``MavlinkDecoder(on_frame=...)`` or of an encoder, one frame per record."""
    return _TLOG_T.pack(t_unix_us) + frame


def decode_one(data: bytes) -> list[Decoded]:
    """Decode a self-contained byte string with a fresh decoder (tests, tools)."""
    return MavlinkDecoder().feed_datagram(data)


def quantize_own_ship(
    s: OwnShipState, origin_N_m: Sequence[float] = (0.0, 0.0, 0.0)
) -> OwnShipState:
    """Exactly what the FCS receives for ``s`` after the wire round trip (for in-process
    runs that must match SIL bit for bit)."""
    recs = MavlinkDecoder(origin_N_m).feed_datagram(MavlinkEncoder(1, 1).own_ship(s, origin_N_m))
    out = recs[0]
    assert isinstance(out, OwnShipState)
    return out


# --------------------------------------------------------------------------- handlers


def _actuators(f: tuple[Any, ...], sys: int, comp: int) -> ActuatorFrame:
    # HIL_ACTUATOR_CONTROLS wire tuple: time_usec, flags, controls[16], mode
    u = f[2:7]
    if not _finite(u):
        raise ValueError("non-finite actuator channel")
    flags = int(f[1])
    cmd = ActuatorCommand(
        time_us=int(f[0]),
        step=flags >> 32,
        lat_pct=50.0 + 50.0 * u[0],
        lon_pct=50.0 + 50.0 * u[1],
        col_pct=100.0 * u[2],
        ped_pct=50.0 + 50.0 * u[3],
        throttle_pct=100.0 * u[4],
    )
    return ActuatorFrame(
        cmd=cmd,
        armed=bool(f[18] & mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
        lockstep=bool(flags & LOCKSTEP_FLAG),
    )


def _heartbeat(m: mavlink.MAVLink_heartbeat_message, sys: int, comp: int) -> Heartbeat:
    return Heartbeat(sys, comp, m.type, m.autopilot, m.base_mode, m.custom_mode, m.system_status)


def _statustext(m: mavlink.MAVLink_statustext_message, sys: int, comp: int) -> StatusText:
    return StatusText(sys, comp, m.severity, _s(m.text), m.id, m.chunk_seq)


def _named_value_float(
    m: mavlink.MAVLink_named_value_float_message, sys: int, comp: int
) -> NamedValueFloat:
    return NamedValueFloat(sys, comp, m.time_boot_ms, _s(m.name), m.value)


def _param_request_list(
    m: mavlink.MAVLink_param_request_list_message, sys: int, comp: int
) -> ParamRequestList:
    return ParamRequestList(sys, comp, m.target_system, m.target_component)


def _param_request_read(
    m: mavlink.MAVLink_param_request_read_message, sys: int, comp: int
) -> ParamRequestRead:
    return ParamRequestRead(
        sys, comp, m.target_system, m.target_component, _s(m.param_id), m.param_index
    )


def _param_set(m: mavlink.MAVLink_param_set_message, sys: int, comp: int) -> ParamSet:
    return ParamSet(
        sys, comp, m.target_system, m.target_component, _s(m.param_id), m.param_value, m.param_type
    )


def _param_value(m: mavlink.MAVLink_param_value_message, sys: int, comp: int) -> ParamValue:
    return ParamValue(
        sys, comp, _s(m.param_id), m.param_value, m.param_type, m.param_count, m.param_index
    )


def _command_long(m: mavlink.MAVLink_command_long_message, sys: int, comp: int) -> CommandLong:
    p = (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7)
    return CommandLong(sys, comp, m.target_system, m.target_component, m.command, m.confirmation, p)


def _command_ack(m: mavlink.MAVLink_command_ack_message, sys: int, comp: int) -> CommandAck:
    return CommandAck(sys, comp, m.command, m.result, m.target_system, m.target_component)


def _ftp(m: mavlink.MAVLink_file_transfer_protocol_message, sys: int, comp: int) -> FtpFrame:
    seq, session, opcode, *_ = _FTP_HDR.unpack(bytes(m.payload[: _FTP_HDR.size]))
    return FtpFrame(
        sys, comp, m.target_network, m.target_system, m.target_component, seq, session, opcode
    )


def _mission_request_list(
    m: mavlink.MAVLink_mission_request_list_message, sys: int, comp: int
) -> MissionRequestList:
    return MissionRequestList(sys, comp, m.target_system, m.target_component, m.mission_type)


def _command_int(m: mavlink.MAVLink_command_int_message, sys: int, comp: int) -> CommandInt:
    p = (m.param1, m.param2, m.param3, m.param4, float(m.x), float(m.y), m.z)
    return CommandInt(sys, comp, m.target_system, m.target_component, m.command, m.frame, p)


def _set_mode(m: mavlink.MAVLink_set_mode_message, sys: int, comp: int) -> SetMode:
    return SetMode(sys, comp, m.target_system, m.base_mode, int(m.custom_mode))


def _timesync(m: mavlink.MAVLink_timesync_message, sys: int, comp: int) -> Timesync:
    return Timesync(sys, comp, int(m.tc1), int(m.ts1))


def _ping(m: mavlink.MAVLink_ping_message, sys: int, comp: int) -> Ping:
    return Ping(sys, comp, int(m.time_usec), int(m.seq), m.target_system, m.target_component)
