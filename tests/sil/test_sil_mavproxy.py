"""A real ground station: MAVProxy, headless (mavlink_zenoh.md section 2.6), connects to the
FCS's ground-station link, detects the helicopter and lists its parameters.

MAVProxy listens (``--master=udpin``) on the port the FCS sends to and forwards everything
(``--out=udpout``) to a port this test reads: the HEARTBEAT that arrives there through
MAVProxy must say MAV_TYPE_HELICOPTER (4) / MAV_AUTOPILOT_GENERIC (0) from system 1,
component 1, and MAVProxy must report every parameter of ``FcsParams.param_list()``.
MAVProxy asks MAVLink-FTP first; the FCS NAKs it, so the parameter list comes within seconds
(without the NAK MAVProxy waits ~10 s before falling back, section 1.5).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.sil.conftest import override_value
from tools.sil_launch import Child, aar_argv, free_port

pytestmark = pytest.mark.sil

_BESIDE = Path(sys.executable).parent / "mavproxy.py"  # the venv's, if not on PATH
MAVPROXY = str(_BESIDE) if _BESIDE.exists() else shutil.which("mavproxy.py")

MAV_TYPE_HELICOPTER = 4  # common.xml MAV_TYPE
MAV_AUTOPILOT_GENERIC = 0  # common.xml MAV_AUTOPILOT


def test_mavproxy_detects_the_helicopter_and_lists_its_parameters(tmp_path, ports) -> None:
    # a real ground station is part of the harness: missing it is a failure, not a skip
    assert MAVPROXY is not None, "MAVProxy missing: make install (pip install --no-deps mavproxy)"
    from fcs.params import load_params
    from link.mavlink_codec import Heartbeat, MavlinkDecoder
    from link.udp import UdpEndpoint

    n_params = len(load_params().param_list())
    gcs_port = int(override_value(ports, "mavlink.gcs_port"))
    down = free_port()
    sets = [a for s in ports for a in ("--set", s)]
    # the FCS alone: the ground-station link runs before (and without) a plant
    fcs = Child("fcs", aar_argv("fcs", "--startup-timeout-s", "120", *sets), tmp_path)
    out = open(tmp_path / "mavproxy.out", "w+")  # noqa: SIM115
    heli = []
    with UdpEndpoint("127.0.0.1", down) as ep:
        dec = MavlinkDecoder()
        fcs.start()
        mp = subprocess.Popen(
            [
                str(MAVPROXY),
                f"--master=udpin:127.0.0.1:{gcs_port}",
                f"--out=udpout:127.0.0.1:{down}",
                "--no-state",
                "--non-interactive",
            ],
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            cwd=tmp_path,
        )
        try:
            text = ""
            t_end = time.monotonic() + 60.0
            while time.monotonic() < t_end:
                data = ep.recv(0.1)
                if data is not None:
                    heli += [r for r in dec.feed_datagram(data) if isinstance(r, Heartbeat)]
                out.seek(0)
                text = out.read()
                if heli and re.search(r"Received \d+ parameters", text):
                    break
        finally:
            mp.terminate()
            try:
                mp.wait(5.0)
            except subprocess.TimeoutExpired:
                mp.kill()
                mp.wait(5.0)
            fcs.stop()
            out.close()
    assert "Detected vehicle 1:1" in text, text[-2000:]
    hb = [h for h in heli if (h.src_system, h.src_component) == (1, 1)]
    assert hb, "no FCS HEARTBEAT came through MAVProxy"
    assert (hb[-1].mav_type, hb[-1].autopilot) == (MAV_TYPE_HELICOPTER, MAV_AUTOPILOT_GENERIC)
    m = re.search(r"Received (\d+) parameters", text)
    assert m, text[-2000:]
    assert int(m.group(1)) == n_params
