"""The drogue feed under attack (docs/FAILSAFE.md), lockstep SIL against the in-process reference:
a man in the middle that relays the tanker's zenoh feed at the FCS's endpoint (the case the
gate is for: a rogue peer elsewhere never reaches the FCS, gossip being off) and adds

- a fake drogue 2 m east after each real sample: every fake rejected (JUMP), the docking
  error equal to the reference (the probe moved 0 m; the target is <= 0.05 m);
- one sample stamped 1000 s in the future: rejected (FUTURE), nothing changes;
- a fake drogue 2 m east *before* each real one, same time stamp (so the first sample the
  FCS ever sees is a fake): two sources disagree (CONFLICT), BREAKAWAY, the probe never
  reaches the drogue plane.
"""

from __future__ import annotations

import json
import socket
import threading

import pytest

from tests.sil.conftest import SEED, wait_tcp_listening
from tools.sil_cmd import fly
from tools.sil_launch import free_port, parse_overrides

pytestmark = pytest.mark.sil


def _relay(stop: threading.Event, z, rogue_ep: str, mode: str, sent: list[int]) -> None:
    """Subscribe to the tanker, republish at ``rogue_ep`` (where the FCS connects) with the
    attack of ``mode``."""
    import zenoh

    from link.messages import DrogueState
    from link.zenoh_link import decode_drogue, encode_drogue

    if not wait_tcp_listening(z.tanker_listen, stop):
        return

    def cfg(listen: list[str], connect: list[str]) -> zenoh.Config:
        c = zenoh.Config()
        c.insert_json5("mode", '"peer"')
        c.insert_json5("scouting/multicast/enabled", "false")
        c.insert_json5("scouting/gossip/enabled", "false")
        c.insert_json5("listen/endpoints", json.dumps(listen))
        c.insert_json5("connect/endpoints", json.dumps(connect))
        return c

    up, down = zenoh.open(cfg([], [z.tanker_listen])), zenoh.open(cfg([rogue_ep], []))
    state = {"future_sent": False, "n": 0}

    def fake(st: DrogueState, dt_us: int) -> bytes:
        p = (st.p_N_m[0], st.p_N_m[1] + 2.0, st.p_N_m[2])
        return encode_drogue(DrogueState(st.time_us + dt_us, p, st.v_N_m_s, st.a_N_m_s2), 0)

    def on(sample) -> None:
        data = sample.payload.to_bytes()
        st, _ = decode_drogue(data)
        if mode == "fake_before":
            down.put(z.drogue_key, fake(st, 0))
            state["n"] += 1
        down.put(z.drogue_key, data)
        if mode == "fake_after":
            down.put(z.drogue_key, fake(st, 1))
            state["n"] += 1
        elif mode == "future" and not state["future_sent"] and st.time_us >= 500_000:
            down.put(z.drogue_key, encode_drogue(
                DrogueState(st.time_us + 10**9, st.p_N_m, st.v_N_m_s, st.a_N_m_s2), 0))  # fmt: skip
            state["future_sent"] = True
            state["n"] += 1

    sub = up.declare_subscriber(z.drogue_key, on)
    try:
        stop.wait(600.0)
    finally:
        sub.undeclare()
        up.close()
        down.close()
        sent.append(state["n"])


def _fly_attacked(tmp_path, ports, mode):
    from link.settings import load_settings

    z = load_settings(overrides=parse_overrides(ports)).zenoh
    rogue_ep = f"tcp/127.0.0.1:{free_port(socket.SOCK_STREAM)}"
    stop = threading.Event()
    sent: list[int] = []
    th = threading.Thread(target=_relay, args=(stop, z, rogue_ep, mode, sent), daemon=True)
    th.start()
    try:
        sil = fly(
            "lockstep", "probe", SEED, overrides=ports, log_dir=tmp_path, timeout_s=300.0,
            fcs_extra=["--set", f'zenoh.fcs_connect="{rogue_ep}"'], max_sim_s=20.0,
        )  # fmt: skip
    finally:
        stop.set()
        th.join(5.0)
    return sil, (sent[0] if sent else 0)


@pytest.fixture(scope="module")
def reference():
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking

    return fly_docking(draw_run(SEED, 0), "probe", record=False)


def test_fake_drogue_after_each_real_sample_never_moves_the_probe(tmp_path, ports, reference):
    sil, sent = _fly_attacked(tmp_path, ports, "fake_after")
    gate = sil["fcs_stats"]["drogue_gate"]
    # one fake per real time stamp rejected (the plant re-publishes step 0 while it waits)
    assert sent > 200 and gate["jump"] >= gate["accept"] - 2, (sent, gate)
    assert gate["breakaways"] == 0 and sil["docked"]
    # the probe moved 0 m: the docking error equals the reference's (lockstep = in-process
    # within 1 mm, docs/design.md); the acceptance target is 0.05 m
    assert abs(sil["docking_error_m"] - reference.error_m) < 1e-3


def test_future_stamped_sample_changes_nothing(tmp_path, ports, reference):
    sil, sent = _fly_attacked(tmp_path, ports, "future")
    gate = sil["fcs_stats"]["drogue_gate"]
    assert sent == 1 and gate["future"] == 1 and gate["breakaways"] == 0
    assert abs(sil["docking_error_m"] - reference.error_m) < 1e-3
    # the real samples after it were all taken (one future stamp had hidden ~1,670)
    assert gate["accept"] >= sil["plant_stats"]["steps"] // 2 - 2


def test_fake_drogue_seen_first_is_a_conflict_and_a_breakaway(tmp_path, ports):
    sil, sent = _fly_attacked(tmp_path, ports, "fake_before")
    fs, ps = sil["fcs_stats"], sil["plant_stats"]
    assert fs["drogue_gate"]["conflict"] > 100 and fs["drogue_gate"]["breakaways"] > 0
    assert any("BREAKAWAY" in t for t in sil["gcs_texts"]) or fs["phase"] != "CONTACT"
    # the probe never reached the drogue plane (the plant never judged a docking)
    assert not ps["judged"] and not sil["docked"]
    assert sil["exit_status"] == {"plant": 0, "fcs": 0}
