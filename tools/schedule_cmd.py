"""``aar schedule [--out PATH] [--check]``: regenerate the FCS gain schedule from the plant
(trim + linearize at each scheduled airspeed; :mod:`plant_sim.uh60.schedule_gen`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tools.common import atomic_write_text

HELP = "regenerate the FCS gain-schedule data file"


def default_path() -> Path:
    from fcs.schedule import Schedule

    return Schedule.default_path()


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default=None, help="output file (default: the FCS's data file)")
    p.add_argument(
        "--check", action="store_true", help="compare with the file instead of writing it"
    )


def render() -> str:
    from plant_sim.uh60.schedule_gen import generate

    return json.dumps(generate(), indent=1) + "\n"


def run(args: argparse.Namespace) -> int:
    out = Path(args.out) if args.out else default_path()
    text = render()
    if args.check:
        old = out.read_text() if out.exists() else ""
        if old != text:
            print(f"aar schedule: {out} differs from the generated schedule", file=sys.stderr)
            return 1
        print(f"aar schedule: {out} is up to date")
        return 0
    atomic_write_text(out, text)
    print(f"aar schedule: wrote {out}")
    return 0
