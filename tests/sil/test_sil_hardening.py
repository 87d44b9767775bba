"""Faults met safely (docs/FAILSAFE.md), with real processes on loopback:

- a frozen peer (SIGSTOP): the survivor reports within the link-loss time, its ground-station
  heartbeat goes on with ``system_status`` CRITICAL, and it exits (status 3) in bounded time
  whatever the stopped peer does (a zenoh close used to wait for as long as it stayed
  stopped);
- forged actuator frames during a realtime flight (from system 77, and posing as the FCS):
  none applied, the flight docks as usual;
- a forged RUN END posing as the plant: not acted on.
"""

from __future__ import annotations

import signal
import threading
import time

import pytest

from link.mavlink_codec import MAV_STATE_CRITICAL, Heartbeat, MavlinkDecoder
from tests.sil.conftest import SEED
from tests.sil.test_sil_faults import _start_pair
from tools.sil_cmd import fly

pytestmark = pytest.mark.sil

#: the survivor: link-loss time (0.5 s) + the bounded zenoh close (1 s, CLOSE_TIMEOUT_S of
#: fcs.service / plant_sim.server) + process exit; measured 1.5-1.6 s
EXIT_LIMIT_S = 3.0


def _watch_heartbeats(tap, child, limit_s: float) -> tuple[float, list[int]]:
    """Until ``child`` exits (at most ``limit_s``): the time it took and the system_status of
    every FCS heartbeat seen on the ground-station port meanwhile."""
    dec = MavlinkDecoder()
    statuses: list[int] = []
    t0 = time.monotonic()
    while child.poll() is None and time.monotonic() - t0 < limit_s:
        data = tap.ep.recv(0.02)
        while data is not None:
            for rec in dec.feed_datagram(data):
                if isinstance(rec, Heartbeat) and rec.src_system == tap.fcs_id[0]:
                    statuses.append(rec.system_status)
            data = tap.ep.recv(0.0)
    return time.monotonic() - t0, statuses


@pytest.mark.parametrize("frozen", ["plant", "fcs"])
def test_frozen_peer_survivor_reports_and_exits_in_bounded_time(tmp_path, ports, frozen) -> None:
    fcs, plant, tap = _start_pair(tmp_path, ports, "realtime")
    stopped, survivor = (plant, fcs) if frozen == "plant" else (fcs, plant)
    try:
        stopped.signal(signal.SIGSTOP)
        dt, statuses = _watch_heartbeats(tap, survivor, EXIT_LIMIT_S + 5.0)
        rc = survivor.wait(0.1)
        print(f"{frozen} stopped: {survivor.name} exited {rc} after {dt:.2f} s")
        assert rc == 3, survivor.stderr_tail()
        assert dt < EXIT_LIMIT_S, (dt, survivor.stderr_tail())
        word = "plant dead" if frozen == "plant" else "FCS dead"
        assert word in survivor.stderr_tail(10)
        if frozen == "plant":
            # the ground station was told: a CRITICAL heartbeat after the loss
            assert MAV_STATE_CRITICAL in statuses, statuses
    finally:
        stopped.signal(signal.SIGCONT)
        plant.stop()
        fcs.stop()
        tap.close()


def _forge_actuators(stop: threading.Event, ports: list[str], sent: list[int]) -> None:
    """Until ``stop``: actuator frames for the next 50 steps, hard-over sticks, every 2 ms,
    from system 77 and posing as the FCS (its ids), unsigned and signed with a guessed key,
    to the plant's HIL port (the attack, before the allow-list: 47 of 50 applied, roll 34.6 deg)."""
    from link.hil_auth import HilEndpoint
    from link.mavlink_codec import MavlinkEncoder
    from link.messages import ActuatorCommand
    from link.settings import load_settings
    from link.signing import secret_from_passphrase
    from link.udp import UdpEndpoint
    from tools.sil_launch import parse_overrides

    s = load_settings(overrides=parse_overrides(ports))
    m = s.mavlink
    encs = [MavlinkEncoder(77, 1), MavlinkEncoder(m.fcs_system_id, m.fcs_component_id)]
    n = 0
    with UdpEndpoint() as ep:
        guess = HilEndpoint(ep, secret_from_passphrase("guess"), m.plant_addr, (0, 0))
        k = 0
        while not stop.is_set():
            for step in range(k, k + 50):
                cmd = ActuatorCommand(step * 10_000, step, 0.0, 100.0, 0.0, 100.0, 0.0)
                for enc in encs:
                    raw = enc.actuators(cmd, lockstep=False)
                    ep.send_to(raw, m.plant_addr)
                    ep.send_to(guess.sign_datagram(raw), m.plant_addr)
                    n += 2
            k += 1
            time.sleep(0.002)
    sent.append(n)


def test_forged_actuator_frames_are_never_applied(tmp_path, ports) -> None:
    stop = threading.Event()
    sent: list[int] = []
    th = threading.Thread(target=_forge_actuators, args=(stop, ports, sent), daemon=True)
    th.start()
    try:
        sil = fly("realtime", "probe", SEED, overrides=ports, log_dir=tmp_path, timeout_s=240.0)
    finally:
        stop.set()
        th.join(5.0)
    ps = sil["plant_stats"]
    auth = ps["hil_auth"]
    assert sent and sent[0] >= 10_000, sent
    # every datagram taken is the FCS's: one per step answered, and the run docks as usual
    assert auth["accepted"] <= ps["steps"] + 5
    assert auth["foreign_source"] >= 10_000
    assert ps["judged"] and sil["docked"], ps["exit_reason"]
    assert sil["exit_status"] == {"plant": 0, "fcs": 0}


def _fly_through_proxy(tmp_path, ports, **proxy_kw):
    """A realtime flight with the HIL link through a UdpFaultProxy (tests/faultproxy.py)."""
    from link.settings import load_settings
    from tests.faultproxy import UdpFaultProxy
    from tools.sil_launch import parse_overrides

    s = load_settings(overrides=parse_overrides(ports))
    with UdpFaultProxy(s.mavlink.fcs_addr, s.mavlink.plant_addr, seed=13, **proxy_kw) as px:
        sil = fly(
            "realtime", "probe", SEED, overrides=ports, log_dir=tmp_path, timeout_s=240.0,
            fcs_extra=[a for o in px.fcs_overrides() for a in ("--set", o)],
            plant_extra=[a for o in px.plant_overrides() for a in ("--set", o)],
        )  # fmt: skip
    return sil, px.counts


@pytest.mark.parametrize(
    ("proxy_kw", "max_error_m"),
    [
        # measured (this VM, loaded): 0.009-0.038 m at 5 ms, 0.084-0.094 m at 20 ms (40 ms
        # more round trip: the closure runs on older commands), 0.025-0.036 m at 20 % loss,
        # against 0.012 m on a direct link; the bound is the paper's success radius (0.2 m)
        ({"delay_s": 0.005, "jitter_s": 0.001}, 0.2),
        ({"delay_s": 0.020, "jitter_s": 0.002}, 0.2),
        ({"drop": 0.2}, 0.2),
    ],
    ids=["5ms", "20ms", "loss20"],
)
def test_realtime_link_under_delay_and_loss_docks_and_ends_cleanly(
    tmp_path, ports, proxy_kw, max_error_m
) -> None:
    sil, counts = _fly_through_proxy(tmp_path, ports, **proxy_kw)
    ps = sil["plant_stats"]
    assert counts.forwarded > 800  # ~620 steps, two datagrams each, less the losses
    assert sil["docked"] and sil["docking_error_m"] < max_error_m, ps["exit_reason"]
    # ends cleanly: RUN END repeated until acknowledged, both exit 0
    assert ps["run_end"]["acked"], ps["run_end"]
    assert sil["exit_status"] == {"plant": 0, "fcs": 0}
    if "delay_s" in proxy_kw:
        # every answer is a period or more late, and used (the freshest command there is)
        assert ps["late_answers"] > 0.8 * ps["steps"]
    else:
        assert counts.dropped > 100
