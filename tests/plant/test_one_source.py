"""One source for each fact, a mismatch refused at start with one line naming it:

* the rates: the link settings' ``rates.*`` pace the process shells; the plant core steps,
  stamps and publishes by ``PlantConfig``'s copy, derived from them (``aar plant``), and a
  core or a plant file at another rate is refused (a server paced at 20 ms around a 10 ms
  core had been accepted);
* the tanker's ground track: the FCS flies a north track only, so a plant core refuses a
  scenario with another;
* the success radius: the runs judge success by the scenario's ``contact.success_radius_m``;
  the manifest and the figures quote that one (they had a fixed 0.2 m).
"""

from __future__ import annotations

import dataclasses
import json
import socket
from pathlib import Path

import pytest

from link.params import ParamError
from link.settings import RateSettings, load_settings
from plant_sim.plant import PlantConfig, PlantCore, load_plant_config
from plant_sim.scenario import load_scenario
from plant_sim.server import PlantServer
from tools.cli import main

SLOW_FCS = RateSettings(plant_hz=200, fcs_hz=50, drogue_hz=50)


def _free() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_the_plant_core_takes_the_link_rates() -> None:
    cfg = load_plant_config(None, SLOW_FCS)
    assert (cfg.plant_rate_hz, cfg.fcs_rate_hz, cfg.drogue_rate_hz) == (200, 50, 50)
    assert cfg.fcs_period_us == 20_000 and cfg.substeps == 4 and cfg.drogue_every == 1


def test_a_plant_file_at_another_rate_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "plant.toml"
    f.write_text("[plant]\nfcs_rate_hz = 100\n")
    with pytest.raises(ParamError, match=r"plant\.fcs_rate_hz.*rates\.fcs_hz = 50"):
        load_plant_config(str(f), SLOW_FCS)
    f.write_text("[plant]\nfcs_rate_hz = 50\n")  # the same value is no conflict
    assert load_plant_config(str(f), SLOW_FCS).fcs_rate_hz == 50


def test_a_server_around_a_core_at_another_rate_is_refused() -> None:
    s = load_settings(
        overrides={
            "mavlink": {"plant_port": _free(), "fcs_port": _free()},
            "rates": {"fcs_hz": 50},
        }
    )
    core = PlantCore(PlantConfig())  # 100 Hz
    with pytest.raises(ParamError, match=r"rates\.fcs_hz.*fcs_rate_hz = 100"):
        PlantServer(s, core, "lockstep", hil_secret=None)


def test_aar_plant_refuses_a_plant_file_against_its_settings(tmp_path: Path, capsys) -> None:
    f = tmp_path / "plant.toml"
    f.write_text("[plant]\nfcs_rate_hz = 100\n")
    code = main(["plant", "--set", "rates.fcs_hz=50", "--plant-config", str(f)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "plant.fcs_rate_hz" in err[0], err


def test_a_track_the_fcs_does_not_fly_is_refused() -> None:
    sc = load_scenario("paper")
    east = dataclasses.replace(sc, tanker=dataclasses.replace(sc.tanker, track_deg=90.0))
    with pytest.raises(ParamError, match=r"tanker\.track_deg.*north"):
        PlantCore(scenario=east)
    PlantCore(scenario=sc)  # north: accepted


def test_aar_plant_refuses_a_track_the_fcs_does_not_fly(tmp_path: Path, capsys) -> None:
    src = Path(__file__).resolve().parents[2] / "plant_sim/data/scenarios/paper.toml"
    f = tmp_path / "east.toml"
    f.write_text(src.read_text().replace("track_deg = 0.0", "track_deg = 90.0", 1))
    code = main(["plant", "--scenario", str(f)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "tanker.track_deg" in err[0], err


def test_the_manifest_and_figures_quote_the_scenario_success_radius(tmp_path: Path) -> None:
    from tools.campaign import success_radius_m
    from tools.plots import success_radius_m as plotted_radius_m

    src = Path(__file__).resolve().parents[2] / "plant_sim/data/scenarios/paper.toml"
    text = src.read_text()
    assert "success_radius_m = 0.2" in text
    f = tmp_path / "wide.toml"
    f.write_text(text.replace("success_radius_m = 0.2", "success_radius_m = 0.35", 1))
    assert success_radius_m({}) == load_scenario("paper").contact.success_radius_m
    assert success_radius_m({"scenario": str(f)}) == 0.35
    out = tmp_path / "c"
    out.mkdir()
    assert plotted_radius_m(out) is None  # no manifest: no line drawn
    (out / "manifest.json").write_text(json.dumps({"parameters": {"success_error_m": 0.35}}))
    assert plotted_radius_m(out) == 0.35
