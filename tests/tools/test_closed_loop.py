"""A short closed-loop docking on the full plant (run 0 of seed 0, the paper's scenario
of DESIGN.md), once with each outer-loop law: the FCS cores flown in-process against
``plant_sim.plant.PlantCore`` by ``tools.closed_loop.fly_docking``.

Checks: the probe reaches the drogue plane; the closure rate at contact lies in the
0.5-2.6 m/s window of drogue.md section 8; the docking errors are those of the paper's
effect (the probe-aware law docks inside the 0.2 m success radius, the standard law's error
is the probe's displacement by the attitude change of the approach); the sticks do not
saturate; the vertical channel does not limit-cycle (the 3.5 Hz collective oscillation the
heave compensator of ``fcs.inner_loop`` removes).
"""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking

CLOSURE_WINDOW_M_S = (0.5, 2.6)  # drogue.md section 8
SUCCESS_RADIUS_M = 0.2  # DESIGN.md


@pytest.fixture(scope="module")
def runs() -> dict:
    return {c: fly_docking(draw_run(0, 0), c) for c in ("standard", "probe")}


@pytest.mark.parametrize("controller", ["standard", "probe"])
def test_docks_with_closure_in_window(runs: dict, controller: str) -> None:
    r = runs[controller]
    assert r.docked
    # the planner commands 1.5 m/s at contact; the along-track tracking error adds ~0.3 m/s
    lo, hi = CLOSURE_WINDOW_M_S
    assert lo <= r.closure_rate_m_s <= hi


def test_probe_aware_docks_inside_the_success_radius(runs: dict) -> None:
    # measured 0.01-0.08 m over seed 0's campaign; the 0.2 m success radius leaves room for
    # the plant model's refinements
    assert runs["probe"].error_m <= SUCCESS_RADIUS_M


def test_standard_error_is_the_attitude_displacement_of_the_probe(runs: dict) -> None:
    # The standard law regulates the CG: the ~1.2 deg pitch change between the start and the
    # contact moves the 9.4 m-forward probe ~0.2 m vertically (measured 0.20-0.22 m, mostly
    # vertical). 0.4 m allows twice that attitude change; the probe-aware law, which sees the
    # probe, must do markedly better (measured 20x).
    std, prb = runs["standard"], runs["probe"]
    assert std.error_m <= 0.4
    assert prb.error_m <= 0.5 * std.error_m


@pytest.mark.parametrize("controller", ["standard", "probe"])
def test_sticks_unsaturated_and_no_limit_cycle(runs: dict, controller: str) -> None:
    h = runs[controller].history
    u = h["u_pct"]
    saturated = np.mean(np.any((u <= 0.0) | (u >= 100.0), axis=1))
    # measured 0: no stick reaches its stop. 1 % of the steps tolerates a brief touch.
    assert saturated <= 0.01
    # after the 0.5 s start transient, the collective moves < 0.8 %/step (10 ms); the 3.5 Hz
    # limit cycle of a heave loop without the compensator moved it ~10 %/step
    du = np.abs(np.diff(u[:, 2]))
    assert du[h["t_s"][1:] > 0.5].max() < 3.0
