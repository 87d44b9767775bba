"""The predictive law's vertical loop sees the tip's rotational vertical rate (omega x the
9.4 m probe lever) low-passed at ``tip_vz_wn_rad_s`` (fcs.toml [predictive]): a pitch-rate
jitter at 3 Hz, what the attitude loops do in turbulence and the collective cannot follow,
moves the vertical command much less than unfiltered, while a slow pitch motion (which
moves the tip as surely as the aircraft) passes.

Driven open loop as ``tests/fcs/test_contact_keeps_steering.py``: the aircraft at its start
state 5 m behind the drogue (calm air), with a sinusoidal pitch rate added to its body rates
and nothing else changed, so only the rate term of the vertical loop sees it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from link.messages import DrogueState, RefuelPhase
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from tools.closed_loop import make_fcs

DT = 0.01
Q_AMP = math.radians(2.0)  # rad/s of pitch rate: 0.33 m/s at the tip


def _zdd_amplitude(freq_hz: float, cycles: int = 6, **params: float) -> tuple[float, object]:
    """Amplitude of the vertical command at ``freq_hz`` (its Fourier coefficient over
    ``cycles`` whole periods, after 1 s), with the pitch-rate jitter minus without it."""
    out = []
    fcs_last = None
    n_win = round(cycles / freq_hz / DT)
    for amp in (Q_AMP, 0.0):
        plant = PlantCore(PlantConfig(scenario="calm"))
        own0, d0 = plant.reset(draw_run(0, 0))
        assert d0 is not None
        fcs = make_fcs("predictive", PL_RAMP_S=60.0, **params)  # barely closing
        zdd = []
        for k in range(int(1.0 / DT) + n_win):
            t = k * DT
            tu = own0.time_us + round(t * 1e6)
            p = tuple(own0.p_N_m[i] + own0.v_N_m_s[i] * t for i in range(3))
            w = own0.omega_B_rad_s
            q = w[1] + amp * math.sin(2.0 * math.pi * freq_hz * t)
            own = replace(
                own0, time_us=tu, step=own0.step + k, p_N_m=p, omega_B_rad_s=(w[0], q, w[2])
            )
            dp = tuple(d0.p_N_m[i] + d0.v_N_m_s[i] * t for i in range(3))
            _cmd, tel = fcs.step(own, DrogueState(tu, dp, d0.v_N_m_s, d0.a_N_m_s2), DT)
            assert tel.phase in (RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH)
            zdd.append(tel.zddot_c_m_s2)
        out.append(np.array(zdd[int(1.0 / DT) :]))
        fcs_last = fcs
    d = out[0] - out[1]
    t = np.arange(len(d)) * DT
    c = np.exp(-2j * math.pi * freq_hz * t)
    return float(2.0 * abs(np.mean(d * c))), fcs_last


def test_fast_pitch_jitter_moves_the_vertical_command_less() -> None:
    filtered, fcs = _zdd_amplitude(3.0)
    assert fcs.state.tip_vz_f_m_s is not None
    raw, fcs_off = _zdd_amplitude(3.0, PR_TIPVZ_WN=0.0)
    assert fcs_off.state.tip_vz_f_m_s is None
    # a first-order low-pass at 8 rad/s passes |1 / (1 + j 18.8 / 8)| = 0.39 of it at 3 Hz;
    # the law's other terms (the pitch feed-forward sees commands, not rates) do not add
    # (measured: 1.17 against 2.69 m/s^2)
    assert raw > 1.0  # K_D 8.8 x 0.33 m/s ~ 2.9 m/s^2 unfiltered: the rate term is in play
    assert filtered < 0.5 * raw, f"3 Hz: {filtered:.2f} vs {raw:.2f} m/s^2"


def test_slow_pitch_motion_still_reaches_the_vertical_loop() -> None:
    filtered, _ = _zdd_amplitude(0.25, cycles=2)
    raw, _ = _zdd_amplitude(0.25, cycles=2, PR_TIPVZ_WN=0.0)
    # at 0.25 Hz (1.57 rad/s) the filter passes 0.98 in magnitude (measured: 2.54 against
    # 2.58 m/s^2)
    assert raw > 0.05
    assert abs(filtered - raw) < 0.1 * raw, f"0.2 Hz: {filtered:.3f} vs {raw:.3f} m/s^2"
