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

``python -m tools.bench_full --parts``: the thread CPU time of one full derivative and of
its parts (:func:`profile_parts`), the profile docs/performance.md quotes.
"""

from __future__ import annotations

import math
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


def profile_parts(n_calls: int = 20000, scenario: str = "kc130j-110kt") -> dict[str, float]:
    """Thread CPU time (us) per call of the full derivative and of its parts, each called
    ``n_calls`` times in a numba loop at the trimmed start of ``scenario`` (best of three;
    the parts' sum is close to the whole, which also forms the sample points): ``full_deriv``,
    ``uh60_deriv`` (of which ``main_rotor_loads``), the hose (``hose_nodes`` +
    ``hose_deriv_after_nodes``, of which ``hose_nodes``), the wind at the hose points and at
    the helicopter's (``wind_at_held``, the time advancing by a quarter step per call so the
    held wake is refreshed as in a run) and the tow point. Each loop runs on borrowed views of
    its arrays (``plant_sim.borrow``), as ``full_rk4_steps`` does."""
    from numba import njit

    from plant_sim import hose as H
    from plant_sim import tanker as TK
    from plant_sim.borrow import borrowed
    from plant_sim.plant import (
        WS_BW,
        WS_BW_OFF,
        WS_F_CONTACT,
        WS_P_NODES,
        WS_PTS_H,
        WS_PTS_HOSE,
        WS_TOW_A,
        WS_TOW_P,
        WS_TOW_V,
        WS_V_NODES,
        WS_W_H,
        WS_W_HOLD,
        WS_W_HOLD_H,
        WS_W_HOSE,
        PlantConfig,
        PlantCore,
        full_deriv,
    )
    from plant_sim.runs import RunDraw
    from plant_sim.uh60 import states as S
    from plant_sim.uh60.main_rotor import main_rotor_loads
    from plant_sim.uh60.model import uh60_deriv
    from plant_sim.wind.field import wind_at_held

    core = PlantCore(PlantConfig(scenario=scenario, max_time_s=30.0))
    core.reset(RunDraw(0, 0, (0.0, 0.0, 0.0), 0.0, 0))
    ws = core.ws
    n = ws[WS_P_NODES].shape[0] - 1
    xd = np.zeros_like(core.x)
    xhd = np.zeros_like(core.xh)
    quarter = 0.25 * core.config.dt_s

    @njit
    def loop_full(m: int, x: Any, xh: Any, u: Any, kx: Any, cfg: Any, tp: Any, wsd: Any,
                  traj: Any, r: Any, xd: Any, xhd: Any, dg: Any, hdg: Any, ws: Any, hp: Any,
                  hsp: Any, wp: Any) -> None:  # fmt: skip
        (x, xh, u, kx, cfg, tp, wsd, traj, r, xd, xhd, dg, hdg, ws, hp, hsp,
         wp) = borrowed((x, xh, u, kx, cfg, tp, wsd, traj, r, xd, xhd, dg, hdg, ws, hp, hsp,
                         wp))  # fmt: skip
        for i in range(m):
            full_deriv(1.0 + quarter * i, x, xh, u, kx, cfg, tp, wsd, traj, r, xd, xhd, dg,
                       hdg, ws, hp, hsp, wp)  # fmt: skip

    @njit
    def loop_uh60(m: int, x: Any, u: Any, w: Any, kx: Any, xd: Any, dg: Any, hp: Any) -> None:
        x, u, w, kx, xd, dg, hp = borrowed((x, u, w, kx, xd, dg, hp))
        for _ in range(m):
            uh60_deriv(x, u, w, kx, 1.0, 330.0, xd, dg, *hp)

    @njit
    def loop_rotor(m: int, x: Any, rt: Any) -> float:
        x, rt = borrowed((x, rt))
        s = 0.0
        for i in range(m):
            r = main_rotor_loads(x[S.IB0], x[S.IB0 + 1], x[S.IB0 + 2], x[S.IB0 + 3],
                                 x[S.IB0D], x[S.IB0D + 1], x[S.IB0D + 2], x[S.IB0D + 3],
                                 x[S.IL0], x[S.IL1S], x[S.IL1C], x[S.IAZ] + 1e-3 * i,
                                 x[S.IOMEGA], 0.0, 56.0, 0.3, 2.0, 0.01, 0.02, 0.0, 0.0, 0.0,
                                 0.0, 0.1, 0.2, -9.8, 0.15, 0.01, -0.05, 1.1, 335.0,
                                 *rt)  # fmt: skip
            s += r[0]
        return s

    @njit
    def loop_hose(m: int, nodes_only: bool, xh: Any, tp: Any, tv: Any, ta: Any, pn: Any,
                  vn: Any, wm: Any, wd: Any, fc: Any, xhd: Any, hdg: Any,
                  hsp: Any) -> None:  # fmt: skip
        (xh, tp, tv, ta, pn, vn, wm, wd, fc, xhd, hdg,
         hsp) = borrowed((xh, tp, tv, ta, pn, vn, wm, wd, fc, xhd, hdg, hsp))  # fmt: skip
        for _ in range(m):
            H.hose_nodes(xh, tp, tv, pn, vn, *hsp)
            if not nodes_only:
                H.hose_deriv_after_nodes(xh, tp, tv, ta, wm, wd, fc, 1.0, 1.5e-5, xhd, hdg, *hsp)

    @njit
    def loop_wind(m: int, pts: Any, out: Any, bw: Any, hold: Any, wp: Any) -> None:
        pts, out, bw, hold, wp = borrowed((pts, out, bw, hold, wp))
        for i in range(m):
            wind_at_held(pts, 1.0 + quarter * i, out, bw, hold, *wp)

    @njit
    def loop_tow(m: int, tp: Any, wsd: Any, traj: Any, p: Any, v: Any, a: Any) -> None:
        tp, wsd, traj, p, v, a = borrowed((tp, wsd, traj, p, v, a))
        for i in range(m):
            TK.tow_point_into(1.0 + quarter * i, tp, wsd, traj, p, v, a)

    full_args = (core.x, core.xh, core.u, core.k1x, core.cfg_arr, core.tp, core.wind_steady,
                 core.traj, core.r_pts_B, xd, xhd, core.dg, core.hdg, ws, core.model.packed,
                 core.hose_packed, core.wind_packed)  # fmt: skip
    loop_full(2, *full_args)  # fills the sample points and their wind for the parts
    hose_args = (core.xh, ws[WS_TOW_P], ws[WS_TOW_V], ws[WS_TOW_A], ws[WS_P_NODES],
                 ws[WS_V_NODES], ws[WS_W_HOSE][:n], ws[WS_W_HOSE][n], ws[WS_F_CONTACT], xhd,
                 core.hdg, core.hose_packed)  # fmt: skip
    parts: dict[str, tuple[Any, tuple[Any, ...]]] = {
        "full_deriv": (loop_full, full_args),
        "uh60_deriv": (
            loop_uh60,
            (core.x, core.u, ws[WS_W_H], core.k1x, xd, core.dg, core.model.packed),
        ),  # fmt: skip
        "main_rotor_loads": (loop_rotor, (core.x, core.model.packed[1])),
        "hose": (loop_hose, (False, *hose_args)),
        "hose_nodes": (loop_hose, (True, *hose_args)),
        "wind_hose_points": (
            loop_wind,
            (ws[WS_PTS_HOSE], ws[WS_W_HOSE], ws[WS_BW], ws[WS_W_HOLD], core.wind_packed),
        ),  # fmt: skip
        "wind_heli_points": (
            loop_wind,
            (ws[WS_PTS_H], ws[WS_W_H], ws[WS_BW_OFF], ws[WS_W_HOLD_H], core.wind_packed),
        ),  # fmt: skip
        "tow_point": (
            loop_tow,
            (core.tp, core.wind_steady, core.traj, ws[WS_TOW_P], ws[WS_TOW_V], ws[WS_TOW_A]),
        ),  # fmt: skip
    }
    out: dict[str, float] = {}
    for name, (loop, args) in parts.items():
        loop(2, *args)  # compile outside the clock
        best = math.inf
        for _ in range(3):
            t0 = time.thread_time()
            loop(n_calls, *args)
            best = min(best, time.thread_time() - t0)
        out[name] = best / n_calls * 1e6
    return out


if __name__ == "__main__":
    import json
    import sys

    if sys.argv[1:] != ["--parts"]:
        print("usage: python -m tools.bench_full --parts (or aar bench plant --full --parts)")
        sys.exit(2)
    print(json.dumps({k: round(v, 2) for k, v in profile_parts().items()}, indent=1))
