"""``aar bench base --base DIR``: the per-run cost of this tree against another checkout.

Two long-lived worker processes, one importing the packages from ``DIR`` (an unpacked
``git archive`` of an older commit: ``PYTHONPATH=DIR``, started in ``DIR``; the worker checks
that ``plant_sim`` really comes from there) and one from this tree. Each first flies an
untimed warm-up docking (numba cache, still-air trim cache), then the two fly the same runs
in turns, run by run, the order swapped at every run, so a shared machine's load falls on
both alike. A run is one ``tools.closed_loop.fly_docking(draw_run(seed, i), law,
scenario=...)`` call as a campaign worker makes it (histories recorded), timed by the wall
clock and by the calling thread's CPU time. Every timed run flies a new draw (indices 1, 2,
... over all laws and rounds), so no run finds its set-up in a cache left by an earlier one.

Prints per law and side the min and median wall (and CPU) seconds per run and the ratios
base / this tree (of the mins, of the medians, and the median of the run-by-run ratios of
the same draw), and the mean docking time (-1 for a run that did not dock), since a run's
cost scales with the flight it simulates. Not a test: the figures depend on the machine and
its load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from link.params import ParamError
from tools.common import int_at_least, print_json

HELP = "per-run cost of fly_docking here against another checkout (--base DIR)"

ROOT = Path(__file__).resolve().parent.parent

# The worker: self-contained (it runs against trees that do not hold this module). Reads
# "law index" lines, answers one JSON line per run.
_WORKER = r"""
import json, sys, time
import plant_sim
from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking
scenario, seed = sys.argv[1], int(sys.argv[2])
fly_docking(draw_run(seed, 0), sys.argv[3], scenario=scenario)
print(json.dumps({"ready": plant_sim.__file__}), flush=True)
for line in sys.stdin:
    law, index = line.split()
    w, c = time.perf_counter(), time.thread_time()
    r = fly_docking(draw_run(seed, int(index)), law, scenario=scenario)
    c, w = time.thread_time() - c, time.perf_counter() - w
    print(json.dumps({"wall_s": w, "cpu_s": c, "sim_s": r.docking_time_s}), flush=True)
"""


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--base", required=True, help="directory of the other checkout")
    p.add_argument(
        "--new", default=None, help="directory of the checkout to compare (default this tree)"
    )
    p.add_argument("--scenario", default="kc130j-110kt", help="default kc130j-110kt")
    p.add_argument(
        "--controllers", default="standard,probe", help="comma-separated (default standard,probe)"
    )
    p.add_argument(
        "--runs", type=int_at_least("runs", 1), default=12, help="runs per law (default 12)"
    )
    p.add_argument("--seed", type=int_at_least("seed", 0), default=7, help="root seed (default 7)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


class _Worker:
    def __init__(self, tree: Path, scenario: str, seed: int, law: str, side: str) -> None:
        env = {**os.environ, "PYTHONPATH": str(tree)}
        self.tree = tree
        self.side = side
        # the worker's stderr kept aside: a worker that cannot start (a scenario or law its
        # checkout does not have) is one line naming its last error, not its traceback
        self._err = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 (closed by close())
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _WORKER, scenario, str(seed), law],
            cwd=tree,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._err,
            text=True,
        )
        ready = self._read()
        origin = Path(str(ready["ready"])).resolve()
        if tree.resolve() not in origin.parents:
            self.close()
            raise ParamError(side, f"{tree} holds no plant_sim (its worker imported {origin})")

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            rc = self.proc.wait()
            self._err.seek(0)
            lines = [ln.strip() for ln in self._err.read().splitlines() if ln.strip()]
            raise ParamError(
                self.side,
                f"the worker for {self.tree} exited ({rc}): {lines[-1] if lines else 'no output'}",
            )
        out: dict[str, Any] = json.loads(line)
        return out

    def fly(self, law: str, index: int) -> dict[str, Any]:
        assert self.proc.stdin is not None
        self.proc.stdin.write(f"{law} {index}\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._err.close()


def bench_base(
    base: Path, scenario: str, laws: list[str], runs: int, seed: int, new: Path | None = None
) -> dict[str, Any]:
    sides = {"base": Path(base), "new": ROOT if new is None else Path(new)}
    workers: dict[str, _Worker] = {}
    try:
        for k, p in sides.items():
            workers[k] = _Worker(p, scenario, seed, laws[0], f"--{k}")
    except BaseException:
        for w in workers.values():
            w.close()
        raise
    times: dict[str, dict[str, list[dict[str, Any]]]] = {
        law: {k: [] for k in sides} for law in laws
    }
    try:
        index = 0
        for law in laws:
            for _ in range(runs):
                index += 1
                order = ("base", "new") if index % 2 else ("new", "base")
                for k in order:
                    times[law][k].append(workers[k].fly(law, index))
    finally:
        for w in workers.values():
            w.close()
    out: dict[str, Any] = {
        "base": str(Path(base).resolve()),
        "new": str(sides["new"].resolve()),
        "scenario": scenario,
        "runs_per_law": runs,
        "seed": seed,
        "load_avg_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "laws": {},
    }
    for law in laws:
        row: dict[str, Any] = {}
        for k in sides:
            walls = [t["wall_s"] for t in times[law][k]]
            cpus = [t["cpu_s"] for t in times[law][k]]
            row[k] = {
                "wall_min_s": min(walls),
                "wall_median_s": statistics.median(walls),
                "cpu_min_s": min(cpus),
                "cpu_median_s": statistics.median(cpus),
                "docking_time_mean_s": statistics.fmean(t["sim_s"] for t in times[law][k]),
            }
        for stat in ("wall_min_s", "wall_median_s", "cpu_min_s", "cpu_median_s"):
            row[f"ratio_{stat.removesuffix('_s')}"] = row["base"][stat] / row["new"][stat]
        # the same draw on both sides: the median of the per-run ratios
        for clock in ("wall", "cpu"):
            pairs = zip(times[law]["base"], times[law]["new"], strict=True)
            row[f"ratio_{clock}_paired_median"] = statistics.median(
                b[f"{clock}_s"] / n[f"{clock}_s"] for b, n in pairs
            )
        out["laws"][law] = row
    return out


def run(args: argparse.Namespace) -> int:
    laws = [c.strip() for c in str(args.controllers).split(",") if c.strip()]
    new = None if args.new is None else Path(args.new)
    out = bench_base(Path(args.base), str(args.scenario), laws, int(args.runs), int(args.seed), new)
    if args.json:
        print_json(out)
        return 0
    print(
        f"{out['scenario']}, {out['runs_per_law']} runs per law, base {out['base']}, "
        f"new {out['new']}"
    )
    for law, row in out["laws"].items():
        b, n = row["base"], row["new"]
        print(
            f"  {law:10s} wall min {b['wall_min_s']:.3f} -> {n['wall_min_s']:.3f} s "
            f"({row['ratio_wall_min']:.2f}x), median {b['wall_median_s']:.3f} -> "
            f"{n['wall_median_s']:.3f} s ({row['ratio_wall_median']:.2f}x); cpu min "
            f"{row['ratio_cpu_min']:.2f}x, median {row['ratio_cpu_median']:.2f}x, run by run "
            f"{row['ratio_cpu_paired_median']:.2f}x; mean docking "
            f"time {b['docking_time_mean_s']:.2f} -> {n['docking_time_mean_s']:.2f} s"
        )
    print(f"  load average (1 min) at the end: {out['load_avg_1min']}")
    return 0
