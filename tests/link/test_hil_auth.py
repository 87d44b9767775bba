"""The HIL link belongs to its two processes (link.hil_auth): signed datagrams from the
peer's endpoint with the peer's ids are taken; forged ones (unsigned, another key, another
source, another id, a replay of a captured frame, oversize, many frames) are dropped and
counted before decoding. Real UDP sockets on loopback."""

from __future__ import annotations

import time

import numpy as np
import pytest

from link import mavlink_codec as mc
from link.hil_auth import HilEndpoint, load_hil_secret
from link.messages import ActuatorCommand, OwnShipState
from link.params import ParamError
from link.ratelimit import PerSourceLimiter, TokenBucket
from link.settings import load_settings
from link.signing import secret_from_passphrase, write_key_file
from link.udp import UdpEndpoint

KEY = secret_from_passphrase("per-run key")
OTHER = secret_from_passphrase("a guess")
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
FCS_IDS, PLANT_IDS = (1, 1), (2, 1)


def _pair(secret_fcs: bytes | None = KEY, secret_plant: bytes | None = KEY):
    a = UdpEndpoint("127.0.0.1", 0)
    b = UdpEndpoint("127.0.0.1", 0)
    a.remote, b.remote = b.local_addr, a.local_addr
    fcs = HilEndpoint(a, secret_fcs, b.local_addr, PLANT_IDS)
    plant = HilEndpoint(b, secret_plant, a.local_addr, FCS_IDS)
    return fcs, plant


def _recv(ep: HilEndpoint, n: int = 1, timeout_s: float = 1.0) -> list[bytes]:
    out: list[bytes] = []
    t_end = time.monotonic() + timeout_s
    while len(out) < n and time.monotonic() < t_end:
        d = ep.recv(0.05)
        if d is not None:
            out.append(d)
    return out


def test_signed_own_ship_and_actuators_pass_and_decode_as_sent():
    fcs, plant = _pair()
    try:
        plant.send(mc.MavlinkEncoder(*PLANT_IDS).own_ship(S0))
        got = _recv(fcs)
        assert len(got) == 1
        recs = mc.MavlinkDecoder().feed_datagram(got[0])
        assert recs == [mc.quantize_own_ship(S0)]
        cmd = ActuatorCommand(10_000, 1, 50.0, 50.0, 40.0, 50.0, 100.0)
        raw = mc.MavlinkEncoder(*FCS_IDS).actuators(cmd)
        fcs.send(raw)
        fcs.send(raw)  # the same bytes again (a repeat): signed afresh, not a replay
        got = _recv(plant, 2)
        assert len(got) == 2
        assert mc.MavlinkDecoder().feed_datagram(got[1])[0].cmd.step == cmd.step
        assert plant.counts.accepted == 2 and plant.counts.rejected == 0
    finally:
        fcs.close()
        plant.close()


def test_ten_thousand_forged_frames_none_taken():
    """The issue's attacks: actuator frames from system 77 and posing as the FCS, unsigned,
    signed with another key, and replays of a captured genuine frame; own-ship frames
    posing as the plant. None is taken; each is counted."""
    fcs, plant = _pair()
    rng = np.random.default_rng(13)
    try:
        genuine = fcs.sign_datagram(
            mc.MavlinkEncoder(*FCS_IDS).actuators(ActuatorCommand(0, 0, 50, 50, 40, 50, 100))
        )
        forger = HilEndpoint(UdpEndpoint("127.0.0.1", 0), OTHER, ("127.0.0.1", 9), FCS_IDS)
        kinds = {
            "sys77": mc.MavlinkEncoder(77, 1),
            "as_fcs": mc.MavlinkEncoder(*FCS_IDS),
            "as_plant": mc.MavlinkEncoder(*PLANT_IDS),
        }
        # the forger's frames reach the plant from the FCS's own endpoint (the strongest
        # attacker: one who could send from that port), so the signature is what stops them
        spoof = HilEndpoint(fcs.udp, None, plant.udp.local_addr, PLANT_IDS)
        n = 0
        for k in range(10_000):
            step = int(rng.integers(0, 10_000))
            cmd = ActuatorCommand(step * 10_000, step, 0.0, 100.0, 0.0, 100.0, 0.0)
            which = k % 5
            if which == 0:
                data = kinds["sys77"].actuators(cmd)
            elif which == 1:
                data = kinds["as_fcs"].actuators(cmd)
            elif which == 2:
                data = forger.sign_datagram(kinds["as_fcs"].actuators(cmd))
            elif which == 3:
                data = genuine  # replayed
            else:
                data = kinds["as_plant"].own_ship(S0)
            spoof.udp.send(data)
            n += 1
            if k % 200 == 199:
                _recv(plant, 10**6, 0.02)
        got = _recv(plant, 10**6, 0.3)
        c = plant.counts
        # the captured genuine frame had not been delivered: its first copy is taken (it is
        # the FCS's own), every later copy is a replay; no forged frame is taken
        assert len(got) <= 1 and c.accepted == 1
        assert c.accepted + c.rejected == n
        assert c.wrong_id >= 2 * n // 5 - 1  # system 77 and the plant's ids
        assert c.unsigned >= n // 5 - 1 and c.bad_signature >= n // 5 - 1
        assert c.replay >= n // 5 - 2
        forger.close()
    finally:
        fcs.close()
        plant.close()


def test_datagrams_from_any_other_source_are_dropped_before_any_check():
    fcs, plant = _pair()
    try:
        with UdpEndpoint() as rogue:
            signed = fcs.sign_datagram(
                mc.MavlinkEncoder(*FCS_IDS).heartbeat(custom_mode=0, armed=True, system_status=4)
            )
            for _ in range(20):
                rogue.send_to(signed, plant.udp.local_addr)  # even correctly signed
            assert _recv(plant, 1, 0.3) == []
        assert plant.counts.foreign_source == 20
    finally:
        fcs.close()
        plant.close()


def test_oversize_and_many_frame_datagrams_are_dropped():
    fcs, plant = _pair()
    try:
        spoof = HilEndpoint(fcs.udp, KEY, plant.udp.local_addr, PLANT_IDS)
        hb = mc.MavlinkEncoder(*FCS_IDS).heartbeat(custom_mode=0, armed=True, system_status=4)
        spoof.udp.send(spoof.sign_datagram(hb * 9))  # 9 frames > MAX_FRAMES
        spoof.udp.send(b"\xfd" * 60000)
        spoof.udp.send(b"\x00" * 20)
        assert _recv(plant, 1, 0.3) == []
        c = plant.counts
        assert c.malformed == 2 and c.oversize == 1
    finally:
        fcs.close()
        plant.close()


def test_unsigned_link_when_signing_is_off_still_checks_source_and_ids():
    fcs, plant = _pair(None, None)
    try:
        fcs.send(mc.MavlinkEncoder(77, 1).heartbeat(custom_mode=0, armed=True, system_status=4))
        fcs.send(mc.MavlinkEncoder(*FCS_IDS).heartbeat(custom_mode=0, armed=True, system_status=4))
        got = _recv(plant, 2, 0.3)
        assert len(got) == 1 and plant.counts.wrong_id == 1
    finally:
        fcs.close()
        plant.close()


def test_key_comes_from_the_environment_or_the_setting(tmp_path):
    m = load_settings().mavlink
    with pytest.raises(ParamError) as exc:
        load_hil_secret(m, env={})
    assert exc.value.field == "mavlink.hil_key_file"
    p = tmp_path / "k"
    phrase = write_key_file(p)
    assert load_hil_secret(m, env={"AAR_HIL_KEY_FILE": str(p)}) == secret_from_passphrase(phrase)
    m2 = load_settings(overrides={"mavlink": {"hil_key_file": str(p)}}).mavlink
    assert load_hil_secret(m2, env={}) == secret_from_passphrase(phrase)
    with pytest.raises(ParamError) as exc:
        load_hil_secret(m, env={"AAR_HIL_KEY_FILE": str(tmp_path / "missing")})
    assert "not found" in str(exc.value)
    m3 = load_settings(overrides={"mavlink": {"hil_signing": False}}).mavlink
    assert load_hil_secret(m3, env={}) is None


def test_token_bucket_and_per_source_limits():
    t = [0]
    b = TokenBucket(100.0, 5.0, clock=lambda: t[0])
    assert sum(b.take() for _ in range(10)) == 5  # the burst
    t[0] += 50_000_000  # 50 ms at 100/s: 5 more
    assert sum(b.take() for _ in range(10)) == 5
    lim = PerSourceLimiter(100.0, 2.0, max_sources=3, clock=lambda: t[0])
    assert [lim.allow("a") for _ in range(3)] == [True, True, False]
    assert lim.allow("b") and lim.allow("c") and lim.allow("d")  # "a" forgotten
    assert len(lim._buckets) == 3 and lim.dropped == 1
