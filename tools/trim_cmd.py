"""``aar trim --speed-kt V [--alt-m H] [--weight-lb W] --json``: level-flight trim of the
UH-60 (:func:`plant_sim.uh60.trim.trim`). Prints the trim's keys (its docstring); a trim that does
not converge exits 1 with one line saying how far it got; bad arguments exit 2."""

from __future__ import annotations

import argparse

from tools.common import float_in, print_json

HELP = "trim the UH-60 in level flight"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed-kt", type=float_in("speed_kt", 0.0, 140.0), required=True,
                   help="true airspeed, 0-140 kt")  # fmt: skip
    p.add_argument("--alt-m", type=float_in("alt_m", 0.0, 4000.0), default=0.0,
                   help="altitude (ISA), m (default 0)")  # fmt: skip
    p.add_argument("--weight-lb", type=float_in("weight_lb", 12000.0, 22000.0),
                   default=16000.0, help="gross weight, lb (default 16000)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import TrimError, trim

    model = UH60Model.load(weight_lb=args.weight_lb)
    try:
        tr = trim(model, args.speed_kt, args.alt_m)
    except TrimError as exc:
        print(f"aar trim: {exc}")
        return 1
    out = tr.to_json()
    if args.json:
        print_json(out)
        return 0
    c = tr.controls_pct
    print(
        f"trim {tr.speed_kt:g} kt, {tr.alt_m:g} m, {tr.weight_lb:g} lb: "
        f"pitch {tr.pitch_deg:.2f} deg, "
        f"roll {tr.roll_deg:.2f} deg, sideslip {tr.sideslip_deg:.2f} deg; sticks lat "
        f"{c['lat']:.1f} lon {c['lon']:.1f} col {c['col']:.1f} ped {c['ped']:.1f} %; power "
        f"{tr.power_kw:.0f} kW; stabilator {tr.stabilator_deg:.1f} deg; residual {tr.residual:.2g}"
    )
    return 0
