"""fcs.gcs_link in-process: a real FcsCore and real loopback sockets, the test speaking as a
ground station (our encoder, pymavlink's framing). Modes and their encodings, one ACK per
command, authority (allow-list, signing), parameter types and locks, request limits, the
standard services. End to end with real processes and clients: tests/sil/test_sil_gcs*.py,
test_sil_signing.py, test_sil_mavproxy.py, test_sil_mavsdk.py."""

from __future__ import annotations

import time
from dataclasses import replace

import pytest

from fcs.core import FcsCore
from fcs.gcs_link import (
    CUSTOM_MODE_BASE,
    PARAM_BURST,
    GcsLink,
    ModeArbiter,
    VehicleView,
    custom_mode,
    phase_of,
    sanitize,
)
from link import mavlink_codec as mc
from link import signing
from link.messages import OwnShipState, RefuelPhase
from link.settings import GeoReference
from link.udp import UdpEndpoint

R = mc.mavlink
OWN = OwnShipState(
    time_us=1_000_000, step=100, p_N_m=(10.0, 20.0, -985.0), v_N_m_s=(56.0, 0.0, 0.0),
    a_N_m_s2=(0.0, 0.0, 0.0), euler_rad=(0.0, 0.05, 0.0), omega_B_rad_s=(0.0, 0.0, 0.0),
    v_air_B_m_s=(56.0, 0.0, 0.0), rotor_speed_rad_s=27.0,
)  # fmt: skip


class Rig:
    """One GcsLink on loopback with a ground-station socket the test talks through."""

    def __init__(self, secret: bytes | None = None, phase=RefuelPhase.STANDBY, flying=True):
        self.core = FcsCore()
        self.core.state = replace(self.core.state, phase=phase)
        self.flying = flying
        self.gcs = UdpEndpoint("127.0.0.1", 0)
        ep = UdpEndpoint("127.0.0.1", 0, remote=self.gcs.local_addr)
        self.link = GcsLink(
            "gcs", ep, mc.MavlinkEncoder(1, 1),
            params=lambda: self.core.params, set_param=self.core.set_param, view=self.view,
            arbiter=ModeArbiter(self.core), geo=GeoReference(), secret=secret,
        )  # fmt: skip
        self.dec = mc.MavlinkDecoder()
        self.got: list[object] = []

    def view(self) -> VehicleView:
        return VehicleView(
            time_boot_ms=1234, flying=self.flying, phase=self.core.state.phase,
            system_status=4, own=OWN, plant_ok=True, drogue_ok=True, home_N_m=OWN.p_N_m,
        )  # fmt: skip

    def send(self, *frames: bytes) -> None:
        for f in frames:
            self.gcs.send_to(f, self.link.ep.local_addr)
        time.sleep(0.01)
        self.link.poll()
        self.link.tick()
        self.pump()

    def pump(self) -> list[object]:
        while (d := self.gcs.recv(0.01)) is not None:
            self.got.extend(self.dec.feed_datagram(d))
        return self.got

    def of(self, cls: type) -> list:
        return [r for r in self.got if isinstance(r, cls)]

    def close(self) -> None:
        self.gcs.close()
        self.link.ep.close()


@pytest.fixture
def rig():
    r = Rig()
    yield r
    r.close()


QGC, ROGUE = mc.MavlinkEncoder(255, 190), mc.MavlinkEncoder(77, 190)


def _set_mode(enc, p1: float, p2: float, p3: float = 0.0) -> bytes:
    return enc.command_long(1, 1, R.MAV_CMD_DO_SET_MODE, (p1, p2, p3))


def test_custom_modes_are_exact_in_float32_and_outside_other_stacks():
    for p in RefuelPhase:
        m = custom_mode(p)
        assert mc.f32(float(m)) == m and phase_of(mc.f32(float(m))) is p
    # ArduCopter's 0..27 and PX4's main modes (main << 16, 1..8) name no phase
    assert all(phase_of(x) is None for x in range(0, 64))
    assert all(phase_of(main << 16) is None for main in range(1, 9))
    assert phase_of(CUSTOM_MODE_BASE + 99) is None and phase_of(float("nan")) is None


def test_sanitize_keeps_printable_ascii_only():
    assert sanitize("DOCKED\x1b[2J\x07 ok\n") == "DOCKED?[2J? ok?"


def test_do_set_mode_encodings(rig):
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.STATION_KEEP)
    rig.send(
        _set_mode(QGC, 1.0, 4.0, 3.0),  # PX4 AUTO.LOITER (MAVSDK hold)
        _set_mode(QGC, 1.0, 2.0),  # ArduCopter ALT_HOLD
        _set_mode(QGC, 0.0, custom_mode(RefuelPhase.APPROACH)),  # custom flag missing
        _set_mode(QGC, 1.0, custom_mode(RefuelPhase.APPROACH), 1.0),  # submode 1
        _set_mode(QGC, 1.0, custom_mode(RefuelPhase.CONTACT)),  # not selectable
    )
    assert [a.result for a in rig.of(mc.CommandAck)] == [R.MAV_RESULT_DENIED] * 5
    assert rig.core.state.pending == ()


def test_mode_change_acknowledged_after_the_step_once(rig):
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.STATION_KEEP)
    rig.send(
        _set_mode(QGC, 1.0, custom_mode(RefuelPhase.APPROACH)),
        _set_mode(QGC, 1.0, custom_mode(RefuelPhase.BREAKAWAY)),
    )
    # the second one is refused at once (one change at a time); the first waits for a step
    assert [a.result for a in rig.of(mc.CommandAck)] == [R.MAV_RESULT_TEMPORARILY_REJECTED]
    assert rig.core.state.pending == ("approach",)
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.APPROACH, pending=())  # a step
    rig.link.arbiter.settle()
    rig.pump()
    assert [a.result for a in rig.of(mc.CommandAck)][1:] == [R.MAV_RESULT_ACCEPTED]
    rig.link.arbiter.settle()  # nothing pending: no second ACK
    assert len(rig.pump()) == len(rig.got) and len(rig.of(mc.CommandAck)) == 2


def test_mode_change_that_does_not_take_is_not_accepted(rig):
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.STATION_KEEP)
    rig.send(_set_mode(QGC, 1.0, custom_mode(RefuelPhase.APPROACH)))
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.BREAKAWAY, pending=())
    rig.link.arbiter.settle()
    rig.pump()
    assert [a.result for a in rig.of(mc.CommandAck)] == [R.MAV_RESULT_TEMPORARILY_REJECTED]
    assert any("did not take" in t.text for t in rig.of(mc.StatusText))


def test_set_mode_message_follows_do_set_mode_rules(rig):
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.STATION_KEEP)
    rig.send(QGC.set_mode(1, 1, 2), ROGUE.set_mode(1, 1, custom_mode(RefuelPhase.APPROACH)))
    assert [(a.command, a.result) for a in rig.of(mc.CommandAck)] == [(11, R.MAV_RESULT_DENIED)]
    rig.send(QGC.set_mode(1, 1, custom_mode(RefuelPhase.APPROACH)))
    assert rig.core.state.pending == ("approach",)
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.APPROACH, pending=())
    rig.link.arbiter.settle()
    rig.pump()
    assert [(a.command, a.result) for a in rig.of(mc.CommandAck)][1:] == [
        (11, R.MAV_RESULT_ACCEPTED)
    ]


def test_not_flying_arm_refused_disarm_accepted():
    r = Rig(flying=False)
    try:
        r.send(
            QGC.command_long(1, 1, R.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,)),
            QGC.command_long(1, 1, R.MAV_CMD_COMPONENT_ARM_DISARM, (0.0, 21196.0)),
            QGC.command_int(1, 1, R.MAV_CMD_NAV_RETURN_TO_LAUNCH),
        )
        assert [(a.command, a.result) for a in r.of(mc.CommandAck)] == [
            (R.MAV_CMD_COMPONENT_ARM_DISARM, R.MAV_RESULT_TEMPORARILY_REJECTED),
            (R.MAV_CMD_COMPONENT_ARM_DISARM, R.MAV_RESULT_ACCEPTED),
            (R.MAV_CMD_NAV_RETURN_TO_LAUNCH, R.MAV_RESULT_UNSUPPORTED),  # COMMAND_INT too
        ]
    finally:
        r.close()


def test_disarm_in_flight_denied_with_reason(rig):
    rig.send(QGC.command_long(1, 1, R.MAV_CMD_COMPONENT_ARM_DISARM, (0.0,)))
    assert [a.result for a in rig.of(mc.CommandAck)] == [R.MAV_RESULT_DENIED]
    assert any("disarm refused" in t.text for t in rig.of(mc.StatusText))


def test_allow_list(rig):
    rig.send(
        _set_mode(ROGUE, 1.0, custom_mode(RefuelPhase.STATION_KEEP)),
        ROGUE.param_set(1, 1, "PRB_Y", 2.8),
        ROGUE.param_request_read(1, 1, "PRB_Y"),  # reads are answered to anyone
    )
    assert rig.of(mc.CommandAck) == [] and rig.core.params.get("PRB_Y") == 0.8
    assert [p.value for p in rig.of(mc.ParamValue)] == [pytest.approx(0.8)]
    assert rig.link.c.not_allowed == 2


def test_signing_accepts_signed_rejects_the_rest():
    secret = signing.secret_from_passphrase("k")
    r = Rig(secret=secret)
    try:
        s = signing.Signer(secret, link_id=5)
        good = s.sign(QGC.param_set(1, 1, "MD_APPR_DELAY", 4.0))
        r.send(good, good, QGC.param_set(1, 1, "MD_APPR_DELAY", 5.0))
        assert r.core.params.get("MD_APPR_DELAY") == 4.0
        c = r.link.verifier.counts
        assert (c.ok, c.replay, c.unsigned) == (1, 1, 1)
        # everything the FCS sent is signed and verifies
        v = signing.Verifier(secret)
        r.link._last_hb_ns = -(10**18)  # a heartbeat due now
        r.link.tick()
        r.link.text("hello")
        frames = []
        while (d := r.gcs.recv(0.02)) is not None:
            frames += signing.split_frames(d)
        assert frames and all(v.check(f) is signing.Verdict.OK for f in frames)
    finally:
        r.close()


def test_integer_parameters_and_locks(rig):
    rig.send(QGC.param_request_read(1, 1, "MD_AUTO_APPR"))
    pv = rig.of(mc.ParamValue)[-1]
    assert pv.param_type == R.MAV_PARAM_TYPE_INT32
    assert mc.int_param_from_wire(pv.value, pv.param_type) == 1
    wire0 = mc.int_param_to_wire(0, R.MAV_PARAM_TYPE_INT32)
    rig.send(QGC.param_set(1, 1, "MD_AUTO_APPR", wire0, R.MAV_PARAM_TYPE_INT32))
    assert rig.core.params.modes.auto_approach is False
    rig.core.state = replace(rig.core.state, phase=RefuelPhase.APPROACH)
    rig.send(QGC.param_set(1, 1, "OL_KP_Z", 400.0))
    assert rig.core.params.get("OL_KP_Z") == 35.0
    assert any("locked during APPROACH" in t.text for t in rig.of(mc.StatusText))


def test_write_envelope(rig):
    rig.send(
        QGC.param_set(1, 1, "PRB_Y", 2.8),  # in the file's bounds, 2 m off the estimate
        QGC.param_set(1, 1, "OL_KP_Y", 400.0),
        QGC.param_set(1, 1, "MD_DRG_TMO", 10.0),  # would remove the telemetry failsafe
        QGC.param_set(1, 1, "PRB_Y", 0.9),  # within 0.15 m: taken
        QGC.param_set(1, 1, "OL_KD_Y", 0.75 * 1.3),  # within x1.4: taken
    )
    p = rig.core.params
    assert (p.get("OL_KP_Y"), p.get("MD_DRG_TMO")) == (0.37, 0.5)
    assert p.get("PRB_Y") == pytest.approx(0.9) and p.get("OL_KD_Y") == pytest.approx(0.975)
    assert sum("outside the GCS range" in t.text for t in rig.of(mc.StatusText)) == 3


def test_param_list_not_restarted_while_answered(rig):
    n = len(rig.core.params.param_list())
    rig.send(*[QGC.param_request_list(1, 1)] * 20)
    for _ in range(n // PARAM_BURST + 2):
        rig.link.tick()
    rig.pump()
    pv = rig.of(mc.ParamValue)
    assert len(pv) == n and sorted(p.param_index for p in pv) == list(range(n))
    assert rig.link.c.param_lists == 1 and rig.link.c.param_lists_ignored == 19


def test_standard_services(rig):
    rig.send(
        QGC.command_long(1, 1, R.MAV_CMD_REQUEST_MESSAGE, (148.0,)),
        QGC.command_long(1, 1, R.MAV_CMD_REQUEST_MESSAGE, (242.0,)),
        QGC.command_long(1, 1, R.MAV_CMD_REQUEST_MESSAGE, (9999.0,)),
        QGC.command_long(1, 1, R.MAV_CMD_SET_MESSAGE_INTERVAL, (30.0, 50_000.0)),
        QGC.command_long(1, 1, R.MAV_CMD_SET_MESSAGE_INTERVAL, (30.0, 1_000.0)),
        QGC.timesync(0, 42),
        QGC.ping(7, 3, 0, 0),
    )
    assert [a.result for a in rig.of(mc.CommandAck)] == [
        R.MAV_RESULT_ACCEPTED, R.MAV_RESULT_ACCEPTED, R.MAV_RESULT_DENIED,
        R.MAV_RESULT_ACCEPTED, R.MAV_RESULT_DENIED,
    ]  # fmt: skip
    assert rig.link.every[R.MAVLINK_MSG_ID_ATTITUDE] == 5  # 50 ms at 100 Hz
    ts = [r for r in rig.of(mc.Timesync)]
    assert ts and ts[0].ts1 == 42 and ts[0].tc1 == 1234 * 1_000_000
    assert [(p.seq, p.time_usec, p.target_system) for p in rig.of(mc.Ping)] == [(3, 7, 255)]
