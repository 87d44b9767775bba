"""The UH-60 flight-condition arguments shared by ``aar trim``, ``aar linearize`` and
``aar response``: speed, altitude, weight, CG station and the pitch-bias actuator switch.
Bad values are one line naming the argument, exit 2 (argparse, or :func:`load_model`)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

from plant_sim.scenario import RECEIVER_SPEED_MAX_KT as SPEED_MAX_KT  # the trim's 0-160 kt
from tools.common import float_in

if TYPE_CHECKING:
    from plant_sim.uh60.model import UH60Model


def on_off(name: str) -> Callable[[str], bool]:
    """argparse type: ``on`` or ``off`` -> bool, anything else one line naming ``name``."""

    def parse(text: str) -> bool:
        if text in ("on", "off"):
            return text == "on"
        raise argparse.ArgumentTypeError(f"{name}: {text!r} is neither 'on' nor 'off'")

    parse.__name__ = name
    return parse


def add_condition_args(p: argparse.ArgumentParser, *, speed_required: bool = True) -> None:
    p.add_argument("--speed-kt", type=float_in("speed_kt", 0.0, SPEED_MAX_KT),
                   required=speed_required, default=None if speed_required else 100.0,
                   help="true airspeed, 0-160 kt")  # fmt: skip
    p.add_argument("--alt-m", type=float_in("alt_m", 0.0, 4000.0), default=0.0,
                   help="altitude (ISA), m (default 0)")  # fmt: skip
    p.add_argument("--weight-lb", type=float_in("weight_lb", 12000.0, 22000.0),
                   default=16000.0, help="gross weight, lb (default 16000)")  # fmt: skip
    p.add_argument("--cg-fs", type=float_in("cg_fs", 0.0, 1000.0), default=None,
                   help="CG fuselage station, in (default: the data's FS 358.0; the "
                   "envelope is mass.fs_cg_envelope_in of uh60.toml)")  # fmt: skip
    p.add_argument("--cg-wl", type=float_in("cg_wl", 0.0, 1000.0), default=None,
                   help="CG water line, in (default: the data's WL 248.2)")  # fmt: skip
    p.add_argument(
        "--pba",
        type=on_off("pba"),
        default=None,
        help="pitch-bias actuator on|off (default: the data's [pba] enabled, on)",
    )


def load_model(args: argparse.Namespace, cmd: str) -> UH60Model | None:
    """The UH-60 model for the parsed arguments, or None after printing one line (the
    caller exits 2) when the data refuse them (a CG outside the envelope)."""
    from link.params import ParamError
    from plant_sim.uh60.model import UH60Model

    try:
        return UH60Model.load(weight_lb=args.weight_lb, fs_cg_in=args.cg_fs,
                              wl_cg_in=args.cg_wl, pba=args.pba)  # fmt: skip
    except ParamError as exc:
        print(f"aar {cmd}: {exc}", file=sys.stderr)
        return None
