"""Zenoh drogue telemetry: payload codecs (round trip, malformed, wrong version) and real
peer sessions on loopback (ports from the settings overridden to free ones, bounded waits)."""

from __future__ import annotations

import time

import pytest
from hypothesis import given
from hypothesis import strategies as st

from link import zenoh_link as zl
from link.messages import DockingEvent, DrogueState
from link.params import ParamError

f = st.floats(allow_nan=False, allow_infinity=False)
v3 = st.tuples(f, f, f)


@given(st.integers(-(2**63), 2**63 - 1), v3, v3, v3, st.integers(0, 2**63 - 1))
def test_drogue_payload_round_trip_is_exact(t, p, v, a, pub):
    s = DrogueState(t, p, v, a)
    data = zl.encode_drogue(s, pub)
    assert len(data) == zl.DROGUE_PAYLOAD_BYTES == 96
    assert zl.decode_drogue(data) == (s, pub)  # float64 on the wire: exact


@given(st.booleans(), st.booleans(), v3, f, f, f, f)
def test_event_payload_round_trip_is_exact(docked, inside, e, n, c, lat, vert):
    ev = DockingEvent(123, docked, e, n, c, lat, vert, inside)
    assert zl.decode_event(zl.encode_event(ev, 9)) == (ev, 9)


S = DrogueState(1, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0), (7.0, 8.0, 9.0))


@pytest.mark.parametrize(
    ("data", "kind"),
    [
        (b"", "malformed"),
        (b"AARD", "malformed"),
        (b"XXXX" + zl.encode_drogue(S, 0)[4:], "malformed"),
        (zl.encode_drogue(S, 0)[:-1], "malformed"),
        (zl.encode_drogue(S, 0) + b"\x00", "malformed"),
        (
            zl.encode_drogue(DrogueState(1, (float("nan"), 0.0, 0.0), S.v_N_m_s, S.a_N_m_s2), 0),
            "malformed",
        ),
        (zl.encode_drogue(S, 0, version=2), "wrong_version"),
        (zl.encode_event(DockingEvent(0, True, (0.0,) * 3, 0, 0, 0, 0, True), 0), "malformed"),
    ],
)
def test_bad_drogue_payloads_are_classified(data, kind):
    with pytest.raises(zl.PayloadError) as exc:
        zl.decode_drogue(data)
    assert exc.value.kind == kind


def test_config_refuses_unsupported_schema(free_settings):
    from dataclasses import replace

    with pytest.raises(ParamError):
        zl.zenoh_config(replace(free_settings.zenoh, schema_version=7), "listen")


def _wait(pred, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.002)
    return True


def test_pub_sub_on_loopback_counts_and_drops_bad_samples(free_settings):
    z = free_settings.zenoh
    with (
        zl.TankerPublisher(z) as pub,
        zl.DrogueSubscriber(z) as sub,
        zl.EventSubscriber(z, session=sub.session) as evs,
    ):
        # the route forms a few ms after the connect (mavlink_zenoh §1.9); 5 s is a ceiling
        assert _wait(pub.drogue_matched, 5.0)
        assert sub.latest() is None
        for k in range(20):
            pub.publish_drogue(
                DrogueState(k * 20_000, (float(k), 0.0, -1000.0), S.v_N_m_s, S.a_N_m_s2)
            )
            assert sub.wait_newer(k, 2.0) is not None
        last = sub.latest()
        assert last is not None and last.state.p_N_m[0] == 19.0 and last.seq == 20
        assert 0 < last.latency_ns < 1_000_000_000 and last.age_ns() >= last.latency_ns
        # hostile samples on the same key: counted, dropped, latest unchanged
        pub.session.put(z.drogue_key, b"garbage")
        pub.session.put(z.drogue_key, zl.encode_drogue(S, 0, version=2))
        pub.session.put(z.drogue_key, zl.encode_drogue(S, 0)[:50])
        assert _wait(lambda: sub.counts.received == 23, 2.0)
        c = sub.counts
        assert (c.valid, c.malformed, c.wrong_version) == (20, 2, 1)
        assert sub.latest() == last
        # docking events reach a second subscriber sharing the FCS session
        ev = DockingEvent(5_000_000, True, (0.05, 0.02, -0.01), 0.055, 1.1, 0.1, -0.05, True)
        pub.publish_event(ev)
        assert evs.wait_count(1, 2.0)
        assert evs.events()[0].event == ev
