"""UDP endpoint on loopback: send/receive, bounded waits, counters; a MAVLink exchange."""

from __future__ import annotations

import time

from link import mavlink_codec as mc
from link.messages import ActuatorCommand
from link.udp import UdpEndpoint


def test_send_receive_and_counts():
    with UdpEndpoint() as a, UdpEndpoint(remote=None) as b:
        a.remote = b.local_addr
        assert a.send(b"ping")
        assert b.recv(timeout_s=1.0) == b"ping"
        assert b.last_peer == a.local_addr
        assert b.send_to(b"pong", b.last_peer)
        assert a.recv(timeout_s=1.0) == b"pong"
        assert a.counts.sent == 1 and a.counts.received == 1 and b.counts.received_bytes == 4


def test_recv_timeout_is_bounded():
    with UdpEndpoint() as a:
        t0 = time.monotonic()
        assert a.recv(timeout_s=0.05) is None
        # select() honours the timeout to scheduler granularity; 0.5 s is a generous ceiling
        # for a loaded 2-core CI machine, 0.04 s the floor allowing for timer slack.
        assert 0.04 <= time.monotonic() - t0 < 0.5
        assert a.recv() is None  # poll


def test_send_without_remote_is_counted_not_raised():
    with UdpEndpoint() as a:
        assert not a.send(b"x")
        assert a.counts.send_errors == 1


def test_recv_all_drains_queue_and_mavlink_over_udp():
    enc, dec = mc.MavlinkEncoder(1, 1), mc.MavlinkDecoder()
    with UdpEndpoint() as tx, UdpEndpoint() as rx:
        for k in range(20):
            tx.send_to(enc.actuators(ActuatorCommand(k, k, 50, 50, 50, 50, 100)), rx.local_addr)
        assert rx.recv(timeout_s=1.0) is not None
        deadline = time.monotonic() + 1.0
        got = []
        while len(got) < 19 and time.monotonic() < deadline:
            got += rx.recv_all()
        recs = [r for g in got for r in dec.feed_datagram(g)]
        assert [r.cmd.step for r in recs] == list(range(1, 20))
