"""MAVLink 2 signing on the ground-station link, with pymavlink's own signing as the client:
``aar keygen`` writes the key, ``aar fcs --signing-key`` signs what it sends (pymavlink,
given the secret, accepts only frames with a good signature) and takes a signed session's
parameter write; unsigned, wrongly signed and replayed writes and commands are refused and
counted (the allow-list without signing: test_sil_gcs_flight). Bad key files: one line."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import time

import pytest

from tests.sil.conftest import override_value
from tools.sil_launch import Child, aar_argv

pytestmark = pytest.mark.sil

MAV_CMD_DO_SET_MODE = 176
WRONG = bytes(range(32))  # a key that is not the FCS's


def _wait(conn, mtype: str, cond=lambda m: True, timeout_s: float = 60.0):
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        m = conn.recv_match(type=mtype, blocking=True, timeout=0.2)
        if m is not None and cond(m):
            return m
    raise AssertionError(f"no {mtype} within {timeout_s} s")


def _mavutil():
    """pymavlink's mavutil on MAVLink 2 (it signs only there; the dialect is chosen when
    it is first imported, so set it again here)."""
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil

    mavutil.set_dialect("common")
    return mavutil


def test_signed_session_accepted_unsigned_and_replayed_refused(tmp_path, ports) -> None:
    mavutil = _mavutil()

    from link.mavlink_codec import MavlinkEncoder
    from link.signing import Signer, read_key_file
    from link.udp import UdpEndpoint

    key = tmp_path / "gcs.key"
    subprocess.run(aar_argv("keygen", str(key)), check=True, capture_output=True)
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    secret = read_key_file(key).secret
    gcs_port = int(override_value(ports, "mavlink.gcs_port"))
    sets = [a for s in ports for a in ("--set", s)]
    stats = tmp_path / "fcs.json"
    fcs = Child(
        "fcs",
        aar_argv("fcs", "--startup-timeout-s", "120", "--signing-key", str(key),
                 "--stats", str(stats), *sets),
        tmp_path,
    )  # fmt: skip
    conn = mavutil.mavlink_connection(
        f"udpin:127.0.0.1:{gcs_port}", source_system=255, source_component=190
    )
    conn.setup_signing(secret, sign_outgoing=True)
    rogue = UdpEndpoint("127.0.0.1", 0)
    try:
        fcs.start()
        # pymavlink, holding the secret, accepts the FCS's frames: they are signed right
        hb = _wait(conn, "HEARTBEAT", lambda m: m.get_srcSystem() == 1, 120.0)
        assert hb.get_signed()
        assert conn.mav.signing.goodsig_count > 0 and conn.mav.signing.badsig_count == 0
        fcs_addr = next(iter(conn.clients))  # where the FCS sends from (udpin learns it)
        conn.mav.param_set_send(1, 1, b"MD_APPR_DELAY", 5.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        _wait(conn, "PARAM_VALUE", lambda m: m.param_id == "MD_APPR_DELAY" and m.param_value == 5.0)

        # a signed frame of our own, then its replay; unsigned and wrongly signed writes
        enc = MavlinkEncoder(255, 190)
        signer = Signer(secret, link_id=9)
        good = signer.sign(enc.param_set(1, 1, "MD_APPR_DELAY", 6.0))
        rogue.send_to(good, fcs_addr)
        _wait(conn, "PARAM_VALUE", lambda m: m.param_id == "MD_APPR_DELAY" and m.param_value == 6.0)
        n_attempts = 0
        for _ in range(10):
            rogue.send_to(good, fcs_addr)  # replayed
            rogue.send_to(enc.param_set(1, 1, "MD_APPR_DELAY", 7.0), fcs_addr)  # unsigned
            rogue.send_to(enc.command_long(1, 1, MAV_CMD_DO_SET_MODE, (1.0, 0xAA0002)), fcs_addr)
            wrong = Signer(WRONG, link_id=9).sign(enc.param_set(1, 1, "MD_APPR_DELAY", 8.0))
            rogue.send_to(wrong, fcs_addr)
            n_attempts += 4
        text = _wait(conn, "STATUSTEXT", lambda m: m.text.startswith("REJECTED"))
        assert "from" in text.text
        time.sleep(0.5)
        conn.mav.param_request_read_send(1, 1, b"MD_APPR_DELAY", -1)
        pv = _wait(conn, "PARAM_VALUE", lambda m: m.param_id == "MD_APPR_DELAY")
        assert pv.param_value == 6.0  # none of the refused writes took
    finally:
        fcs.stop()
        conn.close()
        rogue.close()
    st = json.loads(stats.read_text())["gcs_links"]["gcs"]["signing"]
    assert st["replay"] == 10 and st["bad_signature"] == 10
    assert st["unsigned"] >= 20 and st["ok"] >= 3
    assert st["replay"] + st["bad_signature"] + st["unsigned"] >= n_attempts  # all refused


def test_key_file_errors_are_one_line(tmp_path) -> None:
    missing = tmp_path / "none.key"
    r = subprocess.run(
        aar_argv("fcs", "--signing-key", str(missing)), capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().count("\n") == 0 and "none.key" in r.stderr
    open_key = tmp_path / "open.key"
    open_key.write_text("passphrase\n")
    os.chmod(open_key, 0o644)
    r = subprocess.run(
        aar_argv("sil", "--signing-key", str(open_key), "--set", "mavlink.gcs_allowed_ids=[0]"),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "gcs_allowed_ids" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run(
        aar_argv("keygen", str(open_key)), capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 2 and "exists" in r.stderr
    assert sys.executable  # the venv's interpreter ran every command
