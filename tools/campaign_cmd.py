"""``aar campaign``: the Monte-Carlo docking campaign of the paper's Table I (docs/design.md, "The
paper's scenario"), every controller on the same per-run draws, in parallel on Dask.

    aar campaign --runs 50 --seed 0 --controllers standard,probe --out DIR
                 [--workers K | --scheduler tcp://HOST:PORT] [--json] [--resume] [--max-time-s T]

``--workers K`` starts a local Dask cluster of K worker processes (default: one per core);
``--scheduler`` flies on a running cluster (README, "Campaigns on a cluster").

Writes DIR/manifest.json, runs/, histories/, runs.csv, summary.json and figures/ (see
``tools.campaign``). ``--json`` prints the summary on stdout. An interrupted campaign keeps the
runs it finished; ``--resume`` flies the rest and rewrites the summary.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from tools.common import controller_list, int_at_least, print_json

HELP = "Monte-Carlo docking campaign (Table I)"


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


def _scheduler(text: str) -> str:
    from tools.engine import check_address

    try:
        return check_address(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


_scheduler.__name__ = "scheduler"


def _f(x: float | None, fmt: str = ".3f") -> str:
    return "n/a" if x is None else format(x, fmt)


def _pct(x: float | None) -> str:
    return "n/a" if x is None else format(100.0 * x, ".0f")


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--runs",
        type=int_at_least("runs", 1),
        default=50,
        help="runs per controller (default 50, as in Table I)",
    )
    p.add_argument(
        "--seed",
        type=int_at_least("seed", 0),
        default=0,
        help="root seed; run i is plant_sim.runs.draw_run(seed, i)",
    )
    p.add_argument(
        "--controllers",
        type=controller_list,
        default=("standard", "probe"),
        help="comma-separated controller names (default standard,probe)",
    )
    p.add_argument(
        "--workers",
        type=int_at_least("workers", 1),
        default=None,
        help="worker processes of the local Dask cluster (default: one per core)",
    )
    p.add_argument(
        "--scheduler",
        type=_scheduler,
        default=None,
        metavar="tcp://HOST:PORT",
        help="fly on a running Dask cluster (dask scheduler + dask worker) instead",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.add_argument(
        "--resume", action="store_true", help="keep the complete runs already in DIR, fly the rest"
    )
    p.add_argument(
        "--max-time-s",
        type=_positive_float("max_time_s"),
        default=None,
        help="simulated-time limit of one docking run (passed to the closed loop)",
    )
    p.add_argument(
        "--max-attempts",
        type=int_at_least("max_attempts", 1),
        default=None,
        help="approach attempts per run (default 1, the paper's single pass); success_rate "
        "stays the first-pass rate, episode_success_rate counts any attempt",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="plant scenario: a shipped name (paper, kc130j-110kt, rflysim-15m) or the path "
        "of a .toml file (default: paper)",
    )
    p.add_argument(
        "--servos",
        action="store_true",
        help="the plant with its primary servos and the FCS set for them: the servo "
        "compensation, the predictive law's attitude loops at 5 rad/s (docs/turbulence.md, "
        "'Actuator dynamics'; default: neither)",
    )
    p.add_argument(
        "--runner",
        default=None,
        metavar="MODULE:FUNCTION",
        help="the function that flies one run (default the in-process closed "
        "loop, tools.closed_loop:fly_docking)",
    )


def run(args: argparse.Namespace) -> int:
    if args.scheduler is None:
        from tools.engine import start_forkserver

        start_forkserver()  # its imports overlap with this process's (tools.engine)
    from tools.campaign import DEFAULT_RUNNER, CampaignConfig, CampaignError, run_campaign

    options: dict[str, object] = {}
    if args.max_time_s is not None:
        options["max_time_s"] = args.max_time_s
    if args.max_attempts is not None:
        options["max_attempts"] = args.max_attempts
    if args.servos:
        options["servos"] = True
    if args.scenario is not None:
        from plant_sim.scenario import load_flyable_scenario

        # an unknown name, or a tanker the helicopter cannot fly with: one line naming it, exit 2
        load_flyable_scenario(args.scenario)
        options["scenario"] = args.scenario
    cfg = CampaignConfig(
        runs=args.runs,
        seed=args.seed,
        controllers=tuple(args.controllers),
        out=args.out,
        workers=args.workers,
        options=options,
        runner=args.runner or DEFAULT_RUNNER,
        resume=args.resume,
        scheduler=args.scheduler,
    )
    try:
        summary = run_campaign(cfg)
    except CampaignError as exc:
        print(f"aar campaign: error: {exc}", file=sys.stderr)
        return 1
    from tools.results import CLOSURE_LIMITS_M_S

    if args.json:
        print_json(summary)
    else:
        for name, s in summary["controllers"].items():
            print(
                f"{name:>9}: {s['runs']} runs, error {_f(s['mean_error_m'])} "
                f"± {_f(s['std_error_m'])} m, success {_pct(s['success_rate'])} %, "
                f"δ_D {_f(s['delta_D'])} δ_R {_f(s['delta_R'])} m/s², "
                f"bound {_f(s['bound_m'])} m, max ‖e‖ {_f(s['max_e_norm_m'])} m, "
                f"{s['bound_violations']} violations; episode {_pct(s['episode_success_rate'])} "
                f"%, {_f(s['attempts_mean'], '.2f')} attempts, {s['outside_basket']} outside "
                f"the basket, {s['closure_outside_limits']} closures outside "
                f"{CLOSURE_LIMITS_M_S[0]}-{CLOSURE_LIMITS_M_S[1]} m/s"
            )
        print(f"wall {summary['wall_s']:.1f} s; results in {args.out}")
    return 0
