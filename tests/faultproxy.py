"""Fault injection for the SIL tests: small UDP and TCP proxies that delay, jitter, drop,
reorder and cut the traffic between two real processes on loopback.

UDP (the HIL link): :class:`UdpFaultProxy` has two sockets, ``fcs_side`` and
``plant_side``. Configure the FCS with ``mavlink.plant_port = fcs_side port`` and the plant
with ``mavlink.fcs_port = plant_side port`` (:meth:`UdpFaultProxy.fcs_overrides`,
:meth:`plant_overrides`): every datagram then goes through the proxy, and each process sees
its peer's datagrams coming from the port it expects (the HIL link's source check holds).
Datagrams are forwarded unchanged (signatures stay valid) after ``delay_s`` plus a uniform
``[0, jitter_s]``, dropped with probability ``drop``; with probability ``reorder`` a
datagram is held back one extra ``reorder_s`` (so a later one overtakes it). ``cut()`` drops
everything from then on. Every draw from a seeded numpy Generator.

TCP (the zenoh link): :class:`TcpFaultProxy` accepts on its own port and relays to a target,
each chunk after ``delay_s``; ``cut()`` closes every connection and refuses new ones.

Both run on one thread of the test process, each loop bounded by ``stop()`` and a select
timeout; counters say what happened.
"""

from __future__ import annotations

import heapq
import itertools
import select
import socket
import threading
import time
from dataclasses import dataclass

import numpy as np


@dataclass
class ProxyCounts:
    received: int = 0
    forwarded: int = 0
    dropped: int = 0
    reordered: int = 0
    cut: int = 0


class UdpFaultProxy:
    """See module doc. ``fcs_addr`` / ``plant_addr``: where the processes listen."""

    def __init__(
        self,
        fcs_addr: tuple[str, int],
        plant_addr: tuple[str, int],
        *,
        delay_s: float = 0.0,
        jitter_s: float = 0.0,
        drop: float = 0.0,
        reorder: float = 0.0,
        reorder_s: float = 0.015,
        seed: int = 0,
    ) -> None:
        self.fcs_addr, self.plant_addr = fcs_addr, plant_addr
        self.delay_s, self.jitter_s = delay_s, jitter_s
        self.drop, self.reorder, self.reorder_s = drop, reorder, reorder_s
        self.rng = np.random.default_rng(seed)
        self.fcs_side = self._bind()
        self.plant_side = self._bind()
        self.counts = ProxyCounts()
        self._cut = False
        self._stop = threading.Event()
        self._queue: list[tuple[float, int, socket.socket, bytes, tuple[str, int]]] = []
        self._seq = itertools.count()
        self._thread = threading.Thread(target=self._run, name="udp-fault-proxy", daemon=True)

    @staticmethod
    def _bind() -> socket.socket:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        s.setblocking(False)
        return s

    def port(self, side: str) -> int:
        sock = self.fcs_side if side == "fcs" else self.plant_side
        return int(sock.getsockname()[1])

    def fcs_overrides(self) -> list[str]:
        """``--set`` items for the FCS: it sends its actuators to the proxy."""
        return [f"mavlink.plant_port={self.port('fcs')}"]

    def plant_overrides(self) -> list[str]:
        """``--set`` items for the plant: it sends own-ship state to the proxy."""
        return [f"mavlink.fcs_port={self.port('plant')}"]

    def start(self) -> UdpFaultProxy:
        self._thread.start()
        return self

    def cut(self) -> None:
        self._cut = True

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.fcs_side.close()
        self.plant_side.close()

    def __enter__(self) -> UdpFaultProxy:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _schedule(self, data: bytes, out: socket.socket, to: tuple[str, int]) -> None:
        c = self.counts
        c.received += 1
        if self._cut:
            c.cut += 1
            return
        if self.drop and self.rng.random() < self.drop:
            c.dropped += 1
            return
        t = time.monotonic() + self.delay_s
        if self.jitter_s:
            t += float(self.rng.uniform(0.0, self.jitter_s))
        if self.reorder and self.rng.random() < self.reorder:
            t += self.reorder_s
            c.reordered += 1
        heapq.heappush(self._queue, (t, next(self._seq), out, data, to))

    def _run(self) -> None:
        socks = [self.fcs_side, self.plant_side]
        while not self._stop.is_set():
            now = time.monotonic()
            while self._queue and self._queue[0][0] <= now:
                _, _, out, data, to = heapq.heappop(self._queue)
                try:
                    out.sendto(data, to)
                    self.counts.forwarded += 1
                except OSError:
                    self.counts.dropped += 1
            wait = 0.05 if not self._queue else max(0.0, self._queue[0][0] - time.monotonic())
            ready = select.select(socks, [], [], min(wait, 0.05))[0]
            for s in ready:
                while True:
                    try:
                        data, _ = s.recvfrom(65535)
                    except (BlockingIOError, OSError):
                        break
                    if s is self.fcs_side:  # from the FCS: to the plant, from the plant side
                        self._schedule(data, self.plant_side, self.plant_addr)
                    else:
                        self._schedule(data, self.fcs_side, self.fcs_addr)


class TcpFaultProxy:
    """A TCP relay from its own port to ``target`` that delays each chunk by ``delay_s``
    and can ``cut()`` every connection (see module doc)."""

    def __init__(self, target: tuple[str, int], *, delay_s: float = 0.0) -> None:
        self.target = target
        self.delay_s = delay_s
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(8)
        self.listener.setblocking(False)
        self._pairs: dict[socket.socket, socket.socket] = {}
        self._queue: list[tuple[float, int, socket.socket, bytes]] = []
        self._seq = itertools.count()
        self._cut = False
        self._stop = threading.Event()
        self.connections = 0
        self.bytes = 0
        self._thread = threading.Thread(target=self._run, name="tcp-fault-proxy", daemon=True)

    @property
    def port(self) -> int:
        return int(self.listener.getsockname()[1])

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.port}"

    def start(self) -> TcpFaultProxy:
        self._thread.start()
        return self

    def cut(self) -> None:
        self._cut = True

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        for s in list(self._pairs):
            s.close()
        self.listener.close()

    def __enter__(self) -> TcpFaultProxy:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _close_all(self) -> None:
        for s in list(self._pairs):
            s.close()
        self._pairs.clear()
        self._queue.clear()

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._cut and self._pairs:
                self._close_all()
            now = time.monotonic()
            while self._queue and self._queue[0][0] <= now:
                _, _, dst, data = heapq.heappop(self._queue)
                if dst in self._pairs:
                    try:
                        dst.sendall(data)
                        self.bytes += len(data)
                    except OSError:
                        pass
            wait = 0.05 if not self._queue else max(0.0, self._queue[0][0] - time.monotonic())
            ready = select.select([self.listener, *self._pairs], [], [], min(wait, 0.05))[0]
            for s in ready:
                if s is self.listener:
                    try:
                        client, _ = self.listener.accept()
                    except OSError:
                        continue
                    if self._cut:
                        client.close()
                        continue
                    try:
                        upstream = socket.create_connection(self.target, timeout=1.0)
                    except OSError:
                        client.close()
                        continue
                    self._pairs[client], self._pairs[upstream] = upstream, client
                    self.connections += 1
                    continue
                try:
                    data = s.recv(65536)
                except OSError:
                    data = b""
                peer = self._pairs.get(s)
                if not data or peer is None:
                    for x in (s, peer):
                        if x is not None:
                            self._pairs.pop(x, None)
                            x.close()
                    continue
                heapq.heappush(
                    self._queue, (time.monotonic() + self.delay_s, next(self._seq), peer, data)
                )
