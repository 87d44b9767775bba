"""FcsCore (fcs/core.py): the whole FCS step on the model plant of ``fcs_testplant`` with a
moving drogue: both controllers dock; refuelling modes and commands; determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fcs_testplant import U0, LinearPlant, constant_schedule, helicopter_like_model

from fcs.core import FcsCore
from fcs.params import FcsParams
from fcs.probe import probe_position
from link.messages import DrogueState, OwnShipState, RefuelPhase

DT = 0.01  # FCS at 100 Hz (docs/design.md); drogue telemetry every 2nd step (50 Hz)


def _params(**groups: dict) -> FcsParams:
    p = FcsParams()
    for g, kw in groups.items():
        p = dataclasses.replace(p, **{g: dataclasses.replace(getattr(p, g), **kw)})
    return p


def fly(params: FcsParams, seconds: float, drogue_until_s: float = 1e9, commands=None):
    A, B, x, u = helicopter_like_model()
    core = FcsCore(params, constant_schedule())
    plant = LinearPlant(A, B, x, u, np.zeros(3))
    xbar = np.array(params.probe.xbar_B_m)
    pD0 = probe_position(plant.p_N, plant.x[9:12], xbar) + np.array([5.0, 0.12, -0.08])
    uu = u.copy()
    tels = []
    for k in range(int(seconds / DT)):
        t = k * DT
        amp, w = np.array([0.0, 0.15, 0.1]), np.array([1.0, 1.05, 1.46])
        pD = pD0 + np.array([U0 * t, 0, 0]) + amp * np.sin(w * t)
        vD = np.array([U0, 0, 0]) + amp * w * np.cos(w * t)
        aD = -amp * w * w * np.sin(w * t)
        own = OwnShipState(
            round(t * 1e6), k, tuple(plant.p_N), tuple(plant.v_N), tuple(plant.a_N(uu)),
            tuple(plant.x[9:12]), tuple(plant.x[6:9]), tuple(plant.x[3:6]), 27.0,
        )  # fmt: skip
        dro = DrogueState(own.time_us, tuple(pD), tuple(vD), tuple(aD))
        if commands and k in commands:
            getattr(core, commands[k])()
        cmd, tel = core.step(own, dro if (k % 2 == 0 and t < drogue_until_s) else None, DT)
        assert cmd.step == k and cmd.time_us == own.time_us
        uu = np.array([cmd.lat_pct, cmd.lon_pct, cmd.col_pct, cmd.ped_pct])
        tels.append(tel)
        plant.step(uu, DT)
    return core, tels


@pytest.mark.parametrize("controller", ["standard", "probe"])
def test_autonomous_docking(controller: str) -> None:
    core, tels = fly(_params(outer={"controller": controller}), 9.0)
    phases = [t.phase for t in tels]
    assert phases[0] == RefuelPhase.APPROACH  # armed and approaching from t = 0
    assert RefuelPhase.CONTACT in phases
    contact = next(t for t in tels if t.phase == RefuelPhase.CONTACT)
    # on this well-behaved plant with a 0.18 m start offset and a 0.1-0.15 m drogue motion,
    # both laws bring the probe inside the basket; 0.3 m is the capture radius (docs/uh60.md §6.4)
    assert contact.contact_error_m is not None and contact.contact_error_m < 0.3
    # contact happens near the planned instant at about the planned closure rate
    assert 0.5 <= contact.closure_rate_m_s <= 2.6
    assert all(np.isfinite(t.e_N_m).all() for t in tels)
    # the latched error is interpolated to the drogue plane: it equals the radial offset
    # there, which differs from this step's radial offset by at most the y/z motion in one
    # 10 ms step (|v_rel| < 0.5 m/s -> 5 mm)
    radial = float(np.hypot(contact.p_PD_N_m[1], contact.p_PD_N_m[2]))
    assert abs(contact.contact_error_m - radial) < 5e-3


def test_probe_law_beats_standard_on_vertical_error() -> None:
    """The probe-aware law accounts for the tip moving with pitch: its vertical tracking of the
    desired closure is tighter than the standard law's (the paper's point)."""
    errs = {}
    for ctrl in ("standard", "probe"):
        _, tels = fly(_params(outer={"controller": ctrl}), 6.0)
        errs[ctrl] = max(abs(t.e_N_m[2]) for t in tels[100:])
    assert errs["probe"] < errs["standard"]


def test_manual_commands_and_breakaway() -> None:
    p = _params(modes={"auto_arm": False, "auto_approach": False})
    core, tels = fly(p, 4.0, commands={10: "arm", 50: "approach", 150: "breakaway"})
    assert tels[5].phase == RefuelPhase.STANDBY
    assert tels[20].phase == RefuelPhase.STATION_KEEP
    assert tels[60].phase == RefuelPhase.APPROACH
    assert tels[160].phase == RefuelPhase.BREAKAWAY
    # the back-off (from about 4.8 m behind to 5 m: the 1 s minimum) ends in STATION_KEEP
    assert tels[-1].phase == RefuelPhase.STATION_KEEP
    assert core.approach()
    fresh = FcsCore(p, constant_schedule())
    assert not fresh.breakaway() and not fresh.approach()  # nothing to break from in STANDBY


def test_lost_drogue_forces_breakaway_then_hold() -> None:
    core, tels = fly(FcsParams(), 3.0, drogue_until_s=1.0)
    # timeout 0.5 s after the last sample at t = 0.98 s
    assert tels[140].phase == RefuelPhase.APPROACH
    assert tels[160].phase == RefuelPhase.BREAKAWAY
    assert tels[-1].drogue_age_s is not None and tels[-1].drogue_age_s > 1.0


def test_deterministic() -> None:
    _, a = fly(FcsParams(), 1.0)
    _, b = fly(FcsParams(), 1.0)
    assert a == b


def test_set_param_through_the_core() -> None:
    core = FcsCore(FcsParams(), constant_schedule())
    assert core.set_param("OL_KP_X", 0.5) == 0.5
    assert core.params.outer.kp[0] == 0.5


def test_no_drogue_standby_holds_trim() -> None:
    core, tels = fly(FcsParams(), 2.0, drogue_until_s=-1.0)
    assert all(t.phase == RefuelPhase.STANDBY for t in tels)
    # the hold keeps the trimmed model plant trimmed: attitude commands stay at the captured
    # trim attitude (no drift beyond rounding over 2 s)
    assert max(abs(t.theta_c_rad - tels[0].theta_c_rad) for t in tels) < 1e-6
