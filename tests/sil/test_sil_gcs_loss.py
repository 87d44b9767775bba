"""The ground-station-lost failsafe (docs/FAILSAFE.md): a ground station that was heard and
goes silent during APPROACH makes the FCS break away (``modes.gcs_loss_breakaway``, the
default) or go on (false). A realtime flight with the test as the ground station: it sends
HEARTBEATs as MAVProxy does until the FCS says it is approaching, then falls silent."""

from __future__ import annotations

import threading
import time
import tomllib
from pathlib import Path

import pytest

from tests.sil.conftest import SEED, override_value

pytestmark = pytest.mark.sil


def _params(tmp_path: Path, breakaway: bool) -> Path:
    from fcs.params import default_path

    doc = tomllib.loads(default_path().read_text())
    doc["modes"]["gcs_loss_s"] = 1.0
    doc["modes"]["gcs_loss_breakaway"] = breakaway
    doc["modes"]["approach_delay_s"] = 1.0
    from tools.sweep import toml_dumps  # the project's TOML writer (it reads back equal)

    p = tmp_path / "fcs.toml"
    p.write_text(toml_dumps(doc))
    return p


def _gcs(ports: list[str], stop: threading.Event, texts: list[str]) -> None:
    from link.mavlink_codec import MavlinkDecoder, MavlinkEncoder, StatusText
    from link.udp import UdpEndpoint

    enc, dec = MavlinkEncoder(255, 190), MavlinkDecoder()
    fcs_gcs = None  # the FCS's ground-station socket, as its datagrams show it (udpin)
    with UdpEndpoint("127.0.0.1", int(override_value(ports, "mavlink.gcs_port"))) as ep:
        silent = False
        next_hb = 0.0
        t_end = time.monotonic() + 120.0
        while not stop.is_set() and time.monotonic() < t_end:
            if not silent and fcs_gcs is not None and time.monotonic() >= next_hb:
                ep.send_to(enc.heartbeat(custom_mode=0, armed=False, system_status=0), fcs_gcs)
                next_hb = time.monotonic() + 0.2
            data = ep.recv(0.02)
            if data is None:
                continue
            fcs_gcs = ep.last_peer
            for rec in dec.feed_datagram(data):
                if isinstance(rec, StatusText):
                    texts.append(rec.text)
                    if "FCS phase APPROACH" in rec.text:
                        silent = True  # the ground station is lost from here on


@pytest.mark.parametrize("breakaway", [True, False])
def test_ground_station_lost_in_approach(tmp_path, ports, breakaway: bool) -> None:
    from tools.sil_cmd import fly

    texts: list[str] = []
    stop = threading.Event()
    th = threading.Thread(target=_gcs, args=(ports, stop, texts), daemon=True)
    th.start()
    try:
        res = fly(
            "realtime", "probe", SEED, overrides=ports, log_dir=tmp_path, max_sim_s=12.0,
            timeout_s=120.0, fcs_extra=["--params", str(_params(tmp_path, breakaway))],
        )  # fmt: skip
    finally:
        stop.set()
        th.join(5.0)
    assert any("FCS phase APPROACH" in t for t in texts), texts
    if breakaway:
        assert any("FAILSAFE ground station lost: BREAKAWAY" in t for t in texts), texts
        assert not res["reached_drogue_plane"]  # the breakaway separates
        assert res["fcs_stats"]["gcs_losses"] == 1
    else:
        assert any("ground station lost: continuing" in t for t in texts), texts
        assert res["docked"]
