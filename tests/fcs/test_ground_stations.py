"""The FCS's ground-station side without a plant (fcs.gcs_link.GroundStations): the links it
builds from the settings, and the ground-station-lost watch (failsafe table,
docs/FAILSAFE.md): once per loss, only in APPROACH, BREAKAWAY or continue. Real core, real
sockets on free loopback ports, no key (unsigned)."""

from __future__ import annotations

import dataclasses
import socket
import time

import pytest

from fcs.gcs_link import GroundStations, VehicleView
from link.messages import RefuelPhase
from link.settings import load_settings


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _view() -> VehicleView:
    return VehicleView(0, False, RefuelPhase.STANDBY, 0, None, 0.0, 0.0, 0.0, 0.0, 0, False, False)


@pytest.fixture
def rig():
    from tools.fcs_cmd import build_core

    s = load_settings(overrides={"mavlink": {"gcs_port": _free(), "harness_port": _free()}})
    core = build_core(None, None)
    said: list[str] = []
    gs = GroundStations(
        s.mavlink, s.rates, core, view=_view, secret=None, telemetry_every=10,
        period_us=10_000, log=said.append,
    )  # fmt: skip
    calls: list[int] = []
    core.breakaway = lambda: calls.append(1) or True
    yield gs, core, said, calls
    gs.close()


def test_links_from_the_settings(rig) -> None:
    gs, _, _, _ = rig
    assert [link.name for link in gs.links] == ["gcs", "harness"]
    assert not gs.signed
    assert all(link.arbiter is gs.arbiter for link in gs.links)


def test_ground_station_lost_once_per_loss_in_approach(rig) -> None:
    gs, core, said, calls = rig
    gs._watch()  # never heard: never lost
    loss_ns = int(core.params.modes.gcs_loss_s * 1e9)
    gs.links[1].gcs_heard_ns = time.monotonic_ns() - 2 * loss_ns
    gs._watch()  # silent, but in STANDBY: nothing
    assert (gs.losses, calls) == (0, [])
    core.state = dataclasses.replace(core.state, phase=RefuelPhase.APPROACH)
    gs._watch()
    gs._watch()  # the same loss: said once
    assert (gs.losses, calls) == (1, [1])
    assert said == [
        f"ground station silent for {core.params.modes.gcs_loss_s:g} s in APPROACH: BREAKAWAY"
    ]
    gs.links[0].gcs_heard_ns = time.monotonic_ns()  # heard again (on the other link)
    gs._watch()
    assert not gs.lost
    gs.links[0].gcs_heard_ns -= 2 * loss_ns
    core.params = dataclasses.replace(
        core.params, modes=dataclasses.replace(core.params.modes, gcs_loss_breakaway=False)
    )
    gs._watch()  # a second loss, configured to continue
    assert (gs.losses, calls) == (2, [1])
    assert said[-1].endswith("in APPROACH: continuing")
