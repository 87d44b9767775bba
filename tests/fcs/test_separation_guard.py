"""The separation guard: a probe that is more than ``SEPARATION_LOST_M`` across the track from
the drogue while tracking has lost it; the FCS breaks away, ends the episode and does not try
again. Driven open loop: the aircraft flies on at its start state (a receiver that cannot
follow) while the drogue telemetry moves away vertically at 2 m/s from t = 1 s, consistently
in position and velocity, so that the drogue gate and the predictive law's filter pass it."""

from __future__ import annotations

from dataclasses import replace

import pytest

from fcs.core import SEPARATION_LOST_M
from link.messages import DrogueState, RefuelPhase
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from tools.closed_loop import make_fcs

DT = 0.01
VZ = 2.0  # m/s, the drogue's vertical speed away from the aircraft from T0
T0 = 1.0


def _fly(controller: str, stop_at_m: float, t_end: float = 8.0):
    plant = PlantCore(PlantConfig(scenario="calm"))
    own0, d0 = plant.reset(draw_run(0, 0))
    assert d0 is not None
    fcs = make_fcs(controller, MD_MAX_ATT=3)
    phases, t_over = [], None
    for k in range(int(t_end / DT)):
        t = k * DT
        tu = own0.time_us + round(t * 1e6)
        p = tuple(own0.p_N_m[i] + own0.v_N_m_s[i] * t for i in range(3))
        own = replace(own0, time_us=tu, step=own0.step + k, p_N_m=p)
        dz = min(max(t - T0, 0.0) * VZ, stop_at_m)
        vz = VZ if 0.0 < dz < stop_at_m else 0.0
        dp = tuple(d0.p_N_m[i] + d0.v_N_m_s[i] * t for i in range(3))
        dv = d0.v_N_m_s
        drogue = DrogueState(
            tu, (dp[0], dp[1], dp[2] + dz), (dv[0], dv[1], dv[2] + vz), d0.a_N_m_s2
        )
        _cmd, tel = fcs.step(own, drogue, DT)
        phases.append((t, tel.phase))
        if t_over is None and fcs.episode_over:
            t_over = t
    return phases, t_over, fcs


@pytest.mark.parametrize("controller", ["standard", "probe", "predictive"])
def test_a_lost_drogue_ends_the_episode(controller: str) -> None:
    phases, t_over, fcs = _fly(controller, stop_at_m=20.0)
    assert fcs.state.separation_lost
    # the measured offset passes the guard 2.5 s after the drift starts (plus the small
    # start offset of the draw and, for the predictive law, its filter's lag: 0.3 s)
    assert t_over is not None
    assert T0 + SEPARATION_LOST_M / VZ - 0.3 <= t_over <= T0 + SEPARATION_LOST_M / VZ + 0.3
    after = [ph for t, ph in phases if t >= t_over]
    assert after[0] == RefuelPhase.BREAKAWAY
    assert RefuelPhase.APPROACH not in after  # no re-attempt, however long it holds


@pytest.mark.parametrize("controller", ["probe", "predictive"])
def test_an_offset_inside_the_guard_does_not_trip_it(controller: str) -> None:
    _phases, t_over, fcs = _fly(controller, stop_at_m=SEPARATION_LOST_M - 1.0)
    assert not fcs.state.separation_lost
    assert t_over is None
