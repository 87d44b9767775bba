"""An aborted approach of the predictive law is flown again: after the stop the loops' probe
lever eases from the one latched when the closing ended to the probe's at the planned
attitude, and the re-attempt starts once the point the loops hold (the CG on that lever) has
settled at the retreat point (``fcs.core``: ``LEVER_EASE_S``, ``RETRY_SETTLE_*``).

Why: with the lever latched for good, the heading the yaw steering had left at the abort held
the tip across the track from the retreat point, and the settling was judged on the tip,
which the attitudes swing by +-0.5 m: in light turbulence with aborts forced (PR_ABORT_M
0.5, seed 7, 100 runs) 43 % docked on the first pass and 44 % within three attempts; with
the lever eased and the held point judged, 78 % within three (docs/turbulence.md, "Making
the re-attempt happen"). The run below (light, seed 7, run 2) aborted and was never flown
again before; now its second attempt docks."""

from __future__ import annotations

import numpy as np

from fcs.core import LEVER_EASE_S
from fcs.probe import rot_body_to_ned
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking, make_fcs

SEED, RUN = 7, 2
FORCED = {"PR_ABORT_M": 0.5}  # an abort on a predicted miss of 0.5 m: this run aborts once


def test_an_aborted_approach_is_flown_again_and_docks() -> None:
    r = fly_docking(draw_run(SEED, RUN), "predictive", scenario="light", record=False,
                    max_attempts=3, **FORCED)  # fmt: skip
    assert r.attempts == 2, f"attempts {r.attempts}: the abort was not followed by a re-attempt"
    assert r.success and r.inside_basket


def test_the_lever_is_latched_while_stopping_then_eases_to_the_planned_attitude() -> None:
    plant = PlantCore(PlantConfig(scenario="light"))
    fcs = make_fcs("predictive", MD_MAX_ATT=3, **FORCED)
    own, drogue = plant.reset(draw_run(SEED, RUN))
    dt = plant.config.fcs_period_us * 1e-6
    braking: list[tuple[float, float, float]] = []
    after: list[tuple[float, float]] = []  # (time since the stop, |lever - planned|)
    t_stop = None
    for _ in range(int(40.0 / dt)):
        cmd, _tel = fcs.step(own, drogue, dt)
        st = fcs.state
        if st.lever_N_m is not None:
            if st.abort_stage == 1:
                braking.append(st.lever_N_m)
            elif braking:
                t_stop = plant.t_s if t_stop is None else t_stop
                planned = rot_body_to_ned(st.euler_ref_rad) @ np.array(fcs._consts().xbar)
                after.append(
                    (plant.t_s - t_stop, float(np.linalg.norm(np.array(st.lever_N_m) - planned)))
                )
        if plant.done or fcs.episode_over or st.attempts == 2:
            break
        own, drogue, _ev = plant.step(cmd)
    assert braking, "no abort: the forced threshold no longer aborts this run"
    assert len(set(braking)) == 1, "the lever moved while the closure was being stopped"
    assert after and after[0][1] > 0.3  # latched 0.5 m from the planned attitude's lever
    settled = [d for t, d in after if t >= 3.0 * LEVER_EASE_S]
    # three time constants leave e^-3 of the latched 0.5 m: 0.025 m (bound 0.06 m)
    assert settled and max(settled) < 0.06
