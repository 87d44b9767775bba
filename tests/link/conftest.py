"""Shared fixtures of the link tests: free loopback ports and settings that use them."""

from __future__ import annotations

import socket

import pytest

from link.settings import LinkSettings, load_settings


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    """A port the kernel just handed out on 127.0.0.1 (closed again; tiny reuse race)."""
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def free_settings() -> LinkSettings:
    """Default settings with every port replaced by a free one (tests never collide with a
    running SIL or with each other)."""
    tcp = free_port()
    ep = f"tcp/127.0.0.1:{tcp}"
    return load_settings(
        overrides={
            "mavlink": {
                "plant_port": free_port(socket.SOCK_DGRAM),
                "fcs_port": free_port(socket.SOCK_DGRAM),
                "gcs_port": free_port(socket.SOCK_DGRAM),
            },
            "zenoh": {"tanker_listen": ep, "fcs_connect": ep},
        }
    )
