"""``aar bench TARGET``: benchmarks that print figures (ratios, rates) measured in one run.

Targets: ``plant`` (UH-60 open loop; ``--full`` for the whole plant), ``hose`` (hose-drogue
alone), ``sil`` (lockstep and realtime SIL timing), ``link`` (codec and zenoh latency),
``loop`` (one docking timed by part), ``base`` (the per-run cost against another checkout),
``campaign`` (the engine: walls and runs/s against worker count), ``gcs`` (the
ground-station link with real clients, floods and rogue senders).
Each lives in a module with ``register(p)`` and ``run(args)`` like any subcommand.
"""

from __future__ import annotations

import argparse
import importlib

HELP = "benchmarks: plant, hose, sil, link, loop, base, campaign, gcs"
TARGETS = {
    "plant": ("tools.bench_plant", "UH-60 open loop at 110 kt (--full: whole plant)"),
    "hose": ("tools.bench_hose", "hose-drogue alone"),
    "sil": ("tools.bench_sil", "lockstep and realtime SIL timing"),
    "link": ("link.bench", "MAVLink codec and zenoh latency"),
    "loop": ("tools.bench_loop", "in-process closed loop of one docking, timed by part"),
    "base": ("tools.bench_base", "per-run cost of fly_docking against another checkout"),
    "campaign": ("tools.bench_campaign", "campaign wall time and runs/s against worker count"),
    "gcs": ("tools.bench_gcs", "ground-station link: MAVProxy loss, MAVSDK, flood, rejection"),
}


def register(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="target", metavar="TARGET", required=True)
    for name, (modname, helptext) in TARGETS.items():
        sp = sub.add_parser(name, help=helptext, description=helptext)
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name != modname:
                raise
            sp.set_defaults(_bench_missing=name)
            continue
        mod.register(sp)
        sp.set_defaults(_bench_run=mod.run)


def run(args: argparse.Namespace) -> int:
    if getattr(args, "_bench_missing", None):
        print(f"aar bench: error: {args._bench_missing}: not implemented yet")
        return 2
    return int(args._bench_run(args) or 0)
