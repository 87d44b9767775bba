"""A small non-blocking UDP endpoint (loopback by default) with counters.

No MAVLink here: datagrams in, datagrams out. Sends never block and never raise on a
transient error (a full buffer or a refused peer is counted); receives wait at most the
given timeout (``select``), optionally busy-polling for the first ``spin_s`` of it
(:func:`wait_readable`). ``last_peer`` is the source of the last datagram received, so a
ground-station link can answer whoever talks to it (udpout/udpin as in MAVProxy).
"""

from __future__ import annotations

import os
import select
import socket
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


def spin_allowed() -> bool:
    """True when this process may run on more than one CPU: busy-polling on the only CPU
    would take it from the peer process it waits for."""
    try:
        return len(os.sched_getaffinity(0)) > 1
    except (AttributeError, OSError):  # not Linux
        return (os.cpu_count() or 1) > 1


def wait_readable(socks: Sequence[Any], timeout_s: float, spin_s: float = 0.0) -> list[Any]:
    """The members of ``socks`` (objects with ``fileno()``) readable within ``timeout_s``.

    For the first ``spin_s`` of the wait the sockets are polled without blocking (each poll
    is a zero-timeout ``select``), then the rest is a blocking ``select``. Spinning skips the
    scheduler's wake-up of a sleeping process (tens of microseconds on this kind of VM,
    docs/mavlink_zenoh.md §2) and keeps the caches warm: a lockstep peer that answers within
    ``spin_s`` is seen at once. Use only where the answer is expected that soon.
    """
    timeout_s = max(timeout_s, 0.0)
    if spin_s > 0.0 and timeout_s > 0.0:
        spin_end = time.monotonic() + min(spin_s, timeout_s)
        while True:
            ready = select.select(socks, [], [], 0.0)[0]
            if ready:
                return ready
            now = time.monotonic()
            if now >= spin_end:
                break
        timeout_s -= min(spin_s, timeout_s)
        if timeout_s <= 0.0:
            return []
    return select.select(socks, [], [], timeout_s)[0]


@dataclass(frozen=True, slots=True)
class UdpCounts:
    sent: int
    sent_bytes: int
    send_errors: int
    received: int
    received_bytes: int


class UdpEndpoint:
    """Bound UDP socket. ``remote`` is the default destination of :meth:`send`.

    ``bind_port = 0`` picks an ephemeral port (see :attr:`local_addr`). Use as a context
    manager or call :meth:`close`.
    """

    MAX_DATAGRAM = 65535

    def __init__(
        self,
        bind_host: str = "127.0.0.1",
        bind_port: int = 0,
        *,
        remote: tuple[str, int] | None = None,
        rcvbuf_bytes: int | None = None,
    ) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if rcvbuf_bytes:
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf_bytes)
        self._sock.bind((bind_host, bind_port))
        self._sock.setblocking(False)
        self.remote = remote
        self.last_peer: tuple[str, int] | None = None
        self._sent = self._sent_bytes = self._send_errors = 0
        self._received = self._received_bytes = 0

    @property
    def local_addr(self) -> tuple[str, int]:
        host, port = self._sock.getsockname()[:2]
        return (str(host), int(port))

    @property
    def counts(self) -> UdpCounts:
        return UdpCounts(
            self._sent, self._sent_bytes, self._send_errors, self._received, self._received_bytes
        )

    def fileno(self) -> int:
        return self._sock.fileno()

    def send(self, data: bytes) -> bool:
        """Send to :attr:`remote`; False (and counted) if there is none or it failed."""
        if self.remote is None:
            self._send_errors += 1
            return False
        return self.send_to(data, self.remote)

    def send_to(self, data: bytes, addr: tuple[str, int]) -> bool:
        """Send one datagram to ``addr``; False (and counted) on a transient error."""
        try:
            self._sock.sendto(data, addr)
        except OSError:  # buffer full, peer refused (ICMP), unreachable
            self._send_errors += 1
            return False
        self._sent += 1
        self._sent_bytes += len(data)
        return True

    def recv(self, timeout_s: float = 0.0, spin_s: float = 0.0) -> bytes | None:
        """One datagram, waiting at most ``timeout_s`` (0 = poll), busy-polling for the first
        ``spin_s`` of it (:func:`wait_readable`); None if none came."""
        while True:
            try:
                data, peer = self._sock.recvfrom(self.MAX_DATAGRAM)
            except BlockingIOError:
                if timeout_s <= 0.0:
                    return None
                ready = wait_readable([self._sock], timeout_s, spin_s)
                if not ready:
                    return None
                timeout_s = 0.0  # readable now: one more try, then give up
                continue
            except OSError:  # e.g. ECONNREFUSED reported for an earlier send: poll once more
                if timeout_s <= 0.0:
                    return None
                timeout_s = 0.0
                continue
            self.last_peer = (str(peer[0]), int(peer[1]))
            self._received += 1
            self._received_bytes += len(data)
            return bytes(data)

    def recv_all(self, max_datagrams: int = 1000) -> list[bytes]:
        """Every datagram already queued (non-blocking), at most ``max_datagrams``."""
        out: list[bytes] = []
        while len(out) < max_datagrams:
            d = self.recv(0.0)
            if d is None:
                break
            out.append(d)
        return out

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> UdpEndpoint:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
