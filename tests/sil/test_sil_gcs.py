"""The FCS's ground-station protocol, spoken by the test as a ground station would
(common.xml semantics, docs/mavlink_zenoh.md §1.5): HEARTBEAT identity, the parameter
protocol with bounds enforced, COMMAND_LONG with COMMAND_ACK, MAVLink-FTP answered by a NAK,
MISSION_REQUEST_LIST by MISSION_COUNT 0 (not decoded here: no typed record for it)."""

from __future__ import annotations

import json
import time

import pytest

from tests.sil.conftest import override_value
from tools.sil_launch import Child, aar_argv

pytestmark = pytest.mark.sil

MAV_CMD_DO_SET_MODE = 176  # common.xml
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_CMD_NAV_LAND = 21  # not supported by the FCS
MAV_RESULT_ACCEPTED = 0
MAV_RESULT_TEMPORARILY_REJECTED = 1
MAV_RESULT_UNSUPPORTED = 3
FTP_OP_NAK = 129  # MAVLink FTP
FTP_OP_LIST_DIRECTORY = 3


def test_parameters_commands_and_ftp(tmp_path, ports) -> None:
    from fcs.params import load_params
    from link.mavlink_codec import (
        CommandAck,
        FtpFrame,
        Heartbeat,
        MavlinkDecoder,
        MavlinkEncoder,
        ParamValue,
        StatusText,
    )
    from link.udp import UdpEndpoint

    plist = load_params().param_list()
    sets = [a for s in ports for a in ("--set", s)]
    stats = tmp_path / "fcs.json"
    fcs = Child(
        "fcs", aar_argv("fcs", "--startup-timeout-s", "120", "--stats", str(stats), *sets), tmp_path
    )
    gcs = UdpEndpoint("127.0.0.1", int(override_value(ports, "mavlink.gcs_port")))
    enc, dec = MavlinkEncoder(255, 190), MavlinkDecoder()
    got: list[object] = []

    def pump(until, timeout_s: float = 20.0):
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            data = gcs.recv(0.05)
            if data is not None:
                got.extend(dec.feed_datagram(data))
            if until():
                return
        raise AssertionError(f"timed out; last records: {got[-5:]}")

    def values(pid: str) -> list[float]:
        return [r.value for r in got if isinstance(r, ParamValue) and r.param_id == pid]

    try:
        fcs.start()
        pump(lambda: any(isinstance(r, Heartbeat) for r in got), 120.0)
        hb = next(r for r in got if isinstance(r, Heartbeat))
        assert (hb.src_system, hb.src_component, hb.mav_type, hb.autopilot) == (1, 1, 4, 0)

        def send(data: bytes) -> None:
            assert gcs.last_peer is not None
            gcs.send_to(data, gcs.last_peer)  # answer whoever sends to us (udpin)

        send(enc.param_request_list(1, 1))
        pump(lambda: len({r.param_id for r in got if isinstance(r, ParamValue)}) == len(plist))
        pv = [r for r in got if isinstance(r, ParamValue)]
        assert {r.param_count for r in pv} == {len(plist)}
        assert {r.param_id for r in pv} == {e.param_id for e in plist}

        kp = next(e for e in plist if e.param_id == "OL_KP_X")
        send(enc.param_set(1, 1, "OL_KP_X", 0.5))
        pump(lambda: 0.5 in values("OL_KP_X"))
        n_before = len(values("OL_KP_X"))
        send(enc.param_set(1, 1, "OL_KP_X", kp.max * 10.0))  # out of bounds: refused
        pump(lambda: len(values("OL_KP_X")) > n_before)
        assert values("OL_KP_X")[-1] == 0.5  # the value in force is echoed
        pump(lambda: any(isinstance(r, StatusText) and "OL_KP_X" in r.text for r in got))
        send(enc.param_request_read(1, 1, "OL_KP_X"))
        pump(lambda: len(values("OL_KP_X")) > n_before + 1)
        assert values("OL_KP_X")[-1] == 0.5

        # no plant: nothing to arm (refused with a reason), disarmed already (accepted)
        send(enc.command_long(1, 1, MAV_CMD_COMPONENT_ARM_DISARM, (1.0,)))
        pump(lambda: len([r for r in got if isinstance(r, CommandAck)]) >= 1)
        send(enc.command_long(1, 1, MAV_CMD_COMPONENT_ARM_DISARM, (0.0,)))
        send(enc.command_long(1, 1, MAV_CMD_NAV_LAND))
        pump(lambda: len([r for r in got if isinstance(r, CommandAck)]) >= 3)
        acks = [(r.command, r.result) for r in got if isinstance(r, CommandAck)]
        assert acks == [
            (MAV_CMD_COMPONENT_ARM_DISARM, MAV_RESULT_TEMPORARILY_REJECTED),
            (MAV_CMD_COMPONENT_ARM_DISARM, MAV_RESULT_ACCEPTED),
            (MAV_CMD_NAV_LAND, MAV_RESULT_UNSUPPORTED),
        ]
        pump(lambda: any(isinstance(r, StatusText) and "not flying" in r.text for r in got))

        send(enc.ftp_request(1, 1, seq=7, opcode=FTP_OP_LIST_DIRECTORY))
        pump(lambda: any(isinstance(r, FtpFrame) for r in got))
        nak = next(r for r in got if isinstance(r, FtpFrame))
        assert nak.opcode == FTP_OP_NAK and nak.seq == 8

        # a forged plant text (the plant's id, another socket): not forwarded
        with UdpEndpoint("127.0.0.1", 0) as forger:
            fake = MavlinkEncoder(2, 1).statustext("DOCKED err=0.000m \x1b[2J")
            forger.send_to(fake, ("127.0.0.1", int(override_value(ports, "mavlink.fcs_port"))))
            time.sleep(0.3)
            pump(lambda: True, 0.3)
    finally:
        fcs.stop()
        gcs.close()
    assert not any(isinstance(r, StatusText) and "DOCKED" in r.text for r in got)
    # dropped unread as a datagram from a foreign source (link.hil_auth), never decoded
    assert json.loads(stats.read_text())["hil_auth"]["foreign_source"] >= 1
