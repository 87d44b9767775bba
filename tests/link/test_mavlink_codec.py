"""MAVLink codecs: round trips (hypothesis), own-ship wire precision, interoperability with
pymavlink's own parser, ground-station helpers. Field meanings: docs/ICD.md."""

from __future__ import annotations

import math
import struct

from hypothesis import given, settings
from hypothesis import strategies as st

from link import mavlink_codec as mc
from link.messages import ActuatorCommand, DockingEvent, OwnShipState, RefuelPhase
from link.settings import GeoReference

mavlink = mc.mavlink
fin = st.floats(allow_nan=False, allow_infinity=False)
# Scenario box and then some: the run flies < 10 km from the origin (docs/design.md scenario).
pos = st.floats(-16000.0, 16000.0)
vel = st.floats(-200.0, 200.0)
small = st.floats(-50.0, 50.0)
vec = st.tuples(vel, vel, vel)
ang = st.floats(-math.pi, math.pi)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@st.composite
def own_ship(draw):
    return OwnShipState(
        time_us=draw(st.integers(0, 2**63 - 1)),
        step=draw(st.integers(0, 2**32 - 1)),
        p_N_m=draw(st.tuples(pos, pos, pos)),
        v_N_m_s=draw(vec),
        a_N_m_s2=draw(st.tuples(small, small, small)),
        # pitch kept 10 deg away from gimbal lock, where Euler angles are not unique
        euler_rad=(draw(ang), draw(st.floats(-1.39, 1.39)), draw(ang)),
        omega_B_rad_s=draw(st.tuples(small, small, small)),
        v_air_B_m_s=draw(vec),
        rotor_speed_rad_s=draw(st.floats(0.0, 40.0)),
    )


def _roundtrip(s: OwnShipState, origin=(0.0, 0.0, 0.0)) -> OwnShipState:
    enc = mc.MavlinkEncoder(2, 1)
    dec = mc.MavlinkDecoder(origin)
    out = dec.feed_datagram(enc.own_ship(s, origin))
    assert len(out) == 1 and isinstance(out[0], OwnShipState), dec.counts
    return out[0]


@settings(max_examples=200, deadline=None)
@given(own_ship())
def test_own_ship_round_trip_and_precision(s):
    r = _roundtrip(s)
    assert r.time_us == s.time_us and r.step == s.step  # integers travel exactly
    for a, b in zip(s.p_N_m, r.p_N_m, strict=True):
        # float32 rounding: at most half an ulp = |x| 2^-24; below 16.4 km that is < 0.5 mm,
        # the budget that keeps a docking result within 1 mm (ICD "own-ship precision").
        assert abs(a - b) <= abs(a) * 2.0**-24 + 1e-12
        assert abs(a - b) < 0.5e-3
    for va, vb in (
        (s.v_N_m_s, r.v_N_m_s),
        (s.a_N_m_s2, r.a_N_m_s2),
        (s.omega_B_rad_s, r.omega_B_rad_s),
        (s.v_air_B_m_s, r.v_air_B_m_s),
    ):
        for a, b in zip(va, vb, strict=True):
            # float32, half an ulp; below the float32 normal range (1.2e-38) the absolute
            # error is at most that range, hence the floor.
            assert abs(a - b) <= abs(a) * 2.0**-24 + 1.2e-38
    assert (
        abs(s.rotor_speed_rad_s - r.rotor_speed_rad_s) <= s.rotor_speed_rad_s * 2.0**-24 + 1.2e-38
    )
    # Attitude via a float32 quaternion: each component within 2^-25, which moves an angle by
    # ~1e-7 rad, amplified up to 1/cos(pitch) ~ 5.6 at |pitch| = 1.39 rad: 5e-6 rad bounds it.
    for a, b in zip(s.euler_rad, r.euler_rad, strict=True):
        assert abs(_wrap(a - b)) < 5e-6


@settings(max_examples=50, deadline=None)
@given(own_ship(), st.tuples(pos, pos, st.floats(-2000.0, 0.0)))
def test_origin_shift_keeps_precision_near_origin(s, origin):
    # With the origin at the scenario's start, positions are small on the wire: the error is
    # bounded by |p - origin| 2^-24 (plus float64 rounding of the addition, ~1e-12 m).
    r = _roundtrip(s, origin)
    for a, b, o in zip(s.p_N_m, r.p_N_m, origin, strict=True):
        assert abs(a - b) <= abs(a - o) * 2.0**-24 + 1e-9


def test_quantize_own_ship_is_the_wire_value():
    s = OwnShipState(
        10_000,
        2,
        (1234.56789, -3.21, -1000.1),
        (56.6, 0.1, -0.2),
        (0.0, 0.1, 0.0),
        (0.05, 0.03, 1.2),
        (0.01, -0.02, 0.03),
        (56.0, 1.0, 2.0),
        27.0,
    )
    assert mc.quantize_own_ship(s) == _roundtrip(s)
    assert mc.quantize_own_ship(mc.quantize_own_ship(s)).p_N_m == mc.quantize_own_ship(s).p_N_m


pct = st.floats(0.0, 100.0)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(0, 2**63 - 1),
    st.integers(0, 2**32 - 1),
    pct,
    pct,
    pct,
    pct,
    st.floats(0.0, 150.0),
    st.booleans(),
    st.booleans(),
)
def test_actuators_round_trip(t, step, lat, lon, col, ped, thr, armed, lockstep):
    c = ActuatorCommand(t, step, lat, lon, col, ped, thr)
    (f,) = mc.decode_one(mc.MavlinkEncoder(1, 1).actuators(c, armed=armed, lockstep=lockstep))
    assert isinstance(f, mc.ActuatorFrame)
    assert (f.cmd.time_us, f.cmd.step, f.armed, f.lockstep) == (t, step, armed, lockstep)
    # normalised channel |u| <= 1.5 in float32: error <= 2^-24 * 1.5, times 50 or 100 %/unit
    # -> < 2e-5 % of stick travel.
    for a, b in zip(
        (lat, lon, col, ped, thr),
        (f.cmd.lat_pct, f.cmd.lon_pct, f.cmd.col_pct, f.cmd.ped_pct, f.cmd.throttle_pct),
        strict=True,
    ):
        assert abs(a - b) < 2e-5


def test_actuator_wire_layout_follows_px4_convention():
    c = ActuatorCommand(123, 7, 100.0, 0.0, 100.0, 50.0, 100.0)
    raw = mc.MavlinkEncoder(1, 1).actuators(c)
    (m,) = mavlink.MAVLink(None).parse_buffer(raw)
    assert m.get_type() == "HIL_ACTUATOR_CONTROLS"
    assert list(m.controls[:5]) == [1.0, -1.0, 1.0, 0.0, 1.0]
    assert m.mode == 129 and m.flags & 1 == 1 and m.flags >> 32 == 7 and m.time_usec == 123


def test_frames_parse_with_pymavlink_and_carry_ids():
    enc = mc.MavlinkEncoder(2, 1)
    raw = enc.own_ship(
        OwnShipState(
            5, 1, (1.0, 2.0, 3.0), (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, 27.0
        )
    )
    msgs = mavlink.MAVLink(None).parse_buffer(raw)
    assert [m.get_type() for m in msgs] == ["ODOMETRY", "DEBUG_FLOAT_ARRAY"]
    assert all(m.get_srcSystem() == 2 and m.get_srcComponent() == 1 for m in msgs)
    assert [m.get_seq() for m in msgs] == [0, 1]
    assert msgs[0].frame_id == mavlink.MAV_FRAME_LOCAL_NED
    assert math.isnan(msgs[0].pose_covariance[0])


@given(st.text(st.characters(min_codepoint=32, max_codepoint=126), min_size=1, max_size=120))
def test_statustext_round_trip_with_chunks(text):
    recs = mc.decode_one(mc.MavlinkEncoder(2, 1).statustext(text, mavlink.MAV_SEVERITY_NOTICE))
    assert all(isinstance(r, mc.StatusText) for r in recs)
    assert "".join(r.text for r in recs) == text.rstrip("\x00")
    assert len(recs) == max(1, math.ceil(len(text) / 50))
    assert all(r.severity == mavlink.MAV_SEVERITY_NOTICE for r in recs)


@given(st.text("abcdefghij_", min_size=1, max_size=10), fin, st.integers(0, 2**32 - 1))
def test_named_value_float_round_trip(name, value, t_ms):
    (r,) = mc.decode_one(mc.MavlinkEncoder(1, 1).named_value_float(t_ms, name, value))
    assert isinstance(r, mc.NamedValueFloat)
    assert (r.name, r.time_boot_ms) == (name, t_ms)
    # beyond the float32 range the encoder sends +-inf rather than fail
    big = abs(value) > 3.4028234663852886e38
    assert r.value == (math.copysign(math.inf, value) if big else mc.f32(value))


def test_refuel_figures_and_docking_text():
    enc = mc.MavlinkEncoder(1, 1)
    recs = mc.decode_one(enc.refuel_figures(1000, 0.123, 1.5, RefuelPhase.APPROACH))
    assert [(r.name, round(r.value, 6)) for r in recs] == [
        ("dock_err", 0.123),
        ("closure", 1.5),
        ("phase", 2.0),
    ]
    ev = DockingEvent(1, True, (0.1, 0.0, 0.0), 0.1, 1.2, 0.0, 0.0, True)
    (t,) = mc.decode_one(enc.docking_statustext(ev))
    assert t.text.startswith("DOCKED err=0.100m")


def test_heartbeat_is_a_generic_helicopter():
    (h,) = mc.decode_one(mc.MavlinkEncoder(1, 1).heartbeat(custom_mode=2, armed=True))
    assert (h.src_system, h.src_component) == (1, 1)
    assert h.mav_type == mavlink.MAV_TYPE_HELICOPTER
    assert h.autopilot == mavlink.MAV_AUTOPILOT_GENERIC
    assert h.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED and h.custom_mode == 2


def test_gcs_telemetry_frames_and_scaling():
    ref = GeoReference(lat_deg=37.0, lon_deg=-75.0, alt_m=0.0)
    s = OwnShipState(
        0,
        0,
        (1000.0, 500.0, -1000.0),
        (56.58, 1.0, -0.5),
        (0.0,) * 3,
        (0.1, 0.05, math.radians(350.0)),
        (0.0,) * 3,
        (56.0, 0.0, 3.0),
        27.0,
    )
    msgs = mavlink.MAVLink(None).parse_buffer(
        mc.MavlinkEncoder(1, 1).gcs_telemetry(1234, s, 80.0, ref)
    )
    by = {m.get_type(): m for m in msgs}
    assert set(by) == {"ATTITUDE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT", "VFR_HUD"}
    g = by["GLOBAL_POSITION_INT"]
    # 1000 m north at 37 deg: meridian radius M = a(1-e^2)/(1-e^2 sin^2)^1.5 = 6.35855e6 m
    # -> 9.011e-3 deg; 500 m east: prime-vertical radius 6.38588e6 m * cos 37 deg -> 5.617e-3
    # deg (WGS-84, worked by hand to 4 digits). 1e-7 deg wire step; 2e-6 deg tolerance covers
    # the 4-digit reference values.
    assert abs(g.lat / 1e7 - (37.0 + 9.011e-3)) < 2e-6
    assert abs(g.lon / 1e7 - (-75.0 + 5.617e-3)) < 2e-6
    assert (g.alt, g.relative_alt, g.vx, g.vy, g.vz, g.hdg) == (
        1_000_000,
        1_000_000,
        5658,
        100,
        -50,
        35000,
    )
    v = by["VFR_HUD"]
    assert v.heading == 350 and v.throttle == 80 and abs(v.climb - 0.5) < 1e-6
    assert abs(v.airspeed - math.hypot(56.0, 3.0)) < 1e-4


def test_parameter_and_command_protocol():
    gcs, fcs = mc.MavlinkEncoder(255, 230), mc.MavlinkEncoder(1, 1)
    recs = mc.decode_one(
        gcs.param_request_list(1, 1)
        + gcs.param_request_read(1, 1, "OL_KP_X")
        + gcs.param_set(1, 1, "OL_KP_X", 0.5)
        + gcs.command_long(1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,))
    )
    lst, rd, st_, cmd = recs
    assert isinstance(lst, mc.ParamRequestList) and mc.is_for(lst, 1, 1)
    assert (rd.param_id, rd.param_index) == ("OL_KP_X", -1)
    assert (st_.param_id, st_.value) == ("OL_KP_X", 0.5)
    assert (
        cmd.command == 400
        and cmd.params[0] == 1.0
        and (cmd.src_system, cmd.src_component) == (255, 230)
    )
    assert not mc.is_for(mc.ParamRequestList(255, 230, 7, 1), 1, 1)
    (pv,) = mc.decode_one(fcs.param_value("OL_KP_X", 0.41, 3, 12))
    assert (pv.param_id, pv.param_index, pv.param_count) == ("OL_KP_X", 3, 12)
    assert pv.param_type == mavlink.MAV_PARAM_TYPE_REAL32 and abs(pv.value - 0.41) < 1e-7
    (ack,) = mc.decode_one(fcs.command_ack(400, mavlink.MAV_RESULT_ACCEPTED, 255, 230))
    assert (ack.command, ack.result, ack.target_system) == (400, 0, 255)
    (mcnt,) = mavlink.MAVLink(None).parse_buffer(fcs.mission_count(255, 230))
    assert mcnt.count == 0


def test_ftp_request_is_answered_with_a_nak():
    gcs, fcs = mc.MavlinkEncoder(255, 230), mc.MavlinkEncoder(1, 1)
    (req,) = mc.decode_one(gcs.ftp_request(1, 1, seq=41, opcode=mc.FTP_OP_OPEN_FILE_RO))
    assert isinstance(req, mc.FtpFrame) and req.opcode == mc.FTP_OP_OPEN_FILE_RO
    (m,) = mavlink.MAVLink(None).parse_buffer(fcs.ftp_nak(req))
    assert (m.target_system, m.target_component) == (255, 230)
    seq, session, opcode, size, req_op = struct.unpack("<HBBBB", bytes(m.payload[:6]))
    assert (seq, opcode, size, req_op) == (42, mc.FTP_OP_NAK, 1, mc.FTP_OP_OPEN_FILE_RO)
    assert m.payload[12] == mc.FTP_ERR_FILE_NOT_FOUND  # data[0] after the 12-byte header


def test_euler_quaternion_identity_cases():
    assert mc.euler_to_quat((0.0, 0.0, 0.0)) == (1.0, 0.0, 0.0, 0.0)
    r, p, y = mc.quat_to_euler(mc.euler_to_quat((0.0, 0.0, math.pi / 2)))
    assert abs(y - math.pi / 2) < 1e-15 and abs(r) < 1e-15 and abs(p) < 1e-15


def test_fast_framing_equals_pymavlink_pack_byte_for_byte():
    s = OwnShipState(
        123_456,
        70_000,
        (1234.5, -3.25, -1000.0),
        (56.6, 0.1, -0.2),
        (0.01, 0.0, -0.03),
        (0.05, 0.03, 1.2),
        (0.01, -0.02, 0.03),
        (56.0, 1.0, 2.0),
        27.0,
    )
    c = ActuatorCommand(5_000, 99, 50.5, 40.0, 60.0, 45.0, 100.0)
    ours = mc.MavlinkEncoder(2, 1)
    ref = mc.MavlinkEncoder(2, 1)
    q = list(mc.euler_to_quat(s.euler_rad))
    cov = [math.nan] + [0.0] * 20
    odo = mavlink.MAVLink_odometry_message(
        s.time_us, 1, 1, *s.p_N_m, q, *s.v_N_m_s, *s.omega_B_rad_s, cov, cov, 0, 6, 100
    )
    data = [70_000 & 0xFFFF, 70_000 >> 16, *s.a_N_m_s2, *s.v_air_B_m_s, 27.0] + [0.0] * 49
    dfa = mavlink.MAVLink_debug_float_array_message(s.time_us, b"aar_own", 1, data)
    assert ours.own_ship(s) == ref.pack(odo) + ref.pack(dfa)
    u = [0.01, -0.2, 0.6, -0.1, 1.0] + [0.0] * 11
    hac = mavlink.MAVLink_hil_actuator_controls_message(5_000, u, 129, 1 | (99 << 32))
    assert ours.actuators(c) == ref.pack(hac)


def test_signed_frames_decode_on_the_fast_path():
    # a signing peer appends 13 bytes; we do not verify signatures (no key on this link)
    mav = mavlink.MAVLink(None, 1, 1)
    mav.signing.secret_key = bytes(32)
    mav.signing.sign_outgoing = True
    u = [0.0] * 16
    raw = mavlink.MAVLink_hil_actuator_controls_message(7, u, 129, 1 | (3 << 32)).pack(mav)
    (f,) = mc.decode_one(bytes(raw))
    assert f.cmd.step == 3 and f.cmd.time_us == 7 and f.lockstep


def test_tlog_records_read_back_with_mavutil(tmp_path):
    from pymavlink import mavutil

    enc = mc.MavlinkEncoder(1, 1)
    frames: list[bytes] = []
    dec = mc.MavlinkDecoder(on_frame=frames.append)
    dec.feed_datagram(enc.heartbeat(custom_mode=1, armed=False) + enc.statustext("APPROACH"))
    path = tmp_path / "run.tlog"
    t0 = 1_700_000_000_000_000
    path.write_bytes(b"".join(mc.tlog_entry(f, t0 + 1000 * k) for k, f in enumerate(frames)))
    log = mavutil.mavlink_connection(str(path))
    got = []
    while (m := log.recv_match()) is not None:
        got.append((m.get_type(), round(m._timestamp, 3)))
    assert got == [("HEARTBEAT", 1_700_000_000.0), ("STATUSTEXT", 1_700_000_000.001)]
