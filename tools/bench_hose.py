"""``aar bench hose``: the hose-drogue alone (kc130j-110kt, 20 links) in light Dryden
turbulence plus the tanker wake, tow point on the tanker's straight track, fixed-step RK4 at
200 Hz, started from the static equilibrium. Prints sim_s, wall_s, real_time_factor,
step_hz (and the drogue's RMS excursion as a sanity figure). Compilation (numba cache) is
done before the clock starts.
"""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from plant_sim import hose as hm
from plant_sim import tanker as tk
from plant_sim.wind.field import wind_at
from plant_sim.wind.layout import W_TDEV
from tools.common import float_in, print_json

if TYPE_CHECKING:
    from plant_sim.scenario import Scenario

HELP = "hose-drogue alone"


@njit(cache=True)
def run_hose(
    x: np.ndarray,
    t0: float,
    dt: float,
    n_steps: int,
    tp: np.ndarray,
    wind_steady: np.ndarray,
    traj: np.ndarray,
    rho: float,
    nu: float,
    heli: np.ndarray,
    wp: np.ndarray,
    grid: np.ndarray,
    sc: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
    log_dr: np.ndarray,
    log_tow: np.ndarray,
) -> float:
    """Integrate the hose alone from state ``x`` (modified in place) with RK4; after each
    step the drogue position relative to the tow point (NED) goes into log_dr (n_steps, 3)
    and the tow point's deviation from its nominal path into log_tow (n_steps, 3)."""
    n = lengths.shape[0]
    nx = x.shape[0]
    k1 = np.zeros(nx)
    k2 = np.zeros(nx)
    k3 = np.zeros(nx)
    k4 = np.zeros(nx)
    xs = np.zeros(nx)
    P = np.zeros((n + 1, 3))
    V = np.zeros((n + 1, 3))
    pts = np.zeros((n + 1, 3))
    W = np.zeros((n + 1, 3))
    wmid = np.zeros((n, 3))
    wdr = np.zeros(3)
    fc = np.zeros(3)
    pt = np.zeros(3)
    vt = np.zeros(3)
    at = np.zeros(3)
    diag = np.zeros(hm.N_DIAG_BASE + n)
    t = t0
    for step in range(n_steps):
        for stage in range(4):
            if stage == 0:
                ts = t
                for i in range(nx):
                    xs[i] = x[i]
                kout = k1
            elif stage == 1:
                ts = t + 0.5 * dt
                for i in range(nx):
                    xs[i] = x[i] + 0.5 * dt * k1[i]
                kout = k2
            elif stage == 2:
                ts = t + 0.5 * dt
                for i in range(nx):
                    xs[i] = x[i] + 0.5 * dt * k2[i]
                kout = k3
            else:
                ts = t + dt
                for i in range(nx):
                    xs[i] = x[i] + dt * k3[i]
                kout = k4
            tk.tow_point_into(ts, tp, wind_steady, traj, pt, vt, at)
            if tp[tk.TP_DYN] > 0.5:  # the wake follows a dynamic tanker
                tk.tanker_ref_deviation_into(ts, tp, traj, wp[W_TDEV : W_TDEV + 3])
            hm.hose_nodes(xs, pt, vt, P, V, lengths, hp, work3, work1)
            for i in range(n):
                for k in range(3):
                    pts[i, k] = 0.5 * (P[i, k] + P[i + 1, k])
            for k in range(3):
                pts[n, k] = P[n, k]
            wind_at(pts, ts, W, heli, wp, grid, sc)
            for i in range(n):
                for k in range(3):
                    wmid[i, k] = W[i, k]
            for k in range(3):
                wdr[k] = W[n, k]
            hm.hose_deriv_after_nodes(
                xs, pt, vt, at, wmid, wdr, fc, rho, nu, kout, diag, lengths, hp, work3, work1
            )
        for i in range(nx):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        t += dt
        tk.tow_point_into(t, tp, wind_steady, traj, pt, vt, at)
        hm.hose_nodes(x, pt, vt, P, V, lengths, hp, work3, work1)
        for k in range(3):
            log_dr[step, k] = P[n, k] - pt[k]
        if tp[tk.TP_DYN] > 0.5:
            i, f = tk.traj_row(t, tp, traj)
            for k in range(3):
                log_tow[step, k] = (1.0 - f) * traj[i, tk.TJ_P + k] + f * traj[i + 1, tk.TJ_P + k]
    return t


def setup(
    scenario_name: str | Scenario = "kc130j-110kt",
    seed: int = 1,
    duration_s: float = 60.0,
    dt: float = 1.0 / 200.0,
    rng: np.random.Generator | None = None,
) -> dict[str, Any]:
    """Everything ``run_hose`` needs for a scenario, started at its static equilibrium (in
    still air for a crosswind onset), with the scenario's tanker (dynamic or not)."""
    from plant_sim.equilibrium import solve_scenario
    from plant_sim.scenario import load_scenario
    from plant_sim.wind import no_helicopter, pack_wind

    sc = load_scenario(scenario_name) if isinstance(scenario_name, str) else scenario_name
    res = solve_scenario(
        sc.with_overrides(crosswind_kt=0.0) if sc.wind.crosswind_onset else sc, n_modes=2
    )
    rho, nu = sc.air()
    tp = tk.tanker_params(sc)
    wind = tk.steady_wind_N(sc)
    axis = np.array([np.cos(res.heading_rad), np.sin(res.heading_rad), 0.0])
    lengths, hp, w3, w1 = hm.pack(sc.hose.lengths(), sc.hose_hp(axis))
    rng = np.random.default_rng(seed) if rng is None else rng
    wp, grid, scratch = pack_wind(sc, rng, duration_s)
    traj = tk.no_trajectory()
    if sc.tanker.dynamic:
        traj = tk.tanker_trajectory(sc, (wp, grid, scratch), duration_s + 1.0, 0.5 * dt)
        tp[tk.TP_DYN] = 1.0
        tp[tk.TP_HT] = 0.5 * dt
    return dict(
        x=res.eq.xh.copy(),
        tp=tp,
        wind_steady=wind,
        traj=traj,
        scenario=sc,
        rho=rho,
        nu=nu,
        heli=no_helicopter(),
        wp=wp,
        grid=grid,
        sc=scratch,
        lengths=lengths,
        hp=hp,
        work3=w3,
        work1=w1,
    )


def fly(
    s: dict[str, Any],
    x: np.ndarray,
    dt: float,
    n: int,
    log: np.ndarray,
    log_tow: np.ndarray | None = None,
) -> None:
    """Advance the hose state ``x`` (in place) ``n`` RK4 steps from t = 0 with the packed
    arrays of :func:`setup` ``s``; the drogue position relative to the tow point goes into
    ``log`` (n, 3), the tow point's deviation from its nominal path into ``log_tow``."""
    lt = np.zeros_like(log) if log_tow is None else log_tow
    run_hose(x, 0.0, dt, n, s["tp"], s["wind_steady"], s["traj"], s["rho"], s["nu"], s["heli"],
             s["wp"], s["grid"], s["sc"], s["lengths"], s["hp"], s["work3"], s["work1"], log,
             lt)  # fmt: skip


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seconds", type=float_in("seconds", 0.1, 36000.0), default=60.0)
    p.add_argument("--json", action="store_true")


def run(args: argparse.Namespace) -> int:
    dt = 1.0 / 200.0
    n = int(round(args.seconds / dt))
    s = setup(duration_s=args.seconds)
    log = np.zeros((max(n, 1), 3))
    warm = s["x"].copy()
    fly(s, warm, dt, 2, log)
    t0 = time.perf_counter()
    fly(s, s["x"], dt, n, log)
    wall = time.perf_counter() - t0
    sim = n * dt
    out = {
        "sim_s": sim,
        "wall_s": wall,
        "real_time_factor": sim / wall if wall > 0 else float("inf"),
        "step_hz": n / wall if wall > 0 else float("inf"),
        "links": int(s["lengths"].shape[0]),
        "drogue_rms_m": [float(v) for v in np.std(log, axis=0)],
    }
    if args.json:
        print_json(out)
    else:
        print(
            f"hose alone: {sim:.1f} s simulated in {wall:.3f} s = {out['real_time_factor']:.0f}x "
            f"real time ({out['step_hz']:.0f} steps/s)"
        )
    return 0
