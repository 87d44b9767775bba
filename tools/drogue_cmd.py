"""``aar drogue``: static equilibrium and lowest modes of a scenario's hose-drogue.

Prints (``--json``): scenario, speed_kt, crosswind_kt, wake, drogue_pos_m [aft, right, down]
from the tow point in ground-track axes (m), tow_tension_n, drogue_tension_n,
link_elevation_deg (tow point -> drogue, degrees below horizontal), modes_rad_s, damping and
mode_plane of the lowest modes, residual (rad/s^2).
"""

from __future__ import annotations

import argparse

from tools.common import float_in, print_json

HELP = "hose-drogue static equilibrium and lowest modes"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scenario", default="kc130j-110kt", help="a shipped scenario name or a .toml path"
    )
    p.add_argument("--scenario-file", default=None, help="a scenario TOML instead of a name")
    p.add_argument("--speed-kt", type=float_in("speed_kt", 40.0, 400.0), default=None)
    p.add_argument("--crosswind-kt", type=float_in("crosswind_kt", -50.0, 50.0), default=None)
    p.add_argument("--no-wake", action="store_true", help="leave the tanker wake out")
    p.add_argument("--modes", type=int, default=4, help="number of modes to print")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run(args: argparse.Namespace) -> int:
    from plant_sim.equilibrium import solve_scenario
    from plant_sim.scenario import load_scenario, load_scenario_file

    base = (
        load_scenario_file(args.scenario_file)
        if args.scenario_file
        else load_scenario(args.scenario)
    )
    sc = base.with_overrides(args.speed_kt, args.crosswind_kt)
    res = solve_scenario(sc, wake=False if args.no_wake else None, n_modes=args.modes)
    out = {
        "scenario": sc.name,
        "speed_kt": sc.tanker.tas_kt,
        "crosswind_kt": sc.wind.crosswind_kt,
        "wake": res.wake,
        "drogue_pos_m": [round(float(v), 4) for v in res.drogue_track_m],
        "tow_tension_n": round(float(res.eq.tension_n[0]), 2),
        "drogue_tension_n": round(float(res.eq.tension_n[-1]), 2),
        "link_elevation_deg": [round(float(v), 3) for v in res.eq.link_elevation_deg()],
        "modes_rad_s": [round(float(v), 4) for v in res.modes.omega_rad_s],
        "damping": [round(float(v), 4) for v in res.modes.damping],
        "mode_plane": list(res.modes.plane),
        "residual": float(res.eq.residual),
    }
    if args.json:
        print_json(out)
    else:
        a, r, d = out["drogue_pos_m"]
        print(f"{sc.name}: drogue {a:.2f} m aft, {r:.2f} m right, {d:.2f} m down of tow point")
        print(f"tension at the tow point {out['tow_tension_n']:.0f} N")
        for w, z, pl in zip(out["modes_rad_s"], out["damping"], out["mode_plane"], strict=True):
            print(f"mode {w:.3f} rad/s  zeta {z:.3f}  {pl}")
    return 0
