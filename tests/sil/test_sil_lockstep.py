"""Lockstep SIL against the in-process closed loop (DESIGN.md "Time": for the same seed,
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


def _pester(stop: threading.Event, ports: list[str], sent: list[int], events: list) -> None:
    """Until ``stop``: actuator frames for steps the plant has already passed (it publishes
    the drogue state of step k only after stepping on the answer to k - 1) and for a step
    far ahead, plus garbage datagrams, at both HIL ports."""
    from link.mavlink_codec import MavlinkEncoder
    from link.messages import ActuatorCommand
    from link.settings import load_settings
    from link.udp import UdpEndpoint
    from link.zenoh_link import DrogueSubscriber, EventSubscriber
    from tools.sil_launch import parse_overrides

    s = load_settings(overrides=parse_overrides(ports))
    plant, fcs = s.mavlink.plant_addr, s.mavlink.fcs_addr
    enc = MavlinkEncoder(s.mavlink.fcs_system_id, s.mavlink.fcs_component_id)  # posing as it
    ahead = ActuatorCommand(10**10, 10**6, 0.0, 100.0, 0.0, 100.0, 0.0)
    with UdpEndpoint() as ep:
        while not stop.is_set() and not wait_tcp_listening(s.zenoh.tanker_listen, stop, 0.05):
            ep.send_to(enc.actuators(ahead), plant)
            ep.send_to(bytes(range(256)), fcs)
    with UdpEndpoint() as ep, DrogueSubscriber(s.zenoh) as sub, EventSubscriber(s.zenoh) as evs:
        k = 0
        while not stop.is_set():
            latest = sub.latest()
            ep.send_to(enc.actuators(ahead), plant)
            if latest is not None and latest.state.time_us >= 20_000:
                passed = latest.state.time_us // 10_000 - 1
                for step in (passed, passed - 1):
                    cmd = ActuatorCommand(step * 10_000, step, 0.0, 100.0, 0.0, 100.0, 0.0)
                    ep.send_to(enc.actuators(cmd), plant)
                k += 1
            ep.send_to(b"\xfd\x09garbage" * 3, plant)
            ep.send_to(bytes(range(256)), fcs)
            time.sleep(0.005)
        sent.append(k)
        evs.wait_count(1, 2.0)
        events.extend(evs.events())


def test_lockstep_docking_error_equals_in_process(tmp_path, ports) -> None:
    stop = threading.Event()
    sent: list[int] = []
    events: list = []
    pest = threading.Thread(
        target=_pester,
        args=(stop, ports, sent, events),
        daemon=True,
    )
    pest.start()
    try:
        sil = fly("lockstep", "probe", SEED, overrides=ports, log_dir=tmp_path, timeout_s=240.0)
    finally:
        stop.set()
        pest.join(5.0)
    ref = fly_docking(draw_run(SEED, 0), "probe", record=False)
    ps = sil["plant_stats"]
    assert ps["judged"], ps["exit_reason"]
    # the stale frames were seen and dropped, never stepped on
    assert sent[0] > 0 and ps["stale_frames"] > 0
    assert ps["hil_decoder"]["garbage_bytes"] > 0
    assert sil["fcs_stats"]["hil_decoder"]["garbage_bytes"] > 0
    # DESIGN.md: the same docking error within 1 mm; the only difference is the float32
    # own-ship wire (<= 0.06 mm per position, ~1e-7 relative elsewhere).
    assert abs(sil["docking_error_m"] - ref.error_m) < 1e-3
    assert sil["docked"] == ref.success
    assert abs(ps["event"]["t_s"] - ref.docking_time_s) < 0.011  # same FCS step (10 ms)
    # lockstep: as fast as the machine allows; issue 5 asks >= 5x real time (here a loose
    # floor, the benchmark measures it: a loaded CI host must not fail this test)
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
