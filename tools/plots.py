"""The paper's campaign figures (§VI, Figs. 5-8), redrawn from a campaign's result files alone
(runs.csv, summary.json, manifest.json, histories/*.npz); nothing is simulated here.

    fig5_error_trajectories.png  probe tip minus drogue, lateral (E) and vertical (D)
                                 components against time, both controllers, one sample run
    fig6_docking_error.png       ||x_P - x_D|| against time, one sample run per controller,
                                 the success radius (the manifest's), the docking instant
                                 marked
    fig7_error_histograms.png    histograms of the docking error per controller
    fig8_error_norm_bound.png    ||e(t)|| of every run against the bound (dashed), one panel
                                 per controller

The sample run of Figs. 5 and 6 is the lowest run index that every controller has finished
(run 0 for a complete campaign) unless one is named (``aar plots DIR --run I``). Figures go
through matplotlib's Agg canvas (no display, no pyplot state) and are written atomically into
``DIR/figures/``.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tools.common import atomic_write_bytes
from tools.results import history_path, read_runs_csv, summarize

FIGURES = (
    "fig5_error_trajectories.png",
    "fig6_docking_error.png",
    "fig7_error_histograms.png",
    "fig8_error_norm_bound.png",
)
_DPI = 120
_LABEL = {"standard": "standard", "probe": "probe-aware", "predictive": "predictive"}


class PlotError(RuntimeError):
    """The directory does not hold the result files a figure needs."""


def _label(controller: str) -> str:
    return _LABEL.get(controller, controller)


def load_results(out: Path) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """(run records from runs.csv, per-controller summary, controllers in campaign order)."""
    out = Path(out)
    csv_path = out / "runs.csv"
    if not csv_path.is_file():
        raise PlotError(f"{csv_path} not found: not a campaign directory")
    records = read_runs_csv(csv_path)
    controllers: list[str] = []
    kp = None
    man = out / "manifest.json"
    if man.is_file():
        params = json.loads(man.read_text())["parameters"]
        controllers = list(params["controllers"])
        kp = params.get("kp_diag")
    for r in records:
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    summ_path = out / "summary.json"
    if summ_path.is_file():
        summary = json.loads(summ_path.read_text())["controllers"]
    else:  # an interrupted campaign: the statistics of the runs it finished
        summary = summarize(records, controllers, kp)
    return records, summary, controllers


def success_radius_m(out: Path) -> float | None:
    """The docking-success radius the campaign's runs used (its manifest's
    ``success_error_m``, from the scenario), or None without a manifest (no line drawn)."""
    man = Path(out) / "manifest.json"
    if not man.is_file():
        return None
    value = json.loads(man.read_text())["parameters"].get("success_error_m")
    return None if value is None else float(value)


def _history(out: Path, controller: str, index: int) -> dict[str, np.ndarray] | None:
    p = history_path(out, controller, index)
    if not p.is_file():
        return None
    with np.load(p, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI, metadata={"Software": None})
    atomic_write_bytes(path, buf.getvalue())
    return path


def _sample_index(records: list[dict[str, Any]], controllers: list[str]) -> int | None:
    sets = [{r["index"] for r in records if r["controller"] == c} for c in controllers]
    common = set.intersection(*sets) if sets else set()
    return min(common) if common else None


def _no_data(ax: Any, what: str) -> None:
    ax.text(
        0.5, 0.5, f"no {what} in the result files", ha="center", va="center", transform=ax.transAxes
    )


def fig5_error_trajectories(
    out: Path, records: list[dict[str, Any]], controllers: list[str], idx: int | None
) -> Figure:
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_y, ax_z = fig.subplots(2, 1, sharex=True)
    drawn = False
    for c in controllers:
        h = _history(out, c, idx) if idx is not None else None
        if h is None or "p_PD_N_m" not in h or "t_s" not in h:
            continue
        ax_y.plot(h["t_s"], h["p_PD_N_m"][:, 1], label=_label(c))
        ax_z.plot(h["t_s"], h["p_PD_N_m"][:, 2], label=_label(c))
        drawn = True
    if not drawn:
        _no_data(ax_y, "probe-drogue histories")
    ax_y.set_ylabel("Y_P - Y_D (m, east)")
    ax_z.set_ylabel("Z_P - Z_D (m, down)")
    ax_z.set_xlabel("time (s)")
    for ax in (ax_y, ax_z):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.grid(True, alpha=0.3)
    if drawn:
        ax_y.legend()
    fig.suptitle(f"Fig. 5: probe-drogue error, run {idx}")
    return fig


def fig6_docking_error(
    out: Path,
    records: list[dict[str, Any]],
    controllers: list[str],
    idx: int | None,
    success_m: float | None,
) -> Figure:
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.subplots()
    by_key = {(r["controller"], r["index"]): r for r in records}
    drawn = False
    for c in controllers:
        h = _history(out, c, idx) if idx is not None else None
        if h is None or "p_PD_N_m" not in h or "t_s" not in h:
            continue
        (line,) = ax.plot(h["t_s"], np.linalg.norm(h["p_PD_N_m"], axis=1), label=_label(c))
        r = by_key[(c, idx)]
        if r["docked"]:
            ax.plot([r["docking_time_s"]], [r["error_m"]], "o", color=line.get_color())
        drawn = True
    if not drawn:
        _no_data(ax, "probe-drogue histories")
    if success_m is not None:
        ax.axhline(success_m, color="k", ls="--", lw=1.0, label=f"{success_m} m")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("||x_P - x_D|| (m)")
    ax.set_yscale("log")
    ax.set_ylim(bottom=0.01)  # below 1 cm the log scale only shows the contact itself
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"Fig. 6: docking error against time, run {idx} (o: docking instant)")
    return fig


def fig7_error_histograms(
    out: Path, records: list[dict[str, Any]], controllers: list[str], success_m: float | None
) -> Figure:
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.subplots()
    errs = {
        c: np.array([r["error_m"] for r in records if r["controller"] == c]) for c in controllers
    }
    allv = np.concatenate([v for v in errs.values() if v.size] or [np.zeros(1)])
    allv = allv[np.isfinite(allv)]
    hi = max(float(allv.max()) if allv.size else 0.0, 2 * (success_m or 0.0)) * 1.05
    bins = np.linspace(0.0, hi, 21)
    for c in controllers:
        v = errs[c][np.isfinite(errs[c])]
        ax.hist(v, bins=list(bins), alpha=0.55, label=f"{_label(c)} (n={v.size})")
    if success_m is not None:
        ax.axvline(success_m, color="k", ls="--", lw=1.0, label=f"{success_m} m")
    ax.set_xlabel("docking error ||x_P - x_D|| (m)")
    ax.set_ylabel("runs")
    ax.legend()
    ax.set_title("Fig. 7: docking error at contact")
    return fig


def fig8_error_norm_bound(
    out: Path, records: list[dict[str, Any]], controllers: list[str], summary: dict[str, Any]
) -> Figure:
    fig = Figure(figsize=(7.0, 2.8 * max(1, len(controllers))), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(controllers), 1, sharex=True, squeeze=False)[:, 0])
    for ax, c in zip(axes, controllers, strict=True):
        n = 0
        for r in sorted((r for r in records if r["controller"] == c), key=lambda r: r["index"]):
            h = _history(out, c, r["index"])
            if h is None or "e_m" not in h or "t_s" not in h:
                continue
            ax.plot(h["t_s"], np.linalg.norm(h["e_m"], axis=1), lw=0.7, alpha=0.7)
            n += 1
        if n == 0:
            _no_data(ax, "error histories")
        bound = summary.get(c, {}).get("bound_m")
        top = summary.get(c, {}).get("max_e_norm_m") or 0.0
        ax.set_ylim(0.0, 1.1 * max(top, bound or 0.0) or 1.0)
        if bound is not None:
            ax.axhline(bound, color="k", ls="--", lw=1.2, label=f"bound {bound:.3f} m")
            ax.legend(loc="upper right")
        ax.set_ylabel("||e|| (m)")
        ax.set_title(f"{_label(c)}: {n} runs")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Fig. 8: ||e(t)|| of every run against the bound (δ_D + δ_R)/σ_min(K_P)")
    return fig


def draw_figures(out: str | Path, sample_run: int | None = None) -> list[Path]:
    """Redraw Figs. 5-8 of the campaign in ``out`` into ``out/figures/``; return the paths.
    ``sample_run`` is the run of Figs. 5 and 6 (default: the lowest index every controller
    finished); a run that is not in the results raises :class:`PlotError`."""
    out = Path(out)
    records, summary, controllers = load_results(out)
    idx = _sample_index(records, controllers)
    if sample_run is not None:
        have = {r["index"] for r in records if r["controller"] in controllers}
        if sample_run not in have:
            raise PlotError(f"run {sample_run} is not in the results of {out}")
        idx = sample_run
    figdir = out / "figures"
    success_m = success_radius_m(out)
    figs = (
        fig5_error_trajectories(out, records, controllers, idx),
        fig6_docking_error(out, records, controllers, idx, success_m),
        fig7_error_histograms(out, records, controllers, success_m),
        fig8_error_norm_bound(out, records, controllers, summary),
    )
    return [_save(f, figdir / name) for f, name in zip(figs, FIGURES, strict=True)]
