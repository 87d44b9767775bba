"""A real ground station: MAVProxy, headless (docs/mavlink_zenoh.md §2.6), connects to the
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


def test_mavproxy_sets_a_parameter_and_commands_the_approach_by_name(tmp_path, ports) -> None:
    """MAVProxy (its console on a pipe) as the ground station of a held run, while the
    launcher keeps its harness link: ``param set`` takes, ``mode APPROACH`` (names from
    tools/mavproxy_aar.py) is acknowledged ACCEPTED and flown to a docking, and MAVProxy's
    ``link`` reports no loss on the FCS's own sequence numbers."""
    import threading

    from tools.sil_cmd import fly

    assert MAVPROXY is not None, "MAVProxy missing: make install (pip install --no-deps mavproxy)"
    gcs_port = int(override_value(ports, "mavlink.gcs_port"))
    out_path = tmp_path / "mavproxy.out"
    result: dict = {}

    def run() -> None:
        try:
            result["res"] = fly(
                "lockstep", "probe", 0, overrides=ports, log_dir=tmp_path / "sil",
                max_sim_s=120.0, hold=True, timeout_s=300.0,
            )  # fmt: skip
        except Exception as exc:
            result["error"] = exc

    out = open(out_path, "w")  # noqa: SIM115
    mp = subprocess.Popen(
        [str(MAVPROXY), f"--master=udpin:127.0.0.1:{gcs_port}", "--no-state"],
        stdin=subprocess.PIPE,
        stdout=out,
        stderr=subprocess.STDOUT,
        cwd=tmp_path,
        text=True,
    )

    def say(cmd: str) -> None:
        assert mp.stdin is not None
        mp.stdin.write(cmd + "\n")
        mp.stdin.flush()

    def wait_text(pattern: str, timeout_s: float = 120.0) -> str:
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            text = out_path.read_text()
            if re.search(pattern, text):
                return text
            time.sleep(0.05)
        raise AssertionError(f"no {pattern!r} from MAVProxy: {out_path.read_text()[-2000:]}")

    t = threading.Thread(target=run, daemon=True)
    try:
        say("module load tools.mavproxy_aar")
        t.start()
        wait_text(r"Mode STATION_KEEP")
        time.sleep(0.5)  # lockstep, held: several seconds of simulation, thousands of frames
        say("link")
        text = wait_text(r"link 1 OK \(\d+ packets", 30.0)
        # MAVProxy sets only a parameter it has received: in the full suite its first fetch
        # of the list was once still under way here, and the set was dropped
        wait_text(r"Received \d+ parameters", 60.0)
        say("param set MD_APPR_DELAY 3")
        say("mode APPROACH")
        wait_text(r"DO_SET_MODE: ACCEPTED", 60.0)
        wait_text(r"FCS phase APPROACH|APPROACH> ", 60.0)  # the text comes at once
        t.join(240.0)
    finally:
        mp.terminate()
        try:
            mp.wait(5.0)
        except subprocess.TimeoutExpired:
            mp.kill()
            mp.wait(5.0)
        out.close()
    assert "error" not in result, result.get("error")
    assert result["res"]["docked"] is True
    fcs_log = (tmp_path / "sil" / "fcs.err").read_text()
    assert "param MD_APPR_DELAY = 3 (gcs link, sysid 255)" in fcs_log
    loss = re.findall(r"link 1 OK \((\d+) packets.*?(\d+) lost, ([\d.]+)% loss", text)
    assert loss and int(loss[-1][0]) > 100 and int(loss[-1][1]) == 0, loss
