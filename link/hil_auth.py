"""The HIL link belongs to its two processes: every datagram on it is MAVLink 2 signed
(``link.signing``) with a per-run secret, comes from the peer's configured endpoint, and
carries the peer's system and component ids; anything else is dropped and counted before
it is decoded.

Key: a signing key file (first line = passphrase, secret = its SHA-256, mode 0600) named by
the environment variable ``AAR_HIL_KEY_FILE`` or, failing that, the setting
``mavlink.hil_key_file``; never a command-line argument (another user could read it in the
process list). The launcher (``aar sil``) writes a new one for every run in a private
directory and hands its path to both processes in their environment. With
``mavlink.hil_signing = false`` the link runs unsigned (a peer that cannot sign), still
source- and id-checked, with a warning.

:class:`HilEndpoint` wraps a :class:`link.udp.UdpEndpoint` (transports wrap, never
subclass): ``send`` signs every frame of a datagram (with a fresh timestamp, so re-sending
the same bytes is never a replay), ``recv`` returns only datagrams that passed every check.
Work per call is bounded: ``recv`` looks at most ``MAX_DRAIN`` datagrams, each of at most
``MAX_DATAGRAM_BYTES`` and ``MAX_FRAMES`` frames, the signature (one SHA-256 of < 300 bytes)
checked only after the source and the ids; and at most ``rate_limit_hz`` datagrams per
second (burst ``rate_burst``) from the peer are taken (``link.ratelimit``).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TextIO

from link.params import ParamError
from link.ratelimit import TokenBucket
from link.settings import MavlinkSettings
from link.signing import (
    IFLAG_SIGNED,
    SIGNATURE_LEN,
    Signer,
    SigningKeyError,
    Verdict,
    Verifier,
    read_key_file,
)
from link.udp import UdpEndpoint

KEY_FILE_ENV = "AAR_HIL_KEY_FILE"
#: the largest HIL datagram taken (ours: own-ship 2 frames ~ 430 bytes signed)
MAX_DATAGRAM_BYTES = 2048
#: frames in one HIL datagram at most (ours: 2)
MAX_FRAMES = 8
#: datagrams looked at per ``recv`` call at most (then it returns; the caller polls again)
MAX_DRAIN = 64
_V2 = 0xFD


@dataclass(frozen=True, slots=True)
class HilAuthCounts:
    """Datagrams :class:`HilEndpoint` took (``accepted``) and dropped, by reason."""

    accepted: int
    foreign_source: int
    oversize: int
    malformed: int
    wrong_id: int
    unsigned: int
    bad_signature: int
    replay: int
    stale: int
    rate_limited: int

    @property
    def rejected(self) -> int:
        return (
            self.foreign_source
            + self.oversize
            + self.malformed
            + self.wrong_id
            + self.unsigned
            + self.bad_signature
            + self.replay
            + self.stale
            + self.rate_limited
        )


def load_hil_secret(
    m: MavlinkSettings, env: Mapping[str, str] | None = None, log: TextIO = sys.stderr
) -> bytes | None:
    """The HIL signing secret (None when ``m.hil_signing`` is off). The key file comes from
    ``$AAR_HIL_KEY_FILE`` or ``m.hil_key_file``; ParamError naming ``mavlink.hil_key_file``
    if neither is set or the file cannot be used. A key file others may read: a warning."""
    env = os.environ if env is None else env
    if not m.hil_signing:
        print(
            "aar: warning: mavlink.hil_signing is off: the HIL link is not authenticated",
            file=log,
        )
        return None
    path = env.get(KEY_FILE_ENV) or m.hil_key_file
    if not path:
        raise ParamError(
            "mavlink.hil_key_file",
            f"no HIL signing key: set {KEY_FILE_ENV} or mavlink.hil_key_file to a key file "
            "(aar sil makes one per run), or mavlink.hil_signing=false",
        )
    try:
        kf = read_key_file(path)
    except SigningKeyError as exc:
        raise ParamError("mavlink.hil_key_file", str(exc)) from None
    if kf.warning:
        print(f"aar: warning: {kf.warning}", file=log)
    return kf.secret


class HilEndpoint:
    """The HIL socket of one process (see module doc). ``peer`` = the peer's endpoint
    (host, port) its datagrams must come from; ``peer_ids`` = its (system, component)."""

    def __init__(
        self,
        udp: UdpEndpoint,
        secret: bytes | None,
        peer: tuple[str, int],
        peer_ids: tuple[int, int],
        *,
        link_id: int = 0,
        rate_limit_hz: float = 20_000.0,
        rate_burst: float = 2_000.0,
    ) -> None:
        self.udp = udp
        self.peer = peer
        self.peer_ids = peer_ids
        self._signer = Signer(secret, link_id) if secret is not None else None
        self._verifier = Verifier(secret) if secret is not None else None
        self._bucket = TokenBucket(rate_limit_hz, rate_burst)
        self._c = dict.fromkeys(HilAuthCounts.__slots__, 0)

    @property
    def signed(self) -> bool:
        return self._signer is not None

    @property
    def counts(self) -> HilAuthCounts:
        return HilAuthCounts(**self._c)

    def fileno(self) -> int:
        return self.udp.fileno()

    @property
    def last_peer(self) -> tuple[str, int] | None:
        """Source of the last datagram received (taken or not), as UdpEndpoint's."""
        return self.udp.last_peer

    @property
    def local_addr(self) -> tuple[str, int]:
        return self.udp.local_addr

    # ------------------------------------------------------------------ out
    def sign_datagram(self, data: bytes) -> bytes:
        """Every MAVLink 2 frame of ``data`` (as our encoder framed it) signed."""
        signer = self._signer
        if signer is None:
            return data
        out = bytearray()
        i, n = 0, len(data)
        while i < n:
            total = 12 + data[i + 1]
            out += signer.sign(data[i : i + total])
            i += total
        return bytes(out)

    def send(self, data: bytes) -> bool:
        """Sign and send to the peer (see UdpEndpoint.send)."""
        return self.udp.send(self.sign_datagram(data))

    # ------------------------------------------------------------------ in
    def _check(self, data: bytes) -> str | None:
        """None if ``data`` is acceptable, else the counter to bump."""
        n = len(data)
        if n > MAX_DATAGRAM_BYTES:
            return "oversize"
        sysid, compid = self.peer_ids
        frames: list[tuple[int, int]] = []
        i = 0
        while i < n:
            if n - i < 12 or data[i] != _V2:
                return "malformed"
            signed = data[i + 2] & IFLAG_SIGNED
            total = 12 + data[i + 1] + (SIGNATURE_LEN if signed else 0)
            if n - i < total or len(frames) >= MAX_FRAMES:
                return "malformed"
            if data[i + 5] != sysid or data[i + 6] != compid:
                return "wrong_id"
            if self._verifier is not None and not signed:
                return "unsigned"
            frames.append((i, total))
            i += total
        if not frames:
            return "malformed"
        if self._verifier is not None:
            for i, total in frames:
                v = self._verifier.check(data[i : i + total])
                if v is not Verdict.OK:
                    return v.name.lower()
        return None

    def recv(self, timeout_s: float = 0.0, spin_s: float = 0.0) -> bytes | None:
        """The next datagram that passes every check, waiting at most ``timeout_s`` for the
        first one looked at (busy-polling ``spin_s`` of it); None if none came or
        ``MAX_DRAIN`` datagrams were dropped in a row."""
        c = self._c
        for _ in range(MAX_DRAIN):
            data = self.udp.recv(timeout_s, spin_s)
            if data is None:
                return None
            timeout_s = spin_s = 0.0
            if self.udp.last_peer != self.peer:
                c["foreign_source"] += 1
                continue
            why = self._check(data)
            if why is not None:
                c[why] += 1
                continue
            if not self._bucket.take():
                c["rate_limited"] += 1
                continue
            c["accepted"] += 1
            return data
        return None

    def close(self) -> None:
        self.udp.close()
