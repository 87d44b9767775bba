"""The fault-injection proxies of the SIL tests (tests/faultproxy.py) do what they say:
delay, drop, reorder and cut, on real loopback sockets, bounded waits."""

from __future__ import annotations

import socket
import time

from link.udp import UdpEndpoint
from tests.faultproxy import TcpFaultProxy, UdpFaultProxy


def _through(delay_s=0.0, drop=0.0, reorder=0.0, n=200):
    fcs, plant = UdpEndpoint(), UdpEndpoint()
    px = UdpFaultProxy(fcs.local_addr, plant.local_addr, delay_s=delay_s, drop=drop,
                       reorder=reorder, seed=1).start()  # fmt: skip
    got: list[tuple[int, float]] = []
    try:
        t0 = time.monotonic()

        def drain(wait_s: float) -> None:
            d = plant.recv(wait_s)
            while d is not None:
                got.append((int.from_bytes(d, "little"), time.monotonic() - t0))
                d = plant.recv(0.0)

        for k in range(n):
            fcs.send_to(k.to_bytes(4, "little"), ("127.0.0.1", px.port("fcs")))
            drain(0.001)  # as it comes (a socket buffer holds ~250 small datagrams)
        t_end = time.monotonic() + delay_s + 0.5
        while time.monotonic() < t_end:
            drain(0.05)
        # the plant's datagrams come back to the FCS from the port the FCS sends to
        plant.send_to(b"back", ("127.0.0.1", px.port("plant")))
        back = fcs.recv(1.0 + delay_s)
        assert back == b"back" and fcs.last_peer == ("127.0.0.1", px.port("fcs"))
    finally:
        px.stop()
        fcs.close()
        plant.close()
    return got, px.counts


def test_udp_delay():
    got, c = _through(delay_s=0.02, n=20)
    assert [k for k, _ in got] == list(range(20))
    assert got[0][1] >= 0.02  # the first datagram took at least the delay


def test_udp_drop_is_about_the_rate_asked():
    got, c = _through(drop=0.2, n=500)
    assert c.dropped + len(got) == 500
    assert 60 < c.dropped < 140  # binomial(500, 0.2): mean 100, sd 9


def test_udp_reorder_lets_later_datagrams_overtake():
    got, c = _through(reorder=0.2, n=200)
    order = [k for k, _ in got]
    assert sorted(order) == list(range(200)) and order != sorted(order)
    assert c.reordered > 0


def test_udp_cut_stops_everything():
    fcs, plant = UdpEndpoint(), UdpEndpoint()
    with UdpFaultProxy(fcs.local_addr, plant.local_addr) as px:
        px.cut()
        fcs.send_to(b"x", ("127.0.0.1", px.port("fcs")))
        assert plant.recv(0.2) is None
        assert px.counts.cut == 1
    fcs.close()
    plant.close()


def test_tcp_relay_delay_and_cut():
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    with TcpFaultProxy(srv.getsockname(), delay_s=0.02) as px:
        c = socket.create_connection(("127.0.0.1", px.port), timeout=1.0)
        s, _ = srv.accept()
        s.settimeout(1.0)
        t0 = time.monotonic()
        c.sendall(b"hello")
        assert s.recv(16) == b"hello" and time.monotonic() - t0 >= 0.02
        px.cut()
        c.settimeout(1.0)
        assert c.recv(16) == b""  # the proxy closed it
        s.close()
        c.close()
    srv.close()
