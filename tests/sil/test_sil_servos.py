"""``aar sil --servos`` (docs/turbulence.md, "Actuator dynamics"): the plant process with its
primary servos and the FCS process with the parameters set for them, as files the two
processes read. Lockstep, so the docking must equal the in-process runner's with
``servos=True`` to 1 mm (docs/design.md "Time"); that run (light air, seed 7, run 0) is one
the predictive law as tuned without servos loses (tests/fcs/test_servo_comp.py)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking

pytestmark = pytest.mark.sil


def test_sil_with_servos_docks_as_in_process(tmp_path, ports) -> None:
    argv = [sys.executable, "-m", "tools.cli", "sil", "--controller", "predictive",
            "--scenario", "light", "--seed", "7", "--servos", "--json",
            "--log-dir", str(tmp_path), "--timeout-s", "240"]  # fmt: skip
    for item in ports:
        argv += ["--set", item]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    sil = json.loads(proc.stdout)
    ref = fly_docking(draw_run(7, 0), "predictive", scenario="light", record=False, servos=True)
    assert ref.success and sil["docked"]
    assert abs(sil["docking_error_m"] - ref.error_m) < 1e-3
    assert sil["exit_status"] == {"plant": 0, "fcs": 0}
