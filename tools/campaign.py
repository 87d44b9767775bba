"""Monte-Carlo docking campaign: fly every controller on the same per-run draws, in parallel
on the Dask engine (``tools.engine``: a local cluster or a running one), and keep the
results as files that survive an interruption.

Run ``i`` of root seed ``S`` is ``plant_sim.runs.draw_run(S, i)`` for every controller. The
docking itself is flown by a *runner*, a function ``runner(draw, controller, **options) ->
RunResult`` named ``"module:function"`` (default :data:`DEFAULT_RUNNER`, the in-process
closed loop); it is resolved by name inside each worker, so any function importable there
will do. Workers return each run's record and history bytes (:func:`fly_one`); this
process alone writes the files, so workers need no shared file system.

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

import csv
import dataclasses
import functools
import hashlib
import importlib
import importlib.metadata
import io
import json
import math
import os
import platform
import subprocess
import time
import zipfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, cast

import numpy as np

from link.params import ParamError
from plant_sim.runs import RunDraw, draw_run
from tools.closed_loop import CONTROLLERS, RunResult
from tools.common import atomic_write_bytes, atomic_write_text, to_jsonable
from tools.engine import Engine, EngineLostError, TaskFailure, check_address
from tools.stats import wilson_interval

DEFAULT_RUNNER = "tools.closed_loop:fly_docking"
SUCCESS_ERROR_M = 0.2  # DESIGN.md: success when the docking error is <= 0.2 m
SCHEMA = 1  # version of the per-run JSON and manifest layout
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
RESULT_FIELDS = tuple(f.name for f in dataclasses.fields(RunResult) if f.name != "history")
_VECTOR_FIELDS = ("delta0_m", "error_N_m")  # 3-tuples, one CSV column per component
_BOOL_FIELDS = ("docked", "success", "inside_basket")
_INT_FIELDS = ("index", "root_seed", "attempts")
_STR_FIELDS = ("controller",)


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


# --------------------------------------------------------------------------- file layout


def run_stem(controller: str, index: int) -> str:
    return f"{controller}_{index:04d}"


def run_json_path(out: Path, controller: str, index: int) -> Path:
    return Path(out) / "runs" / f"{run_stem(controller, index)}.json"


def history_path(out: Path, controller: str, index: int) -> Path:
    return Path(out) / "histories" / f"{run_stem(controller, index)}.npz"


def csv_columns() -> list[str]:
    cols: list[str] = []
    for name in RESULT_FIELDS:
        if name in _VECTOR_FIELDS:
            cols += [f"{name}_{k}" for k in range(3)]
        else:
            cols.append(name)
    return cols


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


def result_record(result: RunResult) -> dict[str, Any]:
    """Every scalar field of ``result`` as plain JSON values (3-tuples as lists)."""
    rec: dict[str, Any] = {}
    for name in RESULT_FIELDS:
        v = getattr(result, name)
        if name in _VECTOR_FIELDS:
            rec[name] = [float(x) for x in v]
        elif name in _BOOL_FIELDS:
            rec[name] = bool(v)
        elif name in _INT_FIELDS:
            rec[name] = int(v)
        elif name in _STR_FIELDS:
            rec[name] = str(v)
        else:
            rec[name] = float(v)
    return rec


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """A compressed .npz (readable by ``numpy.load``) whose bytes depend only on the arrays:
    numpy's own ``savez_compressed`` stamps the current time into the zip entries."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                arr = np.ascontiguousarray(np.asarray(arrays[name]))
                np.lib.format.write_array(fh, arr, allow_pickle=False)
    return buf.getvalue()


@functools.cache
def _fcs_gains() -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    from fcs.params import load_params

    outer = load_params().outer
    return tuple(map(float, outer.kp)), tuple(map(float, outer.kd))  # type: ignore[return-value]


def default_kp_diag() -> tuple[float, float, float]:
    """K_P diagonal the FCS ships with (``fcs/data/fcs.toml``, outer.kp; DESIGN.md "Gains")."""
    return _fcs_gains()[0]


def error_bound_m(delta_D: float, delta_R: float, kp_diag: Sequence[float]) -> float:
    """The paper's ultimate bound on ||e|| (eq. 16, Corollary 1), (δ_D + δ_R)/σ_min(K_P), as
    ``fcs.bound`` computes it (its K_D, which this bound does not use, is the FCS default).
    NaN when a δ is not finite."""
    from fcs.bound import docking_bound

    if not (math.isfinite(delta_D) and math.isfinite(delta_R)):
        return math.nan
    return docking_bound(kp_diag, _fcs_gains()[1], delta_D, delta_R).e_norm_bound_m


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def summarize(
    records: Iterable[dict[str, Any]],
    controllers: Sequence[str],
    kp_diag: Sequence[float] | None = None,
) -> dict[str, dict[str, Any]]:
    """Per-controller statistics of finished runs (see module doc). ``records`` as returned by
    :func:`result_record` / :func:`read_runs_csv`; ``kp_diag`` None means
    :func:`default_kp_diag`. A controller without runs gets None statistics and 0 counts."""
    if kp_diag is None:
        kp_diag = default_kp_diag()
    by_ctrl: dict[str, list[dict[str, Any]]] = {c: [] for c in controllers}
    for r in records:
        if r["controller"] in by_ctrl:
            by_ctrl[r["controller"]].append(r)
    out: dict[str, dict[str, Any]] = {}
    for c in controllers:
        rs = sorted(by_ctrl[c], key=lambda r: r["index"])
        n = len(rs)
        err = np.array([r["error_m"] for r in rs], dtype=float)
        dD = max((float(r["delta_D_m_s2"]) for r in rs), default=0.0)
        dR = max((float(r["delta_R_m_s2"]) for r in rs), default=0.0)
        bound = error_bound_m(dD, dR, kp_diag)
        emax = np.array([r["e_norm_max_m"] for r in rs], dtype=float)
        out[c] = {
            "runs": n,
            "mean_error_m": _finite_or_none(float(err.mean())) if n else None,
            "std_error_m": (
                _finite_or_none(float(err.std(ddof=1))) if n > 1 else (0.0 if n else None)
            ),
            "success_rate": (
                sum(bool(r["success"]) and int(r.get("attempts", 1) or 1) == 1 for r in rs) / n
            )
            if n
            else None,
            "delta_D": _finite_or_none(dD),
            "delta_R": _finite_or_none(dR),
            "bound_m": _finite_or_none(bound),
            "max_e_norm_m": _finite_or_none(float(emax.max())) if n else None,
            "bound_violations": int(np.sum(~(emax <= bound))) if n else 0,
            **_episode_stats(rs),
        }
    return out


def _episode_stats(rs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Attempts and episodes (``aar campaign --max-attempts``): ``success_rate`` stays the
    first-pass rate (docked within the success radius on the first attempt); an episode
    succeeds when it docks within the radius in any attempt. Records of campaigns flown
    before attempts were counted read as one attempt each."""
    n = len(rs)
    att = [int(r.get("attempts", 1) or 1) for r in rs]
    first = sum(bool(r["success"]) and a == 1 for r, a in zip(rs, att, strict=True))
    epi = sum(bool(r["success"]) for r in rs)
    docked = [r for r in rs if bool(r.get("docked", True))]
    t_dock = [float(r["docking_time_s"]) for r in docked if "docking_time_s" in r]
    closure = [float(r["closure_rate_m_s"]) for r in docked if "closure_rate_m_s" in r]
    outside = sum(not bool(r.get("inside_basket", True)) for r in docked)
    return {
        "success_wilson95": list(wilson_interval(first, n)) if n else None,
        "episode_success_rate": (epi / n) if n else None,
        "episode_wilson95": list(wilson_interval(epi, n)) if n else None,
        "attempts_mean": float(np.mean(att)) if n else None,
        "time_to_dock_s_p50": float(np.percentile(t_dock, 50)) if t_dock else None,
        "closure_m_s_p95": float(np.percentile(closure, 95)) if closure else None,
        "outside_basket": int(outside),
        "docked": len(docked),
    }


# --------------------------------------------------------------------------- result files


def write_runs_csv(out: Path, records: Iterable[dict[str, Any]]) -> Path:
    """runs.csv from ``records`` (sorted by controller order of appearance, then index)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(csv_columns())
    for r in records:
        row: list[Any] = []
        for name in RESULT_FIELDS:
            v = r[name]
            if name in _VECTOR_FIELDS:
                row += [repr(float(x)) for x in v]
            elif isinstance(v, bool):
                row.append("true" if v else "false")
            elif isinstance(v, float):
                row.append(repr(v))
            else:
                row.append(v)
        w.writerow(row)
    path = Path(out) / "runs.csv"
    atomic_write_text(path, buf.getvalue())
    return path


def read_runs_csv(path: Path) -> list[dict[str, Any]]:
    """The records of a runs.csv, typed back as :func:`result_record` gives them."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    recs = []
    for row in rows:
        rec: dict[str, Any] = {}
        for name in RESULT_FIELDS:
            if name in _VECTOR_FIELDS:
                rec[name] = [float(row[f"{name}_{k}"]) for k in range(3)]
            elif name in _BOOL_FIELDS:
                rec[name] = row[name] == "true"
            elif name in _INT_FIELDS:
                rec[name] = int(row[name])
            elif name in _STR_FIELDS:
                rec[name] = row[name]
            else:
                rec[name] = float(row[name])
        recs.append(rec)
    return recs


def load_run(out: Path, controller: str, index: int, root_seed: int) -> dict[str, Any] | None:
    """The record of a finished run, or None unless its JSON parses, names this run and its
    history file exists with the recorded size (a complete run)."""
    p = run_json_path(out, controller, index)
    try:
        doc = json.loads(p.read_text())
        rec = doc["result"]
        if (
            doc.get("schema") != SCHEMA
            or rec["controller"] != controller
            or rec["index"] != index
            or rec["root_seed"] != root_seed
            or any(name not in rec for name in RESULT_FIELDS)
        ):
            return None
        h = Path(out) / doc["history"]["file"]
        if h.stat().st_size != int(doc["history"]["bytes"]):
            return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return rec  # type: ignore[no-any-return]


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


def store_run(out: Path, controller: str, index: int, rec: dict[str, Any], data: bytes) -> None:
    """Client: write a finished run's history, then its JSON (both atomic), so a JSON that
    exists names a complete run."""
    hpath = history_path(Path(out), controller, index)
    atomic_write_bytes(hpath, data)
    doc = {
        "schema": SCHEMA,
        "result": rec,
        "history": {
            "file": f"histories/{hpath.name}",
            "bytes": len(data),
            "sha256": hashlib.sha256(data).hexdigest(),
        },
    }
    atomic_write_text(run_json_path(Path(out), controller, index), json.dumps(doc, indent=1) + "\n")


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
            "success_error_m": SUCCESS_ERROR_M,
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
    """Fly ``todo`` on ``engine``, storing each run as it comes back; return the failures'
    one-line descriptions in the order they came."""
    tasks = [((c, i), (cfg.runner, draws[i], c, dict(cfg.options))) for c, i in todo]
    failures: list[str] = []
    last_csv = time.monotonic()
    clean = False
    try:
        for key, res in engine.map(fly_one, tasks, progress=progress, desc="campaign"):
            c, i = cast(tuple[str, int], key)
            if isinstance(res, TaskFailure):
                store_failure(out, c, i, cfg.seed, res)
                failures.append(f"run {c} #{i} failed: {res}")
            else:
                rec, data = res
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
