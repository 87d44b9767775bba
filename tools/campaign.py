"""Monte-Carlo docking campaign: fly every controller on the same per-run draws, in parallel
on the Dask engine (``tools.engine``: a local cluster or a running one), and keep the
results as files that survive an interruption.

Run ``i`` of root seed ``S`` is ``plant_sim.runs.draw_run(S, i)`` for every controller. The
docking itself is flown by a *runner*, a function ``runner(draw, controller, **options) ->
RunResult`` named ``"module:function"`` (default :data:`DEFAULT_RUNNER`, the in-process
closed loop); it is resolved by name inside each worker, so any function importable there
will do. A task is one draw: its laws flown in turn by one worker (:func:`fly_draw`, so the
worker's set-up cache serves all but the first). Workers return each run's record and
history bytes (:func:`fly_one`); this process alone writes the files, so workers need no
shared file system.

Files written into the output directory ``DIR``::

    manifest.json                       resolved parameters, per-run draws, git revision,
                                        package versions, start time
    runs/<controller>_<index:04d>.json  one finished run: every scalar field of RunResult and
                                        the size and SHA-256 of its history file; written
                                        atomically as it comes back, *after* its history, so
                                        a JSON with a ``result`` names a complete run; a run
                                        that raised has ``failed`` instead (error and
                                        traceback) and is flown again by ``--resume``
    histories/<controller>_<index:04d>.npz
                                        the run's time histories (RunResult.history),
                                        compressed, byte-reproducible (fixed zip timestamps)
    runs.csv                            one row per (controller, run), regenerated atomically
                                        from runs/*.json periodically and at the end
    summary.json                        per-controller statistics (:func:`summarize`), wall_s
    figures/*.png                       the paper's Figs. 5-8 (``tools.plots``)

Statistics (:func:`summarize`): mean and sample standard deviation (ddof = 1, 0 for a single
run) of the docking error over all runs of a controller; success rate as a fraction in [0, 1];
delta_D, delta_R the maxima over runs of the per-run maxima; ``bound_m`` the paper's bound
(eq. 16) (delta_D + delta_R) / sigma_min(K_P) from ``fcs.bound``, with the FCS's K_P
(``fcs/data/fcs.toml``) unless the runner's options name ``kp``; ``bound_violations`` the runs
whose max_t ||e(t)|| exceeds it.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import json
import os
import platform
import subprocess
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, cast

from link.params import ParamError
from plant_sim.runs import RunDraw, draw_run
from tools.closed_loop import CONTROLLERS, RunResult
from tools.common import atomic_write_text, to_jsonable
from tools.engine import Engine, EngineLostError, TaskFailure, check_address
from tools.results import (
    SCHEMA,
    default_kp_diag,
    load_run,
    npz_bytes,
    result_record,
    run_json_path,
    store_run,
    summarize,
    write_runs_csv,
)

DEFAULT_RUNNER = "tools.closed_loop:fly_docking"

CSV_PERIOD_S = 5.0  # regenerate runs.csv at most this often while the campaign runs
PACKAGES = {  # manifest name -> distribution name
    "numpy": "numpy",
    "scipy": "scipy",
    "numba": "numba",
    "pymavlink": "pymavlink",
    "zenoh": "eclipse-zenoh",
    "matplotlib": "matplotlib",
}

# RunResult's scalar fields, in declaration order (the history dict is not a scalar).


class CampaignError(RuntimeError):
    """A campaign that could not finish (a run failed, a worker died); its finished runs are
    on disk and ``--resume`` completes the rest."""


@dataclass(frozen=True)
class CampaignConfig:
    """What to fly. ``options`` are passed to the runner as keyword arguments (JSON values);
    ``workers`` None means one per core (a local cluster, ``tools.engine``); ``scheduler``
    (``tcp://HOST:PORT``) flies on a running Dask cluster instead."""

    runs: int
    seed: int
    controllers: tuple[str, ...]
    out: Path
    workers: int | None = None
    options: dict[str, Any] = field(default_factory=dict)
    runner: str = DEFAULT_RUNNER
    resume: bool = False
    plots: bool = True
    scheduler: str | None = None


# --------------------------------------------------------------------------- pure helpers


def resolve_runner(spec: str) -> Callable[..., RunResult]:
    """``"package.module:function"`` -> the function."""
    modname, sep, funcname = spec.partition(":")
    if not sep or not modname or not funcname:
        raise ParamError("runner", f"expected 'module:function', got {spec!r}")
    try:
        func = getattr(importlib.import_module(modname), funcname)
    except (ImportError, AttributeError) as exc:
        raise ParamError("runner", f"cannot load {spec!r}: {exc}") from None
    if not callable(func):
        raise ParamError("runner", f"{spec!r} is not callable")
    return func  # type: ignore[no-any-return]


def fly_one(
    runner: str, draw: RunDraw, controller: str, options: dict[str, Any]
) -> tuple[dict[str, Any], bytes]:
    """Worker: fly one run; return its record and its history as .npz bytes (the worker
    writes nothing: the client stores what comes back, :func:`store_run`)."""
    result = resolve_runner(runner)(draw, controller, **options)
    if result.index != draw.index or result.controller != controller:
        raise CampaignError(
            f"runner returned run {result.controller} #{result.index} "
            f"for {controller} #{draw.index}"
        )
    return result_record(result), npz_bytes(result.history)


def fly_draw(
    runner: str, draw: RunDraw, controllers: tuple[str, ...], options: dict[str, Any]
) -> list[tuple[str, tuple[dict[str, Any], bytes] | TaskFailure]]:
    """Worker: fly the laws ``controllers`` of one draw in turn, one task, so that the
    worker's set-up cache (``plant_sim.plant``, the trims and the hose equilibrium of its last
    draws) serves every law after the first; the numbers are the same as each law flown
    alone. Returns each law's outcome in order: :func:`fly_one`'s, or a TaskFailure for a run
    that raised (the draw's other laws are flown all the same)."""
    outs: list[tuple[str, tuple[dict[str, Any], bytes] | TaskFailure]] = []
    for c in controllers:
        try:
            outs.append((c, fly_one(runner, draw, c, options)))
        except Exception as exc:
            outs.append((c, TaskFailure(type(exc).__name__, str(exc), traceback.format_exc())))
    return outs


def store_failure(
    out: Path, controller: str, index: int, root_seed: int, failure: TaskFailure
) -> None:
    """Client: the record of a run that raised, with the worker's traceback. It has no
    ``result``, so :func:`load_run` does not count it and ``--resume`` flies the run again."""
    doc = {
        "schema": SCHEMA,
        "failed": {
            "controller": controller,
            "index": index,
            "root_seed": root_seed,
            "error": str(failure),
            "traceback": failure.traceback,
        },
    }
    atomic_write_text(run_json_path(Path(out), controller, index), json.dumps(doc, indent=1) + "\n")


# --------------------------------------------------------------------------- manifest


def _git(*args: str) -> str | None:
    here = Path(__file__).resolve().parent
    try:
        res = subprocess.run(["git", *args], cwd=here, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip() if res.returncode == 0 else None


def git_revision() -> str:
    """``git rev-parse HEAD`` of the package's checkout, or "unknown"."""
    return _git("rev-parse", "HEAD") or "unknown"


def git_dirty() -> bool | None:
    """Whether tracked files differ from HEAD (None when git is not available)."""
    status = _git("status", "--porcelain", "--untracked-files=no")
    return None if status is None else bool(status)


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name, dist in PACKAGES.items():
        try:
            versions[name] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def build_manifest(
    cfg: CampaignConfig, draws: Sequence[RunDraw], workers: int, engine: str = "local"
) -> dict[str, Any]:
    return {
        "schema": SCHEMA,
        "parameters": {
            "runs": cfg.runs,
            "seed": cfg.seed,
            "controllers": list(cfg.controllers),
            "workers": workers,
            "engine": engine,
            "runner": cfg.runner,
            "options": to_jsonable(cfg.options),
            "kp_diag": list(_kp_diag(cfg.options)),
            "success_error_m": success_radius_m(cfg.options),
            "scenario_resolved": resolved_scenario(cfg.options),
        },
        "draws": [dataclasses.asdict(d) for d in draws],
        "git_revision": git_revision(),
        "git_dirty": git_dirty(),
        "versions": package_versions(),
        "start_time_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def resolved_scenario(options: dict[str, Any]) -> dict[str, Any]:
    """Every parameter of the scenario the runs fly (the runner's ``scenario`` option, else
    the plant's default), as loaded: a campaign reads back whole even if a scenario file
    changes later, and ``--resume`` refuses one that changed in between."""
    from plant_sim.plant import PlantConfig
    from plant_sim.scenario import load_scenario

    name = options.get("scenario") or PlantConfig().scenario
    return dict(to_jsonable(dataclasses.asdict(load_scenario(str(name)))))


def success_radius_m(options: dict[str, Any]) -> float:
    """The docking-success radius of the scenario the runs fly (``contact.success_radius_m``):
    the one the runs' ``success`` used, so the manifest and the figures quote the same."""
    from plant_sim.plant import PlantConfig
    from plant_sim.scenario import load_scenario

    name = options.get("scenario") or PlantConfig().scenario
    return float(load_scenario(str(name)).contact.success_radius_m)


def _kp_diag(options: dict[str, Any]) -> tuple[float, float, float]:
    """K_P for the bound: the runner's ``kp`` option when given, else the FCS default."""
    kp = options.get("kp")
    if kp is None:
        return default_kp_diag()
    try:
        vals = tuple(float(x) for x in kp)
    except (TypeError, ValueError):
        raise ParamError("options.kp", f"expected three numbers, got {kp!r}") from None
    if len(vals) != 3:
        raise ParamError("options.kp", f"expected three numbers, got {len(vals)}")
    return (vals[0], vals[1], vals[2])


# --------------------------------------------------------------------------- the campaign


def validate(cfg: CampaignConfig) -> None:
    """Raise :class:`ParamError` naming the first bad field of ``cfg``."""
    if cfg.runs < 1:
        raise ParamError("runs", f"must be >= 1, got {cfg.runs}")
    if cfg.seed < 0:
        raise ParamError("seed", f"must be >= 0, got {cfg.seed}")
    if not cfg.controllers:
        raise ParamError("controllers", "no controller named")
    for c in cfg.controllers:
        if c not in CONTROLLERS:
            raise ParamError("controllers", f"unknown controller {c!r} (known: {CONTROLLERS})")
    if len(set(cfg.controllers)) != len(cfg.controllers):
        raise ParamError("controllers", f"repeated name in {list(cfg.controllers)}")
    if cfg.workers is not None and cfg.workers < 1:
        raise ParamError("workers", f"must be >= 1, got {cfg.workers}")
    if cfg.workers is not None and cfg.scheduler is not None:
        raise ParamError("workers", "give --workers or --scheduler, not both")
    if cfg.scheduler is not None:
        check_address(cfg.scheduler)
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise ParamError("out", f"{out} exists and is not a directory")
    _kp_diag(cfg.options)
    if not cfg.resume and (out / "manifest.json").exists():
        raise ParamError("out", f"{out} already holds a campaign (use --resume or a new DIR)")
    if cfg.resume and (out / "manifest.json").exists():
        try:
            old = json.loads((out / "manifest.json").read_text())["parameters"]
        except (OSError, ValueError, KeyError, TypeError):
            raise ParamError("out", f"{out / 'manifest.json'} is unreadable") from None
        if old.get("seed") != cfg.seed:
            raise ParamError("seed", f"{cfg.seed} differs from the campaign's {old.get('seed')}")
        if old.get("options") != to_jsonable(cfg.options):
            raise ParamError("options", "differ from the campaign's; resume with the same ones")
        if old.get("runner", DEFAULT_RUNNER) != cfg.runner:
            raise ParamError(
                "runner", f"{cfg.runner} differs from the campaign's {old.get('runner')}"
            )
        if "scenario_resolved" in old and old["scenario_resolved"] != to_jsonable(
            resolved_scenario(cfg.options)
        ):
            raise ParamError("scenario", "its parameters changed since the campaign started")


def collect(out: Path, cfg: CampaignConfig) -> list[dict[str, Any]]:
    """Records of the complete runs among those ``cfg`` names, in (controller, index) order."""
    recs = []
    for c in cfg.controllers:
        for i in range(cfg.runs):
            rec = load_run(out, c, i, cfg.seed)
            if rec is not None:
                recs.append(rec)
    return recs


def run_campaign(
    cfg: CampaignConfig, *, progress: bool = True, engine: Engine | None = None
) -> dict[str, Any]:
    """Fly the campaign ``cfg`` (skipping complete runs when ``cfg.resume``), write its files
    and return the summary. The runs fly on ``engine`` when given (left open: a sweep
    shares one), else on an :class:`~tools.engine.Engine` of ``cfg.workers`` /
    ``cfg.scheduler`` started here and closed at the end; an engine that cannot start is a
    ParamError before anything is written. Results come back to this process, which alone
    writes them, each as it arrives. A run that raises fails alone (its record holds the
    traceback) and the others go on; the campaign then raises :class:`CampaignError`. On
    KeyboardInterrupt the outstanding runs are cancelled, the finished ones stay on disk
    (runs.csv regenerated from them) and the exception propagates."""
    from tqdm import tqdm  # noqa: F401  (the engine's progress bar; fail early if missing)

    validate(cfg)
    t0 = time.perf_counter()
    out = Path(cfg.out)
    draws = [draw_run(cfg.seed, i) for i in range(cfg.runs)]
    done = {(r["controller"], r["index"]) for r in collect(out, cfg)} if cfg.resume else set()
    # Interleave controllers so both results of run i arrive together.
    todo = [(c, i) for i in range(cfg.runs) for c in cfg.controllers if (c, i) not in done]
    own = engine is None and bool(todo)
    if own:
        workers = None if cfg.scheduler else max(1, min(cfg.workers or _cores(), len(todo)))
        engine = Engine(workers=workers, scheduler=cfg.scheduler)
        engine.start()  # EngineError (a ParamError) before anything is written
    try:
        desc: dict[str, Any] = (
            engine.describe() if engine is not None else {"engine": "local", "workers": 0}
        )
        out.mkdir(parents=True, exist_ok=True)
        if cfg.resume:  # temporary files of writes a killed process never finished
            for tmp in [*out.glob("runs/.*.tmp"), *out.glob("histories/.*.tmp")]:
                tmp.unlink(missing_ok=True)
        manifest = build_manifest(cfg, draws, desc["workers"], desc["engine"])
        if cfg.resume and (out / "manifest.json").exists():  # validate() has read it once
            old = json.loads((out / "manifest.json").read_text())
            resumed = [*old.get("resumed_utc", []), manifest["start_time_utc"]]
            manifest["start_time_utc"] = old.get("start_time_utc", manifest["start_time_utc"])
            manifest["resumed_utc"] = resumed
        atomic_write_text(out / "manifest.json", json.dumps(manifest, indent=1) + "\n")
        failures: list[str] = []
        if todo:
            assert engine is not None
            # A summary of an earlier, smaller campaign in DIR would outlive an interruption.
            (out / "summary.json").unlink(missing_ok=True)
            failures = _fly(cfg, out, draws, todo, engine, progress)
    finally:
        if own and engine is not None:
            engine.close()
    records = collect(out, cfg)
    write_runs_csv(out, records)
    if failures:
        first = failures[0]
        if len(failures) > 1:
            first = f"{len(failures)} runs failed (tracebacks in their runs/*.json); {first}"
        raise CampaignError(first)
    missing = len(cfg.controllers) * cfg.runs - len(records)
    if missing:
        raise CampaignError(f"{missing} runs have no complete result files")
    summary = {
        "controllers": summarize(records, cfg.controllers, _kp_diag(cfg.options)),
        "wall_s": round(time.perf_counter() - t0, 3),
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    if cfg.plots:
        from tools.plots import draw_figures

        draw_figures(out)
        summary["wall_s"] = round(time.perf_counter() - t0, 3)
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    return summary


def _fly(
    cfg: CampaignConfig,
    out: Path,
    draws: Sequence[RunDraw],
    todo: Sequence[tuple[str, int]],
    engine: Engine,
    progress: bool,
) -> list[str]:
    """Fly ``todo`` on ``engine``, one task per draw (:func:`fly_draw`: its laws in turn on
    one worker), storing each run as its draw comes back; return the failures' one-line
    descriptions in the order they came. A worker lost mid-draw costs that draw's task,
    flown again elsewhere; nothing is stored before the whole draw is back."""
    laws: dict[int, list[str]] = {}
    for c, i in todo:
        laws.setdefault(i, []).append(c)
    tasks = [(i, (cfg.runner, draws[i], tuple(cs), dict(cfg.options))) for i, cs in laws.items()]
    failures: list[str] = []
    last_csv = time.monotonic()
    clean = False
    try:
        for key, res in engine.map(fly_draw, tasks, progress=progress, desc="campaign",
                                   unit="draw"):  # fmt: skip
            i = cast(int, key)
            outcomes = [(c, res) for c in laws[i]] if isinstance(res, TaskFailure) else res
            for c, r in outcomes:
                if isinstance(r, TaskFailure):
                    store_failure(out, c, i, cfg.seed, r)
                    failures.append(f"run {c} #{i} failed: {r}")
                else:
                    rec, data = r
                    store_run(out, c, i, rec, data)
            if time.monotonic() - last_csv > CSV_PERIOD_S:
                write_runs_csv(out, collect(out, cfg))
                last_csv = time.monotonic()
        clean = True
    except EngineLostError as exc:
        raise CampaignError(f"{exc}; finished runs are kept, --resume flies the rest") from None
    finally:
        if not clean:
            write_runs_csv(out, collect(out, cfg))
    return failures


def _cores() -> int:
    """Cores this process may run on (the affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1
