"""The whole-plant benchmark behind ``aar bench plant --full``.

UH-60 + KC-130J tanker + 20-link hose-drogue + the air (crosswind 0, Dryden light
turbulence, tanker wake, bow wave: scenario ``kc130j-110kt``), the helicopter trimmed at
110 kt in the pre-contact position with its sticks held (open loop), integrated by the
plant's joint RK4 at 200 Hz in chunks of one simulated second per numba call
(``plant_sim.plant.full_rk4_steps``), the wake and bow wave held for the plant's default
10 ms (``--wind-hold-s 0``: evaluated at every stage, as before the hold). The start
(trim, hose equilibrium, the turbulence field, numba compilation) is done before the clock
starts. Prints the same keys as the UH-60-alone benchmark: sim_s, wall_s,
real_time_factor, step_hz, and the hold; also the stepping thread's CPU time (cpu_s,
real_time_factor_cpu: the figure on a machine shared with other jobs, where the wall
counts the time the thread waited for a core).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np


def bench_full(
    seconds: float, scenario: str = "kc130j-110kt", seed: int = 0, wind_hold_s: float | None = None
) -> dict[str, Any]:
    """``wind_hold_s``: the hold of the wake and bow wave (``wind.field.wind_at_held``;
    None: the plant's default, 0: evaluated at every stage)."""
    from plant_sim.plant import N_REC, PlantConfig, PlantCore, full_rk4_steps
    from plant_sim.runs import RunDraw
    from plant_sim.wind.layout import W_HOLD

    core = PlantCore(PlantConfig(scenario=scenario, max_time_s=seconds + 10.0))
    core.reset(RunDraw(seed, 0, (0.0, 0.0, 0.0), 0.0, seed))
    if wind_hold_s is not None:
        core.wind_packed[0][W_HOLD] = wind_hold_s
    dt = core.config.dt_s
    chunk = int(round(1.0 / dt))
    rec = np.zeros((chunk, N_REC))

    def steps(t0: float, n: int) -> None:
        full_rk4_steps(
            t0,
            dt,
            n,
            core.x,
            core.xh,
            core.k1x,
            core.k1h,
            core.u,
            core.cfg_arr,
            core.tp,
            core.wind_steady,
            core.traj,
            core.r_pts_B,
            core.probe_B,
            rec,
            core.dg,
            core.hdg,
            core.ws,
            core.model.packed,
            core.hose_packed,
            core.wind_packed,
        )

    steps(0.0, 1)  # compile / load the cache outside the clock
    n_total = max(1, int(round(seconds / dt)))
    done = 0
    t_wall = time.perf_counter()
    t_cpu = time.thread_time()
    while done < n_total:
        n = min(chunk, n_total - done)
        steps(dt * (1 + done), n)
        done += n
    wall = time.perf_counter() - t_wall
    cpu = time.thread_time() - t_cpu
    sim = n_total * dt
    return {
        "sim_s": sim,
        "wall_s": wall,
        "real_time_factor": sim / wall,
        "cpu_s": cpu,
        "real_time_factor_cpu": sim / cpu,
        "step_hz": n_total / wall,
        "dt_s": dt,
        "scenario": scenario,
        "wind_hold_s": float(core.wind_packed[0][W_HOLD]),
        "final_finite": bool(np.all(np.isfinite(core.x)) and np.all(np.isfinite(core.xh))),
    }
