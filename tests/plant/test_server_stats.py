"""The plant shell's statistics are always strict JSON: a diverged run's non-finite error
becomes null (it had made the dump raise: exit 1 with a traceback and no statistics file,
instead of the documented exit 4 with its statistics)."""

from __future__ import annotations

import io
import json
import math
import socket
from types import SimpleNamespace

from link.settings import load_settings
from plant_sim.plant import PlantConfig
from plant_sim.server import EXIT_DIVERGED, PlantServer


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_diverged_statistics_dump_as_strict_json() -> None:
    s = load_settings(overrides={"mavlink": {"plant_port": _free(), "fcs_port": _free()}})
    nan3 = (math.nan, math.nan, math.nan)
    info = SimpleNamespace(p_probe_N=nan3, p_drogue_N=(0.0, 0.0, 0.0))
    core = SimpleNamespace(config=PlantConfig(), info=info)
    srv = PlantServer(s, core, "lockstep", hil_secret=None, log=io.StringIO())
    try:
        d = json.loads(srv.stats_json(EXIT_DIVERGED))
    finally:
        srv.hil.close()
    assert d["exit_status"] == 4 and d["docking_error_m"] is None
