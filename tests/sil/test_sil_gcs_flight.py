"""A ground station flying the FCS (``aar sil --hold``, lockstep): the test is the ground
station on the user's port while the launcher keeps its own harness link. Mode changes by
``DO_SET_MODE`` with the documented custom modes, one truthful COMMAND_ACK each (a second
change while one is in progress is refused, not silently dropped), PX4 and ArduCopter
encodings denied, a rogue system id ignored, parameters locked during the approach, and
no ground-station frame in the harness's .tlog. Field meanings: docs/ICD.md."""

from __future__ import annotations

import threading
import time

import pytest

from tests.sil.conftest import SEED, override_value

pytestmark = pytest.mark.sil

MAV_CMD_DO_SET_MODE = 176  # common.xml
MAV_RESULT_ACCEPTED, MAV_RESULT_TEMPORARILY_REJECTED, MAV_RESULT_DENIED = 0, 1, 2
CUSTOM = 1  # MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
ARMED = 128  # MAV_MODE_FLAG_SAFETY_ARMED


def test_gcs_commands_a_held_run(tmp_path, ports) -> None:
    from fcs.gcs_link import custom_mode
    from link.mavlink_codec import (
        CommandAck,
        Heartbeat,
        MavlinkDecoder,
        MavlinkEncoder,
        NamedValueFloat,
        ParamValue,
        StatusText,
        decode_one,
    )
    from link.messages import RefuelPhase
    from link.udp import UdpEndpoint
    from tools.sil_cmd import fly

    gcs = UdpEndpoint("127.0.0.1", int(override_value(ports, "mavlink.gcs_port")))
    qgc, rogue = MavlinkEncoder(255, 190), MavlinkEncoder(77, 190)
    dec = MavlinkDecoder()
    got: list[object] = []
    result: dict = {}

    def run() -> None:
        try:
            result["res"] = fly(
                "lockstep", "probe", SEED, overrides=ports, log_dir=tmp_path,
                max_sim_s=45.0, hold=True, timeout_s=300.0,
            )  # fmt: skip
        except Exception as exc:
            result["error"] = exc

    def pump(until, timeout_s: float = 60.0) -> None:
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            data = gcs.recv(0.02)
            if data is not None:
                got.extend(dec.feed_datagram(data))
            if until():
                return
        raise AssertionError(f"timed out; last records: {got[-6:]}; {result}")

    def phase() -> int | None:
        hb = [r for r in got if isinstance(r, Heartbeat) and r.src_system == 1]
        return hb[-1].custom_mode if hb else None

    def acks() -> list[int]:
        return [r.result for r in got if isinstance(r, CommandAck)]

    def send(data: bytes) -> None:
        assert gcs.last_peer is not None
        gcs.send_to(data, gcs.last_peer)

    def set_mode(enc, p1: float, p2: float, p3: float = 0.0) -> None:
        send(enc.command_long(1, 1, MAV_CMD_DO_SET_MODE, (p1, p2, p3)))

    t = threading.Thread(target=run, daemon=True)
    t.start()
    try:
        # held: armed (flying) and station-keeping, waiting for the ground station
        pump(lambda: phase() == custom_mode(RefuelPhase.STATION_KEEP), 240.0)
        hb = [r for r in got if isinstance(r, Heartbeat) and r.src_system == 1][-1]
        assert hb.base_mode & ARMED and hb.system_status == 4  # MAV_STATE_ACTIVE

        # a rogue system id: ignored (no ACK), the vehicle keeps station
        set_mode(rogue, CUSTOM, custom_mode(RefuelPhase.APPROACH))
        send(rogue.param_set(1, 1, "PRB_Y", 2.8))
        # PX4's hold (main AUTO, sub LOITER) and ArduCopter's ALT_HOLD (2): denied
        set_mode(qgc, CUSTOM, 4.0, 3.0)
        pump(lambda: len(acks()) >= 1)
        set_mode(qgc, CUSTOM, 2.0)
        pump(lambda: len(acks()) >= 2)
        set_mode(qgc, 0.0, custom_mode(RefuelPhase.APPROACH))  # custom flag missing
        pump(lambda: len(acks()) >= 3)
        assert acks() == [MAV_RESULT_DENIED] * 3
        assert phase() == custom_mode(RefuelPhase.STATION_KEEP)

        # approach, and a breakaway right behind it: one happens, each gets one true ACK
        set_mode(qgc, CUSTOM, custom_mode(RefuelPhase.APPROACH))
        set_mode(qgc, CUSTOM, custom_mode(RefuelPhase.BREAKAWAY))
        pump(lambda: len(acks()) >= 5)
        # mid-approach (the ACCEPTED came after the step that entered APPROACH; lockstep
        # flies the approach in about a second of wall time) a gain write is refused
        send(qgc.param_set(1, 1, "OL_KP_Z", 400.0))
        assert sorted(acks()[3:]) == [MAV_RESULT_ACCEPTED, MAV_RESULT_TEMPORARILY_REJECTED]
        assert any(isinstance(r, StatusText) and "in progress" in r.text for r in got)
        pump(lambda: any(isinstance(r, StatusText) and "locked" in r.text for r in got))
        pump(lambda: any(isinstance(r, ParamValue) and r.param_id == "OL_KP_Z" for r in got))
        kpz = [r.value for r in got if isinstance(r, ParamValue) and r.param_id == "OL_KP_Z"]
        assert kpz[-1] == pytest.approx(35.0)
        pump(lambda: any(
            isinstance(r, NamedValueFloat) and r.name == "phase"
            and int(r.value) == int(RefuelPhase.APPROACH) for r in got
        ), 30.0)  # fmt: skip
        t.join(240.0)
    finally:
        gcs.close()
    assert "error" not in result, result.get("error")
    res = result["res"]
    assert res["docked"] is True, res
    fs = res["fcs_stats"]["gcs_links"]["gcs"]
    assert fs["not_allowed"] == 2  # the rogue's mode command and parameter write
    assert fs["decoder"]["seq_lost"] == 0
    assert dec.counts.seq_lost == 0  # this link numbers its own frames
    # the harness's log holds the FCS's frames only, none of this ground station's
    raw = (tmp_path / "sil.tlog").read_bytes()
    srcs = set()
    i = 0
    while i < len(raw):
        frame = raw[i + 8 :]
        n = 12 + frame[1] + (13 if frame[2] & 1 else 0)
        srcs.update(getattr(r, "src_system", None) for r in decode_one(frame[:n]))
        i += 8 + n
    assert srcs <= {1, None}, srcs
