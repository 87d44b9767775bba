"""The MAVLink stream decoder never raises on hostile input and counts what it drops:
random garbage, truncated frames, bad CRC, bad flags, unknown ids, unpaired own-ship frames
(docs/ICD.md, "Robustness"). Good frames mixed into garbage are all recovered."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from link import mavlink_codec as mc
from link.messages import ActuatorCommand, OwnShipState

S0 = OwnShipState(
    10_000,
    1,
    (100.0, 2.0, -1000.0),
    (56.6, 0.0, 0.0),
    (0.0,) * 3,
    (0.0, 0.05, 0.0),
    (0.0,) * 3,
    (56.6, 0.0, 0.0),
    27.0,
)


def _good_frames(n: int) -> list[bytes]:
    enc = mc.MavlinkEncoder(1, 1)
    return [
        enc.actuators(ActuatorCommand(k * 10_000, k, 50.0, 50.0, 40.0, 50.0, 100.0))
        for k in range(n)
    ]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_random_bytes_never_raise(data):
    d = mc.MavlinkDecoder()
    d.feed(data)
    d.flush()
    d.feed_datagram(data)
    c = d.counts
    assert c.bytes_in == 2 * len(data)


@settings(max_examples=100, deadline=None)
@given(st.binary(min_size=1, max_size=300), st.data())
def test_garbage_between_good_frames_loses_none_of_them(garbage, data):
    frames = _good_frames(5)
    stream = b"".join(garbage + f for f in frames) + garbage
    d = mc.MavlinkDecoder()
    out = []
    i = 0
    while i < len(stream):  # random chunking: a byte stream cut anywhere
        k = data.draw(st.integers(1, 80))
        out += d.feed(stream[i : i + k])
        i += k
    out += d.flush()
    # a corrupt "frame" hiding in the garbage is rejected and the scan resumes one byte
    # later, so every real frame is found (a fake frame passing the 16-bit CRC of a known id
    # is the only way to lose one; hypothesis would report it).
    steps = [r.cmd.step for r in out if isinstance(r, mc.ActuatorFrame)]
    assert steps[-5:] == [0, 1, 2, 3, 4]


def test_seeded_garbage_datagrams_are_counted_and_dropped():
    rng = np.random.default_rng(5)
    d = mc.MavlinkDecoder()
    good = _good_frames(50)
    got = 0
    for k, frame in enumerate(good):
        junk = rng.integers(0, 256, int(rng.integers(1, 200)), dtype=np.uint8).tobytes()
        if k % 3 == 0:  # make the junk look like a frame start
            junk = b"\xfd" + junk
        d.feed_datagram(junk)  # junk yields no record we use...
        got += sum(isinstance(r, mc.ActuatorFrame) for r in d.feed_datagram(frame))
    c = d.counts
    assert got == 50  # ...and never costs a good datagram
    assert c.garbage_bytes + c.truncated + c.bad_crc + c.malformed + c.unknown_id > 0


def test_truncated_frame_is_counted():
    frame = _good_frames(1)[0]
    for cut in (1, 2, 5, 10, len(frame) - 1):
        d = mc.MavlinkDecoder()
        assert d.feed_datagram(frame[:cut]) == []
        assert d.counts.truncated >= 1 and d.counts.records == 0


def test_bad_crc_is_counted():
    frame = bytearray(_good_frames(1)[0])
    frame[-1] ^= 0xFF
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(bytes(frame)) == []
    assert d.counts.bad_crc == 1


def test_flipped_payload_byte_is_a_bad_crc():
    frame = bytearray(_good_frames(1)[0])
    frame[15] ^= 0x01
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(bytes(frame)) == [] and d.counts.bad_crc == 1


def test_unknown_incompat_flags_are_malformed():
    frame = bytearray(_good_frames(1)[0])
    frame[2] = 0x02  # only bit0 (signed) is defined
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(bytes(frame)) == [] and d.counts.malformed == 1


def test_unknown_message_id_is_counted():
    # header of a MAVLink 2 frame with msgid 0xABCDE (not in common.xml), 4-byte payload
    frame = bytes([0xFD, 4, 0, 0, 0, 1, 1, 0xDE, 0xBC, 0x0A, 1, 2, 3, 4, 0, 0])
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(frame) == [] and d.counts.unknown_id == 1


def test_non_finite_actuator_values_are_malformed():
    raw = mc.MavlinkEncoder(1, 1).actuators(ActuatorCommand(0, 0, float("nan"), 50, 50, 50, 100))
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(raw) == [] and d.counts.malformed == 1


def test_own_ship_halves_must_pair():
    raw = mc.MavlinkEncoder(2, 1).own_ship(S0)
    (m1, m2) = mc.mavlink.MAVLink(None).parse_buffer(raw)
    odo, extra = bytes(m1.get_msgbuf()), bytes(m2.get_msgbuf())
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(extra) == []  # extras without odometry
    assert d.feed_datagram(odo) == [] and d.feed_datagram(odo) == []  # odometry twice
    assert d.counts.unpaired == 2
    assert len(d.feed_datagram(odo + extra)) == 1


def test_unhandled_messages_and_sequence_gaps_are_counted_and_logged():
    enc = mc.MavlinkEncoder(1, 1)
    a = enc.pack(mc.mavlink.MAVLink_system_time_message(0, 0))
    enc.pack(mc.mavlink.MAVLink_system_time_message(0, 0))  # never sent: one lost
    b = enc.statustext("hello")
    raw: list[bytes] = []
    d = mc.MavlinkDecoder(on_frame=raw.append)
    out = d.feed_datagram(a + b)
    assert [type(r) for r in out] == [mc.StatusText]
    assert d.counts.unhandled == 1 and d.counts.seq_lost == 1 and raw == [a, b]


# ----------------------------------------------------------------- bounded work (hostile input)


def test_oversize_datagram_is_dropped_unread():
    d = mc.MavlinkDecoder()
    assert d.feed_datagram(b"\xfe" * 65507) == []
    c = d.counts
    assert c.oversize == 1 and c.bad_crc == 0 and c.dropped == 1


def test_datagram_of_frame_starts_is_abandoned_after_the_reject_cap():
    # 4 KB of 0xFE: every byte a MAVLink 1 start whose CRC fails; without the cap each of the
    # ~3,800 starts cost a CRC of 262 bytes (a 64 KB datagram: ~210-330 ms here)
    d = mc.MavlinkDecoder()
    d.feed_datagram(b"\xfe" * mc.MAX_DATAGRAM_BYTES)
    c = d.counts
    assert c.overload == 1
    assert c.bad_crc + c.truncated == mc.MAX_REJECTS_PER_DATAGRAM


def test_reject_cap_still_finds_a_good_frame_behind_a_few_bad_starts():
    good = _good_frames(1)[0]
    d = mc.MavlinkDecoder()
    out = d.feed_datagram(b"\xfd\x09" * (mc.MAX_REJECTS_PER_DATAGRAM - 1) + good)
    assert [r.cmd.step for r in out if isinstance(r, mc.ActuatorFrame)] == [0]


def test_worst_case_datagrams_cost_a_bounded_time():
    import time

    rng = np.random.default_rng(13)
    n = mc.MAX_DATAGRAM_BYTES
    worst = [
        b"\xfe" * 65507,
        b"\xfe" * n,
        b"\xfd" * n,
        b"\xfd\x01" * (n // 2),
        rng.integers(0, 256, n, dtype=np.uint8).tobytes(),
    ]
    d = mc.MavlinkDecoder()
    for data in worst:
        t = []
        for _ in range(5):
            t0 = time.perf_counter()
            d.feed_datagram(data)
            t.append(time.perf_counter() - t0)
        # measured: median <= 0.05 ms, max 0.4 ms (first call); 2 ms is a fifth of a 100 Hz
        # period, far above a loaded CI machine's noise on the median and far below the
        # ~210 ms one 64 KB datagram cost before the caps
        assert sorted(t)[2] < 2e-3, (data[:4], t)
