"""Lockstep SIL against the in-process closed loop (docs/design.md "Time": for the same seed,
in-process and lockstep SIL give the same docking error to within 1 mm).

Both fly run 0 of seed ``SEED`` with the same cores; the SIL carries the own-ship state over
MAVLink (float32 ODOMETRY, see link.mavlink_codec: at most 0.06 mm of quantisation within
2 km of the origin) and the drogue state over zenoh (float64, exact). While the SIL flies,
the test also throws repeated and stale actuator frames at the plant and garbage at both
HIL ports: lockstep must not advance time on any of them, so the result must not move.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from plant_sim.runs import draw_run
from tests.sil.conftest import SEED, wait_tcp_listening
from tools.closed_loop import fly_docking
from tools.sil_cmd import fly

pytestmark = pytest.mark.sil


def _endpoints(ports: list[str]):
    from link.mavlink_codec import MavlinkEncoder
    from link.settings import load_settings
    from tools.sil_launch import parse_overrides

    s = load_settings(overrides=parse_overrides(ports))
    enc = MavlinkEncoder(s.mavlink.fcs_system_id, s.mavlink.fcs_component_id)  # posing as it
    return s, enc


def _pester_blind(stop: threading.Event, ports: list[str], sent: list[int]) -> None:
    """Until ``stop``, with no zenoh (so from before the plant binds its port): an actuator
    frame for a step far ahead, and garbage datagrams, at both HIL ports. The plant binds
    its HIL port before it trims, so these reach it on any host, however slow."""
    from link.messages import ActuatorCommand
    from link.udp import UdpEndpoint

    s, enc = _endpoints(ports)
    ahead = enc.actuators(ActuatorCommand(10**10, 10**6, 0.0, 100.0, 0.0, 100.0, 0.0))
    n = 0
    with UdpEndpoint() as ep:
        while not stop.is_set():
            ep.send_to(ahead, s.mavlink.plant_addr)
            ep.send_to(b"\xfd\x09garbage" * 3, s.mavlink.plant_addr)
            ep.send_to(bytes(range(256)), s.mavlink.fcs_addr)
            n += 1
            time.sleep(0.005)
    sent.append(n)


def _pester_passed(stop: threading.Event, ports: list[str], sent: list[int], events: list) -> None:
    """Until ``stop``: actuator frames for the two steps the plant has just passed (it
    publishes the drogue state of step k only after stepping on the answer to k - 1), read
    off the tanker's zenoh stream. Its session opens once the tanker listens; on a loaded
    host that can take longer than the whole (short) lockstep flight, so the test does not
    count on these frames arriving in time (the blind pester's do)."""
    import zenoh

    from link.messages import ActuatorCommand
    from link.udp import UdpEndpoint
    from link.zenoh_link import DrogueSubscriber, EventSubscriber, open_session

    s, enc = _endpoints(ports)
    if not wait_tcp_listening(s.zenoh.tanker_listen, stop, 120.0):
        sent.append(0)
        return
    session: zenoh.Session = open_session(s.zenoh, "connect")  # one session for both
    try:
        with (
            UdpEndpoint() as ep,
            DrogueSubscriber(s.zenoh, session) as sub,
            EventSubscriber(s.zenoh, session) as evs,
        ):
            k = 0
            while not stop.is_set():
                latest = sub.latest()
                if latest is not None and latest.state.time_us >= 20_000:
                    passed = latest.state.time_us // 10_000 - 1
                    for step in (passed, passed - 1):
                        cmd = ActuatorCommand(step * 10_000, step, 0.0, 100.0, 0.0, 100.0, 0.0)
                        ep.send_to(enc.actuators(cmd), s.mavlink.plant_addr)
                    k += 1
                time.sleep(0.005)
            sent.append(k)
            evs.wait_count(1, 2.0)
            events.extend(evs.events())
    finally:
        session.close()


def test_lockstep_docking_error_equals_in_process(tmp_path, ports) -> None:
    stop = threading.Event()
    blind: list[int] = []
    passed: list[int] = []
    events: list = []
    pesters = [
        threading.Thread(target=_pester_blind, args=(stop, ports, blind), daemon=True),
        threading.Thread(target=_pester_passed, args=(stop, ports, passed, events), daemon=True),
    ]
    for t in pesters:
        t.start()
    try:
        sil = fly("lockstep", "probe", SEED, overrides=ports, log_dir=tmp_path, timeout_s=240.0)
    finally:
        stop.set()
        for t in pesters:
            t.join(5.0)
    ref = fly_docking(draw_run(SEED, 0), "probe", record=False)
    ps = sil["plant_stats"]
    assert ps["judged"], ps["exit_reason"]
    # the stale frames and the garbage were dropped before decoding, never stepped on: they
    # come from neither process's HIL endpoint and are not signed (link.hil_auth)
    assert blind[0] > 0 and passed
    # (stale_frames may still count the FCS's own second answer to a state the plant
    # re-sent after 0.1 s, under load)
    assert ps["hil_auth"]["foreign_source"] > 0
    assert ps["hil_auth"]["accepted"] <= ps["steps"] + ps["stale_frames"] + 2
    assert sil["fcs_stats"]["hil_auth"]["foreign_source"] > 0
    assert ps["hil_decoder"]["garbage_bytes"] == 0
    assert sil["fcs_stats"]["hil_decoder"]["garbage_bytes"] == 0
    # docs/design.md: the same docking error within 1 mm; the only difference is the float32
    # own-ship wire (<= 0.06 mm per position, ~1e-7 relative elsewhere).
    assert abs(sil["docking_error_m"] - ref.error_m) < 1e-3
    assert sil["docked"] == ref.success
    assert abs(ps["event"]["t_s"] - ref.docking_time_s) < 0.011  # same FCS step (10 ms)
    # lockstep: as fast as the machine allows; the design asks >= 5x real time (aar bench sil
    # measures it); here a loose floor: a loaded CI host must not fail this test
    assert sil["real_time_factor"] > 1.0
    assert sil["exit_status"] == {"plant": 0, "fcs": 0}
    # the judgement went out on zenoh too (and as STATUSTEXT, forwarded to the GCS)
    assert len(events) == 1 and events[0].event.error_norm_m == sil["docking_error_m"]
    assert any(t.startswith(("DOCKED", "MISS")) for t in sil["gcs_texts"])
    # the tlog reads with pymavlink's own tool
    beside = Path(sys.executable).parent / "mavlogdump.py"  # the venv's, if not on PATH
    dump = str(beside) if beside.exists() else shutil.which("mavlogdump.py")
    assert dump is not None, "pymavlink's mavlogdump.py is not on PATH"
    out = subprocess.run(
        [dump, "--types", "HEARTBEAT,NAMED_VALUE_FLOAT", sil["tlog"]],
        capture_output=True, text=True, timeout=60,
    ).stdout  # fmt: skip
    assert "HEARTBEAT {type : 4, autopilot : 0" in out
    assert "name : dock_err" in out
