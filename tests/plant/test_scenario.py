"""Scenario loading: strict TOML, unknown keys / names and bad values refused; the CLI turns
them into one line naming the field and exit status 2."""

from __future__ import annotations

import numpy as np
import pytest

from link.params import ParamError
from plant_sim.scenario import known_scenarios, load_scenario, load_scenario_file
from tools.cli import main


def test_shipped_scenarios_load():
    assert {"rflysim-15m", "kc130j-110kt"} <= set(known_scenarios())
    r = load_scenario("rflysim-15m")
    # docs/drogue.md §4.1: 2 m first link + 9 x 1.444 m = 15 m
    np.testing.assert_allclose(r.hose.lengths(), [2.0] + [13.0 / 9] * 9)
    assert abs(r.tanker.tas_m_s - 120.0) < 1e-3
    k = load_scenario("kc130j-110kt")
    assert k.hose.n_links == 20 and abs(k.hose.lengths().sum() - 24.4) < 1e-12
    assert abs(k.tanker.tas_m_s - 56.59) < 0.01  # docs/design.md: 110 kt = 56.58 m/s


def _write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


def test_unknown_key_names_it(tmp_path):
    p = _write(tmp_path, "[hose]\nlenght_m = 10.0\n")
    with pytest.raises(ParamError) as ei:
        load_scenario_file(p)
    assert ei.value.field == "bad.hose.lenght_m"


def test_negative_hose_length(tmp_path):
    p = _write(tmp_path, "[hose]\nlength_m = -3.0\n")
    with pytest.raises(ParamError) as ei:
        load_scenario_file(p)
    assert ei.value.field == "bad.hose.length_m"


def test_bad_enum_value(tmp_path):
    p = _write(tmp_path, "[wind.turbulence]\nseverity = 'hurricane'\n")
    with pytest.raises(ParamError) as ei:
        load_scenario_file(p)
    assert "severity" in ei.value.field


def test_unknown_scenario_lists_known():
    with pytest.raises(ParamError) as ei:
        load_scenario("kc10-300kt")
    assert "rflysim-15m" in str(ei.value) and "kc130j-110kt" in str(ei.value)


def test_scenario_by_path(tmp_path):
    # a file of one's own, by path: the same loader as the shipped ones, named by its stem
    p = tmp_path / "gusty.toml"
    p.write_text("[wind.turbulence]\nenabled = true\nseverity = 'moderate'\n")
    sc = load_scenario(str(p))
    assert sc.name == "gusty" and sc.wind.turbulence.severity == "moderate"
    with pytest.raises(ParamError) as ei:
        load_scenario(str(tmp_path / "missing.toml"))
    assert ei.value.field == "scenario" and "not found" in str(ei.value)


def test_cli_bad_input_exits_2(capsys):
    assert main(["drogue", "--scenario", "nope", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scenario" in err[0]
    with pytest.raises(SystemExit) as ei:
        main(["drogue", "--speed-kt", "-5"])
    assert ei.value.code == 2
    assert "speed_kt" in capsys.readouterr().err


@pytest.mark.parametrize(
    "text, field",
    [
        ("[hose]\nlenght_m = 10.0\n", "hose.lenght_m"),
        ("[hose]\nlength_m = -3.0\n", "hose.length_m"),
    ],
)
def test_cli_bad_scenario_file_exits_2(tmp_path, capsys, text, field):
    p = _write(tmp_path, text)
    assert main(["drogue", "--scenario-file", str(p), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0]


def test_cli_drogue_json(capsys):
    import json

    assert main(["drogue", "--scenario", "rflysim-15m", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("drogue_pos_m", "tow_tension_n", "link_elevation_deg", "modes_rad_s", "damping"):
        assert key in out
    assert len(out["link_elevation_deg"]) == 10
    assert len(out["modes_rad_s"]) == len(out["damping"]) >= 2


@pytest.mark.parametrize(
    "argv",
    [
        ["campaign", "--runs", "2", "--controllers", "predictive"],
        ["sweep", "--param", "drogue.cd=0.7,0.8", "--runs", "2"],
        ["sil"],
    ],
)
def test_commands_that_fly_the_helicopter_refuse_a_hose_only_scenario(tmp_path, capsys, argv):
    # rflysim-15m's tanker flies at 233 kt, beyond the UH-60's 0-160 kt: one line naming it,
    # exit 2, nothing written (before this check a campaign trimmed, failed every run and
    # exited 1)
    out = tmp_path / "out"
    extra = [] if argv[0] == "sil" else ["--out", str(out)]
    assert main([*argv, "--scenario", "rflysim-15m", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "rflysim-15m" in err[0] and "tas_kt" in err[0]
    assert not out.exists()


def test_a_sweep_to_a_speed_the_helicopter_cannot_fly_is_one_line(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", "--scenario", "paper", "--param", "tanker.tas_kt=110,200", "--runs", "1",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "tas_kt" in err[0] and "200" in err[0]
    assert not out.exists()
