"""The FCS's HIL link without a plant process (fcs.hil_link.HilLink): own-ship frames taken
in order or newest-first, repeated and implausible ones dropped and counted (a re-sent
answered state is answered again), the plant's STATUSTEXT forwarded and its RUN END
acknowledged, and the link-lost watch. Real sockets on free loopback ports: the test plays
the plant with its own endpoint, encoder and decoder; no key (unsigned)."""

from __future__ import annotations

import socket
import time

import pytest

from fcs.hil_link import HilLink
from link.hil_auth import HilEndpoint
from link.mavlink_codec import (
    RUN_END_ACK_TEXT,
    RUN_END_TEXT,
    ActuatorFrame,
    MavlinkDecoder,
    MavlinkEncoder,
    StatusText,
)
from link.messages import ActuatorCommand, OwnShipState
from link.settings import load_settings
from link.shell import LinkLostError
from link.udp import UdpEndpoint, wait_readable

PERIOD_US = 10_000


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Plant:
    """The plant's end of the link: sends own-ship frames and texts, receives answers."""

    def __init__(self, m) -> None:
        self.ep = HilEndpoint(
            UdpEndpoint(m.host, m.plant_port, remote=m.fcs_addr),
            None,
            m.fcs_addr,
            (m.fcs_system_id, m.fcs_component_id),
        )
        self.enc = MavlinkEncoder(m.plant_system_id, m.plant_component_id)
        self.dec = MavlinkDecoder()
        self.origin = m.ownship.origin_N_m

    def state(self, step: int, time_us: int | None = None) -> None:
        t = step * PERIOD_US if time_us is None else time_us
        z = (0.0, 0.0, 0.0)
        own = OwnShipState(t, step, z, z, z, z, z, (56.0, 0.0, 0.0), 27.0)
        self.ep.send(self.enc.own_ship(own, self.origin))

    def text(self, text: str, severity: int) -> None:
        self.ep.send(self.enc.statustext(text, severity))

    def received(self, timeout_s: float = 1.0) -> list[object]:
        out: list[object] = []
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            data = self.ep.recv(0.05)
            if data is None:
                if out:
                    return out
                continue
            out += self.dec.feed_datagram(data)
        return out


def _drain(hil: HilLink, until, timeout_s: float = 2.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not until():
        assert time.monotonic() < deadline, "nothing came"
        if wait_readable([hil.ep], 0.05):
            hil.drain()


@pytest.fixture
def rig():
    s = load_settings(
        overrides={
            "mavlink": {
                "plant_port": _free(),
                "fcs_port": _free(),
                "gcs_port": _free(),
                "link_loss_timeout_s": 0.2,
            }
        }
    )
    said: list[tuple[str, int]] = []
    ends: list[str] = []
    hil = HilLink(
        s.mavlink,
        PERIOD_US,
        None,
        startup_timeout_s=0.4,
        on_text=lambda t, sev: said.append((t, sev)),
        on_run_end=ends.append,
    )
    plant = _Plant(s.mavlink)
    yield hil, plant, said, ends
    hil.close()
    plant.ep.close()


def _cmd(step: int) -> ActuatorCommand:
    return ActuatorCommand(step * PERIOD_US, step, 1.0, 2.0, 50.0, 3.0, 100.0)


def plant_own(step: int) -> OwnShipState:
    z = (0.0, 0.0, 0.0)
    return OwnShipState(step * PERIOD_US, step, z, z, z, z, z, (56.0, 0.0, 0.0), 27.0)


def test_frames_in_order_repeats_answered_again(rig) -> None:
    hil, plant, _, _ = rig
    assert hil.take(newest=False) == (None, 0)
    plant.state(1)
    plant.state(0)
    _drain(hil, lambda: len(hil.pending) == 2)
    own, passed = hil.take(newest=False)  # lockstep: the oldest first
    assert (own.step, passed) == (0, 0)
    hil.answer(own, _cmd(0), lockstep=True)
    assert hil.last_step == 0
    (frame,) = plant.received()
    assert isinstance(frame, ActuatorFrame) and frame.lockstep
    assert frame.cmd.step == 0 and frame.cmd.col_pct == pytest.approx(50.0, abs=1e-4)
    plant.state(0)  # the answered state again: counted, answered again (the same bytes)
    plant.state(1)  # pending already
    _drain(hil, lambda: hil.repeated_frames == 2)
    (again,) = plant.received()
    assert again == frame
    assert [p.step for p in hil.pending] == [1]
    for k in (2, 3, 4):
        plant.state(k)
    _drain(hil, lambda: len(hil.pending) == 4)
    own, passed = hil.take(newest=True)  # realtime: the newest, the others passed over
    assert (own.step, passed, hil.pending) == (4, 3, [])


def test_implausible_frames_dropped(rig) -> None:
    hil, plant, _, _ = rig
    plant.state(10)
    plant.state(10**6)  # far ahead: it had ended flights
    plant.state(11, 11 * PERIOD_US + 1)  # time not moving with the step
    plant.state(11)
    _drain(hil, lambda: len(hil.pending) == 2)
    assert hil.implausible_frames == 2
    assert [p.step for p in hil.pending] == [10, 11]
    j = 11 + hil.max_step_jump
    assert hil.plausible(plant_own(j)) and not hil.plausible(plant_own(j + hil.max_step_jump + 1))


def test_plant_texts_forwarded_run_end_acknowledged(rig) -> None:
    hil, plant, said, ends = rig
    plant.text("DOCKED error 0.05 m", 6)
    plant.text(f"{RUN_END_TEXT} 12.0 s", 6)
    _drain(hil, lambda: hil.run_over)
    assert said == [("DOCKED error 0.05 m", 6)] and hil.plant_texts == ["DOCKED error 0.05 m"]
    assert ends == [f"plant: {RUN_END_TEXT} 12.0 s"]
    acks = [r for r in plant.received() if isinstance(r, StatusText)]
    assert [a.text for a in acks] == [RUN_END_ACK_TEXT]
    assert hil.foreign_texts == 0


def test_run_end_repeats_answered_after_the_run(rig) -> None:
    """The plant repeats RUN END every 20 ms until it hears the acknowledgement; repeats
    that come after the FCS has left its loop (its first acknowledgement lost) are answered
    too, until the plant has been quiet for RUN_END_LINGER_QUIET_S."""
    from fcs.hil_link import RUN_END_LINGER_QUIET_S

    hil, plant, _, ends = rig
    assert hil.linger_for_run_end() == 0  # no run end yet: returns at once
    plant.text(f"{RUN_END_TEXT} 12.0 s", 6)
    _drain(hil, lambda: hil.run_over)
    plant.received()  # the first acknowledgement ("lost")
    for _ in range(3):
        plant.text(f"{RUN_END_TEXT} 12.0 s", 6)
    t0 = time.monotonic()
    assert hil.linger_for_run_end() == 3
    waited = time.monotonic() - t0
    assert RUN_END_LINGER_QUIET_S <= waited < RUN_END_LINGER_QUIET_S + 0.2
    acks = [r for r in plant.received() if isinstance(r, StatusText)]
    assert [a.text for a in acks] == [RUN_END_ACK_TEXT] * 3
    assert hil.run_end_repeats == 3 and len(ends) == 1


def test_link_lost_after_the_start_up_limit_then_the_link_loss_time(rig) -> None:
    hil, plant, _, _ = rig
    plant.state(0)
    _drain(hil, lambda: bool(hil.pending))
    assert hil.fresh()
    hil.check_alive(0)  # a frame pending: alive
    own, _ = hil.take(newest=False)
    hil.answer(own, _cmd(0), lockstep=True)
    hil.step_ended(time.monotonic_ns())
    time.sleep(0.25)  # past the link-loss time, within the start-up limit
    hil.check_alive(1)  # the plant's first step may compile its kernels
    assert not hil.fresh()
    time.sleep(0.2)
    with pytest.raises(LinkLostError, match=r"\(limit 0.4 s\) after step 0"):
        hil.check_alive(1)
    plant.state(1)
    _drain(hil, lambda: bool(hil.pending))
    hil.take(newest=False)
    hil.step_ended(time.monotonic_ns())
    hil.check_alive(2)
    time.sleep(0.25)
    with pytest.raises(LinkLostError, match=r"plant dead: .* \(limit 0.2 s\) after step 0"):
        hil.check_alive(2)
