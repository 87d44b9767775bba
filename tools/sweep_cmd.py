"""``aar sweep``: one Monte-Carlo campaign per value of one scenario setting, all on the same
per-run draws, and the success rates against the value (``tools.sweep``).

    aar sweep --scenario NAME|PATH --param KEY=V1,V2,... --controllers standard,probe
              --runs N [--seed S] [--max-attempts K] [--servos] [--workers K] [--max-time-s T]
              --out DIR [--json] [--resume]

Writes DIR/sweep.json, results.csv, figures/sweep_success.png, scenarios/ (the variant scenario
of each value) and values/ (the campaign of each value). ``--json`` prints sweep.json on
stdout; otherwise a table. Every value is checked before anything is written; an interrupted
sweep keeps its finished runs and ``--resume`` flies the rest.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from tools.common import controller_list, int_at_least, print_json

HELP = "success rate against a scenario setting, one campaign a value"


def _param(text: str) -> tuple[str, tuple[str, ...]]:
    """KEY=V1,V2,... -> (KEY, (V1, V2, ...)); the values are typed against the scenario later."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"param: expected KEY=V1,V2,..., got {text!r}")
    values = tuple(t.strip() for t in rest.split(","))
    if not rest.strip() or any(not v for v in values):
        raise argparse.ArgumentTypeError(f"param: an empty value in {text!r}")
    return key, values


_param.__name__ = "param"


def _positive_float(name: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: not a number: {text!r}") from None
        if not value > 0.0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"{name}: must be a positive number, got {text}")
        return value

    parse.__name__ = name
    return parse


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scenario",
        required=True,
        help="base scenario: a shipped name (paper, kc130j-110kt, ...) or the path of a .toml",
    )
    p.add_argument(
        "--param",
        type=_param,
        required=True,
        metavar="KEY=V1,V2,...",
        help="the dotted scenario setting and its values, e.g. wind.turbulence.sigma_m_s=0,1,2",
    )
    p.add_argument(
        "--controllers",
        type=controller_list,
        default=("standard", "probe"),
        help="comma-separated controller names (default standard,probe)",
    )
    p.add_argument(
        "--runs",
        type=int_at_least("runs", 1),
        default=20,
        help="runs per value and controller (default 20)",
    )
    p.add_argument(
        "--seed",
        type=int_at_least("seed", 0),
        default=0,
        help="root seed of every campaign (the same per-run draws for every value)",
    )
    p.add_argument(
        "--max-attempts",
        type=int_at_least("max_attempts", 1),
        default=1,
        help="docking attempts per run (runner option max_attempts; default 1, one pass)",
    )
    p.add_argument(
        "--servos",
        action="store_true",
        help="the plant with its primary servos and the FCS set for them, in every campaign "
        "(docs/turbulence.md, 'Actuator dynamics'; default: neither)",
    )
    p.add_argument(
        "--workers",
        type=int_at_least("workers", 1),
        default=None,
        help="worker processes of each campaign (default: one per core)",
    )
    p.add_argument(
        "--max-time-s",
        type=_positive_float("max_time_s"),
        default=None,
        help="simulated-time limit of one docking run (passed to the closed loop)",
    )
    p.add_argument(
        "--runner",
        default=None,
        metavar="MODULE:FUNCTION",
        help="the function that flies one run (default the campaign's, the in-process loop)",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument("--json", action="store_true", help="print sweep.json on stdout")
    p.add_argument(
        "--resume", action="store_true", help="keep the runs already in DIR, fly the rest"
    )


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100.0 * x:.0f}"


def _f(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.3f}"


def run(args: argparse.Namespace) -> int:
    from tools.engine import start_forkserver

    start_forkserver()  # its imports overlap with this process's (tools.engine)
    from tools.campaign import CampaignError
    from tools.sweep import SweepConfig, result_rows, run_sweep

    key, values = args.param
    cfg = SweepConfig(
        scenario=args.scenario,
        key=key,
        values=values,
        controllers=tuple(args.controllers),
        runs=args.runs,
        out=args.out,
        seed=args.seed,
        max_attempts=args.max_attempts,
        workers=args.workers,
        max_time_s=args.max_time_s,
        runner=args.runner,
        resume=args.resume,
        servos=args.servos,
    )
    try:
        doc = run_sweep(cfg)
    except CampaignError as exc:
        print(f"aar sweep: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print_json(doc)
        return 0
    head = f"{key} [{doc['unit']}]" if doc["unit"] else key
    width = max(len(head), *(len(e["label"]) for e in doc["per_value"]))
    print(
        f"{head:<{width}}  {'controller':<10}  {'runs':>4}  {'success %':>9}  "
        f"{'95 % CI':>9}  {'episode %':>9}  {'mean err m':>10}"
    )
    for r in result_rows(doc["per_value"]):
        ci = (
            f"{_pct(r['success_rate_lo'])}-{_pct(r['success_rate_hi'])}"
            if r["success_rate_lo"] is not None
            else "n/a"
        )
        print(
            f"{r['value']:<{width}}  {r['controller']:<10}  {r['runs']:>4}  "
            f"{_pct(r['success_rate']):>9}  {ci:>9}  {_pct(r['episode_success_rate']):>9}  "
            f"{_f(r['mean_error_m']):>10}"
        )
    rate = doc["runs_per_s"]
    print(
        f"wall {doc['wall_s']:.1f} s, {doc['runs_flown']} runs flown"
        f"{'' if rate is None else f', {rate:.2f} runs/s'}; results in {args.out}"
    )
    return 0
