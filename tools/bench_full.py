"""The whole-plant benchmark behind ``aar bench plant --full``.

UH-60 + KC-130J tanker + 20-link hose-drogue + the air (crosswind 0, Dryden light
turbulence, tanker wake, bow wave: scenario ``kc130j-110kt``), the helicopter trimmed at
110 kt in the pre-contact position with its sticks held (open loop), integrated by the
plant's joint RK4 at 200 Hz in chunks of one simulated second per numba call
(``plant_sim.plant.full_rk4_steps``), restarted from the trimmed start every
``RESTART_S`` (5 s) of simulated time so that what is timed stays near trim, as a docking
run does (held sticks drift off trim; the state is no longer finite 16-18 s in), the wake and
bow wave held for the plant's default 10 ms (``--wind-hold-s 0``: evaluated at every
stage, as before the hold). The start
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

# the open-loop flight is restarted from its trimmed start every RESTART_S of simulated time
RESTART_S = 5.0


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

    start = (core.x.copy(), core.xh.copy(), core.k1x.copy(), core.k1h.copy())
    steps(0.0, 1)  # compile / load the cache outside the clock
    n_total = max(1, int(round(seconds / dt)))
    n_restart = int(round(RESTART_S / dt))
    done = 0
    t_wall = time.perf_counter()
    t_cpu = time.thread_time()
    while done < n_total:
        if done and done % n_restart == 0:
            # back to the trimmed start (the clock and the air go on): with its sticks held
            # the helicopter drifts off trim and, from 16-18 s on, its state is no longer
            # finite; a docking run flies near trim, so that is what is timed
            for a, a0 in zip((core.x, core.xh, core.k1x, core.k1h), start, strict=True):
                a[:] = a0
        n = min(chunk, n_total - done, n_restart - done % n_restart)
        steps(dt * (1 + done), n)
        done += n
        finite = bool(np.all(np.isfinite(core.x)) and np.all(np.isfinite(core.xh)))
        if not finite:
            break
    wall = time.perf_counter() - t_wall
    cpu = time.thread_time() - t_cpu
    sim = done * dt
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
        "final_finite": finite,
        "restart_s": RESTART_S,
    }
