"""``aar plots``: the paper's Figs. 5-8 drawn from a campaign's result files alone. The result
files come from :func:`tiny_runner` (the real closed loop is tested with the closed loop)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tools.campaign import CampaignConfig, run_campaign
from tools.closed_loop import RunResult
from tools.plots import FIGURES

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
REPO = Path(__file__).resolve().parents[2]


def tiny_runner(draw, controller: str, **options) -> RunResult:
    """Stands in for the closed loop *only* to produce result files to plot: deterministic in
    (draw, controller), no model of the docking (the real closed loop is tested elsewhere)."""
    g = 1.0 if controller == "standard" else 0.5
    t = np.linspace(0.0, 3.0, 31)
    e = g * np.outer(np.exp(-t), np.array(draw.delta0_m) + [0.0, 0.03 * draw.crosswind_kt, 0.0])
    p = e + np.outer(1.0 - t / 3.0, [-5.0, 0.0, 0.0])
    err = g * (0.05 + 0.06 * abs(draw.crosswind_kt))
    return RunResult(
        draw.index, draw.root_seed, controller, draw.crosswind_kt, draw.delta0_m,
        True, err <= 0.2, 3.0, err, (0.0, err, 0.0), 1.0, 0.1, 0.0, True,
        0.15, 0.4 * g, float(np.linalg.norm(e, axis=1).max()), 0.0,
        history={"t_s": t, "e_m": e, "p_PD_N_m": p},
    )  # fmt: skip


def _figures_ok(figdir: Path) -> None:
    import matplotlib.image as mpimg

    for name in FIGURES:
        data = (figdir / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 5000, name  # a drawn figure, not blank
        img = mpimg.imread(figdir / name)
        assert img.shape[0] > 200 and img.shape[1] > 200
        assert float(np.std(img[..., :3])) > 0.01, name  # not a single flat colour


def _aar_plots(d: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    # A fresh interpreter in another directory: this test module (the runner) is not
    # importable there, so the figures can only come from the files.
    return subprocess.run(
        [sys.executable, "-m", "tools.cli", "plots", str(d)],
        capture_output=True, text=True, timeout=120, cwd=cwd,
    )  # fmt: skip


def test_plots_from_result_files_alone(tmp_path: Path) -> None:
    src = tmp_path / "campaign"
    cfg = CampaignConfig(runs=4, seed=5, controllers=("standard", "probe"), out=src,
                         workers=1, runner=f"{__name__}:tiny_runner")  # fmt: skip
    run_campaign(cfg, progress=False)
    _figures_ok(src / "figures")  # the campaign draws them at its end
    # Copy only the result files to a new place, without the figures, and redraw there.
    dst = tmp_path / "copy"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("figures"))
    res = _aar_plots(dst, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    _figures_ok(dst / "figures")
    # An interrupted campaign (no summary.json, runs missing) still plots what it finished.
    (dst / "summary.json").unlink()
    for p in (dst / "runs").glob("probe_0003.json"):
        p.unlink()
    shutil.rmtree(dst / "figures")
    lines = (dst / "runs.csv").read_text().splitlines()
    (dst / "runs.csv").write_text("\n".join(lines[:-1]) + "\n")  # drop probe #3
    res = _aar_plots(dst, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    _figures_ok(dst / "figures")


def test_plots_named_sample_run(tmp_path: Path) -> None:
    from tools.plots import PlotError, draw_figures

    out = tmp_path / "c"
    cfg = CampaignConfig(runs=2, seed=5, controllers=("probe",), out=out, workers=1,
                         runner=f"{__name__}:tiny_runner", plots=False)  # fmt: skip
    run_campaign(cfg, progress=False)
    assert [p.name for p in draw_figures(out, sample_run=1)] == list(FIGURES)
    with pytest.raises(PlotError, match="run 2 "):
        draw_figures(out, sample_run=2)


@pytest.mark.parametrize("what", ["missing", "empty"])
def test_plots_bad_dir_exits_2_with_one_line(what: str, tmp_path: Path) -> None:
    d = tmp_path / "d"
    if what == "empty":
        d.mkdir()
    res = _aar_plots(d, cwd=REPO)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "DIR" in lines[0] and "Traceback" not in res.stderr
