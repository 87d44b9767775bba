"""``aar linearize --speed-kt V [--alt-m H] [--weight-lb W] [--cg-fs IN] [--pba on|off]
--json``: full-order A, B about a level-flight trim (with the pitch-bias actuator, when on,
closed around the airframe at its steady law), their eigenvalues, and the quasi-static
8-state model with its stability and control derivatives (:mod:`plant_sim.uh60.linearize`)."""

from __future__ import annotations

import argparse

import numpy as np

from tools.common import print_json
from tools.uh60_args import add_condition_args, load_model

HELP = "linearize the UH-60 about a level-flight trim"


def register(p: argparse.ArgumentParser) -> None:
    add_condition_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from plant_sim.uh60.linearize import linearize
    from plant_sim.uh60.trim import TrimError, trim

    model = load_model(args, "linearize")
    if model is None:
        return 2
    try:
        tr = trim(model, args.speed_kt, args.alt_m)
    except TrimError as exc:
        print(f"aar linearize: trim did not converge: {exc}")
        return 1
    lin = linearize(model, tr.x, tr.u, alt_m=args.alt_m, pba=model.pba.enabled)
    ev = sorted(lin.eigenvalues, key=lambda z: (abs(z), z.imag))
    out = {
        "speed_kt": args.speed_kt,
        "alt_m": args.alt_m,
        "states": list(lin.states),
        "inputs": list(lin.inputs),
        "A": lin.A,
        "B": lin.B,
        "eigenvalues": [{"re": float(z.real), "im": float(z.imag)} for z in ev],
        "quasi_static": {
            "states": list(lin.qs_states),
            "inputs": list(lin.qs_inputs),
            "A": lin.A_qs,
            "B": lin.B_qs,
            "derivatives": lin.derivatives,
        },
    }
    if args.json:
        print_json(out)
    else:
        d = lin.derivatives
        print(f"linearized at {args.speed_kt:g} kt, {args.alt_m:g} m")
        for k, v in d.items():
            print(f"  {k:6s} {v: .4g}")
        print("  eigenvalues:", ", ".join(f"{z.real:.3g}{z.imag:+.3g}j" for z in ev[:12]))
    return 0 if np.all(np.isfinite(lin.A)) else 1
