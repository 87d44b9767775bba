"""Bad input to the SIL commands: one line naming the field, exit status 2, no traceback,
and nothing started (STYLE/house rules)."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytestmark = pytest.mark.sil


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["sil", "--set", "mavlink.gcs_port=99999"], "gcs_port"),
        (["sil", "--set", "rates.drogue_hz=30"], "rates"),
        (["sil", "--set", "nonsense"], "--set"),
        (["sil", "--mode", "fast"], "--mode"),
        (["sil", "--gcs-forward", "nowhere"], "--gcs-forward"),
        (["sil", "--rt-priority", "-1"], "--rt-priority"),
        (["plant", "--max-sim-s", "0"], "--max-sim-s"),
        (["fcs", "--set", "zenoh.fcs_connect=tcp/nowhere"], "fcs_connect"),
        (["fcs", "--mode", "realtime", "--rt-priority", "200"], "--rt-priority"),
        (["monitor", "--port", "0", "--seconds", "1"], "--port"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv: list[str], field: str) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "tools.cli", *argv], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], r.stderr
    assert "Traceback" not in r.stderr
