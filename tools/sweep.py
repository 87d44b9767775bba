"""Parameter sweep: one Monte-Carlo campaign (``tools.campaign``) per value of one scenario
setting, every campaign on the same root seed (so the same per-run draws), and a tidy table and
a figure of the success rates against the value.

The setting is a dotted key of the scenario TOML (``wind.turbulence.sigma_m_s``,
``hose.ei_n_m2``): any field of :class:`plant_sim.scenario.Scenario`'s dataclasses that holds a
number, an integer, a boolean or a string. For each value the base scenario's TOML is read,
the key set (its table created if the file leaves it to the defaults), and the variant written
as a scenario file of its own, which the campaign flies by path and records whole in its
manifest. Every value is checked by the scenario loader itself before anything is written.

Files written into the output directory ``DIR`` (all atomically)::

    sweep.json                      the sweep's parameters, per-value campaign summaries, wall
                                    time and throughput; rewritten after every value
                                    (``complete`` false until the last one is done)
    results.csv                     one row per (value, controller), see :data:`CSV_COLUMNS`
    scenarios/<KEY>=<value>.toml    the variant scenario of each value
    values/<KEY>=<value>/           the campaign of each value (``tools.campaign``'s layout,
                                    without its figures)
    figures/sweep_success.png       success rate against the value, one line per controller,
                                    Wilson 95 % intervals (:func:`tools.stats.wilson_interval`)

Rates in results.csv and the figure are recomputed from each campaign's summary.json: the
number of successes is ``round(rate * runs)``, exact for any rate the campaign computes as a
count over its runs.
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import io
import json
import math
import re
import sys
import tempfile
import time
import tomllib
import types
import typing
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

from link.params import ParamError
from tools.common import atomic_write_bytes, atomic_write_text, to_jsonable
from tools.stats import wilson_interval

SCHEMA = 1  # version of sweep.json's layout
FIGURE = "sweep_success.png"
CSV_COLUMNS = (
    "value",
    "controller",
    "runs",
    "success_rate",
    "success_rate_lo",
    "success_rate_hi",
    "episode_success_rate",
    "episode_success_rate_lo",
    "episode_success_rate_hi",
    "mean_error_m",
    "std_error_m",
    "attempts_mean",
    "time_to_dock_s_p50",
    "closure_m_s_p95",
    "outside_basket",
    "closure_outside_limits",
)
# results.csv columns copied from a campaign summary as they are (left empty when absent)
_COPIED = (
    "mean_error_m",
    "std_error_m",
    "attempts_mean",
    "time_to_dock_s_p50",
    "closure_m_s_p95",
    "outside_basket",
    "closure_outside_limits",
)
# Units spelled by a name's suffix (docs/frames.md, Units), longest first; used when the field's
# metadata gives none.
_SUFFIX_UNITS = (
    ("_n_s_m", "N s/m"),
    ("_n_m_s", "N m s/rad"),
    ("_m_s2", "m/s²"),
    ("_n_m2", "N m²"),
    ("_kg_m", "kg/m"),
    ("_m_s", "m/s"),
    ("_m2", "m²"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_kg", "kg"),
    ("_kt", "kt"),
    ("_hz", "Hz"),
    ("_ms", "ms"),
    ("_us", "µs"),
    ("_m", "m"),
    ("_s", "s"),
    ("_n", "N"),
)
_METADATA_UNITS = {"m^2": "m²", "N m^2": "N m²", "m/s^2": "m/s²", "kg/m^3": "kg/m³"}
_LABEL = {"standard": "standard", "probe": "probe-aware"}
_SAFE = re.compile(r"[^A-Za-z0-9._+-]")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


# --------------------------------------------------------------------------- the setting


@dataclass(frozen=True)
class Setting:
    """A scenario setting addressed by a dotted key: its Python type and its unit."""

    key: str
    kind: type  # float, int, bool or str
    unit: str  # "" when it has none


def _strip_optional(tp: Any) -> Any:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return tp


def unit_from_name(name: str) -> str:
    """The unit a field's name spells with its suffix (``sigma_m_s`` -> ``m/s``), or ""."""
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix) and len(name) > len(suffix):
            return unit
    return ""


def resolve_setting(key: str) -> Setting:
    """The :class:`Setting` a dotted key names in the Scenario dataclasses; ParamError naming
    the key when it names no setting, a table, or a list (a list cannot take one value)."""
    from plant_sim.scenario import Scenario

    parts = key.split(".")
    if not key or any(not p for p in parts):
        raise ParamError("param", f"{key!r} is not a dotted scenario key")
    cls: Any = Scenario
    where = ""
    for i, part in enumerate(parts):
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        if part not in fields:
            table = where or "the scenario"
            raise ParamError(
                key, f"not a scenario setting ({table} has: {', '.join(sorted(fields))})"
            )
        tp = _strip_optional(typing.get_type_hints(cls)[part])
        where = ".".join(parts[: i + 1])
        if i < len(parts) - 1:
            if not (dataclasses.is_dataclass(tp) and isinstance(tp, type)):
                raise ParamError(key, f"{where} is a setting, not a table")
            cls = tp
            continue
        if dataclasses.is_dataclass(tp):
            sub = ", ".join(f.name for f in dataclasses.fields(tp))
            raise ParamError(key, f"is a table, not a setting (it has: {sub})")
        if typing.get_origin(tp) is tuple:
            raise ParamError(key, "is a list; a sweep sets a single number or string")
        if tp not in (float, int, bool, str):
            raise ParamError(key, f"is a {getattr(tp, '__name__', tp)}; a sweep sets one value")
        unit = str(fields[part].metadata.get("unit", "") or "")
        unit = _METADATA_UNITS.get(unit, unit) or unit_from_name(part)
        return Setting(key, tp, unit)
    raise AssertionError("unreachable")


def parse_value(setting: Setting, text: str) -> float | int | bool | str:
    """One sweep value as the setting's type; ParamError naming the key when it does not
    parse (a number must be finite; a boolean is true or false)."""
    t = text.strip()
    if setting.kind is float:
        try:
            v = float(t)
        except ValueError:
            raise ParamError(setting.key, f"not a number: {text!r}") from None
        if not math.isfinite(v):
            raise ParamError(setting.key, f"not a finite number: {text!r}")
        return v
    if setting.kind is int:
        try:
            return int(t)
        except ValueError:
            raise ParamError(setting.key, f"not an integer: {text!r}") from None
    if setting.kind is bool:
        if t.lower() in ("true", "false"):
            return t.lower() == "true"
        raise ParamError(setting.key, f"expected true or false, got {text!r}")
    if not t:
        raise ParamError(setting.key, "empty value")
    return t


def value_label(value: float | int | bool | str) -> str:
    """The value as it names files and table rows: shortest round-trip repr for a number,
    true/false, a string with characters other than ``A-Za-z0-9._+-`` replaced by ``_``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return _SAFE.sub("_", str(value))


# --------------------------------------------------------------------------- TOML


def _toml_key(k: str) -> str:
    return k if _BARE_KEY.match(k) else json.dumps(k, ensure_ascii=False)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # always has '.', 'e' or both: a TOML float
    if isinstance(v, str):
        # JSON's escapes (\" \\ \b \f \n \r \t \uXXXX) are all TOML basic-string escapes.
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def toml_dumps(table: dict[str, Any], header: str = "") -> str:
    """TOML text of a table of tables, numbers, booleans, strings and lists (what scenario
    files hold); checked to read back equal with tomllib."""
    lines = [f"# {ln}" if ln else "#" for ln in header.splitlines()]

    def emit(tbl: dict[str, Any], path: list[str]) -> None:
        scalars = [(k, v) for k, v in tbl.items() if not isinstance(v, dict)]
        subs = [(k, v) for k, v in tbl.items() if isinstance(v, dict)]
        if path and (scalars or not subs):
            if lines:
                lines.append("")
            lines.append("[" + ".".join(_toml_key(p) for p in path) + "]")
        for k, v in scalars:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
        for k, v in subs:
            emit(v, [*path, k])

    emit(table, [])
    text = "\n".join(lines) + "\n"
    if tomllib.loads(text) != table:
        raise RuntimeError("TOML writer: the text does not read back as the table")
    return text


# --------------------------------------------------------------------------- the plan


@dataclass(frozen=True)
class SweepConfig:
    """What to sweep. ``values`` are the texts given on the command line; ``max_attempts``
    is passed to the runner (option ``max_attempts``) only when > 1."""

    scenario: str  # a shipped name or the path of a .toml file
    key: str
    values: tuple[str, ...]
    controllers: tuple[str, ...]
    runs: int
    out: Path
    seed: int = 0
    max_attempts: int = 1
    workers: int | None = None
    max_time_s: float | None = None
    runner: str | None = None
    resume: bool = False
    servos: bool = False  # the plant's primary servos and the FCS set for them (runner option)


@dataclass(frozen=True)
class Variant:
    value: float | int | bool | str
    label: str
    toml_text: str
    scenario_file: Path  # DIR/scenarios/<KEY>=<label>.toml
    campaign_dir: Path  # DIR/values/<KEY>=<label>


@dataclass(frozen=True)
class Plan:
    cfg: SweepConfig
    setting: Setting
    base_name: str
    variants: tuple[Variant, ...]


def base_scenario_file(scenario: str) -> tuple[Path, str]:
    """(TOML file, scenario name) of a shipped name or a path; ParamError as the loader
    raises it for an unknown name or a bad file."""
    from plant_sim.scenario import load_scenario

    sc = load_scenario(scenario)  # an unknown name, a missing or bad file: one line
    if scenario.endswith(".toml"):
        return Path(scenario), sc.name
    path = Path(str(resources.files("plant_sim") / "data" / "scenarios" / f"{scenario}.toml"))
    return path, sc.name


def _with_value(table: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    out = copy.deepcopy(table)
    node = out
    parts = key.split(".")
    for p in parts[:-1]:
        child = node.setdefault(p, {})
        if not isinstance(child, dict):
            raise ParamError(key, f"{p} is a value in the scenario file, not a table")
        node = child
    node[parts[-1]] = value
    return out


def _sweep_options(cfg: SweepConfig, scenario_file: Path) -> dict[str, Any]:
    opts: dict[str, Any] = {}
    if cfg.max_time_s is not None:
        opts["max_time_s"] = cfg.max_time_s
    if cfg.max_attempts > 1:  # a runner that predates attempts does not take the option
        opts["max_attempts"] = cfg.max_attempts
    if cfg.servos:
        opts["servos"] = True
    opts["scenario"] = str(scenario_file)
    return opts


def campaign_config(plan: Plan, v: Variant) -> Any:
    """The :class:`tools.campaign.CampaignConfig` of one value (no figures)."""
    from tools.campaign import DEFAULT_RUNNER, CampaignConfig

    cfg = plan.cfg
    return CampaignConfig(
        runs=cfg.runs,
        seed=cfg.seed,
        controllers=tuple(cfg.controllers),
        out=v.campaign_dir,
        workers=cfg.workers,
        options=_sweep_options(cfg, v.scenario_file),
        runner=cfg.runner or DEFAULT_RUNNER,
        resume=cfg.resume,
        plots=False,
    )


def prepare(cfg: SweepConfig) -> Plan:
    """Check everything and build every variant scenario, writing nothing: ParamError names
    the first bad field (a controller, the key, a value the loader refuses, the directory)."""
    from plant_sim.scenario import load_flyable_scenario
    from tools.campaign import resolve_runner, validate
    from tools.closed_loop import CONTROLLERS

    if cfg.runs < 1:
        raise ParamError("runs", f"must be >= 1, got {cfg.runs}")
    if cfg.seed < 0:
        raise ParamError("seed", f"must be >= 0, got {cfg.seed}")
    if cfg.max_attempts < 1:
        raise ParamError("max_attempts", f"must be >= 1, got {cfg.max_attempts}")
    if not cfg.controllers:
        raise ParamError("controllers", "no controller named")
    for c in cfg.controllers:
        if c not in CONTROLLERS:
            raise ParamError(
                "controllers", f"unknown controller {c!r} (known: {', '.join(CONTROLLERS)})"
            )
    if cfg.runner is not None:
        resolve_runner(cfg.runner)  # a runner that does not load: one line, before any file
    if not cfg.values:
        raise ParamError("param", f"no value given for {cfg.key}")
    setting = resolve_setting(cfg.key)
    base_file, base_name = base_scenario_file(cfg.scenario)
    with base_file.open("rb") as fh:
        base_table = tomllib.load(fh)  # the loader has just read it: it parses
    values = [parse_value(setting, t) for t in cfg.values]
    for i, v in enumerate(values):
        if v in values[:i]:
            raise ParamError(cfg.key, f"repeated value {cfg.values[i]!r}")
    labels = [value_label(v) for v in values]
    if len(set(labels)) != len(labels):
        raise ParamError(cfg.key, f"two values name the same file: {labels}")

    out = Path(cfg.out)
    variants = []
    with tempfile.TemporaryDirectory(prefix="aar-sweep-") as tmp:
        for v, label in zip(values, labels, strict=True):
            table = _with_value(base_table, cfg.key, v)
            if cfg.key != "name":
                table["name"] = f"{base_name}[{cfg.key}={label}]"
            header = (
                f"Scenario {base_name!r} with {cfg.key} = {label}, written by aar sweep.\n"
                "Every other value is the base scenario's; its file cites their sources."
            )
            text = toml_dumps(table, header)
            # The loader itself judges the value (type, bounds, cross-checks, a tanker the
            # helicopter can fly with), on a copy outside DIR, named as the base so that its
            # message reads base.<key>.
            probe = Path(tmp) / f"{_SAFE.sub('_', base_name) or 'scenario'}.toml"
            probe.write_text(text)
            try:
                load_flyable_scenario(str(probe))
            except ParamError as exc:
                raise ParamError(exc.field, f"{exc.message} (sweep value {label})") from None
            stem = f"{cfg.key}={label}"
            variants.append(
                Variant(
                    value=v,
                    label=label,
                    toml_text=text,
                    scenario_file=(out / "scenarios" / f"{stem}.toml").absolute(),
                    campaign_dir=out / "values" / stem,
                )
            )
    plan = Plan(cfg, setting, base_name, tuple(variants))
    _check_out(plan)
    for variant in plan.variants:
        validate(campaign_config(plan, variant))
    return plan


def _check_out(plan: Plan) -> None:
    cfg = plan.cfg
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise ParamError("out", f"{out} exists and is not a directory")
    doc_path = out / "sweep.json"
    held = doc_path.exists() or (out / "values").exists()
    if held and not cfg.resume:
        raise ParamError("out", f"{out} already holds a sweep (use --resume or a new DIR)")
    if not cfg.resume:
        return
    if doc_path.exists():
        try:
            old = json.loads(doc_path.read_text())
        except (OSError, ValueError):
            raise ParamError("out", f"{doc_path} is unreadable") from None
        checks = (("key", cfg.key), ("scenario", cfg.scenario), ("seed", cfg.seed),
                  ("servos", cfg.servos))  # fmt: skip
        for name, now in checks:
            if old.get(name, False if name == "servos" else None) != now:
                raise ParamError(
                    name, f"{now!r} differs from the sweep's {old.get(name)!r} in {out}"
                )
    for v in plan.variants:
        if v.scenario_file.exists() and v.scenario_file.read_text() != v.toml_text:
            raise ParamError(
                "scenario",
                f"{v.scenario_file.name} in {out} differs from the base scenario with this "
                "value; resume with the scenario the sweep started with",
            )


# --------------------------------------------------------------------------- results


def _successes(rate: float, runs: int) -> int:
    return int(round(rate * runs))


def result_rows(per_value: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows of results.csv (dicts keyed by :data:`CSV_COLUMNS`; None = empty)."""
    rows = []
    for entry in per_value:
        for c, s in entry["summary"].items():
            runs = int(s.get("runs") or 0)
            row: dict[str, Any] = dict.fromkeys(CSV_COLUMNS)
            row.update(value=entry["label"], controller=c, runs=runs)
            for rate_key in ("success_rate", "episode_success_rate"):
                rate = s.get(rate_key)
                if rate is None or runs < 1:
                    continue
                lo, hi = wilson_interval(_successes(rate, runs), runs)
                row[rate_key] = rate
                row[f"{rate_key}_lo"] = lo
                row[f"{rate_key}_hi"] = hi
            for k in _COPIED:
                row[k] = s.get(k)
            rows.append(row)
    return rows


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_results_csv(out: Path, rows: list[dict[str, Any]]) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([_csv_cell(r[c]) for c in CSV_COLUMNS])
    path = Path(out) / "results.csv"
    atomic_write_text(path, buf.getvalue())
    return path


def draw_sweep_figure(out: Path, doc: dict[str, Any]) -> Path:
    """figures/sweep_success.png from sweep.json's content: first-pass success rate against
    the value per controller (solid, Wilson 95 % error bars), the episode rate dashed when
    the campaigns report it. The series at one value are spread by 1 % of the axis (of one
    category's width for a non-numeric setting) so that their bars do not hide each other."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    key, unit = doc["key"], doc.get("unit") or ""
    entries = doc["per_value"]
    numeric = all(
        isinstance(e["value"], int | float) and not isinstance(e["value"], bool) for e in entries
    )
    xs = [float(e["value"]) if numeric else float(i) for i, e in enumerate(entries)]
    span = (max(xs) - min(xs)) if numeric and len(xs) > 1 else 1.0
    controllers = list(doc["controllers"])
    has_episode = any(
        s.get("episode_success_rate") is not None for e in entries for s in e["summary"].values()
    )
    kinds = ("success_rate", "episode_success_rate") if has_episode else ("success_rate",)
    n_series = len(controllers) * len(kinds)
    fig = Figure(figsize=(8.6, 4.6))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for j, c in enumerate(controllers):
        color = f"C{j}"
        for m, (rate_key, style, what) in enumerate(
            (
                ("success_rate", "-", "first pass"),
                ("episode_success_rate", "--", f"within {doc.get('max_attempts', 1)} attempts"),
            )[: len(kinds)]
        ):
            shift = 0.01 * span * (j * len(kinds) + m - (n_series - 1) / 2.0)
            px, py, lo_err, hi_err = [], [], [], []
            for x, e in zip(xs, entries, strict=True):
                s = e["summary"].get(c, {})
                rate, runs = s.get(rate_key), int(s.get("runs") or 0)
                if rate is None or runs < 1:
                    continue
                lo, hi = wilson_interval(_successes(rate, runs), runs)
                px.append(x + shift)
                py.append(100.0 * rate)
                lo_err.append(100.0 * max(0.0, rate - lo))
                hi_err.append(100.0 * max(0.0, hi - rate))
            if not px:
                continue
            ax.errorbar(
                px,
                py,
                yerr=[lo_err, hi_err],
                fmt="o" + style,
                color=color,
                capsize=3,
                markersize=4,
                alpha=1.0 if style == "-" else 0.75,
                label=f"{_LABEL.get(c, c)}, {what}",
            )
    xlabel = f"{key} [{unit}]" if unit else key
    ax.set_xlabel(xlabel)
    ax.set_ylabel("docking success [%]")
    ax.set_ylim(-3.0, 103.0)
    if not numeric:
        ax.set_xticks(xs, [e["label"] for e in entries])
    ax.grid(True, alpha=0.3)
    if not numeric:
        ax.set_xlim(-0.5, len(xs) - 0.5)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(
        f"Docking success against {xlabel}\nscenario {doc['base_scenario']}, "
        f"{doc['runs']} runs per point (seed {doc['seed']}), Wilson 95 % intervals",
        fontsize=10,
    )
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, metadata={"Software": None})
    path = Path(out) / "figures" / FIGURE
    atomic_write_bytes(path, buf.getvalue())
    return path


# --------------------------------------------------------------------------- the sweep


def _progress_line(doc: dict[str, Any], k: int, entry: dict[str, Any]) -> str:
    parts = []
    for c, s in entry["summary"].items():
        rate, err = s.get("success_rate"), s.get("mean_error_m")
        pct = "n/a" if rate is None else f"{100.0 * rate:.0f} %"
        mean = "n/a" if err is None else f"{err:.3f} m"
        parts.append(f"{c} {pct} ({mean})")
    return (
        f"sweep {k}/{len(doc['values'])} {doc['key']}={entry['label']}: "
        f"{', '.join(parts)}; {entry['wall_s']:.1f} s"
    )


def _write_doc(out: Path, doc: dict[str, Any]) -> None:
    atomic_write_text(out / "sweep.json", json.dumps(to_jsonable(doc), indent=1) + "\n")


def run_sweep(cfg: SweepConfig, *, progress: bool = True) -> dict[str, Any]:
    """Fly the sweep ``cfg`` and return sweep.json's content. ParamError (before anything is
    written) for bad input; a campaign's CampaignError or KeyboardInterrupt propagates, the
    finished values and runs staying on disk for ``resume``."""
    from plant_sim.scenario import load_scenario
    from tools.campaign import collect, git_revision, run_campaign

    plan = prepare(cfg)
    t0 = time.perf_counter()
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    for v in plan.variants:
        atomic_write_text(v.scenario_file, v.toml_text)
        load_scenario(str(v.scenario_file))  # the file the campaign flies, as it flies it
    doc: dict[str, Any] = {
        "schema": SCHEMA,
        "key": cfg.key,
        "unit": plan.setting.unit,
        "scenario": cfg.scenario,
        "base_scenario": plan.base_name,
        "values": [v.value for v in plan.variants],
        "controllers": list(cfg.controllers),
        "runs": cfg.runs,
        "seed": cfg.seed,
        "max_attempts": cfg.max_attempts,
        "max_time_s": cfg.max_time_s,
        "servos": cfg.servos,
        "workers": cfg.workers,
        "runner": cfg.runner,
        "git_revision": git_revision(),
        "start_time_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "complete": False,
        "per_value": [],
        "runs_total": len(plan.variants) * len(cfg.controllers) * cfg.runs,
        "runs_flown": 0,
        "wall_s": 0.0,
        "runs_per_s": None,
    }
    _write_doc(out, doc)
    for k, v in enumerate(plan.variants, start=1):
        ccfg = campaign_config(plan, v)
        had = len(collect(v.campaign_dir, ccfg)) if cfg.resume else 0
        t_v = time.perf_counter()
        run_campaign(ccfg, progress=progress)
        summary = json.loads((v.campaign_dir / "summary.json").read_text())
        entry = {
            "value": v.value,
            "label": v.label,
            "campaign": str(v.campaign_dir.relative_to(out)),
            "scenario_file": f"scenarios/{v.scenario_file.name}",
            "summary": summary["controllers"],
            "wall_s": round(time.perf_counter() - t_v, 3),
        }
        doc["per_value"].append(entry)
        doc["runs_flown"] += len(cfg.controllers) * cfg.runs - had
        doc["wall_s"] = round(time.perf_counter() - t0, 3)
        write_results_csv(out, result_rows(doc["per_value"]))
        _write_doc(out, doc)
        if progress:
            print(_progress_line(doc, k, entry), file=sys.stderr, flush=True)
    draw_sweep_figure(out, doc)
    doc["complete"] = True
    doc["wall_s"] = round(time.perf_counter() - t0, 3)
    doc["runs_per_s"] = round(doc["runs_flown"] / doc["wall_s"], 3) if doc["wall_s"] else None
    _write_doc(out, doc)
    return doc
