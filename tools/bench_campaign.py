"""``aar bench campaign``: the engine's parallel speed-up and throughput on real dockings.

    aar bench campaign [--runs N] [--workers 1,2] [--scenario NAME|PATH] [--seed S] [--json]

Flies the same campaign (``--runs`` per controller, both controllers: 2N runs of the
in-process closed loop, seed ``--seed``) once per worker count of ``--workers`` on the
local Dask cluster (``tools.engine``), each into a fresh temporary directory, and prints
per count: wall time (cluster start, worker warm-up and the files included: what a user
waits for), throughput in runs/s, the ratio of each wall to the first count's, and the
median of the runs' own wall times (a median that grows with the worker count means the
workers did not get a core each: other load on the machine). It also checks that every
count gave the same per-run results bit for bit (all fields but the run's own wall time,
and the history files) and prints it as ``identical``.

Every count is timed the same way: an untimed one-run campaign on one worker goes first, so
that what a process pays once (Dask's client-side imports, multiprocessing's first spawn,
the manifest's first version lookups) is in no count's wall. It had been in the first
count's only, 0.3-0.5 s, which flattered the ratio when that count was one worker
(docs/performance.md, "Start-up and exit"). Every count starts a new local cluster, whose
workers the engine forks from its fork server, started by that warm-up with the package
loaded (``tools.engine``): so these walls are what a process that flies more than one
campaign waits for (a script, a notebook, the test suite).

``--fresh`` times each count as a user's own command instead: ``aar campaign`` in a new
process (``python -m tools.cli campaign --runs N --seed S --workers K --out DIR``), timed
from its start to its exit, so its interpreter, its imports, the fork server's loading and
the campaign's four figures are in the wall; there is then no warm-up.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tools.common import int_at_least, print_json

HELP = "campaign wall time and throughput against worker count"


def _worker_counts(text: str) -> list[int]:
    try:
        counts = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"workers: not a list of integers: {text!r}") from None
    if not counts or min(counts) < 1:
        raise argparse.ArgumentTypeError(f"workers: counts must be >= 1, got {text!r}")
    return counts


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=int_at_least("runs", 1), default=20,
                   help="runs per controller (default 20: a 40-run campaign)")  # fmt: skip
    p.add_argument("--workers", type=_worker_counts, default=[1, 2],
                   help="comma-separated worker counts (default 1,2)")  # fmt: skip
    p.add_argument("--seed", type=int_at_least("seed", 0), default=0)
    p.add_argument("--scenario", default=None, help="plant scenario (default: paper)")
    p.add_argument("--fresh", action="store_true",
                   help="time each count as a new aar campaign process (figures in)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _results(out: Path) -> tuple[dict[str, object], list[float]]:
    recs: dict[str, object] = {}
    walls = []
    for p in sorted((out / "runs").glob("*.json")):
        doc = json.loads(p.read_text())
        rec = {k: v for k, v in doc["result"].items() if k != "wall_s"}
        recs[p.stem] = (rec, doc["history"]["sha256"])
        walls.append(float(doc["result"]["wall_s"]))
    return recs, walls


def _fresh_campaign(args: argparse.Namespace, workers: int, out: Path) -> str | None:
    """``aar campaign`` as a user runs it, in a new process (``--fresh``); its last line of
    error if it failed."""
    argv = [sys.executable, "-m", "tools.cli", "campaign", "--runs", str(args.runs),
            "--seed", str(args.seed), "--controllers", "standard,probe",
            "--workers", str(workers), "--out", str(out)]  # fmt: skip
    if args.scenario is not None:
        argv += ["--scenario", args.scenario]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=1800, check=False)
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no message"])[-1]
        return f"aar campaign --workers {workers} exited {proc.returncode}: {tail}"
    return None


def run(args: argparse.Namespace) -> int:
    from tools.campaign import CampaignConfig, run_campaign

    options: dict[str, object] = {}
    if args.scenario is not None:
        from plant_sim.scenario import load_flyable_scenario

        load_flyable_scenario(args.scenario)  # an unknown or unflyable one: one line, exit 2
        options["scenario"] = args.scenario
    n_runs = 2 * args.runs
    rows = []
    first: dict[str, object] | None = None
    identical = True
    with tempfile.TemporaryDirectory(prefix="aar-bench-campaign-") as tmp:
        if not args.fresh:
            warm = CampaignConfig(runs=1, seed=args.seed, controllers=("standard",),
                                  out=Path(tmp) / "warm-up", workers=1, options=options,
                                  plots=False)  # fmt: skip
            run_campaign(warm, progress=False)  # untimed: the process's one-time costs (above)
        for n, k in enumerate(args.workers):  # a count may repeat (a warm-up, a re-measure)
            out = Path(tmp) / f"{n}-w{k}"
            t0 = time.perf_counter()
            if args.fresh:
                err = _fresh_campaign(args, k, out)
                if err is not None:
                    print(f"aar bench campaign: error: {err}", file=sys.stderr)
                    return 1
            else:
                cfg = CampaignConfig(runs=args.runs, seed=args.seed,
                                     controllers=("standard", "probe"), out=out, workers=k,
                                     options=options, plots=False)  # fmt: skip
                run_campaign(cfg, progress=False)
            wall = time.perf_counter() - t0
            res, walls = _results(out)
            if first is None:
                first = res
            identical = identical and res == first and len(res) == n_runs
            rows.append({"workers": k, "wall_s": wall, "runs_per_s": n_runs / wall,
                         "median_run_s": statistics.median(walls)})  # fmt: skip
    for r in rows:
        r["wall_ratio"] = r["wall_s"] / rows[0]["wall_s"]
    out_doc = {"runs": n_runs, "seed": args.seed, "scenario": args.scenario or "paper",
               "fresh": bool(args.fresh), "by_workers": rows,
               "identical": identical}  # fmt: skip
    if args.json:
        print_json(out_doc)
    else:
        for r in rows:
            print(
                f"{n_runs} runs on {r['workers']} worker(s): wall {r['wall_s']:.1f} s, "
                f"{r['runs_per_s']:.2f} runs/s, {r['wall_ratio']:.2f}x the wall of "
                f"{rows[0]['workers']}; median run {r['median_run_s']:.3f} s"
            )
        print(f"per-run results identical across worker counts: {identical}")
    return 0 if identical else 1
