"""``aar plots DIR``: redraw a campaign's figures (the paper's Figs. 5-8) from its result files
alone into ``DIR/figures/``; never re-runs a simulation (see ``tools.plots``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tools.common import print_json

HELP = "redraw a campaign's figures from its result files"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("dir", type=Path, metavar="DIR", help="a campaign's output directory")
    p.add_argument(
        "--run", type=int, default=None, metavar="I",
        help="the sample run of Figs. 5 and 6 (default: the lowest index every controller has)",
    )  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the figure paths as JSON")


def run(args: argparse.Namespace) -> int:
    if not args.dir.is_dir():
        print(f"aar plots: error: DIR: {args.dir} is not a directory", file=sys.stderr)
        return 2
    from tools.plots import PlotError, draw_figures

    try:
        paths = draw_figures(args.dir, sample_run=args.run)
    except PlotError as exc:
        field = "run" if args.run is not None and "run " in str(exc) else "DIR"
        print(f"aar plots: error: {field}: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print_json({"figures": [str(p) for p in paths]})
    else:
        for p in paths:
            print(p)
    return 0
