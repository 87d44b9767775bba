"""Level-flight trim of the UH-60 plant against GenHel's trim in NASA TM-85890 Table 4
(K. B. Hilbert, *A Mathematical Model of the UH-60 Helicopter*, 1984), as transcribed in
docs/uh60.md §4.1, and the trends of docs/uh60.md §4.4.

TM-85890's conditions are those of its Table 1 (16,400 lb, sea level), so the comparison
trims at 16,400 lb; its sticks are in inches with 10 in of travel for the collective, so
collective % = 10 x inches from the bottom. Tolerances: pitch within 1 deg,
collective within 5 % of travel (a model of this class, a JSBSim rotor with uniform inflow,
met TM-85890 within 1.5 deg and 0.3 in, docs/uh60.md §4.1).

Known gaps, kept visible (xfail, not tuned), measured with the GenHel rotor terms of
docs/validation.md (tip loss B = 0.97, root cut-out 0.189 R, elastic twist; docs/validation.md) and
the pitch-bias actuator, at TM-85890's CG: collective 52.4 / 48.7 / 41.2 / 38.3 / 44.4 / 69.6 % at
1 / 20 / 40 / 60 / 100 / 140 kt against 57.2 / 53.6 / 45.8 / 41.9 / 44.2 / 57.2 (before issue
10: 43.7 / ... / 35.4 / 55.8); pitch 1.87 deg at 100 kt (2.47) and -1.99 at 140 kt (-0.30).
The 140 kt collective is where the two GenHel sources part: TM-85890's sea-level 57.2 % and
the GenHel curve of NASA TM-88360 Fig. B1 (5,250 ft) 71.8 %, which the USAAEFA flight test
confirms (72.2 %) and the plant matches (69.5 %); the plant's collective at 140 kt hardly
moves with density (69.6 % at sea level), GenHel's in those two sources moves by 14.6 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant_sim.atmosphere import isa
from plant_sim.integrator import uh60_rk4_steps
from plant_sim.uh60 import states as S
from plant_sim.uh60.airframe_data import p_index
from plant_sim.uh60.empennage import stabilator_deg
from plant_sim.uh60.model import N_DIAG, UH60Model
from plant_sim.uh60.trim import NAZ, TrimError, trim, uh60_deriv_avg

# TM-85890 Table 4 (docs/uh60.md §4.1): kt -> (pitch deg, collective in)
TM85890 = {100.0: (2.47, 4.425), 140.0: (-0.30, 5.718)}
SPEEDS = (0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0)


@pytest.fixture(scope="module")
def tm_model():
    # TM-85890 Table 1: 16,400 lb, CG FS 360.4 / WL 247.2 (the validation work made the CG settable)
    return UH60Model.load(weight_lb=16400.0, fs_cg_in=360.4, wl_cg_in=247.2)


@pytest.fixture(scope="module")
def model():
    return UH60Model.load()


@pytest.fixture(scope="module")
def sweep(model):
    return {v: trim(model, v) for v in SPEEDS}


@pytest.mark.parametrize(
    "speed",
    [
        100.0,
        pytest.param(
            140.0,
            marks=pytest.mark.xfail(
                strict=True,
                reason="pitch -1.99 deg against -0.30 at 140 kt (docs/validation.md)",
            ),
        ),
    ],
)
def test_pitch_against_tm85890(tm_model, speed):
    tr = trim(tm_model, speed)
    assert abs(tr.pitch_deg - TM85890[speed][0]) < 1.0


@pytest.mark.parametrize(
    "speed",
    [
        100.0,
        pytest.param(
            140.0,
            marks=pytest.mark.xfail(
                strict=True,
                reason="collective 69.6 % against 57.2 % at 140 kt (docstring, docs/validation.md)",
            ),
        ),
    ],
)
def test_collective_against_tm85890(tm_model, speed):
    tr = trim(tm_model, speed)
    assert abs(tr.controls_pct["col"] - 10.0 * TM85890[speed][1]) < 5.0


def test_80_kt_against_jgenhel(sweep):
    # J-GenHel's own trim at 80 kt, 16,000 lb, sea level (docs/uh60.md §3.2, §3.6): lambda0 =
    # 0.01475, lambda1c = 0.0206, v = 8.9 ft/s, heading -3.8 deg. Quoted to 2-3 digits; 3 % on
    # the inflow, 2 ft/s and 1 deg on the free sideslip (ours carries the full-revolution
    # average of betad's contribution, see plant_sim.uh60.trim)
    tr = sweep[80.0]
    assert tr.inflow["lambda0"] == pytest.approx(0.01475, rel=0.03)
    assert tr.inflow["lambda1c"] == pytest.approx(0.0206, rel=0.03)
    assert abs(tr.x[S.IV] / 0.3048 - 8.9) < 2.0
    assert abs(tr.heading_deg + 3.8) < 1.0


def test_power_minimum_near_60_to_80_kt(sweep):
    power = {v: tr.power_kw for v, tr in sweep.items()}
    v_min = min(power, key=power.get)
    assert 60.0 <= v_min <= 80.0
    # the bucket: hover and 140 kt both need clearly more (at least 30 %)
    assert power[0.0] > 1.3 * power[v_min] and power[140.0] > 1.3 * power[v_min]


def test_pedal_moves_right_with_speed(sweep):
    ped = [sweep[v].controls_pct["ped"] for v in SPEEDS]
    # right pedal = higher %; TM-85890 goes from -1.28 in (1 kt) to -0.01 in (140 kt)
    assert ped[-1] - ped[0] > 10.0
    # monotone to 0.5 % of travel
    assert all(b > a - 0.5 for a, b in zip(ped, ped[1:], strict=False))


def test_stabilator_schedule(model, sweep):
    P = model.packed[0][0]
    for v, tr in sweep.items():
        # sea level: Veq = V; the lateral specific force of the banked low-speed trims enters
        expected = stabilator_deg(tr.controls_pct["col"], v, tr.diag["ay_g"], 0.0, P)
        assert tr.stabilator_deg == pytest.approx(expected, abs=1e-6)
    assert sweep[0.0].stabilator_deg == pytest.approx(39.0)  # docs/uh60.md §4.4: 39 deg in hover
    tr110 = trim(model, 110.0)
    assert -1.0 <= tr110.stabilator_deg <= 2.5  # docs/uh60.md §4.4: about 0-2 deg at 110 kt


def test_hover_attitude(sweep):
    # docs/uh60.md §4.4 / TM-85890 at 1 kt: theta 5.05 deg, phi -2.34 deg (left wing down);
    # 1 deg covers the 16,000 vs 16,400 lb and CG differences
    tr = sweep[0.0]
    assert abs(tr.pitch_deg - 5.05) < 1.0
    assert abs(tr.roll_deg + 2.34) < 1.0


def test_trim_holds_over_one_revolution(model, sweep):
    tr = sweep[100.0]
    rho, _, _, a, _ = isa(0.0)
    wind = np.zeros((3, 3))
    # derivative averaged 4x more finely over the revolution (160 azimuths): what the
    # trim's 40-azimuth average leaves out (aliasing of the high harmonics of the table
    # lookups) stays below 2e-3 m/s^2 and 2e-3 rad/s^2 (about 13 N m of roll moment)
    xd = np.zeros(S.N_X)
    dg = np.zeros(N_DIAG)
    # the sticks the airframe sees: the pilot's plus the pitch-bias actuator (docs/validation.md)
    uh60_deriv_avg(tr.x, tr.u_eff, wind, np.zeros(S.N_X), rho, a, 4 * NAZ, xd, dg, *model.packed)
    assert np.max(np.abs(xd[0:3])) < 2e-3
    assert np.max(np.abs(xd[3:6])) < 2e-3
    # fly one revolution open loop: the trim (made of azimuth-averaged MBC states) starts a
    # small 4/rev flap transient; the airframe must stay put to well within what a
    # controller notices (0.05 m/s, 0.3 deg, 0.05 rad/s)
    n = int(round(2.0 * math.pi / tr.rotor_speed_rad_s / 0.005))
    x1 = uh60_rk4_steps(tr.x, tr.u_eff, wind, 0.005, n, rho, a, *model.packed)
    assert np.max(np.abs(x1[0:3] - tr.x[0:3])) < 0.05
    assert np.max(np.abs(x1[3:6] - tr.x[3:6])) < 0.05
    assert np.max(np.abs(np.degrees(x1[6:9] - tr.x[6:9]))) < 0.3
    assert abs(x1[S.IOMEGA] - tr.x[S.IOMEGA]) < 0.01


def test_collective_step_droops_rotor_speed_and_governor_recovers(model, sweep):
    tr = sweep[100.0]
    rho, _, _, a, _ = isa(0.0)
    wind = np.zeros((3, 3))
    u = tr.u_eff.copy()  # the pitch-bias actuator held at its trim position
    u[S.UCOL] += 10.0  # one inch of collective
    x = tr.x.copy()
    om = []
    for _ in range(100):  # 5 s in 50 ms chunks
        x = uh60_rk4_steps(x, u, wind, 0.005, 10, rho, a, *model.packed)
        om.append(x[S.IOMEGA])
    om = np.array(om)
    om0 = tr.rotor_speed_rad_s
    droop = (om0 - om.min()) / om0
    # the torque demand rises faster than the engine lag (1.25 s) follows: a droop of some
    # tenths of a percent with the stiff TM-85890 governor gains (0.75 % seen), then back to
    # within 0.2 % at 5 s (isochronous PID)
    assert 0.003 < droop < 0.05
    assert abs(om[-1] - om0) < 0.002 * om0
    assert np.argmin(om) < 40  # the minimum comes within the first 2 s


def test_non_convergence_reports_the_residual(model):
    with pytest.raises(TrimError, match="residual"):
        trim(model, 100.0, itmax=2)


def test_engine_torque_matches_power(model, sweep):
    tr = sweep[80.0]
    P = model.packed[0][0]
    # in trim the engine torque balances the main-rotor plus geared tail-rotor torque
    q_load = tr.diag["q_mr_Nm"] + P[p_index("TR_GEAR")] * tr.diag["q_tr_Nm"]
    assert tr.x[S.IQENG] == pytest.approx(q_load, rel=1e-3)


def test_aar_trim_json_keys(capsys):
    import json

    from tools.cli import main

    assert main(["trim", "--speed-kt", "100", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == [
        "speed_kt", "alt_m", "pitch_deg", "roll_deg", "sideslip_deg", "controls_pct",
        "blade_deg", "flap_deg", "inflow", "power_kw", "rotor_speed_rad_s", "residual",
        "pba_pct", "weight_lb", "cg_fs_in",  # the actuator's share, the condition
    ]  # fmt: skip
    assert list(out["controls_pct"]) == ["lat", "lon", "col", "ped"]
    assert list(out["blade_deg"]) == ["theta0", "theta1c", "theta1s", "tail"]
    assert list(out["flap_deg"]) == ["beta0", "beta1c", "beta1s", "betad"]
    assert list(out["inflow"]) == ["lambda0", "lambda1s", "lambda1c", "tail"]
    assert out["residual"] < 5e-4


def test_aar_trim_bad_input_and_non_convergence(capsys, monkeypatch):
    from plant_sim.uh60 import trim as trim_mod
    from tools.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["trim", "--speed-kt", "161"])  # the range is 0-160 kt (docs/validation.md)
    assert exc.value.code == 2
    assert "speed_kt" in capsys.readouterr().err

    def no_trim(*args, **kwargs):
        raise TrimError("trim at 100 kt did not converge: scaled residual 0.3 after 80", 0.3, 80)

    monkeypatch.setattr(trim_mod, "trim", no_trim)
    assert main(["trim", "--speed-kt", "100"]) == 1
    msg = capsys.readouterr().out.strip()
    assert "residual 0.3" in msg and "\n" not in msg
