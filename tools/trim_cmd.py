"""``aar trim --speed-kt V [--alt-m H] [--weight-lb W] [--cg-fs IN] [--pba on|off] --json``:
level-flight trim of the UH-60 (:func:`plant_sim.uh60.trim.trim`). Prints the trim's keys (its
docstring; the sticks are the pilot's, with the pitch-bias actuator acting; ``pba_pct`` its
share); a trim that does not converge exits 1 with one line saying how far it got; bad
arguments (a speed outside 0-160 kt, a CG outside the envelope) exit 2."""

from __future__ import annotations

import argparse

from tools.common import print_json
from tools.uh60_args import add_condition_args, load_model

HELP = "trim the UH-60 in level flight"


def register(p: argparse.ArgumentParser) -> None:
    add_condition_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from plant_sim.uh60.trim import TrimError, trim

    model = load_model(args, "trim")
    if model is None:
        return 2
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
        f"{tr.power_kw:.0f} kW; PBA {tr.pba_pct:.2f} %; stabilator {tr.stabilator_deg:.1f} deg; "
        f"residual {tr.residual:.2g}"
    )
    return 0
