"""The dynamic tanker (plant_sim.tanker module doc) and the scenario's telemetry model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from plant_sim import tanker as tk
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from plant_sim.scenario import load_scenario
from plant_sim.wind.field import pack_wind


def _traj(name: str, seed: int = 3, duration: float = 200.0) -> np.ndarray:
    sc = load_scenario(name)
    wpk = pack_wind(sc, np.random.default_rng(seed), duration_s=duration)
    return tk.tanker_trajectory(sc, wpk, duration, 0.0025)


def test_calm_dynamic_tanker_flies_the_nominal_path_exactly() -> None:
    assert not np.any(_traj("calm", duration=5.0))


def test_tanker_follows_the_air_mass_in_its_band_and_holds_its_path_below() -> None:
    """The linear model's response to a long lateral gust step: the tanker drifts with the
    air at first (heading hold), then the track loop brings it back (bounded, small)."""
    sc = load_scenario("light")
    ap = tk.autopilot_params(sc)
    s = np.zeros(tk.N_TK)
    d = np.zeros(tk.N_TK)
    gust = np.array([0.0, 1.0, 0.0])  # 1 m/s to the right, a step
    h = 0.01
    y = []
    for _k in range(int(200.0 / h)):
        tk._tk_deriv(s, gust, ap, d)
        s += h * d
        y.append(s[tk._Y])
    y = np.array(y)
    # after 10 s it has drifted several metres downwind (it follows the air: 1 m/s for ~10 s
    # less the lag of the heading loop); the proportional track loop (0.05 rad/s) stops the
    # drift where its heading correction equals the crab the gust needs, y = v_g / w_track
    assert 3.0 < y[int(10.0 / h)] < 10.0
    assert y[-1] == pytest.approx(1.0 / sc.tanker.track_bw_rad_s, rel=0.02)
    assert abs(s[tk._V]) < 0.01
    assert np.max(np.abs(s[tk._PH])) < np.radians(10.0)


def test_light_tanker_moves_and_the_lever_follows_the_attitude() -> None:
    tr = _traj("light")
    dev = tr[:, tk.TJ_REF : tk.TJ_REF + 3]
    assert np.std(dev[:, 1]) > 0.5 and np.std(dev[:, 2]) > 0.5  # lateral, vertical drift
    # velocity column = the derivative of the position column (central differences)
    h = 0.0025
    p = tr[:, tk.TJ_P : tk.TJ_P + 3]
    v = tr[:, tk.TJ_V : tk.TJ_V + 3]
    dp = (p[2:] - p[:-2]) / (2 * h)
    # the central difference's truncation, h^2/6 times the tow point's jerk (the lever's
    # 12.5 m times the angular jerk), measured 0.009 m/s at most over 200 s; a wrong sign or
    # lever would be of the order of the velocity itself (metres per second)
    assert np.max(np.abs(dp - v[1:-1])) < 0.02


def test_tow_point_lookup_is_exact_at_grid_points_and_interpolates_between() -> None:
    sc = load_scenario("light")
    wpk = pack_wind(sc, np.random.default_rng(1), duration_s=10.0)
    tr = tk.tanker_trajectory(sc, wpk, 10.0, 0.0025)
    tp = tk.tanker_params(sc)
    tp[tk.TP_DYN] = 1.0
    tp[tk.TP_HT] = 0.0025
    w = tk.steady_wind_N(sc)
    p0, _v0, _a0 = tk.tow_point(4.0, tp, w)  # nominal (no table)
    p1, _v1, a1 = tk.tow_point(4.0, tp, w, tr)
    k = 1600
    assert np.allclose(p1 - p0, tr[k, tk.TJ_P : tk.TJ_P + 3], atol=1e-12, rtol=0)
    assert np.allclose(a1, tr[k, tk.TJ_A : tk.TJ_A + 3], atol=1e-12, rtol=0)
    pm, _, _ = tk.tow_point(4.00125, tp, w, tr)
    pm0, _, _ = tk.tow_point(4.00125, tp, w)
    mid = 0.5 * (tr[k, tk.TJ_P : tk.TJ_P + 3] + tr[k + 1, tk.TJ_P : tk.TJ_P + 3])
    assert np.allclose(pm - pm0, mid, atol=1e-9)


def test_calm_equals_paper_bit_for_bit() -> None:
    """'calm' is 'paper' with the tanker in the air: no gusts, so the same run."""
    d = draw_run(0, 1)
    out = []
    for name in ("paper", "calm"):
        core = PlantCore(PlantConfig(scenario=name))
        core.reset(d)
        from link.messages import ActuatorCommand

        u = core.u_trim
        cmd = ActuatorCommand(0, 0, float(u[0]), float(u[1]), float(u[2]), float(u[3]), 100.0)
        for _ in range(50):
            own, _dr, _ev = core.step(dataclasses.replace(cmd, step=core.k))
        out.append((own.p_N_m, core.info.p_drogue_N.copy()))
    assert out[0][0] == out[1][0]
    assert np.array_equal(out[0][1], out[1][1])


def test_telemetry_latency_and_noise_follow_the_scenario() -> None:
    d = draw_run(0, 0)
    core = PlantCore(PlantConfig(scenario="light"))
    _own, first = core.reset(d)
    from link.messages import ActuatorCommand

    u = core.u_trim
    cmd = ActuatorCommand(0, 0, float(u[0]), float(u[1]), float(u[2]), float(u[3]), 100.0)
    samples = []
    truth = {}
    for _ in range(40):
        _own, dr, _ev = core.step(dataclasses.replace(cmd, step=core.k))
        truth[core.t_us] = core.info.p_drogue_N.copy()
        if dr is not None:
            samples.append(dr)
    lat_us = 40_000  # light.toml: latency_s = 0.04
    late = [s for s in samples if s.time_us >= 10_000]
    assert late and all(core.t_us - s.time_us >= 0 for s in late)
    # each sample is the truth of its own (earlier) time, plus a few cm of noise
    errs = [np.array(s.p_N_m) - truth[s.time_us] for s in late if s.time_us in truth]
    assert errs
    e = np.concatenate(errs)
    assert 0.005 < float(np.std(e)) < 0.08  # light.toml: pos_noise_m = 0.03
    sent_at = {s.time_us + lat_us for s in late}
    assert all(t in truth for t in sent_at if t <= core.t_us)


@pytest.mark.parametrize("name", ["calm", "light", "moderate", "gust-onset"])
def test_ladder_scenarios_load(name: str) -> None:
    sc = load_scenario(name)
    assert sc.tanker.dynamic
    if name in ("light", "moderate"):
        assert sc.wind.turbulence.enabled and sc.wind.turbulence.sigma_m_s > 2.0
        assert sc.telemetry.pos_noise_m > 0 and sc.telemetry.latency_s > 0
