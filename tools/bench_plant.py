"""``aar bench plant [--seconds S] [--json]``: the UH-60 alone, trimmed at 110 kt and 1000 m
(the design point, docs/design.md), flown open loop (sticks held at trim, no wind) with the RK4
integrator at 200 Hz. Prints sim_s, wall_s, real_time_factor, step_hz. Compilation (numba
cache) and the trim are done before the clock starts; the steps run in chunks of one
simulated second per numba call (``plant_sim.integrator.uh60_rk4_steps``).

``--full``: the whole plant (UH-60 + tanker + hose-drogue + wind, turbulence on), same
keys; see :mod:`tools.bench_full`. ``--full --parts``: the thread CPU per call of one full
derivative and of each of its parts (``tools.bench_full.profile_parts``; docs/performance.md,
"Plant step").
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from tools.common import float_in, print_json

HELP = "UH-60 open loop at 110 kt"
SPEED_KT = 110.0
ALT_M = 1000.0


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seconds", type=float_in("seconds", 0.1, 3600.0), default=20.0,
                   help="simulated seconds (default 20)")  # fmt: skip
    p.add_argument("--dt", type=float_in("dt", 1e-4, 0.01), default=0.005,
                   help="integration step, s (default 0.005)")  # fmt: skip
    p.add_argument("--full", action="store_true",
                   help="the whole plant: UH-60 + tanker + hose-drogue + wind")  # fmt: skip
    p.add_argument("--wind-hold-s", type=float_in("wind_hold_s", 0.0, 0.1), default=None,
                   help="--full: hold of the wake and bow wave, s (0: every stage; "
                   "default the plant's 0.01)")  # fmt: skip
    p.add_argument("--parts", action="store_true",
                   help="--full: thread CPU per call of one full derivative and of each of "
                   "its parts, us (numba loops of 20,000 calls)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    if args.parts and not args.full:
        print("aar bench plant: --parts needs --full", file=sys.stderr)
        return 2
    if args.full:
        return _run_full(args)
    from plant_sim.atmosphere import isa
    from plant_sim.integrator import uh60_rk4_steps
    from plant_sim.uh60 import states as S
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import TrimError, trim

    model = UH60Model.load()
    try:
        tr = trim(model, SPEED_KT, ALT_M)
    except TrimError as exc:
        print(f"aar bench plant: {exc}")
        return 1
    rho, _, _, a_sound, _ = isa(ALT_M)
    wind = np.zeros((3, 3))
    x = tr.x.copy()
    u = tr.u.copy()
    dt = float(args.dt)
    uh60_rk4_steps(x, u, wind, dt, 1, rho, a_sound, *model.packed)  # warm-up (compile/cache)
    n_total = max(1, int(round(args.seconds / dt)))
    chunk = max(1, int(round(1.0 / dt)))
    done = 0
    t0 = time.perf_counter()
    while done < n_total:
        n = min(chunk, n_total - done)
        x = uh60_rk4_steps(x, u, wind, dt, n, rho, a_sound, *model.packed)
        done += n
    wall = time.perf_counter() - t0
    sim = n_total * dt
    out = {
        "sim_s": sim,
        "wall_s": wall,
        "real_time_factor": sim / wall,
        "step_hz": n_total / wall,
        "dt_s": dt,
        "final_speed_m_s": float(math.sqrt(x[S.IU] ** 2 + x[S.IV] ** 2 + x[S.IW] ** 2)),
        "final_finite": bool(np.all(np.isfinite(x))),
    }
    if args.json:
        print_json(out)
    else:
        print(
            f"UH-60 open loop {SPEED_KT:g} kt: {sim:g} s simulated in {wall:.3f} s wall, "
            f"{out['real_time_factor']:.0f}x real time, {out['step_hz']:.0f} steps/s"
        )
    return 0


def _run_full(args: argparse.Namespace) -> int:
    from tools.bench_full import bench_full, profile_parts

    if abs(float(args.dt) - 0.005) > 1e-12:
        print("aar bench plant: --full runs at the plant's 200 Hz step (drop --dt)")
        return 2
    if args.parts:
        parts = {k: round(v, 2) for k, v in profile_parts().items()}
        if args.json:
            print_json(parts)
        else:
            print("us per call: " + ", ".join(f"{k} {v:g}" for k, v in parts.items()))
        return 0
    out = bench_full(float(args.seconds), wind_hold_s=args.wind_hold_s)
    if args.json:
        print_json(out)
    else:
        print(
            f"whole plant ({out['scenario']}): {out['sim_s']:g} s simulated in "
            f"{out['wall_s']:.3f} s wall, {out['real_time_factor']:.1f}x real time, "
            f"{out['step_hz']:.0f} steps/s (wind hold {1e3 * out['wind_hold_s']:g} ms); "
            f"CPU {out['cpu_s']:.3f} s, {out['real_time_factor_cpu']:.1f}x"
        )
    return 0 if out["final_finite"] else 1
