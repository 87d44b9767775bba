"""``aar plant``: the plant process (``plant_sim.server``): ``PlantCore`` flying run 0 of
``--seed`` (the same scenario as run 0 of ``aar campaign --seed S``), own-ship state out and
actuator frames in over MAVLink UDP, drogue telemetry and docking events on zenoh. Exit
status 3 when the FCS goes silent; statistics as JSON on stdout (and in ``--stats``)."""

from __future__ import annotations

import argparse
import os
import sys
from typing import TYPE_CHECKING

from tools.common import float_in, int_at_least
from tools.sil_launch import (
    add_rt_priority_arg,
    add_settings_args,
    exit_with_parent,
    load_link_settings,
    out_file_arg,
    set_rt_priority,
)

if TYPE_CHECKING:
    from link.settings import RateSettings
    from plant_sim.plant import PlantCore

HELP = "run the plant process (MAVLink + zenoh)"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    p.add_argument(
        "--seed", type=int_at_least("seed", 0), default=0, help="root seed (run 0 of the campaign)"
    )
    p.add_argument(
        "--run", type=int_at_least("run", 0), default=0, help="run index within the seed"
    )
    p.add_argument(
        "--max-sim-s",
        type=float_in("--max-sim-s", 1.0, 3600.0),
        default=120.0,
        help="end the run after this much simulation time",
    )
    p.add_argument(
        "--stats",
        default=None,
        metavar="PATH",
        type=out_file_arg("--stats"),
        help="write statistics (JSON)",
    )
    p.add_argument("--plant-config", default=None, metavar="TOML", help="plant parameters")
    p.add_argument(
        "--scenario", default=None, help="scenario name or .toml path (over the plant config's)"
    )
    p.add_argument(
        "--startup-timeout-s",
        type=float_in("--startup-timeout-s", 0.1, 3600.0),
        default=300.0,
        help="wait this long for the first actuator frame",
    )
    add_rt_priority_arg(p)
    add_settings_args(p)


def build_core(
    max_sim_s: float,
    config_path: str | None = None,
    scenario: str | None = None,
    rates: RateSettings | None = None,
) -> PlantCore:
    from plant_sim.plant import PlantCore, load_plant_config

    if scenario is not None:
        from plant_sim.scenario import load_flyable_scenario

        load_flyable_scenario(scenario)  # an unknown or unflyable one: one line, exit 2
    cfg = load_plant_config(config_path, rates, max_time_s=max_sim_s, scenario=scenario)
    return PlantCore(cfg)


def run(args: argparse.Namespace) -> int:
    from plant_sim.runs import draw_run
    from plant_sim.server import PlantServer

    exit_with_parent()  # started by a launcher: never outlive it

    if args.run < 0:
        from link.params import ParamError

        raise ParamError("--run", "must be >= 0")
    settings = load_link_settings(args)
    if args.mode == "realtime":
        set_rt_priority(args.rt_priority, "plant")
    try:
        server = PlantServer(
            settings,
            build_core(args.max_sim_s, args.plant_config, args.scenario, settings.rates),
            args.mode,
            max_sim_s=args.max_sim_s,
            startup_timeout_s=args.startup_timeout_s,
            stats_path=args.stats,
        )
    except OSError as exc:  # a port in use: one line, no traceback
        m = settings.mavlink
        print(f"aar plant: error: cannot open udp {m.host}:{m.plant_port}: {exc}", file=sys.stderr)
        return 1
    rc = server.run(draw_run(args.seed, args.run))
    if server.close_timed_out:  # a zenoh thread still waits for a stopped peer: do not join it
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    return rc
