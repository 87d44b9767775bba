"""The paper's Table I campaign (DESIGN.md "The paper's scenario": 50 runs of seed 0, both
laws, the same draws) against the targets of the refuelling issue: the probe-aware law's
mean docking error at most 0.8x the standard's, its success rate at least 1.5x the
standard's and at least 60 %, no run's ||e(t)|| above the bound its own delta_D, delta_R
imply. Source of the comparison: Jayarathne, Paternain, Mishra, Table I (standard
0.22 +- 0.09 m, 38 %; probe-aware 0.14 +- 0.07 m, 74 %). About 30 s on two cores.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.campaign import CampaignConfig, run_campaign


@pytest.mark.slow
def test_table_one_targets(tmp_path: Path) -> None:
    cfg = CampaignConfig(runs=50, seed=0, controllers=("standard", "probe"), out=tmp_path,
                         workers=2, plots=False)  # fmt: skip
    summary = run_campaign(cfg, progress=False)
    std = summary["controllers"]["standard"]
    prb = summary["controllers"]["probe"]
    assert std["runs"] == prb["runs"] == 50
    # the targets, exactly as stated (no extra tolerance: they are the acceptance)
    assert prb["mean_error_m"] <= 0.8 * std["mean_error_m"]
    assert prb["success_rate"] >= 1.5 * std["success_rate"]
    assert prb["success_rate"] >= 0.6
    assert std["bound_violations"] == 0
    assert prb["bound_violations"] == 0
