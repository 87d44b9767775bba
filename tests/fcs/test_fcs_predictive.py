"""The predictive law's pieces (fcs.predictive) and its terminal guidance in the FCS modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcs.params import load_params
from fcs.predictive import (
    brake_distance_m,
    brake_time_s,
    kf_at,
    kf_gain,
    kf_update,
    predicted_miss,
)
from link.params import ParamError


def test_kf_tracks_a_hose_mode_through_noise_better_than_the_raw_samples() -> None:
    rng = np.random.default_rng(5)
    K = kf_gain(0.3, 0.03, 0.05, 0.2)
    w, A = 1.07, 0.8  # the hose's lowest lateral mode (aar drogue), 0.8 m amplitude
    kf = None
    raw_err, kf_err = [], []
    for k in range(2000):
        t = k * 0.02
        p = A * math.sin(w * t)
        v = A * w * math.cos(w * t)
        a = -A * w * w * math.sin(w * t)
        z = (p + 0.03 * rng.standard_normal(), 0.0, 0.0)
        kf = kf_update(kf, k * 20_000, z, (v + 0.05 * rng.standard_normal(), 0.0, 0.0),
                       (a + 0.2 * rng.standard_normal(), 0.0, 0.0), K)  # fmt: skip
        if k > 200:
            pe, _ve, _ae = kf_at(kf, k * 20_000 + 40_000)  # 40 ms ahead (the latency)
            tt = t + 0.04
            kf_err.append(pe[0] - A * math.sin(w * tt))
            raw_err.append(z[0] - A * math.sin(w * tt))
    assert np.std(kf_err) < 0.6 * np.std(raw_err)
    assert np.std(kf_err) < 0.03


def test_kf_ignores_samples_not_newer_than_its_estimate() -> None:
    K = kf_gain(0.3, 0.03, 0.05, 0.2)
    kf = kf_update(None, 100, (1.0, 2.0, 3.0), (0.0,) * 3, (0.0,) * 3, K)
    assert kf_update(kf, 100, (9.0, 9.0, 9.0), (0.0,) * 3, (0.0,) * 3, K) == kf
    assert kf_update(kf, 50, (9.0, 9.0, 9.0), (0.0,) * 3, (0.0,) * 3, K) == kf


def test_predicted_miss_and_braking() -> None:
    ly, lz, t_go = predicted_miss((-1.0, 0.1, -0.05), (1.0, 0.2, 0.0), (0.0, -0.4, 0.0))
    assert t_go == pytest.approx(1.0)
    assert ly == pytest.approx(0.1 + 0.2 + 0.2)
    assert lz == pytest.approx(-0.05)
    # min-jerk stop: peak deceleration 1.875 v / T, distance v T / 2
    v, a = 1.5, 2.0
    T = brake_time_s(v, a)
    assert 1.875 * v / T == pytest.approx(a)
    assert brake_distance_m(v, a) == pytest.approx(0.5 * v * T)


def test_controller_and_attempts_are_parameters() -> None:
    p = load_params()
    p2 = p.set("OL_CTRL", 2.0)
    assert p2.outer.controller == "predictive"
    assert p.set("MD_MAX_ATT", 3.0).modes.max_attempts == 3
    with pytest.raises(ParamError):
        p.set("MD_MAX_ATT", 0.0)
    with pytest.raises(ParamError):
        p.set("MD_MAX_ATT", 2.5)
    with pytest.raises(ParamError):
        p.set("OL_CTRL", 3.0)


@pytest.mark.slow
def test_predictive_docks_in_calm_air() -> None:
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking

    r = fly_docking(draw_run(0, 0), "predictive", scenario="calm", record=False)
    assert r.docked and r.success and r.attempts == 1
