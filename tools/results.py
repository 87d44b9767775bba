"""The results format of a campaign directory, written by ``tools.campaign`` and read by
``tools.plots``, ``tools.sweep`` and anyone auditing a campaign: the file layout, the per-run
record (every scalar field of :class:`tools.closed_loop.RunResult`), its JSON and CSV forms,
the history archive, and the per-controller statistics (:func:`summarize`). The layout is
described in ``tools.campaign``'s module docstring; :data:`SCHEMA` versions it.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import hashlib
import io
import json
import math
import zipfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tools.closed_loop import RunResult
from tools.common import atomic_write_bytes, atomic_write_text
from tools.stats import wilson_interval

SCHEMA = 1  # version of the per-run JSON and manifest layout

RESULT_FIELDS = tuple(f.name for f in dataclasses.fields(RunResult) if f.name != "history")
_VECTOR_FIELDS = ("delta0_m", "error_N_m")  # 3-tuples, one CSV column per component
_BOOL_FIELDS = ("docked", "success", "inside_basket")
_INT_FIELDS = ("index", "root_seed", "attempts")
_STR_FIELDS = ("controller",)
# the closure rates at contact a receiver pilot keeps (m/s; docs/turbulence.md, "The laws"):
# slower, the coupling may not latch; faster, the hose whips
CLOSURE_LIMITS_M_S = (0.5, 2.6)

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
    """K_P diagonal the FCS ships with (``fcs/data/fcs.toml``, outer.kp; docs/design.md "Gains")."""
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
    lo, hi = CLOSURE_LIMITS_M_S
    closure_out = sum(not (lo <= c <= hi) for c in closure)
    return {
        "success_wilson95": list(wilson_interval(first, n)) if n else None,
        "episode_success_rate": (epi / n) if n else None,
        "episode_wilson95": list(wilson_interval(epi, n)) if n else None,
        "attempts_mean": float(np.mean(att)) if n else None,
        "time_to_dock_s_p50": float(np.percentile(t_dock, 50)) if t_dock else None,
        "closure_m_s_p95": float(np.percentile(closure, 95)) if closure else None,
        "outside_basket": int(outside),
        "closure_outside_limits": int(closure_out),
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
