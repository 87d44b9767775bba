"""Shared helpers of the SIL tier: real ``aar plant`` / ``aar fcs`` processes on loopback,
every link on free ports chosen per test (``tools.sil_launch.free_ports_overrides``)."""

from __future__ import annotations

import pytest

from tools.sil_launch import free_ports_overrides

#: Root seed of the SIL tests: run 0 of ``aar campaign --seed 0`` (the README's demo).
SEED = 0


@pytest.fixture
def ports() -> list[str]:
    """Settings overrides putting plant, FCS, ground station and zenoh on free ports."""
    return free_ports_overrides()


def override_value(overrides: list[str], key: str) -> str:
    """The value of ``key`` (``section.key``) in a list of ``--set`` overrides."""
    for item in overrides:
        k, _, v = item.partition("=")
        if k == key:
            return v.strip('"')
    raise KeyError(key)


def wait_tcp_listening(endpoint: str, stop: object, timeout_s: float = 300.0) -> bool:
    """Wait until ``tcp/HOST:PORT`` accepts a connection (the tanker's zenoh listener is up),
    so that a test's own zenoh peer connects at its first attempt instead of in zenoh's
    retry back-off. ``stop``: a threading.Event that ends the wait early."""
    import socket
    import time

    host, _, port = endpoint.removeprefix("tcp/").rpartition(":")
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end and not stop.is_set():  # type: ignore[attr-defined]
        try:
            with socket.create_connection((host, int(port)), timeout=0.2):
                return True
        except OSError:
            time.sleep(0.02)
    return False
