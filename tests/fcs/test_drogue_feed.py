"""The FCS's drogue feed without a tanker process (fcs.drogue_feed.DrogueFeed): the wait for
a due sample (and its timeout), the newest sample on the steps where none is due, every
sample since the last step gated in order, a jump rejected and said, a persistent
disagreement said once and a BREAKAWAY requested. Real zenoh on a free loopback port: the
test publishes with the tanker's own publisher."""

from __future__ import annotations

import socket
import time

import pytest

from fcs.drogue_feed import DrogueFeed
from link.messages import DrogueState, OwnShipState
from link.settings import load_settings
from link.zenoh_link import TankerPublisher

V_N = (56.0, 0.0, 0.0)
A_N = (0.0, 0.0, 0.0)


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _own(time_us: int) -> OwnShipState:
    z = (0.0, 0.0, 0.0)
    return OwnShipState(time_us, time_us // 10_000, z, z, z, z, z, V_N, 27.0)


def _drogue(time_us: int, off_m: float = 0.0) -> DrogueState:
    return DrogueState(time_us, (56.0 * time_us * 1e-6, off_m, -1000.0), V_N, A_N)


@pytest.fixture
def rig():
    ep = f"tcp/127.0.0.1:{_free()}"
    s = load_settings(overrides={"zenoh": {"tanker_listen": ep, "fcs_connect": ep}})
    said: list[str] = []
    texts: list[tuple[str, int]] = []
    calls: list[int] = []
    with TankerPublisher(s.zenoh) as pub:
        feed = DrogueFeed(
            s,
            say=said.append,
            text=lambda t, sev: texts.append((t, sev)),
            breakaway=lambda: calls.append(1),
            stopped=lambda: False,
        )
        feed.open()
        deadline = time.monotonic() + 5.0  # the route forms a few ms after the connect
        while not pub.drogue_matched():
            assert time.monotonic() < deadline
            time.sleep(0.002)
        yield feed, pub, said, texts, calls
        assert feed.close(2.0, lambda: None)


def _publish(feed: DrogueFeed, pub: TankerPublisher, st: DrogueState) -> None:
    assert feed.sub is not None
    seq = feed.sub.latest().seq if feed.sub.latest() else 0
    pub.publish_drogue(st)
    assert feed.sub.wait_newer(seq, 2.0) is not None


def test_due_sample_waited_for_newest_otherwise(rig) -> None:
    feed, pub, _, _, _ = rig
    p = feed.period_us
    assert feed.sample_for(_own(p // 2), 1.0) is None  # none due, none there: at once
    t0 = time.monotonic()
    assert feed.sample_for(_own(0), 0.1) is None  # due, never came: the wait runs out
    assert time.monotonic() - t0 >= 0.1 and feed.timeouts == 1
    _publish(feed, pub, _drogue(0))
    got = feed.sample_for(_own(0), 1.0)
    assert got is not None and got.state == _drogue(0) and feed.timeouts == 1
    assert feed.take(_own(0), got) == _drogue(0)
    assert feed.take(_own(0), got) is None  # handed over already
    assert (len(feed.age_ns), len(feed.latency_ns)) == (1, 1)
    # a due sample published late is waited for
    pub.publish_drogue(_drogue(p))
    got = feed.sample_for(_own(p), 2.0)
    assert got is not None and got.state.time_us == p and feed.timeouts == 1


def test_every_sample_since_the_last_step_is_gated(rig) -> None:
    feed, pub, said, texts, calls = rig
    p = feed.period_us
    _publish(feed, pub, _drogue(0))
    assert feed.take(_own(0), feed.sample_for(_own(0), 1.0)) == _drogue(0)
    _publish(feed, pub, _drogue(p))
    _publish(feed, pub, _drogue(p, off_m=2.0))  # a forger right after the real one
    latest = feed.sample_for(_own(p + p // 2), 1.0)
    assert latest is not None and latest.state.p_N_m[1] == 2.0
    # the real sample cannot be hidden: it is taken, the forged one rejected and said
    assert feed.take(_own(p + p // 2), latest) == _drogue(p)
    assert feed.gate.counts["conflict"] == 1
    assert said == ["drogue sample rejected (CONFLICT, innovation 2.00 m) at t=0.03 s (1 so far)"]
    assert (texts, calls) == ([], [])


def test_persistent_jumps_request_breakaway_said_once(rig) -> None:
    feed, pub, said, texts, calls = rig
    p = feed.period_us
    _publish(feed, pub, _drogue(0))
    assert feed.take(_own(0), feed.sample_for(_own(0), 1.0)) == _drogue(0)
    n = feed.gate.params.persist_n
    for k in range(1, n + 2):
        _publish(feed, pub, _drogue(k * p, off_m=2.0))
        assert feed.take(_own(k * p), feed.sample_for(_own(k * p), 1.0)) is None
    assert feed.gate.counts["jump"] == n + 1
    assert said[0].startswith("drogue sample rejected (JUMP, innovation 2.00 m)")
    assert said.count("drogue telemetry disagrees with its prediction: BREAKAWAY") == 1
    assert texts == [("FCS drogue implausible: BREAKAWAY", 4)]
    assert calls == [1, 1]  # requested as long as it persists
