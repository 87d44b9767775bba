"""The pitch-bias actuator (GenHel NASA CR-166309 Fig. 5.1.4, ``plant_sim.uh60.pba``):
its steady law against the figures quoted from that law in docs/validation.md, its rate limit and
authority against the closed-form solution, and its place in the trim, the plant and
``aar response``."""

from __future__ import annotations

import json
import math

import pytest

from plant_sim.uh60.pba import PBAParams, PitchBiasActuator, advance_pct, pba_steady_pct

KT = 1852.0 / 3600.0
P = PBAParams()


def test_steady_law_hand_values():
    # PBA = -0.375 theta - 0.13125 q + 0.0525 limit(V - 80, 0..100) - 4.9 (% of travel):
    # hover at 5 deg nose up: -1.875 - 4.9 = -6.775; 100 kt at 2.5 deg: -0.9375 + 1.05 - 4.9
    # = -4.7875; 140 kt at -0.4 deg: 0.15 + 3.15 - 4.9 = -1.6 (docs/validation.md: -6.8, -4.8, -1.6)
    th = math.radians
    assert pba_steady_pct(P, th(5.0), 0.0, 0.0) == pytest.approx(-6.775, abs=1e-12)
    assert pba_steady_pct(P, th(2.5), 0.0, 100.0 * KT) == pytest.approx(-4.7875, abs=1e-12)
    assert pba_steady_pct(P, th(-0.4), 0.0, 140.0 * KT) == pytest.approx(-1.6, abs=1e-12)
    # pitch rate 10 deg/s: -1.3125 %; the airspeed term saturates at 180 kt (100 kt above 80)
    assert pba_steady_pct(P, 0.0, th(10.0), 0.0) == pytest.approx(-4.9 - 1.3125, abs=1e-12)
    assert pba_steady_pct(P, 0.0, 0.0, 250.0 * KT) == pytest.approx(-4.9 + 5.25, abs=1e-12)
    # authority +-15 %: 40 deg nose up would ask -20 % (the attitude limit holds it at 20 deg,
    # -7.5 - 4.9 = -12.4), with a 30 deg/s pitch rate -16.3 %: held at -15
    assert pba_steady_pct(P, th(40.0), 0.0, 0.0) == pytest.approx(-12.4, abs=1e-12)
    assert pba_steady_pct(P, th(40.0), th(30.0), 0.0) == -15.0
    off = PBAParams(enabled=False)
    assert pba_steady_pct(off, th(5.0), 0.0, 0.0) == 0.0


def test_rate_limit_then_lag():
    # from 0 to a command of -4 %: the error exceeds RATE/GAIN = 0.3 %, so the actuator
    # ramps at 3 %/s for (4 - 0.3)/3 = 1.2333 s, then closes the last 0.3 % as exp(-10 t)
    assert advance_pct(P, 0.0, -4.0, 1.0) == pytest.approx(-3.0, abs=1e-12)
    t_r = (4.0 - 0.3) / 3.0
    assert advance_pct(P, 0.0, -4.0, t_r + 0.1) == pytest.approx(-4.0 + 0.3 * math.exp(-1.0))
    # stepping in 10 ms periods gives the same as one call (the solution is exact)
    x = 0.0
    for _ in range(150):
        x = advance_pct(P, x, -4.0, 0.01)
    assert x == pytest.approx(advance_pct(P, 0.0, -4.0, 1.5), abs=1e-12)
    # the authority limits the position
    assert advance_pct(P, 14.9, 40.0, 10.0) == 15.0


def test_actuator_holds_its_command_for_0_1_s():
    act = PitchBiasActuator(P)
    act.reset(0.0, 0.0, 0.0)
    assert act.value_pct == pytest.approx(-4.9)
    # at t = 0 the command is sampled: a 10 deg/s pitch rate asks -1.3125 % more; the command
    # is held for the hold (0.1 s = 10 periods) even if the rate goes back to zero, and the
    # actuator ramps at its 3 %/s limit over it (the error stays above RATE/GAIN = 0.3 %)
    act.step(10_000, 0.0, math.radians(10.0), 0.0)
    for _ in range(9):
        act.step(10_000, 0.0, 0.0, 0.0)
    assert act.value_pct == pytest.approx(-4.9 - 3.0 * 0.1, abs=1e-9)
    # the next sample (t = 0.1 s) sees zero rate: the actuator goes back towards -4.9
    v = act.value_pct
    act.step(10_000, 0.0, 0.0, 0.0)
    assert act.value_pct > v


def test_trim_reports_the_pilot_stick_with_the_pba_acting():
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import trim

    on = trim(UH60Model.load(), 100.0, 0.0)
    off = trim(UH60Model.load(pba=False), 100.0, 0.0)
    # the same airframe trim: the mixer input is the same, the pilot's stick differs by the
    # actuator's steady position (law above at the trimmed attitude and airspeed)
    assert on.pitch_deg == pytest.approx(off.pitch_deg, abs=0.02)
    assert on.u_eff[1] == pytest.approx(off.u[1], abs=0.05)
    expect = pba_steady_pct(P, math.radians(on.pitch_deg), 0.0, 100.0 * KT)
    assert on.pba_pct == pytest.approx(expect, abs=0.01)
    assert on.u[1] - off.u[1] == pytest.approx(-on.pba_pct, abs=0.05)
    assert off.pba_pct == 0.0


def test_aar_response_json_and_bad_input(capsys):
    from tools.cli import main

    assert main(["response", "--speed-kt", "80", "--input", "lat", "--step-pct", "2",
                 "--duration-s", "2", "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    for k in ("t_s", "p_deg_s", "q_deg_s", "r_deg_s", "phi_deg", "theta_deg", "psi_deg",
              "u_m_s", "v_m_s", "w_m_s", "lat_pct", "lon_pct", "col_pct", "ped_pct"):  # fmt: skip
        assert len(out[k]) == 201
    # right lateral stick: the stick steps at 1 s and the helicopter rolls right
    assert out["lat_pct"][101] - out["lat_pct"][99] == pytest.approx(2.0)
    assert abs(out["p_deg_s"][100]) < 0.2 and out["p_deg_s"][150] > 1.0
    # a step off the stick's travel, a CG outside the envelope, a speed above 160 kt: exit 2
    assert main(["response", "--speed-kt", "80", "--input", "col", "--step-pct", "90"]) == 2
    assert "step_pct" in capsys.readouterr().err
    assert main(["trim", "--speed-kt", "80", "--cg-fs", "380"]) == 2
    assert "cg_fs" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["response", "--speed-kt", "170", "--input", "lat", "--step-pct", "1"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["response", "--speed-kt", "80", "--input", "yaw", "--step-pct", "1"])
    assert exc.value.code == 2


@pytest.mark.parametrize("pba", [True, False])
def test_plant_core_adds_the_actuator_to_the_commanded_stick(pba):
    # the plant process's setting (PlantConfig.pba): the airframe's longitudinal input is the
    # commanded stick plus the actuator, which starts at the formation trim's steady position
    # and, with the trim's sticks held for 0.5 s, stays within 0.05 % of it
    from link.messages import ActuatorCommand
    from plant_sim.plant import PlantConfig, PlantCore
    from plant_sim.runs import draw_run

    core = PlantCore(PlantConfig(pba=pba))
    core.reset(draw_run(0, 0))
    u = core.u_trim
    p0 = core.pba.value_pct
    assert core.u_eff[1] - u[1] == pytest.approx(p0, abs=1e-12)
    if pba:
        assert -6.0 < p0 < -3.0  # about -4.9 + 0.0525 (Veq - 80) - 0.375 theta near 110 kt
    else:
        assert p0 == 0.0
    for k in range(50):
        cmd = ActuatorCommand(k * 10_000, k, u[0], u[1], u[2], u[3], 100.0)
        core.step(cmd)
        assert core.u_eff[1] - core.u[1] == pytest.approx(
            core.pba.value_pct if pba else 0.0, abs=0.05
        )
    assert abs(core.pba.value_pct - p0) < 0.05
