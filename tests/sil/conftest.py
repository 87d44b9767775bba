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
