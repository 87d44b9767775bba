"""MAVSDK-Python (the native ``mavsdk`` binding, an unmodified client) as the ground station
of ``aar sil --hold`` on the user's port: it discovers the vehicle, reads its version and
every parameter (integer ones with ``get_param_int``), sets one, sees it armed and in the air
with a home and a GPS fix, is refused PX4's hold and return-to-launch, and commands
the approach and a breakaway by the documented custom mode through MAVLink passthrough
(``mavlink_direct``), each acknowledged ACCEPTED once it has happened."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import pytest

from fcs.params import load_params
from tests.sil.conftest import SEED, override_value

pytestmark = pytest.mark.sil


def test_mavsdk_is_installed() -> None:
    # a real client is part of the harness: missing it is a failure, not a skip
    import importlib.util

    assert importlib.util.find_spec("mavsdk"), "MAVSDK-Python missing: pip install -e '.[test]'"


def _mode_command(custom: int) -> object:
    from mavsdk.plugins.mavlink_direct import MavlinkMessage

    fields = {
        "target_system": 1, "target_component": 1, "command": 176, "confirmation": 0,
        "param1": 1, "param2": custom, "param3": 0, "param4": 0, "param5": 0, "param6": 0,
        "param7": 0,
    }  # fmt: skip
    return MavlinkMessage(
        message_name="COMMAND_LONG", target_system_id=1, target_component_id=1,
        fields_json=json.dumps(fields),
    )  # fmt: skip


async def _session(gcs_port: int, started: threading.Event, out: dict) -> None:
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.action import ActionAsync
    from mavsdk.asyncio.plugins.info import InfoAsync
    from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync
    from mavsdk.asyncio.plugins.param import ParamAsync
    from mavsdk.asyncio.plugins.telemetry import TelemetryAsync

    from fcs.gcs_link import custom_mode
    from link.messages import RefuelPhase

    cfg = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    async with Mavsdk(cfg) as m:
        await m.add_any_connection(f"udpin://127.0.0.1:{gcs_port}")
        started.set()
        system = await m.first_autopilot(timeout_s=240.0)
        assert system is not None, "MAVSDK discovered no autopilot"
        out["version"] = await InfoAsync(system).get_version()
        param = ParamAsync(system)
        allp = await param.get_all_params()
        out["n_params"] = len(allp.int_params) + len(allp.float_params)
        out["int_params"] = sorted(p.name for p in allp.int_params)
        out["MD_AUTO_APPR"] = await param.get_param_int("MD_AUTO_APPR")
        await param.set_param_float("MD_APPR_DELAY", 2.0)
        out["MD_APPR_DELAY"] = await param.get_param_float("MD_APPR_DELAY")
        tel = TelemetryAsync(system)
        t_end = time.monotonic() + 120.0
        while not (await tel.armed() and await tel.in_air()):
            assert time.monotonic() < t_end, "never armed and in the air"
            await asyncio.sleep(0.05)
        out["armed"], out["in_air"] = True, True
        out["home"] = await tel.home()
        out["gps_fix"] = (await tel.gps_info()).fix_type
        action = ActionAsync(system)
        await action.arm()  # armed already: accepted, nothing changes
        for name in ("hold", "return_to_launch"):
            try:
                await getattr(action, name)()
                out[name] = "ACCEPTED"
            except Exception as exc:
                out[name] = str(exc)
        direct = MavlinkDirectAsync(system)
        for phase in (RefuelPhase.APPROACH, RefuelPhase.BREAKAWAY):
            ack = await direct.send_command(_mode_command(custom_mode(phase)))
            out[phase.name] = json.loads(ack.fields_json)["result"]


def test_mavsdk_discovers_reads_sets_and_commands(tmp_path, ports) -> None:
    from tools.sil_cmd import fly

    gcs_port = int(override_value(ports, "mavlink.gcs_port"))
    out: dict = {}
    result: dict = {}
    started = threading.Event()

    def session() -> None:
        try:
            asyncio.run(_session(gcs_port, started, out))
        except Exception as exc:
            out["error"] = repr(exc)
        finally:
            started.set()

    t = threading.Thread(target=session, daemon=True)
    t.start()
    assert started.wait(60.0)
    result["res"] = fly(
        "lockstep", "probe", SEED, overrides=ports, log_dir=tmp_path,
        max_sim_s=120.0, hold=True, timeout_s=300.0,
    )  # fmt: skip
    t.join(60.0)
    assert "error" not in out, out
    assert out["version"].flight_sw_minor == 1  # 0.1.0, the package's version
    n_params = len(load_params().param_list())  # every tunable value of fcs/data/fcs.toml
    assert out["n_params"] == n_params and "MD_AUTO_APPR" in out["int_params"]
    assert out["MD_AUTO_APPR"] == 0  # --hold
    assert out["MD_APPR_DELAY"] == pytest.approx(2.0)
    assert out["armed"] and out["in_air"] and out["gps_fix"] is not None
    # MAVSDK sends both as DO_SET_MODE in PX4's encoding (AUTO + LOITER / RTL submode)
    assert "DENIED" in out["hold"].upper() and "DENIED" in out["return_to_launch"].upper()
    assert out["APPROACH"] == 0 and out["BREAKAWAY"] == 0  # MAV_RESULT_ACCEPTED, each
    res = result["res"]
    assert res["fcs_phase"] in ("BREAKAWAY", "STATION_KEEP") and not res["docked"]
    gl = res["fcs_stats"]["gcs_links"]["gcs"]
    assert gl["decoder"]["seq_lost"] == 0
