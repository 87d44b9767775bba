"""FCS shell failsafes without a plant (fcs.service): overruns in a row request BREAKAWAY;
implausible own-ship frames (a step far ahead, a time that does not move with the step) are
dropped, never a state change. Real sockets on free loopback ports, no key (unsigned)."""

from __future__ import annotations

import io
import socket

import pytest

from fcs.service import OVERRUNS_IN_ROW, FcsService
from link.messages import OwnShipState
from link.settings import load_settings


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def svc():
    from tools.fcs_cmd import build_core

    s = load_settings(
        overrides={"mavlink": {"plant_port": _free(), "fcs_port": _free(), "gcs_port": _free()}}
    )
    service = FcsService(s, build_core(None, None), "realtime", hil_secret=None, log=io.StringIO())
    yield service
    service.hil.close()
    service.gcs.close()


def _own(step: int, time_us: int) -> OwnShipState:
    z = (0.0, 0.0, 0.0)
    return OwnShipState(time_us, step, z, z, z, z, z, (56.0, 0.0, 0.0), 27.0)


def test_overruns_in_a_row_request_breakaway(svc) -> None:
    calls = []
    svc.core.breakaway = lambda: calls.append(1) or True
    for _ in range(OVERRUNS_IN_ROW - 1):
        svc.ex.stats.overruns += 1
        svc._watch_overruns()
    svc._watch_overruns()  # a step on time: the run starts again
    assert calls == []
    for _ in range(OVERRUNS_IN_ROW):
        svc.ex.stats.overruns += 1
        svc._watch_overruns()
    assert calls == [1]


def test_implausible_own_ship_frames_are_dropped(svc) -> None:
    p = svc.period_us
    assert svc.hil.plausible(_own(10, 10 * p))
    assert svc.hil.plausible(_own(11, 11 * p))
    assert not svc.hil.plausible(_own(10**6, 10**6 * p))  # far ahead: it had ended flights
    assert not svc.hil.plausible(_own(12, 12 * p + 1))  # time not moving with the step
    assert svc.hil.plausible(_own(12, 12 * p))  # the reference did not move
    assert svc.hil.plausible(_own(12 + svc.hil.max_step_jump, (12 + svc.hil.max_step_jump) * p))
