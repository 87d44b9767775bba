"""``aar drogue``: static equilibrium and lowest modes of a scenario's hose-drogue.

Prints (``--json``): scenario, speed_kt, crosswind_kt, wake, drogue_pos_m [aft, right, down]
from the tow point in ground-track axes (m), tow_tension_n, drogue_tension_n,
link_elevation_deg (tow point -> drogue, degrees below horizontal), modes_rad_s, damping and
mode_plane of the lowest modes, residual (rad/s^2).

``--stats``: the drogue's motion relative to the tanker's tow point, the hose alone in the
scenario's air (its turbulence drawn as run 0 of ``--seed`` draws it, its tanker dynamic or
not) for ``--duration-s`` after a 10 s settling time: key ``stats`` with ``rms_m``
{aft, right, down} about the mean position (ground-track axes), ``peak_m`` (largest radial
excursion from the mean), ``accel_rms_m_s2`` (rms of the drogue's acceleration relative to the
tow point, by differences at the 200 Hz step), ``dominant_hz`` (peak of the Welch spectrum of
the lateral plus vertical motion); key ``tanker`` the same for the tow point's motion about
its nominal straight path (zeros for a kinematic tanker).
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from tools.common import float_in, int_at_least, print_json

if TYPE_CHECKING:
    from plant_sim.scenario import Scenario

SETTLE_S = 10.0  # the hose leaves its static equilibrium for the turbulent one

HELP = "hose-drogue static equilibrium and lowest modes"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scenario", default="kc130j-110kt", help="a shipped scenario name or a .toml path"
    )
    p.add_argument("--scenario-file", default=None, help="a scenario TOML instead of a name")
    p.add_argument("--speed-kt", type=float_in("speed_kt", 40.0, 400.0), default=None)
    p.add_argument("--crosswind-kt", type=float_in("crosswind_kt", -50.0, 50.0), default=None)
    p.add_argument("--no-wake", action="store_true", help="leave the tanker wake out")
    p.add_argument("--modes", type=int_at_least("modes", 1), default=4, help="modes to print")
    p.add_argument(
        "--stats", action="store_true", help="fly the hose alone and print its motion statistics"
    )
    p.add_argument("--duration-s", type=float_in("duration_s", 10.0, 3600.0), default=120.0)
    p.add_argument("--seed", type=int_at_least("seed", 0), default=0)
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
    if args.stats:
        return _stats(args, sc)
    res = solve_scenario(sc, wake=False if args.no_wake else None, n_modes=args.modes)
    assert res.modes is not None  # --modes >= 1
    out: dict[str, Any] = {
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


def motion_stats(rel_N: np.ndarray, dt: float, track_rad: float) -> dict[str, object]:
    """Statistics of a motion history (n, 3) NED sampled every ``dt`` (see module doc)."""
    from scipy.signal import welch

    c, s = math.cos(track_rad), math.sin(track_rad)
    aft = -(rel_N[:, 0] * c + rel_N[:, 1] * s)
    right = -rel_N[:, 0] * s + rel_N[:, 1] * c
    down = rel_N[:, 2]
    m = np.stack([aft, right, down], axis=1)
    d = m - m.mean(axis=0)
    acc = np.diff(m, n=2, axis=0) / dt**2
    f, pxx = welch(d[:, 1], fs=1.0 / dt, nperseg=min(len(d), int(round(60.0 / dt))))
    _f, pzz = welch(d[:, 2], fs=1.0 / dt, nperseg=min(len(d), int(round(60.0 / dt))))
    tot = pxx + pzz
    k = int(np.argmax(tot[1:])) + 1 if len(tot) > 1 else 0
    return {
        "rms_m": {
            n: round(float(np.sqrt(np.mean(d[:, i] ** 2))), 4)
            for i, n in enumerate(("aft", "right", "down"))
        },  # fmt: skip
        "peak_m": round(float(np.max(np.linalg.norm(d, axis=1))), 4),
        "accel_rms_m_s2": round(float(np.sqrt(np.mean(np.sum(acc**2, axis=1)))), 4),
        "dominant_hz": round(float(f[k]), 4),
    }


def _stats(args: argparse.Namespace, sc: Scenario) -> int:
    from plant_sim.runs import draw_run
    from tools.bench_hose import fly, setup

    dt = 1.0 / 200.0
    total = SETTLE_S + args.duration_s
    n = int(round(total / dt))
    draw = draw_run(args.seed, 0)
    s = setup(sc, duration_s=total, dt=dt, rng=np.random.default_rng(draw.turbulence_seed))
    log = np.zeros((n, 3))
    log_tow = np.zeros((n, 3))
    fly(s, s["x"], dt, n, log, log_tow)
    k0 = int(round(SETTLE_S / dt))
    track = math.radians(sc.tanker.track_deg)
    out: dict[str, Any] = {
        "scenario": sc.name,
        "seed": args.seed,
        "duration_s": args.duration_s,
        "turbulence": sc.wind.turbulence.enabled,
        "tanker_dynamic": sc.tanker.dynamic,
        "stats": motion_stats(log[k0:], dt, track),
        "tanker": motion_stats(log_tow[k0:], dt, track),
    }
    if args.json:
        print_json(out)
    else:
        st, tk = out["stats"], out["tanker"]
        r = st["rms_m"]
        print(
            f"{sc.name}: drogue about the tow point rms aft {r['aft']:.3f} right "
            f"{r['right']:.3f} down {r['down']:.3f} m, peak {st['peak_m']:.3f} m, accel rms "
            f"{st['accel_rms_m_s2']:.3f} m/s^2, dominant {st['dominant_hz']:.3f} Hz"
        )
        r = tk["rms_m"]
        print(
            f"tanker tow point about its path rms aft {r['aft']:.3f} right {r['right']:.3f} "
            f"down {r['down']:.3f} m, peak {tk['peak_m']:.3f} m"
        )
    return 0
