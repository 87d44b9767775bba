"""PlantCore.reset's set-up cache (plant_sim.plant._SETUP_CACHE): a run set up from the
cache (the same plant parameters, scenario and draw as a run before it in the process) flies
the same numbers, to the bit, as the run that computed the set-up, and the cache hands out
copies, so a run cannot change what the next one starts from."""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim import plant as P
from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking


def _same(a: object, b: object) -> None:
    ra, rb = a.__dict__.copy(), b.__dict__.copy()  # type: ignore[attr-defined]
    ra.pop("wall_s"), rb.pop("wall_s")
    ha, hb = ra.pop("history"), rb.pop("history")
    assert ra == rb
    assert ha.keys() == hb.keys()
    for k in ha:
        assert ha[k].tobytes() == hb[k].tobytes(), k


@pytest.mark.parametrize("scenario", ["light", "paper"])
def test_a_run_from_the_cache_is_the_run_that_filled_it(
    scenario: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    P._SETUP_CACHE.clear()
    draw = draw_run(7, 3)
    first = fly_docking(draw, "standard", scenario=scenario, max_time_s=1.5)
    assert len(P._SETUP_CACHE) == 1

    def no_trim(*_a: object) -> None:
        raise AssertionError("the set-up was computed again")

    monkeypatch.setattr(P.PlantCore, "_trim_in_formation", no_trim)
    again = fly_docking(draw, "standard", scenario=scenario, max_time_s=1.5)
    _same(first, again)
    monkeypatch.undo()
    P._SETUP_CACHE.clear()
    fresh = fly_docking(draw, "standard", scenario=scenario, max_time_s=1.5)
    _same(first, fresh)


def test_the_cache_keeps_the_last_draws_and_copies() -> None:
    P._SETUP_CACHE.clear()
    core = P.PlantCore(P.PlantConfig(scenario="paper"))
    for i in range(P.SETUP_CACHE_SIZE + 1):
        core.reset(draw_run(7, i))
    assert len(P._SETUP_CACHE) == P.SETUP_CACHE_SIZE
    core.reset(draw_run(7, 1))
    core.xh[:] = np.nan  # a run writing into its state leaves the cached set-up alone
    core.wind_packed[0][:] = np.nan
    other = P.PlantCore(P.PlantConfig(scenario="paper"))
    other.reset(draw_run(7, 1))
    assert np.all(np.isfinite(other.xh)) and np.all(np.isfinite(other.wind_packed[0]))
    P._SETUP_CACHE.clear()
