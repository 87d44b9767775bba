"""The interface control document in code: one row per field of every message on every link.

``icd_rows(settings)`` returns the rows with ports, keys and rates taken from the settings;
``render_markdown(rows)`` prints the table that docs/ICD.md carries between its
``icd-table`` markers (a test checks the two match, and that the rows match the codecs:
MAVLink fields exist in the dialect, zenoh rows spell the payload ``struct`` layout).
Regenerate the table with ``python -m link.registry``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from link.settings import LinkSettings, load_settings


@dataclass(frozen=True)
class IcdRow:
    """One field of one message on one link."""

    link: str  # HIL own-ship | HIL actuators | HIL status | GCS down | GCS up | drogue | event
    direction: str  # e.g. "plant->FCS"
    endpoint: str  # UDP destination or zenoh key
    rate: str  # "100 Hz", "on event", "on request"
    message: str  # MAVLink message name or zenoh payload name
    field: str  # wire field (MAVLink name, [i] or [a:b] for array elements)
    wire_type: str  # uint64, float32, char[50], f64, i64, 4s, u16 ...
    unit: str  # SI unit or wire unit ("-" if none)
    frame: str  # NED, body FRD, geodetic, "-"
    content: str  # what it carries / scaling / fixed value


_COLUMNS = [f.name for f in fields(IcdRow)]
_HEADERS = [
    "link",
    "direction",
    "endpoint",
    "rate",
    "message",
    "field",
    "type",
    "unit",
    "frame",
    "content",
]


def icd_rows(s: LinkSettings | None = None) -> list[IcdRow]:
    """Every field of every link, with endpoints and rates from ``s`` (default settings)."""
    s = s if s is not None else load_settings()
    m, z, r = s.mavlink, s.zenoh, s.rates
    rows: list[IcdRow] = []

    def add(link: str, d: str, ep: str, rate: str, msg: str, spec: list[tuple[str, ...]]) -> None:
        for f, t, u, fr, c in spec:
            rows.append(IcdRow(link, d, ep, rate, msg, f, t, u, fr, c))

    fcs_ep = f"udp {m.host}:{m.fcs_port}"
    plant_ep = f"udp {m.host}:{m.plant_port}"
    gcs_ep = f"udp {m.gcs_host}:{m.gcs_port}"
    fcs_rate = f"{r.fcs_hz} Hz"
    tel = f"{r.telemetry_hz} Hz"
    # -- HIL: own-ship state, plant -> FCS, both frames in one datagram --------------------
    own = ("HIL own-ship", "plant->FCS", fcs_ep, fcs_rate)
    add(
        *own,
        "ODOMETRY",
        [
            ("time_usec", "uint64", "us", "-", "OwnShipState.time_us (sim time)"),
            ("frame_id", "uint8", "-", "-", "MAV_FRAME_LOCAL_NED (1)"),
            ("child_frame_id", "uint8", "-", "-", "MAV_FRAME_LOCAL_NED (1): velocity in NED"),
            ("x", "float32", "m", "NED", "p_N_m[0] - origin_N_m[0]; error <= |x| 2^-24"),
            ("y", "float32", "m", "NED", "p_N_m[1] - origin_N_m[1]; error <= |y| 2^-24"),
            ("z", "float32", "m", "NED", "p_N_m[2] - origin_N_m[2]; error <= |z| 2^-24"),
            ("q", "float32[4]", "-", "body FRD to NED", "w,x,y,z from euler_rad (3-2-1)"),
            ("vx", "float32", "m/s", "NED", "v_N_m_s[0]"),
            ("vy", "float32", "m/s", "NED", "v_N_m_s[1]"),
            ("vz", "float32", "m/s", "NED", "v_N_m_s[2]"),
            ("rollspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[0] (p)"),
            ("pitchspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[1] (q)"),
            ("yawspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[2] (r)"),
            ("pose_covariance", "float32[21]", "-", "-", "NaN first = unknown"),
            ("velocity_covariance", "float32[21]", "-", "-", "NaN first = unknown"),
            ("reset_counter", "uint8", "-", "-", "0"),
            ("estimator_type", "uint8", "-", "-", "MAV_ESTIMATOR_TYPE_MOCAP (6): truth"),
            ("quality", "int8", "%", "-", "100"),
        ],
    )
    add(
        *own,
        "DEBUG_FLOAT_ARRAY",
        [
            ("time_usec", "uint64", "us", "-", "same as ODOMETRY.time_usec (pairs the frames)"),
            ("name", "char[10]", "-", "-", '"aar_own"'),
            ("array_id", "uint16", "-", "-", "own-ship extras layout version (1)"),
            ("data[0]", "float32", "-", "-", "step & 0xFFFF (exact)"),
            ("data[1]", "float32", "-", "-", "step >> 16 (exact)"),
            ("data[2:5]", "float32[3]", "m/s^2", "NED", "a_N_m_s2"),
            ("data[5:8]", "float32[3]", "m/s", "body FRD", "v_air_B_m_s (air-relative)"),
            ("data[8]", "float32", "rad/s", "-", "rotor_speed_rad_s"),
        ],
    )
    # -- HIL: actuators, FCS -> plant ------------------------------------------------------
    add(
        "HIL actuators",
        "FCS->plant",
        plant_ep,
        fcs_rate,
        "HIL_ACTUATOR_CONTROLS",
        [
            ("time_usec", "uint64", "us", "-", "sim time of the own-ship state answered"),
            ("controls[0]", "float32", "-", "-", "lat = (lat_pct - 50)/50, -1..1"),
            ("controls[1]", "float32", "-", "-", "lon = (lon_pct - 50)/50, -1..1"),
            ("controls[2]", "float32", "-", "-", "col = col_pct/100, 0..1 (0 = full down)"),
            ("controls[3]", "float32", "-", "-", "ped = (ped_pct - 50)/50, -1..1"),
            ("controls[4]", "float32", "-", "-", "throttle = throttle_pct/100 (1 = governor ref.)"),
            ("controls[5:16]", "float32[11]", "-", "-", "0"),
            ("mode", "uint8", "-", "-", "129 armed (CUSTOM_MODE|SAFETY_ARMED), 1 disarmed"),
            ("flags", "uint64", "-", "-", "bit0 lockstep; bits 32-63 ActuatorCommand.step"),
        ],
    )
    add(
        "HIL status",
        "plant->FCS",
        fcs_ep,
        "on docking",
        "STATUSTEXT",
        [
            ("severity", "uint8", "-", "-", "NOTICE (5) docked, WARNING (4) miss"),
            ("text", "char[50]", "-", "-", '"DOCKED err=0.123m vc=1.20m/s" or "MISS ..."'),
        ],
    )
    add(
        "HIL status",
        "plant->FCS",
        fcs_ep,
        "at the end of a run",
        "STATUSTEXT",
        [
            ("severity", "uint8", "-", "-", "NOTICE (5)"),
            ("text", "char[50]", "-", "-", '"RUN END: <reason>": the FCS exits with status 0'),
        ],
    )
    # -- ground station, FCS -> GCS --------------------------------------------------------
    hb = f"{r.gcs_heartbeat_hz} Hz"
    dn = ("GCS down", f"FCS {m.fcs_system_id}:{m.fcs_component_id}->GCS", gcs_ep)
    add(
        *dn,
        hb,
        "HEARTBEAT",
        [
            ("type", "uint8", "-", "-", "MAV_TYPE_HELICOPTER (4)"),
            ("autopilot", "uint8", "-", "-", "MAV_AUTOPILOT_GENERIC (0)"),
            (
                "base_mode",
                "uint8",
                "-",
                "-",
                "CUSTOM_MODE_ENABLED (1) | SAFETY_ARMED (128) while the FCS flies the aircraft",
            ),
            ("custom_mode", "uint32", "-", "-", "0xAA0000 + RefuelPhase value"),
            (
                "system_status",
                "uint8",
                "-",
                "-",
                "STANDBY (3) before flying, ACTIVE (4), CRITICAL (5) drogue lost, "
                "EMERGENCY (6) plant lost",
            ),
        ],
    )
    add(
        *dn,
        tel,
        "SYS_STATUS",
        [
            (
                "onboard_control_sensors_present",
                "uint32",
                "-",
                "-",
                "gyro, accel, AHRS, GPS (plant link); rate/attitude/altitude/position control; "
                "VISION_POSITION (drogue telemetry); PREARM_CHECK (signing on)",
            ),
            ("onboard_control_sensors_enabled", "uint32", "-", "-", "controls while flying"),
            (
                "onboard_control_sensors_health",
                "uint32",
                "-",
                "-",
                "plant link fresh, drogue age <= MD_DRG_TMO, no signature rejected for 1 s; "
                "absent fence/terrain/logging/mag/airspeed reported healthy",
            ),
            ("load", "uint16", "d%", "-", "FCS execution time / period"),
            ("errors_comm", "uint16", "-", "-", "frames dropped by the HIL decoder"),
        ],
    )
    add(
        *dn,
        tel,
        "GPS_RAW_INT",
        [
            ("time_usec", "uint64", "us", "-", "sim time"),
            (
                "fix_type",
                "uint8",
                "-",
                "-",
                "GPS_FIX_TYPE_3D_FIX (3): simulation truth, no GPS model",
            ),
            ("lat", "int32", "1e-7 deg", "geodetic", "as GLOBAL_POSITION_INT"),
            ("lon", "int32", "1e-7 deg", "geodetic", "as GLOBAL_POSITION_INT"),
            ("alt", "int32", "mm", "MSL", "geo.alt_m - p_N_m[2]"),
            ("vel", "uint16", "cm/s", "-", "|v_N_m_s[0:2]|"),
            ("cog", "uint16", "cdeg", "-", "course over ground 0..35999"),
        ],
    )
    add(
        *dn,
        tel,
        "EXTENDED_SYS_STATE",
        [("landed_state", "uint8", "-", "-", "MAV_LANDED_STATE_IN_AIR (2) once flying")],
    )
    add(
        *dn,
        f"{r.telemetry_hz / 10:g} Hz",
        "HOME_POSITION",
        [
            ("latitude", "int32", "1e-7 deg", "geodetic", "own-ship position at the first step"),
            ("longitude", "int32", "1e-7 deg", "geodetic", "own-ship position at the first step"),
            ("altitude", "int32", "mm", "MSL", "own-ship position at the first step"),
            ("x", "float32", "m", "NED", "the same point, local"),
        ],
    )
    add(
        *dn,
        tel,
        "ATTITUDE",
        [
            ("roll", "float32", "rad", "body FRD to NED", "euler_rad[0]"),
            ("pitch", "float32", "rad", "body FRD to NED", "euler_rad[1]"),
            ("yaw", "float32", "rad", "body FRD to NED", "euler_rad[2]"),
            ("rollspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[0]"),
            ("pitchspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[1]"),
            ("yawspeed", "float32", "rad/s", "body FRD", "omega_B_rad_s[2]"),
        ],
    )
    add(
        *dn,
        tel,
        "LOCAL_POSITION_NED",
        [
            ("x", "float32", "m", "NED", "p_N_m[0]"),
            ("y", "float32", "m", "NED", "p_N_m[1]"),
            ("z", "float32", "m", "NED", "p_N_m[2]"),
            ("vx", "float32", "m/s", "NED", "v_N_m_s[0]"),
            ("vy", "float32", "m/s", "NED", "v_N_m_s[1]"),
            ("vz", "float32", "m/s", "NED", "v_N_m_s[2]"),
        ],
    )
    g = m.geo
    ref = f"about lat {g.lat_deg}, lon {g.lon_deg}, alt {g.alt_m} m (WGS-84 radii)"
    add(
        *dn,
        tel,
        "GLOBAL_POSITION_INT",
        [
            ("lat", "int32", "1e-7 deg", "geodetic", f"from NED {ref}"),
            ("lon", "int32", "1e-7 deg", "geodetic", f"from NED {ref}"),
            ("alt", "int32", "mm", "MSL", "geo.alt_m - p_N_m[2]"),
            ("relative_alt", "int32", "mm", "above NED origin", "-p_N_m[2]"),
            ("vx", "int16", "cm/s", "NED", "v_N_m_s[0]"),
            ("vy", "int16", "cm/s", "NED", "v_N_m_s[1]"),
            ("vz", "int16", "cm/s", "NED", "v_N_m_s[2]"),
            ("hdg", "uint16", "cdeg", "-", "yaw 0..35999"),
        ],
    )
    add(
        *dn,
        tel,
        "VFR_HUD",
        [
            ("airspeed", "float32", "m/s", "-", "|v_air_B_m_s|"),
            ("groundspeed", "float32", "m/s", "-", "|v_N_m_s[0:2]|"),
            ("heading", "int16", "deg", "-", "yaw 0..359"),
            ("throttle", "uint16", "%", "-", "throttle_pct"),
            ("alt", "float32", "m", "MSL", "geo.alt_m - p_N_m[2]"),
            ("climb", "float32", "m/s", "-", "-v_N_m_s[2]"),
        ],
    )
    add(
        *dn,
        tel,
        "NAMED_VALUE_FLOAT",
        [
            (
                "name",
                "char[10]",
                "-",
                "-",
                '"dock_err" (m) | "closure" (m/s) | "phase" (RefuelPhase) | "sim_s" (s)',
            ),
            (
                "value",
                "float32",
                "m, m/s, -, s",
                "-",
                "docking error, closure rate, phase, simulation time",
            ),
        ],
    )
    add(
        *dn,
        "on phase change",
        "STATUSTEXT",
        [
            ("severity", "uint8", "-", "-", "INFO (6)"),
            ("text", "char[50]", "-", "-", '"FCS phase <NAME>" (RefuelPhase name)'),
        ],
    )
    add(
        *dn,
        "as the plant sends them",
        "STATUSTEXT",
        [
            ("severity", "uint8", "-", "-", "as received from the plant"),
            (
                "text",
                "char[50]",
                "-",
                "-",
                "the plant's docking judgement, forwarded (plant socket only, printable ASCII)",
            ),
        ],
    )
    add(
        *dn,
        "on failure or refusal",
        "STATUSTEXT",
        [
            ("severity", "uint8", "-", "-", "WARNING (4) refusals, CRITICAL (2), EMERGENCY (0)"),
            (
                "text",
                "char[50]",
                "-",
                "-",
                '"CMD <id>: <reason>", "PARAM <id> refused: <reason>", "REJECTED <counts>", '
                '"FAILSAFE ...", "FCS stopping: ..." (rate-limited)',
            ),
        ],
    )
    add(
        *dn,
        "on request",
        "PARAM_VALUE",
        [
            ("param_id", "char[16]", "-", "-", "gain name (<= 16 chars)"),
            ("param_value", "float32", "param unit", "-", "value; INT32 ones bytewise"),
            (
                "param_type",
                "uint8",
                "-",
                "-",
                "REAL32 (9); INT32 (6) for booleans, OL_CTRL (an enum) and MD_MAX_ATT",
            ),
            ("param_count", "uint16", "-", "-", "number of parameters"),
            ("param_index", "uint16", "-", "-", "0..count-1"),
        ],
    )
    add(
        *dn,
        "on request",
        "COMMAND_ACK",
        [
            ("command", "uint16", "-", "-", "the COMMAND_LONG / COMMAND_INT command answered"),
            (
                "result",
                "uint8",
                "-",
                "-",
                "MAV_RESULT_*: exactly one per command; ACCEPTED only for what happened",
            ),
            ("target_system", "uint8", "-", "-", "the sender"),
        ],
    )
    add(
        *dn,
        "on request",
        "PARAM_ERROR",
        [
            ("param_id", "char[16]", "-", "-", "the parameter refused"),
            (
                "error",
                "uint8",
                "-",
                "-",
                "DOES_NOT_EXIST, VALUE_OUT_OF_RANGE, PERMISSION_DENIED (locked)",
            ),
        ],
    )
    add(
        *dn,
        "on request",
        "AUTOPILOT_VERSION",
        [
            (
                "capabilities",
                "uint64",
                "-",
                "-",
                "MAVLINK2 | COMMAND_INT | PARAM_ENCODE_BYTEWISE",
            ),
            (
                "flight_sw_version",
                "uint32",
                "-",
                "-",
                "package version major<<24|minor<<16|patch<<8",
            ),
            ("uid", "uint64", "-", "-", "0xAA5200000000 | sysid<<8 | compid"),
        ],
    )
    add(
        *dn,
        "on request",
        "TIMESYNC",
        [
            ("tc1", "int64", "ns", "-", "FCS time since start"),
            ("ts1", "int64", "ns", "-", "the request's ts1"),
        ],
    )
    add(*dn, "on request", "PING", [("seq", "uint32", "-", "-", "the request's seq and time")])
    add(
        *dn,
        "on request",
        "MESSAGE_INTERVAL",
        [
            ("message_id", "uint16", "-", "-", "a streamed message"),
            ("interval_us", "int32", "us", "-", "sim-time interval now (-1 off)"),
        ],
    )
    add(
        *dn,
        "on request",
        "FILE_TRANSFER_PROTOCOL",
        [
            (
                "payload",
                "uint8[251]",
                "-",
                "-",
                "FTP NAK (opcode 129): FileNotFound / UnknownCommand",
            ),
        ],
    )
    add(
        *dn,
        "on request",
        "MISSION_COUNT",
        [
            ("count", "uint16", "-", "-", "0 (no mission)"),
        ],
    )
    # -- ground station, GCS -> FCS --------------------------------------------------------
    up = ("GCS up", f"GCS->FCS {m.fcs_system_id}:{m.fcs_component_id}", "reply to FCS source port")
    add(*up, "1 Hz", "HEARTBEAT", [("type", "uint8", "-", "-", "GCS presence")])
    add(
        *up,
        "on demand",
        "PARAM_REQUEST_LIST",
        [("target_system", "uint8", "-", "-", "FCS id or 0")],
    )
    add(
        *up,
        "on demand",
        "PARAM_REQUEST_READ",
        [
            ("param_id", "char[16]", "-", "-", "by name when param_index = -1"),
            ("param_index", "int16", "-", "-", "by index when >= 0"),
        ],
    )
    add(
        *up,
        "on demand",
        "PARAM_SET",
        [
            ("param_id", "char[16]", "-", "-", "gain name"),
            (
                "param_value",
                "float32",
                "param unit",
                "-",
                "new value (bounds enforced, locked in APPROACH/CONTACT, echoed)",
            ),
            ("param_type", "uint8", "-", "-", "REAL32 as a float; integer types bytewise"),
        ],
    )
    add(
        *up,
        "on demand",
        "COMMAND_LONG",
        [
            (
                "command",
                "uint16",
                "-",
                "-",
                "176 DO_SET_MODE, 400 ARM_DISARM, 512 REQUEST_MESSAGE, 511/510 SET/GET_MESSAGE_"
                "INTERVAL, 520 REQUEST_AUTOPILOT_CAPABILITIES; others UNSUPPORTED",
            ),
            (
                "param1",
                "float32",
                "-",
                "-",
                "DO_SET_MODE: MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1) set",
            ),
            (
                "param2",
                "float32",
                "-",
                "-",
                "DO_SET_MODE: custom mode 0xAA0001 STATION_KEEP, 0xAA0002 APPROACH, "
                "0xAA0004 BREAKAWAY",
            ),
            ("param3", "float32", "-", "-", "DO_SET_MODE: custom submode, must be 0"),
        ],
    )
    add(
        *up,
        "on demand",
        "COMMAND_INT",
        [("command", "uint16", "-", "-", "as COMMAND_LONG (param1..4; x, y, z unused)")],
    )
    add(
        *up,
        "on demand",
        "SET_MODE",
        [
            (
                "custom_mode",
                "uint32",
                "-",
                "-",
                "as DO_SET_MODE param2 (base_mode as param1); COMMAND_ACK command = 11",
            )
        ],
    )
    add(*up, "on demand", "TIMESYNC", [("tc1", "int64", "ns", "-", "0: a request")])
    add(*up, "on demand", "PING", [("target_system", "uint8", "-", "-", "0: a request")])
    add(
        *up,
        "on demand",
        "FILE_TRANSFER_PROTOCOL",
        [
            ("payload", "uint8[251]", "-", "-", "any FTP request: answered with a NAK"),
        ],
    )
    add(
        *up,
        "on demand",
        "MISSION_REQUEST_LIST",
        [("target_system", "uint8", "-", "-", "answered with MISSION_COUNT 0")],
    )
    # -- zenoh -----------------------------------------------------------------------------
    dr = ("drogue", f"tanker->FCS ({z.tanker_listen} listens)", z.drogue_key, f"{r.drogue_hz} Hz")
    head = [
        ("magic", "4s", "-", "-", ""),
        ("version", "u16", "-", "-", f"schema version ({z.schema_version})"),
        ("flags", "u16", "-", "-", ""),
        ("time_us", "i64", "us", "-", "sim time"),
        ("pub_mono_ns", "i64", "ns", "-", "publisher CLOCK_MONOTONIC at put"),
    ]

    def zhead(magic: str, flags: str) -> list[tuple[str, ...]]:
        out: list[tuple[str, ...]] = []
        for f, t, u, fr, c in head:
            c = {"magic": magic, "flags": flags}.get(f, c)
            out.append((f, t, u, fr, str(c)))
        return out

    vec: list[tuple[str, ...]] = [
        (f"{name}[{i}]", "f64", unit, "NED", f"drogue {what}")
        for name, unit, what in (
            ("p_N_m", "m", "position"),
            ("v_N_m_s", "m/s", "velocity"),
            ("a_N_m_s2", "m/s^2", "acceleration"),
        )
        for i in range(3)
    ]
    add(*dr, "drogue state", zhead('b"AARD"', "0") + vec)
    ev = ("event", f"tanker->FCS ({z.tanker_listen} listens)", z.event_key, "on docking")
    add(
        *ev,
        "docking event",
        zhead('b"AARE"', "bit0 docked, bit1 inside_basket")
        + [
            ("error_N_m[0]", "f64", "m", "NED", "probe tip - drogue centre"),
            ("error_N_m[1]", "f64", "m", "NED", "probe tip - drogue centre"),
            ("error_N_m[2]", "f64", "m", "NED", "probe tip - drogue centre"),
            ("error_norm_m", "f64", "m", "-", "|error_N_m|"),
            ("closure_rate_m_s", "f64", "m/s", "-", "closure at contact"),
            ("lateral_rel_vel_m_s", "f64", "m/s", "-", "lateral relative velocity"),
            ("vertical_rel_vel_m_s", "f64", "m/s", "-", "vertical relative velocity"),
        ],
    )
    return rows


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def render_markdown(rows: list[IcdRow]) -> str:
    """The ICD table as GitHub markdown (one line per row, '|' escaped)."""
    lines = [
        "| " + " | ".join(_HEADERS) + " |",
        "|" + "---|" * len(_HEADERS),
    ]
    for row in rows:
        lines.append("| " + " | ".join(_cell(getattr(row, c)) for c in _COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def parse_markdown(table: str) -> list[IcdRow]:
    """Rows of a table written by :func:`render_markdown` (header and rule skipped)."""
    out = []
    for line in table.strip().splitlines()[2:]:
        body = line.strip()[1:-1].replace("\\|", "\x00")
        cells = [c.strip().replace("\x00", "|") for c in body.split("|")]
        if len(cells) != len(_COLUMNS):
            raise ValueError(f"ICD row with {len(cells)} cells, expected {len(_COLUMNS)}: {line}")
        out.append(IcdRow(*cells))
    return out


BEGIN = "<!-- icd-table:begin (generated by: python -m link.registry) -->"
END = "<!-- icd-table:end -->"


def main() -> None:
    print(BEGIN)
    print(render_markdown(icd_rows()), end="")
    print(END)


if __name__ == "__main__":
    main()
