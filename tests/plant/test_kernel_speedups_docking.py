"""The change of docking error the kernel speed-ups make (``test_kernel_speedups.py`` holds
the kernels to ~1e-12): docking runs of the three laws flown with the plant as it is and with
the plant rebuilt on the reference kernels (``kernel_reference``: the main rotor and the hose
dynamics as first written, swapped into fresh, uncached compilations of the UH-60 derivative,
the trim's averaged derivative and the joint RK4), in steady air (paper) and in light
turbulence (kc130j-110kt). Measured here: at most 6e-14 m (paper) and 2.7e-13 m
(kc130j-110kt); over the campaigns' runs 0-9 (docs/performance.md, "Plant step") 8e-14 m and
2.0e-12 m, the same runs docked at the same times. Compiles the reference plant (~1.5 min):
slow."""

from __future__ import annotations

from typing import Any

import pytest
from kernel_reference import hose_deriv_after_nodes_ref, hose_deriv_ref, main_rotor_loads_ref
from numba import njit

from plant_sim.runs import draw_run

LAWS = ("standard", "probe", "predictive")
RUNS = range(4)
SEED = 7


def _fresh(dispatcher: Any) -> Any:
    """A new, uncached compilation of a numba function (its globals read when it compiles)."""
    opts = {k: v for k, v in dispatcher.targetoptions.items() if k not in ("cache", "nopython")}
    return njit(**opts)(dispatcher.py_func)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["paper", "kc130j-110kt"])
def test_docking_error_against_the_reference_kernels(
    scenario: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import plant_sim.plant as P
    import plant_sim.uh60.model as M
    import plant_sim.uh60.trim as TR
    from plant_sim import hose as H
    from tools.closed_loop import fly_docking

    keys = [(law, i) for i in RUNS for law in LAWS]
    P.clear_setup_cache()
    now = {k: fly_docking(draw_run(SEED, k[1]), k[0], scenario=scenario) for k in keys}

    monkeypatch.setattr(M, "main_rotor_loads", main_rotor_loads_ref)
    monkeypatch.setattr(H, "hose_deriv", hose_deriv_ref)
    monkeypatch.setattr(H, "hose_deriv_after_nodes", hose_deriv_after_nodes_ref)
    uh60_ref = _fresh(M.uh60_deriv)
    for mod in (M, P, TR):
        monkeypatch.setattr(mod, "uh60_deriv", uh60_ref)
    monkeypatch.setattr(TR, "uh60_deriv_avg", _fresh(TR.uh60_deriv_avg))
    monkeypatch.setattr(TR, "_avg_batch", _fresh(TR._avg_batch))
    monkeypatch.setattr(P, "full_deriv", _fresh(P.full_deriv))
    monkeypatch.setattr(P, "_stage", _fresh(P._stage))
    monkeypatch.setattr(P, "full_rk4_steps", _fresh(P.full_rk4_steps))
    P.clear_setup_cache()  # the trim and the hose equilibrium again, on the reference
    try:
        ref = {k: fly_docking(draw_run(SEED, k[1]), k[0], scenario=scenario) for k in keys}
    finally:
        P.clear_setup_cache()
    worst = 0.0
    for k in keys:
        a, b = now[k], ref[k]
        assert a.docked == b.docked and a.success == b.success, k
        assert abs(a.docking_time_s - b.docking_time_s) <= 0.005, k  # one plant step
        worst = max(worst, abs(a.error_m - b.error_m))
    print(f"{scenario}: largest change of docking error {worst:.3g} m")
    # bound 1 um: ~1e5 x the measured, 2e5 x under the 0.2 m success radius; not 0: the
    # reference build really is another one
    assert 0.0 < worst <= 1e-6, worst
