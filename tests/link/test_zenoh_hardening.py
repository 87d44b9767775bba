"""The drogue feed belongs to the tanker (docs/mavlink_zenoh.md §1.9): gossip off, so the FCS
connects only to its configured endpoint and a rogue peer that joins the tanker is never
connected to; zenoh usrpwd authentication one setting away (``zenoh.credentials_file``): a
peer without the credentials cannot connect to the tanker, and a listener without them cannot
stand in for the tanker at the FCS's endpoint. Real sessions on free loopback ports, bounded
waits."""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path

import pytest
import zenoh

from link import zenoh_link as zl
from link.messages import DrogueState
from link.params import ParamError
from link.settings import load_settings
from tests.link.conftest import free_port

S = DrogueState(1_000, (1.0, 2.0, 3.0), (56.0, 0.0, 0.0), (0.0, 0.0, 0.0))
#: how long a test publishes and waits for a sample: a session on loopback connects in
#: ~10-50 ms here; a refused one never does (zenoh retries in the background)
WAIT_S = 1.5


def _creds(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text)
    p.chmod(0o600)
    return str(p)


def _received(pub_session: zenoh.Session, sub: zl.DrogueSubscriber, key: str) -> int:
    """Publish valid samples on ``key`` from ``pub_session`` for at most WAIT_S; the valid
    samples ``sub`` received."""
    t_end = time.monotonic() + WAIT_S
    k = 0
    while time.monotonic() < t_end:
        pub_session.put(key, zl.encode_drogue(dataclasses.replace(S, time_us=k), 0))
        k += 1
        if sub.counts.valid >= 3:
            break
        time.sleep(0.01)
    return sub.counts.valid


def test_gossip_is_off_by_default(free_settings) -> None:
    cfg = json.loads(zl.zenoh_config(free_settings.zenoh, "connect").get_json("scouting"))
    assert cfg["gossip"]["enabled"] is False
    assert cfg["multicast"]["enabled"] is False


def test_fcs_never_connects_to_a_rogue_peer_that_joined_the_tanker(free_settings) -> None:
    z = free_settings.zenoh
    rogue_ep = f"tcp/127.0.0.1:{free_port()}"
    rc = zl.zenoh_config(dataclasses.replace(z, tanker_listen=rogue_ep), "listen")
    rc.insert_json5("connect/endpoints", json.dumps([z.fcs_connect]))
    with zl.TankerPublisher(z) as tanker, zl.DrogueSubscriber(z) as sub:
        rogue = zenoh.open(rc)
        try:
            # the real tanker's samples arrive (the route exists) ...
            t_end = time.monotonic() + WAIT_S * 4
            while sub.counts.valid == 0 and time.monotonic() < t_end:
                tanker.publish_drogue(S)
                time.sleep(0.01)
            assert sub.counts.valid > 0
            before = sub.counts.valid
            # ... the rogue's never do: the FCS is not told of it, and the tanker (a peer)
            # does not route between peers
            assert _received(rogue, sub, z.drogue_key) == before
        finally:
            rogue.close()  # type: ignore[no-untyped-call]


def test_usrpwd_authenticated_link_carries_samples(free_settings, tmp_path) -> None:
    z = dataclasses.replace(
        free_settings.zenoh, credentials_file=_creds(tmp_path, "c", "tanker:s3cret-1\n")
    )
    with zl.TankerPublisher(z) as tanker, zl.DrogueSubscriber(z) as sub:
        assert _received(tanker.session, sub, z.drogue_key) >= 3


@pytest.mark.parametrize("who", ["no credentials", "wrong password"])
def test_peer_without_the_credentials_cannot_connect_to_the_tanker(
    free_settings, tmp_path, who
) -> None:
    z = dataclasses.replace(
        free_settings.zenoh, credentials_file=_creds(tmp_path, "c", "tanker:s3cret-1\n")
    )
    other = (
        dataclasses.replace(z, credentials_file="")
        if who == "no credentials"
        else dataclasses.replace(z, credentials_file=_creds(tmp_path, "w", "tanker:guess\n"))
    )
    with zl.TankerPublisher(z) as tanker, zl.DrogueSubscriber(other) as sub:
        assert _received(tanker.session, sub, z.drogue_key) == 0


def test_listener_without_the_credentials_cannot_stand_in_for_the_tanker(
    free_settings, tmp_path
) -> None:
    z = dataclasses.replace(
        free_settings.zenoh, credentials_file=_creds(tmp_path, "c", "tanker:s3cret-1\n")
    )
    for rogue_creds in ("", _creds(tmp_path, "r", "rogue:whatever\n")):
        rz = dataclasses.replace(z, credentials_file=rogue_creds)
        with zl.TankerPublisher(rz) as rogue, zl.DrogueSubscriber(z) as sub:
            assert _received(rogue.session, sub, z.drogue_key) == 0


@pytest.mark.parametrize(
    ("text", "mode", "why"),
    [
        (None, 0o600, "FileNotFoundError"),
        ("", 0o600, "no user:password"),
        ("just-a-word\n", 0o600, "not user:password"),
        ("tanker:pw\n", 0o644, "readable by other users"),
    ],
)
def test_bad_credentials_file_is_refused_naming_the_setting(tmp_path, text, mode, why) -> None:
    p = tmp_path / "creds"
    if text is not None:
        p.write_text(text)
        os.chmod(p, mode)
    with pytest.raises(ParamError) as exc:
        load_settings(overrides={"zenoh": {"credentials_file": str(p)}})
    assert exc.value.field == "zenoh.credentials_file"
    assert why in str(exc.value)
