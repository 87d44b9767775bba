"""Zenoh drogue telemetry: versioned payload codecs, the tanker's publisher and the FCS's
subscriber. Peer mode, multicast scouting off, explicit endpoints, no router
(docs/mavlink_zenoh.md §1.9; docs/design.md "Interfaces").

Payloads (little-endian ``struct``, float64, SI, NED; docs/ICD.md has the field table):

- drogue state, key ``settings.drogue_key``, 96 bytes::

    magic b"AARD" | version u16 | flags u16 (0) | time_us i64 (sim time)
    | pub_mono_ns i64 (publisher's CLOCK_MONOTONIC at put) | p_N_m 3 x f64 | v_N_m_s 3 x f64
    | a_N_m_s2 3 x f64

- docking event, key ``settings.event_key``, 80 bytes::

    magic b"AARE" | version u16 | flags u16 (bit0 docked, bit1 inside_basket) | time_us i64
    | pub_mono_ns i64 | error_N_m 3 x f64 | error_norm_m | closure_rate_m_s
    | lateral_rel_vel_m_s | vertical_rel_vel_m_s (f64 each)

A sample whose magic or length is wrong, or whose numbers are not finite, is *malformed*; a
sample with the right magic and another version is *wrong_version*. Both are counted and
dropped, never raised. CLOCK_MONOTONIC is shared by every process on one Linux host, so
``rx_mono_ns - pub_mono_ns`` is the one-way latency and ``now - pub_mono_ns`` the drogue age.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import struct
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Literal, Self

import zenoh

from link.messages import DockingEvent, DrogueState
from link.params import ParamError
from link.settings import ZenohSettings, read_credentials

DROGUE_MAGIC = b"AARD"
EVENT_MAGIC = b"AARE"
SUPPORTED_VERSIONS = frozenset({1})
_DROGUE = struct.Struct("<4sHHqq9d")
_EVENT = struct.Struct("<4sHHqq7d")
_HEAD = struct.Struct("<4sH")
DROGUE_PAYLOAD_BYTES = _DROGUE.size
EVENT_PAYLOAD_BYTES = _EVENT.size


class PayloadError(ValueError):
    """A sample that cannot be decoded; ``kind`` is ``"malformed"`` or ``"wrong_version"``."""

    def __init__(self, kind: Literal["malformed", "wrong_version"], message: str) -> None:
        super().__init__(message)
        self.kind = kind


# --------------------------------------------------------------------------- codecs


def encode_drogue(s: DrogueState, pub_mono_ns: int, version: int = 1) -> bytes:
    """DrogueState -> 96-byte payload (layout in the module doc)."""
    return _DROGUE.pack(
        DROGUE_MAGIC, version, 0, s.time_us, pub_mono_ns, *s.p_N_m, *s.v_N_m_s, *s.a_N_m_s2
    )


def _check_head(data: bytes, magic: bytes, size: int, version: int) -> None:
    if len(data) < _HEAD.size:
        raise PayloadError("malformed", f"{len(data)} bytes is too short")
    m, v = _HEAD.unpack_from(data)
    if m != magic:
        raise PayloadError("malformed", f"bad magic {m!r}")
    if v != version:
        raise PayloadError("wrong_version", f"version {v}, expected {version}")
    if len(data) != size:
        raise PayloadError("malformed", f"{len(data)} bytes, expected {size}")


def decode_drogue(data: bytes, version: int = 1) -> tuple[DrogueState, int]:
    """Payload -> (DrogueState, pub_mono_ns); PayloadError if malformed or wrong version."""
    _check_head(data, DROGUE_MAGIC, _DROGUE.size, version)
    _, _, _, t_us, pub_ns, *x = _DROGUE.unpack(data)
    if not all(math.isfinite(v) for v in x):
        raise PayloadError("malformed", "non-finite drogue state")
    st = DrogueState(
        time_us=t_us,
        p_N_m=(x[0], x[1], x[2]),
        v_N_m_s=(x[3], x[4], x[5]),
        a_N_m_s2=(x[6], x[7], x[8]),
    )
    return st, pub_ns


def encode_event(e: DockingEvent, pub_mono_ns: int, version: int = 1) -> bytes:
    """DockingEvent -> 80-byte payload (layout in the module doc)."""
    flags = (1 if e.docked else 0) | (2 if e.inside_basket else 0)
    return _EVENT.pack(
        EVENT_MAGIC,
        version,
        flags,
        e.time_us,
        pub_mono_ns,
        *e.error_N_m,
        e.error_norm_m,
        e.closure_rate_m_s,
        e.lateral_rel_vel_m_s,
        e.vertical_rel_vel_m_s,
    )


def decode_event(data: bytes, version: int = 1) -> tuple[DockingEvent, int]:
    """Payload -> (DockingEvent, pub_mono_ns); PayloadError if malformed or wrong version."""
    _check_head(data, EVENT_MAGIC, _EVENT.size, version)
    _, _, flags, t_us, pub_ns, *x = _EVENT.unpack(data)
    if not all(math.isfinite(v) for v in x) or flags & ~3:
        raise PayloadError("malformed", "non-finite number or unknown flag in docking event")
    ev = DockingEvent(
        time_us=t_us,
        docked=bool(flags & 1),
        error_N_m=(x[0], x[1], x[2]),
        error_norm_m=x[3],
        closure_rate_m_s=x[4],
        lateral_rel_vel_m_s=x[5],
        vertical_rel_vel_m_s=x[6],
        inside_basket=bool(flags & 2),
    )
    return ev, pub_ns


# --------------------------------------------------------------------------- sessions


def zenoh_config(settings: ZenohSettings, role: Literal["listen", "connect"]) -> zenoh.Config:
    """Session config: peer mode, multicast scouting as set (off by default), gossip as set
    (off by default: the session connects only to its configured endpoint, never to a peer
    another one told it of), only the explicit endpoint of ``role`` (the default config would
    listen on every interface), and zenoh usrpwd authentication when
    ``credentials_file`` is set (own user and password = its first line; peers accepted =
    all its lines). With authentication on, a peer without the credentials can neither
    connect to the tanker nor stand in for it at the FCS's endpoint (tests/link)."""
    if settings.mode != "peer":
        raise ParamError("zenoh.mode", "only 'peer' is supported")
    if settings.schema_version not in SUPPORTED_VERSIONS:
        raise ParamError(
            "zenoh.schema_version",
            f"{settings.schema_version} is not one of {sorted(SUPPORTED_VERSIONS)}",
        )
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(settings.mode))
    c.insert_json5("scouting/multicast/enabled", json.dumps(settings.multicast_scouting))
    c.insert_json5("scouting/gossip/enabled", json.dumps(settings.gossip))
    if settings.credentials_file:
        user, pw = read_credentials(settings.credentials_file)[0]
        c.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
        c.insert_json5("transport/auth/usrpwd/password", json.dumps(pw))
        c.insert_json5(
            "transport/auth/usrpwd/dictionary_file", json.dumps(settings.credentials_file)
        )
    listen = [settings.tanker_listen] if role == "listen" else []
    connect = [settings.fcs_connect] if role == "connect" else []
    c.insert_json5("listen/endpoints", json.dumps(listen))
    c.insert_json5("connect/endpoints", json.dumps(connect))
    return c


def open_session(settings: ZenohSettings, role: Literal["listen", "connect"]) -> zenoh.Session:
    """Open a zenoh peer session: ``"listen"`` = the tanker (plant), ``"connect"`` = the FCS
    or the harness. A connecting peer opens even if the listener is not up yet (zenoh
    retries in the background)."""
    return zenoh.open(zenoh_config(settings, role))


def close_bounded(
    close: Any, timeout_s: float, while_waiting: Any = None, poll_s: float = 0.05
) -> bool:
    """Call ``close()`` (a session's or a publisher's) on a daemon thread and wait at most
    ``timeout_s`` for it, calling ``while_waiting()`` every ``poll_s`` meanwhile (e.g. a
    heartbeat); True if it returned. A zenoh close waits for its peers: with a peer stopped
    (SIGSTOP) it had waited as long as the peer stayed stopped. A close that has not
    returned is abandoned with its thread; the caller then ends the process at once
    (``os._exit``) rather than wait at interpreter exit."""
    done = threading.Event()

    def run() -> None:
        with contextlib.suppress(Exception):  # a failing close must not block the exit
            close()
        done.set()

    threading.Thread(target=run, name="zenoh-close", daemon=True).start()
    t_end = time.monotonic() + timeout_s
    while not done.is_set():
        left = t_end - time.monotonic()
        if left <= 0.0:
            return False
        if while_waiting is not None:
            while_waiting()
        done.wait(min(poll_s, left))
    return True


# --------------------------------------------------------------------------- publisher


class TankerPublisher:
    """The tanker's side: publishes drogue state (best effort, DROP on congestion, so the
    plant never blocks) and docking events (BLOCK: rare and must arrive).

    ``session=None`` opens (and later closes) a listening session from ``settings``.
    """

    def __init__(self, settings: ZenohSettings, session: zenoh.Session | None = None) -> None:
        self._own = session is None
        self._session = session if session is not None else open_session(settings, "listen")
        self._version = settings.schema_version
        self._drogue = self._session.declare_publisher(
            settings.drogue_key,
            congestion_control=zenoh.CongestionControl.DROP,
            priority=zenoh.Priority.REAL_TIME,
            express=settings.express,
        )
        self._event = self._session.declare_publisher(
            settings.event_key,
            congestion_control=zenoh.CongestionControl.BLOCK,
            priority=zenoh.Priority.DATA_HIGH,
            express=True,
        )
        self.drogue_sent = 0
        self.events_sent = 0

    @property
    def session(self) -> zenoh.Session:
        return self._session

    def publish_drogue(self, s: DrogueState) -> None:
        self._drogue.put(encode_drogue(s, time.monotonic_ns(), self._version))
        self.drogue_sent += 1

    def publish_event(self, e: DockingEvent) -> None:
        self._event.put(encode_event(e, time.monotonic_ns(), self._version))
        self.events_sent += 1

    def drogue_matched(self) -> bool:
        """True once at least one subscriber matches the drogue key."""
        status: object = self._drogue.matching_status  # MatchingStatus (the stub says bool)
        return bool(getattr(status, "matching", status))

    def close(self) -> None:
        self._drogue.undeclare()  # type: ignore[no-untyped-call]
        self._event.undeclare()  # type: ignore[no-untyped-call]
        if self._own:
            self._session.close()  # type: ignore[no-untyped-call]

    def __enter__(self) -> TankerPublisher:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --------------------------------------------------------------------------- subscribers


@dataclass(frozen=True, slots=True)
class SubscriberCounts:
    received: int
    valid: int
    malformed: int
    wrong_version: int


@dataclass(frozen=True, slots=True)
class DrogueSample:
    """The latest valid drogue sample with its transport timestamps (CLOCK_MONOTONIC ns)."""

    state: DrogueState
    pub_mono_ns: int
    rx_mono_ns: int
    seq: int  # 1 for the first valid sample, +1 per valid sample

    @property
    def latency_ns(self) -> int:
        """One-way publish -> receive latency."""
        return self.rx_mono_ns - self.pub_mono_ns

    def age_ns(self, now_mono_ns: int | None = None) -> int:
        """Time since the tanker published it (at ``now``, default: now)."""
        return (time.monotonic_ns() if now_mono_ns is None else now_mono_ns) - self.pub_mono_ns


@dataclass(frozen=True, slots=True)
class EventSample:
    event: DockingEvent
    pub_mono_ns: int
    rx_mono_ns: int


class _Subscriber:
    def __init__(self, settings: ZenohSettings, key: str, session: zenoh.Session | None) -> None:
        self._own = session is None
        self._session = session if session is not None else open_session(settings, "connect")
        self._version = settings.schema_version
        self._cond = threading.Condition()
        self._received = self._valid = self._malformed = self._wrong_version = 0
        self._sub = self._declare(key)

    def _declare(self, key: str) -> Any:
        """The zenoh subscriber; here with a callback on zenoh's thread."""
        return self._session.declare_subscriber(key, self._on_sample)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        # on zenoh's thread (callback) or the caller's (queue): copy, stamp, unpack, store
        rx = time.monotonic_ns()
        data = sample.payload.to_bytes()
        try:
            item = self._decode(data, rx)
        except PayloadError as exc:
            with self._cond:
                self._received += 1
                if exc.kind == "wrong_version":
                    self._wrong_version += 1
                else:
                    self._malformed += 1
            return
        with self._cond:
            self._received += 1
            self._valid += 1
            self._store(item)
            self._cond.notify_all()

    def _decode(self, data: bytes, rx: int) -> object:  # pragma: no cover - overridden
        raise NotImplementedError

    def _store(self, item: object) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    @property
    def counts(self) -> SubscriberCounts:
        with self._cond:
            return SubscriberCounts(
                self._received, self._valid, self._malformed, self._wrong_version
            )

    @property
    def session(self) -> zenoh.Session:
        return self._session

    def close(self) -> None:
        self._sub.undeclare()
        if self._own:
            self._session.close()  # type: ignore[no-untyped-call]

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


#: samples zenoh queues for a DrogueSubscriber between two looks (the oldest are dropped
#: beyond it; the FCS looks every step, at 100 Hz, for 50 Hz samples)
DROGUE_QUEUE = 256
#: DrogueSubscriber.wait_newer: poll the queue without sleeping this long, then every
#: DROGUE_POLL_S
DROGUE_SPIN_S = 0.002
DROGUE_POLL_S = 0.0002


class DrogueSubscriber(_Subscriber):
    """The FCS's side: keeps the latest valid drogue sample (thread-safe) and counts
    malformed and wrong-version samples. ``session=None`` opens (and later closes) a
    connecting session from ``settings``.

    Samples wait in zenoh's queue (a ring of ``DROGUE_QUEUE``) and are decoded by whoever
    asks (:meth:`latest`, :meth:`wait_newer`, :attr:`counts`): no Python callback on zenoh's
    thread, so no hand-over of the interpreter lock between that thread and the FCS loop
    (that hand-over cost a noticeable part of each drogue sample's step in lockstep SIL:
    ``aar bench sil --only lockstep``). ``rx_mono_ns`` is therefore
    the instant the sample was taken from the queue (at most the drogue age)."""

    def __init__(self, settings: ZenohSettings, session: zenoh.Session | None = None) -> None:
        self._latest: DrogueSample | None = None
        self._recent: deque[DrogueSample] = deque(maxlen=DROGUE_QUEUE)
        super().__init__(settings, settings.drogue_key, session)

    def _declare(self, key: str) -> Any:
        return self._session.declare_subscriber(key, zenoh.handlers.RingChannel(DROGUE_QUEUE))

    def _pump(self) -> bool:
        """Decode every queued sample; True if there was one."""
        got = False
        while True:
            sample = self._sub.try_recv()
            if sample is None:
                return got
            got = True
            self._on_sample(sample)

    @property
    def counts(self) -> SubscriberCounts:
        with self._cond:
            self._pump()
        return super().counts

    def _decode(self, data: bytes, rx: int) -> tuple[DrogueState, int, int]:
        st, pub = decode_drogue(data, self._version)
        return st, pub, rx

    def _store(self, item: object) -> None:
        assert isinstance(item, tuple)
        st, pub, rx = item
        self._latest = DrogueSample(st, int(pub), int(rx), self._valid)
        self._recent.append(self._latest)

    def since(self, seq: int) -> list[DrogueSample]:
        """Every valid sample with a ``seq`` greater than ``seq`` still held (the last
        ``DROGUE_QUEUE``), oldest first: a consumer that gates samples sees each one, not
        only the newest (a forged sample right after each real one would hide it)."""
        with self._cond:
            self._pump()
            return [x for x in self._recent if x.seq > seq]

    def latest(self) -> DrogueSample | None:
        """The newest valid sample, or None before the first one."""
        with self._cond:
            self._pump()
            return self._latest

    def wait_newer(self, seq: int, timeout_s: float) -> DrogueSample | None:
        """Wait at most ``timeout_s`` for a sample with ``seq`` greater than ``seq`` (polling
        the queue: without sleeping for the first ``DROGUE_SPIN_S``, then every
        ``DROGUE_POLL_S``)."""
        now = time.monotonic()
        deadline, spin_end = now + timeout_s, now + DROGUE_SPIN_S
        while True:
            with self._cond:
                self._pump()
                if self._latest is not None and self._latest.seq > seq:
                    return self._latest
            now = time.monotonic()
            if now >= deadline:
                return None
            if now >= spin_end:
                time.sleep(min(DROGUE_POLL_S, deadline - now))
            else:
                os.sched_yield()  # zenoh's thread may share our CPU


class EventSubscriber(_Subscriber):
    """Docking events (the harness, or the FCS): keeps the last ``maxlen`` valid events."""

    def __init__(
        self, settings: ZenohSettings, session: zenoh.Session | None = None, maxlen: int = 1000
    ) -> None:
        self._events: deque[EventSample] = deque(maxlen=maxlen)
        super().__init__(settings, settings.event_key, session)

    def _decode(self, data: bytes, rx: int) -> EventSample:
        ev, pub = decode_event(data, self._version)
        return EventSample(ev, pub, rx)

    def _store(self, item: object) -> None:
        assert isinstance(item, EventSample)
        self._events.append(item)

    def events(self) -> list[EventSample]:
        with self._cond:
            return list(self._events)

    def wait_count(self, n: int, timeout_s: float) -> bool:
        """Wait at most ``timeout_s`` until at least ``n`` valid events have arrived."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while self._valid < n:
                left = deadline - time.monotonic()
                if left <= 0.0:
                    return False
                self._cond.wait(left)
            return True
