"""MAVLink 2 message signing: sign outgoing frames, verify incoming ones with replay
protection. Pure functions and small state objects on ``bytes``; no I/O except the key-file
helpers at the end.

Reference: MAVLink message signing, https://mavlink.io/en/guide/message_signing.html
(the wire format and the acceptance rules below), and pymavlink's implementation of it
(``MAVLink_message.sign_packet``, ``MAVLink.check_signature``), which the unit tests
cross-check byte for byte.

Wire format. A signed MAVLink 2 frame has bit 0 (``MAVLINK_IFLAG_SIGNED``) set in its
``incompat_flags`` (covered by the CRC) and a 13-byte signature block after the CRC:

==========  =====  =========================================================================
field       bytes  content
==========  =====  =========================================================================
link_id     1      the sender's link number (0..255), one stream per (sysid, compid, link)
timestamp   6      little-endian, units of 10 us since 2015-01-01 00:00:00 UTC; strictly
                   increasing per stream (the sender adds 1 when its clock has not moved)
signature   6      first 6 bytes of SHA-256(secret + frame[:-6]), that is of secret, header
                   (magic included), payload, CRC, link_id and timestamp
==========  =====  =========================================================================

The secret is 32 bytes. MAVProxy's ``signing setup PASSPHRASE`` and QGroundControl derive it
as SHA-256 of the passphrase (:func:`secret_from_passphrase`).

Acceptance (:class:`Verifier`), per the signing guide: the signature must match; a frame
whose timestamp is not newer than the last accepted one of its (sysid, compid, link_id)
stream is a replay; the first frame of a new stream is refused if its timestamp is more than
one minute behind the verifier's own timestamp (the larger of its clock and the newest
timestamp accepted). Unlike pymavlink, the stream's timestamp moves only after the signature
has been checked, so a forged frame cannot advance a stream and lock its real sender out.
"""

from __future__ import annotations

import enum
import hashlib
import hmac
import os
import secrets
import stat
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

#: bit 0 of a MAVLink 2 frame's incompat_flags: a signature block follows the CRC.
IFLAG_SIGNED = 0x01
#: link_id (1) + timestamp (6) + signature (6)
SIGNATURE_LEN = 13
SECRET_LEN = 32
#: 2015-01-01T00:00:00Z as a Unix time (the signing epoch).
SIGNING_EPOCH_UNIX_S = 1420070400
#: one signing tick is 10 us
TICKS_PER_S = 100_000
#: a new stream may start at most this many ticks (one minute) behind our timestamp
NEW_STREAM_WINDOW_TICKS = 60 * TICKS_PER_S
_MAX_TS = (1 << 48) - 1
_V2 = 0xFD
_HDR_LEN = 10  # magic, len, incompat, compat, seq, sysid, compid, msgid (3)
_TS = struct.Struct("<Q")


class SigningKeyError(ValueError):
    """A key file that cannot be used; the message is one line naming the file."""


def secret_from_passphrase(passphrase: str | bytes) -> bytes:
    """The 32-byte secret of a passphrase: SHA-256 of its bytes (MAVProxy ``signing setup``,
    QGroundControl). A ``str`` is encoded as UTF-8 (MAVProxy encodes ASCII; the two agree
    on every ASCII passphrase)."""
    raw = passphrase.encode("utf-8") if isinstance(passphrase, str) else passphrase
    return hashlib.sha256(raw).digest()


def timestamp_now(unix_s: float | None = None) -> int:
    """Signing timestamp (10 us ticks since 2015-01-01 UTC) of a Unix time (default now)."""
    t = time.time() if unix_s is None else unix_s
    return max(0, min(_MAX_TS, int((t - SIGNING_EPOCH_UNIX_S) * TICKS_PER_S)))


def is_signed(frame: bytes | bytearray) -> bool:
    """True if ``frame`` is a MAVLink 2 frame with the signed flag (MAVLink 1 never is)."""
    return len(frame) > 2 and frame[0] == _V2 and bool(frame[2] & IFLAG_SIGNED)


def _check_secret(secret: bytes) -> bytes:
    if not isinstance(secret, (bytes, bytearray)) or len(secret) != SECRET_LEN:
        raise ValueError(f"signing secret must be {SECRET_LEN} bytes")
    return bytes(secret)


def _crc_extra(msg_id: int) -> int:
    from pymavlink.dialects.v20 import common

    cls = common.mavlink_map.get(msg_id)
    if cls is None:
        raise ValueError(f"message id {msg_id} is not in the common dialect (crc_extra unknown)")
    return int(cls.crc_extra)


def _x25(data: bytes | bytearray, crc_extra: int) -> int:
    from pymavlink.dialects.v20 import common

    c = common.x25crc(bytes(data))
    c.accumulate(bytes((crc_extra,)))
    return int(c.crc)


class Signer:
    """Signs outgoing MAVLink 2 frames for one link: ``sign(frame) -> signed frame``.

    ``link_id`` names this link's stream to the receiver. The timestamp starts from
    ``clock()`` (Unix seconds, default ``time.time``) and is strictly increasing: each frame
    gets max(clock, previous + 1), as the signing guide asks. ``count`` frames signed.
    """

    def __init__(
        self,
        secret: bytes,
        link_id: int = 0,
        clock: Callable[[], float] = time.time,
    ) -> None:
        if not 0 <= link_id <= 255:
            raise ValueError(f"link_id {link_id} is outside 0..255")
        self._secret = _check_secret(secret)
        self.link_id = link_id
        self._clock = clock
        self.timestamp = 0  # the last timestamp used
        self.count = 0

    def next_timestamp(self) -> int:
        ts = max(timestamp_now(self._clock()), self.timestamp + 1)
        self.timestamp = min(ts, _MAX_TS)
        return self.timestamp

    def signature(self, frame: bytes | bytearray) -> bytes:
        """The 13-byte signature block for ``frame`` = header (signed flag already set) +
        payload + CRC. For encoders that frame messages themselves: append the result."""
        block = bytes((self.link_id,)) + _TS.pack(self.next_timestamp())[:6]
        h = hashlib.sha256(self._secret)
        h.update(frame)
        h.update(block)
        self.count += 1
        return block + h.digest()[:6]

    def sign(self, frame: bytes | bytearray, crc_extra: int | None = None) -> bytes:
        """Sign one complete unsigned MAVLink 2 frame: set the signed flag, recompute the
        CRC (the flag is under it; ``crc_extra`` looked up in the common dialect if not
        given) and append the signature block. A frame already signed is re-signed (its old
        block dropped). Raises ValueError on anything that is not one MAVLink 2 frame."""
        if len(frame) < _HDR_LEN + 2 or frame[0] != _V2:
            raise ValueError("not a MAVLink 2 frame")
        plen = frame[1]
        end = _HDR_LEN + plen + 2
        expect = end + (SIGNATURE_LEN if frame[2] & IFLAG_SIGNED else 0)
        if len(frame) != expect:
            raise ValueError(f"frame length {len(frame)} does not match its header ({expect})")
        body = bytearray(frame[: end - 2])
        body[2] |= IFLAG_SIGNED
        msg_id = body[7] | body[8] << 8 | body[9] << 16
        extra = _crc_extra(msg_id) if crc_extra is None else crc_extra
        body += struct.pack("<H", _x25(body[1:], extra))
        return bytes(body) + self.signature(body)

    def sign_all(self, data: bytes) -> bytes:
        """Sign every MAVLink 2 frame of a concatenation of frames (one datagram of
        several messages); MAVLink 1 frames, which cannot carry a signature, and anything
        that is not a frame pass unchanged."""
        return b"".join(
            self.sign(f) if f[:1] == b"\xfd" and len(f) > _HDR_LEN else f
            for f in split_frames(data)
        )


def split_frames(data: bytes | bytearray) -> list[bytes]:
    """Cut a datagram into its MAVLink frames by their headers (magic, length, signed
    flag), without checking CRCs; bytes that are not a frame, and a truncated last frame,
    come out as chunks of their own (a decoder then counts them)."""
    out: list[bytes] = []
    i, n, junk = 0, len(data), 0
    while i < n:
        b = data[i]
        if b == _V2 and n - i >= 3:
            total = _HDR_LEN + data[i + 1] + 2 + (SIGNATURE_LEN if data[i + 2] & 1 else 0)
        elif b == 0xFE and n - i >= 2:
            total = 8 + data[i + 1]
        else:
            i += 1
            continue
        if n - i < total:
            break
        if junk < i:
            out.append(bytes(data[junk:i]))
        out.append(bytes(data[i : i + total]))
        i += total
        junk = i
    if junk < n:
        out.append(bytes(data[junk:n]))
    return out


class Verdict(enum.IntEnum):
    """What :meth:`Verifier.check` found."""

    OK = 0
    UNSIGNED = 1  # MAVLink 1, or MAVLink 2 without the signed flag
    BAD_SIGNATURE = 2  # wrong key, tampered frame, or a truncated signature block
    REPLAY = 3  # timestamp not newer than its stream's last accepted one
    STALE = 4  # new stream more than a minute behind our timestamp


@dataclass(frozen=True, slots=True)
class SigningCounts:
    """Frames :class:`Verifier` saw, by verdict; ``streams`` = streams known."""

    ok: int
    unsigned: int
    bad_signature: int
    replay: int
    stale: int
    streams: int

    @property
    def rejected(self) -> int:
        return self.unsigned + self.bad_signature + self.replay + self.stale


class Verifier:
    """Checks incoming frames against one secret: ``check(frame) -> Verdict``, counting
    every verdict. ``frame`` is one complete, delimited frame (as a decoder splits them;
    the CRC is the decoder's business, though a frame with a bad CRC cannot carry a good
    signature). Streams are keyed (sysid, compid, link_id) and created only by frames with
    a good signature; at most ``max_streams`` are kept (the stalest one forgotten first).
    """

    def __init__(
        self,
        secret: bytes,
        clock: Callable[[], float] = time.time,
        max_streams: int = 256,
    ) -> None:
        self._secret = _check_secret(secret)
        self._clock = clock
        self._streams: dict[tuple[int, int, int], int] = {}
        self._max_streams = max_streams
        self.timestamp = 0  # the newest timestamp accepted
        self._c = {v: 0 for v in Verdict}

    @property
    def counts(self) -> SigningCounts:
        c = self._c
        return SigningCounts(
            ok=c[Verdict.OK],
            unsigned=c[Verdict.UNSIGNED],
            bad_signature=c[Verdict.BAD_SIGNATURE],
            replay=c[Verdict.REPLAY],
            stale=c[Verdict.STALE],
            streams=len(self._streams),
        )

    def _verdict(self, frame: bytes | bytearray) -> Verdict:
        if not is_signed(frame):
            return Verdict.UNSIGNED
        if len(frame) != _HDR_LEN + frame[1] + 2 + SIGNATURE_LEN:
            return Verdict.BAD_SIGNATURE
        want = hashlib.sha256(self._secret)
        want.update(frame[:-6])
        if not hmac.compare_digest(want.digest()[:6], bytes(frame[-6:])):
            return Verdict.BAD_SIGNATURE
        link_id = frame[-13]
        ts = _TS.unpack(bytes(frame[-12:-6]) + b"\x00\x00")[0]
        key = (frame[5], frame[6], link_id)
        last = self._streams.get(key)
        if last is not None:
            if ts <= last:
                return Verdict.REPLAY
        else:
            ref = max(self.timestamp, timestamp_now(self._clock()))
            if ts + NEW_STREAM_WINDOW_TICKS < ref:
                return Verdict.STALE
            if len(self._streams) >= self._max_streams:
                del self._streams[min(self._streams, key=self._streams.__getitem__)]
        self._streams[key] = ts
        self.timestamp = max(self.timestamp, ts)
        return Verdict.OK

    def check(self, frame: bytes | bytearray) -> Verdict:
        v = self._verdict(frame)
        self._c[v] += 1
        return v


# --------------------------------------------------------------------------- key files


def new_passphrase() -> str:
    """A random passphrase (43 URL-safe characters, 256 bits from the operating system's
    CSPRNG: a key must not come from a seeded generator)."""
    return secrets.token_urlsafe(32)


def write_key_file(path: str | os.PathLike[str], passphrase: str | None = None) -> str:
    """Write a passphrase (new by default) to ``path``, created mode 0600 and replaced
    atomically; returns the passphrase. Refuses (FileExistsError) to overwrite a file."""
    p = Path(path)
    phrase = new_passphrase() if passphrase is None else passphrase
    if p.exists():
        raise FileExistsError(f"key file {p} exists (not overwritten)")
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        with os.fdopen(fd, "w", encoding="ascii") as f:
            f.write(phrase + "\n")
        os.link(tmp, p)  # fails if p appeared meanwhile: never clobbers
    finally:
        tmp.unlink(missing_ok=True)
    return phrase


@dataclass(frozen=True, slots=True)
class KeyFile:
    """A loaded key file: the secret, and a one-line warning if others may read it."""

    secret: bytes
    warning: str | None


def read_key_file(path: str | os.PathLike[str]) -> KeyFile:
    """Load a key file: its first line (trailing whitespace stripped) is the passphrase,
    the secret its SHA-256. Raises :class:`SigningKeyError` (one line naming the file) if
    it is missing, unreadable, not ASCII text or empty; a file readable or writable by
    group or others gives a warning (the caller prints it)."""
    p = Path(path)
    try:
        st = p.stat()
        if not stat.S_ISREG(st.st_mode):
            raise SigningKeyError(f"signing key file {p}: not a regular file")
        raw = p.read_bytes()
    except FileNotFoundError:
        raise SigningKeyError(f"signing key file {p}: not found") from None
    except OSError as exc:
        raise SigningKeyError(f"signing key file {p}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        raise SigningKeyError(f"signing key file {p}: not ASCII text") from None
    lines = text.splitlines()
    phrase = lines[0].rstrip() if lines else ""
    if not phrase:
        raise SigningKeyError(f"signing key file {p}: empty (no passphrase on its first line)")
    warning = None
    if st.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        warning = (
            f"signing key file {p} is accessible by group or others "
            f"(mode {stat.S_IMODE(st.st_mode):04o}; chmod 600 it)"
        )
    return KeyFile(secret_from_passphrase(phrase), warning)
