"""``aar fcs``: the flight-control process (``fcs.service``): own-ship state in over MAVLink
UDP, drogue telemetry over zenoh, ``FcsCore`` at the FCS rate, HIL_ACTUATOR_CONTROLS out, and
the ground-station link. Exit status 3 when the plant goes silent; timing statistics as JSON
on stdout (and in ``--stats``) at exit."""

from __future__ import annotations

import argparse
import os
import sys
from typing import TYPE_CHECKING

from tools.common import float_in
from tools.sil_launch import (
    add_rt_priority_arg,
    add_settings_args,
    add_signing_arg,
    exit_with_parent,
    load_link_settings,
    load_signing_secret,
    out_file_arg,
    set_rt_priority,
    signing_key_path,
)

if TYPE_CHECKING:
    from fcs.core import FcsCore

HELP = "run the flight-control process (MAVLink + zenoh)"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    p.add_argument(
        "--controller",
        choices=("standard", "probe", "predictive"),
        default=None,
        help="outer-loop law (default: the parameter file's)",
    )
    p.add_argument("--params", default=None, metavar="TOML", help="FCS parameter file")
    p.add_argument(
        "--stats",
        default=None,
        metavar="PATH",
        type=out_file_arg("--stats"),
        help="write timing stats (JSON)",
    )
    p.add_argument(
        "--startup-timeout-s",
        type=float_in("--startup-timeout-s", 0.1, 3600.0),
        default=300.0,
        help="wait this long for the first own-ship frame",
    )
    p.add_argument(
        "--hold",
        action="store_true",
        help="station-keep once armed until a ground station commands the approach "
        "(parameter MD_AUTO_APPR = 0)",
    )
    add_signing_arg(p)
    add_rt_priority_arg(p)
    add_settings_args(p)


def build_core(params_path: str | None, controller: str | None, hold: bool = False) -> FcsCore:
    from fcs.core import FcsCore
    from fcs.params import CONTROLLERS, load_params

    params = load_params(params_path)
    if controller is not None:
        params = params.set("OL_CTRL", float(CONTROLLERS.index(controller)))
    if hold:
        params = params.set("MD_AUTO_APPR", 0.0)
    return FcsCore(params)


def run(args: argparse.Namespace) -> int:
    from fcs.service import FcsService

    exit_with_parent()  # started by a launcher: never outlive it

    settings = load_link_settings(args)
    secret = load_signing_secret(signing_key_path(args, settings), "fcs")
    if args.mode == "realtime":
        set_rt_priority(args.rt_priority, "fcs")
    core = build_core(args.params, args.controller, args.hold)
    try:
        svc = FcsService(
            settings,
            core,
            args.mode,
            startup_timeout_s=args.startup_timeout_s,
            stats_path=args.stats,
            signing_secret=secret,
        )
    except OSError as exc:  # a port in use: one line, no traceback
        m = settings.mavlink
        print(
            f"aar fcs: error: cannot open udp {m.host}:{m.fcs_port} or the GCS port: {exc}",
            file=sys.stderr,
        )
        return 1
    rc = svc.run()
    if svc.close_timed_out:  # a zenoh thread still waits for a stopped peer: do not join it
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    return rc
