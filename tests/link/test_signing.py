"""MAVLink 2 signing (link.signing) against pymavlink's own implementation: the same bytes
out for the same secret, link id and timestamp; frames each side signs are accepted by the
other; tampered, unsigned, wrong-key, replayed and stale frames refused; key files."""

from __future__ import annotations

import os
import stat

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from link import mavlink_codec as mc
from link import signing as sg

mavlink = mc.mavlink
SECRET = sg.secret_from_passphrase("correct horse battery staple")
NOW = 1_800_000_000.0  # a fixed Unix time (2027), so tests do not read the clock


def _pymav(secret: bytes | None, sysid: int = 255, compid: int = 190, link_id: int = 0):
    m = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    if secret is not None:
        m.signing.secret_key = secret
        m.signing.link_id = link_id
        m.signing.sign_outgoing = True
        m.signing.timestamp = sg.timestamp_now(NOW)
    return m


def _cmd(mav, command: int = 400, p1: float = 1.0) -> bytes:
    msg = mavlink.MAVLink_command_long_message(1, 1, command, 0, p1, 0, 0, 0, 0, 0, 0)
    return bytes(msg.pack(mav))


def test_passphrase_secret_is_mavproxy_and_qgc_derivation():
    import hashlib

    assert sg.secret_from_passphrase("abc") == hashlib.sha256(b"abc").digest()
    assert len(SECRET) == 32
    # MAVProxy's own helper (modules/mavproxy_signing.py) derives the same key
    from MAVProxy.modules.mavproxy_signing import SigningModule

    assert SigningModule.passphrase_to_key(None, "abc") == sg.secret_from_passphrase("abc")


def test_timestamp_epoch_and_units():
    assert sg.timestamp_now(sg.SIGNING_EPOCH_UNIX_S) == 0
    assert sg.timestamp_now(sg.SIGNING_EPOCH_UNIX_S + 1.5) == 150_000
    assert sg.timestamp_now(0.0) == 0  # before the epoch: clamped, never negative


def test_signer_matches_pymavlink_byte_for_byte():
    """pymavlink signs with timestamp T then T+1; our signer, clocked to the same T, gives
    the same bytes for the same unsigned frame."""
    ts0 = sg.timestamp_now(NOW)
    signed_mav = _pymav(SECRET, link_id=7)
    plain_mav = _pymav(None)
    signer = sg.Signer(SECRET, link_id=7, clock=lambda: NOW)
    for k in range(3):
        ref = _cmd(signed_mav, p1=float(k))
        plain = _cmd(plain_mav, p1=float(k))
        assert not sg.is_signed(plain) and sg.is_signed(ref)
        ours = signer.sign(plain)
        assert ours == ref
        assert int.from_bytes(ours[-12:-6], "little") == ts0 + k  # strictly increasing
        assert ours[-13] == 7
    assert signer.count == 3


def test_signature_block_for_self_framed_messages():
    """``signature`` on a header that already carries the flag = what ``sign`` appends."""
    plain = _cmd(_pymav(None))
    a = sg.Signer(SECRET, clock=lambda: NOW).sign(plain)
    body = a[:-13]
    b = sg.Signer(SECRET, clock=lambda: NOW).signature(body)
    assert body + b == a


@settings(max_examples=60, deadline=None)
@given(
    sysid=st.integers(1, 255),
    compid=st.integers(0, 255),
    link_id=st.integers(0, 255),
    text=st.binary(min_size=0, max_size=50).map(lambda b: bytes(x % 95 + 32 for x in b)),
)
def test_pymavlink_accepts_what_we_sign(sysid, compid, link_id, text):
    plain = bytes(
        mavlink.MAVLink_statustext_message(4, text, 0, 0).pack(_pymav(None, sysid, compid))
    )
    signed = sg.Signer(SECRET, link_id=link_id, clock=lambda: NOW).sign(plain)
    rx = mavlink.MAVLink(None)
    rx.signing.secret_key = SECRET
    msg = rx.decode(bytearray(signed))  # raises MAVError on a bad signature
    assert msg.get_type() == "STATUSTEXT" and rx.signing.goodsig_count == 1
    assert msg.get_header().srcSystem == sysid


def test_verifier_accepts_pymavlink_and_rejects_forgeries():
    tx = _pymav(SECRET, sysid=255, compid=190, link_id=1)
    v = sg.Verifier(SECRET, clock=lambda: NOW)
    good = [_cmd(tx, p1=float(k)) for k in range(5)]
    assert [v.check(f) for f in good] == [sg.Verdict.OK] * 5
    # a replay of any of them, in or out of order
    assert v.check(good[2]) is sg.Verdict.REPLAY
    assert v.check(good[4]) is sg.Verdict.REPLAY
    # unsigned, MAVLink 1, wrong key, one flipped payload bit, truncated signature
    assert v.check(_cmd(_pymav(None))) is sg.Verdict.UNSIGNED
    v1 = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    v1.WIRE_PROTOCOL_VERSION = "1.0"
    m1 = mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3)
    assert v.check(bytes(m1.pack(v1, force_mavlink1=True))) is sg.Verdict.UNSIGNED
    other = _pymav(sg.secret_from_passphrase("guess"), link_id=1)
    other.signing.timestamp += 10**6
    assert v.check(_cmd(other)) is sg.Verdict.BAD_SIGNATURE
    tampered = bytearray(_cmd(tx))
    tampered[12] ^= 0x01
    assert v.check(tampered) is sg.Verdict.BAD_SIGNATURE
    assert v.check(_cmd(tx)[:-1]) is sg.Verdict.BAD_SIGNATURE
    # the forgeries did not move the stream: the real sender's next frame still passes
    assert v.check(_cmd(tx)) is sg.Verdict.OK
    c = v.counts
    assert (c.ok, c.replay, c.unsigned, c.bad_signature, c.stale) == (6, 2, 2, 3, 0)
    assert c.rejected == 7 and c.streams == 1


def test_streams_are_per_sysid_compid_link():
    v = sg.Verifier(SECRET, clock=lambda: NOW)
    a = _pymav(SECRET, sysid=255, link_id=0)
    b = _pymav(SECRET, sysid=255, link_id=1)  # same timestamps, another link: own stream
    c = _pymav(SECRET, sysid=245, link_id=0)
    assert {v.check(_cmd(m)) for m in (a, b, c)} == {sg.Verdict.OK}
    assert v.counts.streams == 3


def test_new_stream_more_than_a_minute_old_is_stale():
    v = sg.Verifier(SECRET, clock=lambda: NOW)
    old = _pymav(SECRET)
    old.signing.timestamp = sg.timestamp_now(NOW - 61.0)
    assert v.check(_cmd(old)) is sg.Verdict.STALE
    recent = _pymav(SECRET, sysid=200)
    recent.signing.timestamp = sg.timestamp_now(NOW - 59.0)
    assert v.check(_cmd(recent)) is sg.Verdict.OK


def test_stream_table_is_bounded():
    v = sg.Verifier(SECRET, clock=lambda: NOW, max_streams=4)
    for link_id in range(10):
        assert v.check(_cmd(_pymav(SECRET, link_id=link_id))) is sg.Verdict.OK
    assert v.counts.streams == 4


def test_signer_rejects_non_frames():
    s = sg.Signer(SECRET)
    with pytest.raises(ValueError):
        s.sign(b"\xfe\x09" + bytes(15))
    with pytest.raises(ValueError):
        s.sign(_cmd(_pymav(None))[:-1])
    with pytest.raises(ValueError):
        sg.Signer(b"short")
    with pytest.raises(ValueError):
        sg.Signer(SECRET, link_id=256)


def test_key_file_round_trip_mode_and_errors(tmp_path):
    p = tmp_path / "gcs.key"
    phrase = sg.write_key_file(p)
    assert stat.S_IMODE(p.stat().st_mode) == 0o600
    kf = sg.read_key_file(p)
    assert kf.secret == sg.secret_from_passphrase(phrase) and kf.warning is None
    assert len(phrase) >= 40 and phrase != sg.write_key_file(tmp_path / "other.key")
    with pytest.raises(FileExistsError):
        sg.write_key_file(p)
    os.chmod(p, 0o644)
    assert "chmod 600" in (sg.read_key_file(p).warning or "")
    for bad, why in (
        (tmp_path / "missing.key", "not found"),
        (tmp_path, "not a regular file"),
    ):
        with pytest.raises(sg.SigningKeyError, match=why):
            sg.read_key_file(bad)
    empty = tmp_path / "empty.key"
    empty.write_text("\n")
    with pytest.raises(sg.SigningKeyError, match="empty"):
        sg.read_key_file(empty)
    binary = tmp_path / "bin.key"
    binary.write_bytes(b"\xff\xfe")
    with pytest.raises(sg.SigningKeyError, match="ASCII"):
        sg.read_key_file(binary)


def test_split_frames_and_sign_all():
    mav = _pymav(None)
    a, b = _cmd(mav, p1=1.0), _cmd(mav, p1=2.0)
    assert sg.split_frames(a + b) == [a, b]
    assert sg.split_frames(b"\x00\x01" + a + b[:-3]) == [b"\x00\x01", a, b[:-3]]
    signed = sg.Signer(SECRET, clock=lambda: NOW).sign_all(a + b)
    parts = sg.split_frames(signed)
    assert len(parts) == 2 and all(sg.is_signed(f) for f in parts)
    v = sg.Verifier(SECRET, clock=lambda: NOW)
    assert [v.check(f) for f in parts] == [sg.Verdict.OK, sg.Verdict.OK]
