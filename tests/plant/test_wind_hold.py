"""The held wind (``plant_sim.wind.field.wind_at_held``): the plant evaluates the tanker
wake and the bow wave at the hose and helicopter points every 10 ms and extrapolates them
in between, and reuses the turbulence of a call at the same time as the one before. This
bounds what that changes: the same numbers as ``wind_at`` with no hold, a second-order
extrapolation error, and the docking runs of both laws in steady air (paper) and in light
turbulence (kc130j-110kt) against the same runs evaluated at every stage."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from plant_sim.plant import WS_BW, WS_PTS_HOSE, PlantConfig, PlantCore
from plant_sim.runs import RunDraw, draw_run
from plant_sim.wind import field as F
from plant_sim.wind.field import make_hold, pack_wind, wind_at, wind_at_held


@pytest.fixture(scope="module")
def core() -> PlantCore:
    c = PlantCore(PlantConfig(scenario="kc130j-110kt", max_time_s=20.0))
    c.reset(RunDraw(0, 0, (0.0, 0.0, 0.0), 0.0, 0))
    return c


def _heli(core: PlantCore) -> np.ndarray:
    hs = core.ws[WS_BW].copy()  # the helicopter as the bow wave sees it (after reset)
    assert hs[9] == 1.0 and hs[7] > 0.0
    return hs


def test_no_hold_is_wind_at_bit_for_bit(core: PlantCore) -> None:
    wp, grid, sc = core.wind_packed
    wp0 = wp.copy()
    wp0[F.W_HOLD] = 0.0
    rng = np.random.default_rng(3)
    hold = make_hold(21)
    hs = _heli(core)
    for k in range(20):
        pts = np.ascontiguousarray(core.ws[WS_PTS_HOSE] + rng.normal(scale=0.5, size=(21, 3)))
        t = 0.37 * k if k % 3 else 0.37 * (k - 1)  # repeated times too
        a, b = np.zeros((21, 3)), np.zeros((21, 3))
        wind_at(pts, t, a, hs, wp0, grid, sc)
        wind_at_held(pts, t, b, hs, hold, wp0, grid, sc)
        assert np.array_equal(a, b)


def test_held_slow_part_is_extrapolated_to_second_order(core: PlantCore) -> None:
    """Hose points flying with the tanker and moving at 1 m/s relative to it and to the
    helicopter (the closure), turbulence off: the error against wind_at falls ~4x when the
    hold halves."""
    wp, grid, sc = core.wind_packed
    hs0 = _heli(core)
    v_tanker = wp[F.W_TV : F.W_TV + 3]
    v = np.array([1.0, 0.3, -0.2])  # m/s, points relative to both bodies

    def worst(h: float) -> float:
        wph = wp.copy()
        wph[F.W_TURB_ON] = 0.0
        wph[F.W_HOLD] = h
        hold = make_hold(21)
        err = 0.0
        for k in range(81):  # 0 .. 0.2 s at the RK4 stage times of a 5 ms step
            t = 0.0025 * k
            pts = np.ascontiguousarray(core.ws[10] + (v_tanker + v) * t)
            hs = hs0.copy()
            hs[0:3] += v_tanker * t  # the helicopter in formation
            a, b = np.zeros((21, 3)), np.zeros((21, 3))
            wind_at(pts, t, a, hs, wph, grid, sc)
            wind_at_held(pts, t, b, hs, hold, wph, grid, sc)
            if t >= 0.02:  # after two evaluations: a rate (before it, a hold of the value)
                err = max(err, float(np.abs(a - b).max()))
        return err

    e10, e5 = worst(0.01), worst(0.005)
    # measured 3.7e-5 and 5.3e-6 m/s, against a bow wave of up to ~0.3 m/s at these points
    assert 0.0 < e10 < 1e-4
    assert e10 / e5 > 3.0  # second order: 4 in the limit (measured 7)


@pytest.mark.parametrize("scenario", ["paper", "kc130j-110kt"])
def test_docking_error_barely_moves(scenario: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Runs 0-3 of seed 0, both laws, held (the plant's default) against every stage.
    Measured (``wind_at_held``'s docstring): at most 0.013 mm (paper) and 0.28 mm (light
    turbulence, where small differences grow along the flight); the bound 1 mm is ~3.5x the
    largest, 200x under the 0.2 m success radius and at the campaign's printed resolution."""
    import plant_sim.plant as plant_mod
    from tools.closed_loop import fly_docking

    runs = [(c, i) for i in range(4) for c in ("standard", "probe")]
    held = {k: fly_docking(draw_run(0, k[1]), k[0], scenario=scenario) for k in runs}
    monkeypatch.setattr(plant_mod, "pack_wind", functools.partial(pack_wind, hold_s=0.0))
    exact = {k: fly_docking(draw_run(0, k[1]), k[0], scenario=scenario) for k in runs}
    for k in runs:
        h, e = held[k], exact[k]
        assert h.docked == e.docked and h.success == e.success, k
        assert abs(h.error_m - e.error_m) <= 1e-3, (k, h.error_m, e.error_m)
        assert abs(h.docking_time_s - e.docking_time_s) <= 0.005, k  # one plant step
