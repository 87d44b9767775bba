"""``aar bench sil``: the SIL timing figures (docs/mavlink_zenoh.md §2.5), each from one
docking of run 0 of ``--seed``, every link on free loopback ports.

- lockstep: real-time factor (simulation time / wall time of the flight; target >= 5x,
  goal 20x), with the per-step HIL round trip;
- realtime: HIL latency p50/p99 (own-ship frame sent by the plant -> matching actuator frame
  received by the plant; target p99 <= 2 ms, goal 0.5 ms), FCS rate and period jitter,
  drogue age.
"""

from __future__ import annotations

import argparse
import platform
import sys
from typing import Any

from tools.common import int_at_least, print_json

HELP = "lockstep and realtime SIL timing"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int_at_least("seed", 0), default=0)
    p.add_argument("--controller", choices=("standard", "probe", "predictive"), default="probe")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--only", choices=("lockstep", "realtime"), default=None)
    p.add_argument(
        "--cpu", type=int, default=None, metavar="N", help="run both processes on CPU N only"
    )


def _fig(res: dict[str, Any]) -> dict[str, Any]:
    return {
        "docked": res["docked"],
        "docking_error_m": res["docking_error_m"],
        "sim_s": res["sim_s"],
        "wall_s": res["wall_s"],
        "real_time_factor": res["real_time_factor"],
        "fcs": res["fcs"],
        "latency_ms": res["latency_ms"],
        "drogue_age_ms": res["drogue_age_ms"],
        "core_step_ms": res["plant_stats"]["core_step_ms"],
        "fcs_exec_ms": {
            "p50": res["fcs_stats"]["executive"]["exec_p50_ms"],
            "p99": res["fcs_stats"]["executive"]["exec_p99_ms"],
        },
    }


def run(args: argparse.Namespace) -> int:
    from tools.sil_cmd import SilError, fly
    from tools.sil_launch import check_cpu

    check_cpu(args.cpu)  # bad CPU: one line, exit 2

    out: dict[str, Any] = {"seed": args.seed, "controller": args.controller, "cpus": _cpus()}
    modes = [args.only] if args.only else ["lockstep", "realtime"]
    try:
        for mode in modes:
            print(f"aar bench sil: flying {mode} ...", file=sys.stderr)
            out[mode] = _fig(fly(mode, args.controller, args.seed, free_ports=True, cpu=args.cpu))
    except SilError as exc:
        print(f"aar bench sil: error: {exc}", file=sys.stderr)
        return 1
    out["python"] = platform.python_version()
    if args.json:
        print_json(out)
        return 0
    if "lockstep" in out:
        ls = out["lockstep"]
        print(f"lockstep: {ls['real_time_factor']:.1f}x real time "
              f"({ls['sim_s']:.2f} s in {ls['wall_s']:.2f} s; target >= 5x, goal 20x); "
              f"round trip p50 {ls['latency_ms']['p50']:.3f} ms")  # fmt: skip
    if "realtime" in out:
        rt = out["realtime"]
        print(f"realtime: latency p50 {rt['latency_ms']['p50']:.3f} ms, "
              f"p99 {rt['latency_ms']['p99']:.3f} ms (target p99 <= 2 ms, goal 0.5 ms); "
              f"FCS {rt['fcs']['rate_hz']:.3f} Hz, jitter p99 "
              f"{rt['fcs']['period_jitter_p99_ms']:.3f} ms; drogue age p99 "
              f"{rt['drogue_age_ms']['p99']:.3f} ms")  # fmt: skip
    return 0


def _cpus() -> int:
    import os

    return len(os.sched_getaffinity(0))
