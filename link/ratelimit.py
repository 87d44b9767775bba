"""Rate limits for incoming datagrams: a token bucket, and one bucket per source.

A bucket holds at most ``burst`` tokens and gains ``rate_hz`` per second of
CLOCK_MONOTONIC; each datagram taken costs one. A source over its rate has its datagrams
dropped (the caller counts them) and cannot make a process do more work per second than
``rate_hz`` datagrams' worth. :class:`PerSourceLimiter` keeps at most ``max_sources``
buckets (the one idle longest is forgotten first), so a flood from many source ports cannot
grow it without bound.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Callable, Hashable


class TokenBucket:
    """``take()`` -> True if a token was there (and is spent)."""

    __slots__ = ("rate_hz", "burst", "_tokens", "_t", "_clock")

    def __init__(
        self, rate_hz: float, burst: float, clock: Callable[[], int] = time.monotonic_ns
    ) -> None:
        if not (rate_hz > 0.0 and burst >= 1.0):
            raise ValueError("rate_hz must be > 0 and burst >= 1")
        self.rate_hz = rate_hz
        self.burst = burst
        self._tokens = burst
        self._clock = clock
        self._t = clock()

    def take(self) -> bool:
        now = self._clock()
        self._tokens = min(self.burst, self._tokens + (now - self._t) * 1e-9 * self.rate_hz)
        self._t = now
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return True
        return False


class PerSourceLimiter:
    """One :class:`TokenBucket` per source key (e.g. the UDP peer address)."""

    def __init__(
        self,
        rate_hz: float,
        burst: float,
        max_sources: int = 64,
        clock: Callable[[], int] = time.monotonic_ns,
    ) -> None:
        self.rate_hz = rate_hz
        self.burst = burst
        self.max_sources = max_sources
        self._clock = clock
        self._buckets: OrderedDict[Hashable, TokenBucket] = OrderedDict()
        self.dropped = 0

    def allow(self, source: Hashable) -> bool:
        b = self._buckets.get(source)
        if b is None:
            if len(self._buckets) >= self.max_sources:
                self._buckets.popitem(last=False)
            b = self._buckets[source] = TokenBucket(self.rate_hz, self.burst, self._clock)
        else:
            self._buckets.move_to_end(source)
        ok = b.take()
        if not ok:
            self.dropped += 1
        return ok
