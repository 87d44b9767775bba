"""Link loss: killing the FCS mid-run makes the plant stop with a clear message within 1 s,
and the reverse (docs/FAILSAFE.md), in realtime (where "mid-run" is seconds long) and, for
the plant's missing-frame timeout, in lockstep. The link-loss time is
``mavlink.link_loss_timeout_s`` (0.5 s by default, link.toml)."""

from __future__ import annotations

import signal
import time

import pytest

from tests.sil.conftest import SEED
from tools.sil_cmd import GcsTap
from tools.sil_launch import Child, aar_argv, parse_overrides


def _start_pair(tmp_path, ports, mode="realtime"):
    from link.settings import load_settings

    settings = load_settings(overrides=parse_overrides(ports))
    sets = [a for s in ports for a in ("--set", s)]
    fcs = Child("fcs", aar_argv("fcs", "--mode", mode, *sets), tmp_path)
    plant = Child("plant", aar_argv("plant", "--mode", mode, "--seed", str(SEED), *sets), tmp_path)
    tap = GcsTap(settings, tmp_path / "faults.tlog")
    fcs.start()
    t_end = time.monotonic() + 120.0
    while tap.heartbeats == 0 and time.monotonic() < t_end and fcs.poll() is None:
        tap.poll(0.05)
    assert tap.heartbeats, fcs.stderr_tail()
    plant.start()
    # mid-run: the FCS reports 1.5 s of simulation time to the ground station (the first
    # plant start on a fresh checkout compiles its numba kernels: allow minutes)
    t_end = time.monotonic() + 300.0
    while tap.sim_ms < 1500 and time.monotonic() < t_end and plant.poll() is None:
        tap.poll(0.05)
    assert tap.sim_ms >= 1500, plant.stderr_tail()
    return fcs, plant, tap


def _time_to_exit(child: Child, limit_s: float) -> float:
    t0 = time.monotonic()
    rc = child.wait(limit_s + 5.0)
    assert rc is not None, f"{child.name} still running {limit_s + 5:g} s after the kill"
    return time.monotonic() - t0


@pytest.mark.sil
@pytest.mark.parametrize("mode", ["realtime", "lockstep"])
def test_killing_the_fcs_stops_the_plant_within_1s(tmp_path, ports, mode) -> None:
    # lockstep: the missing actuator frame times out; the docking is ~5 s of simulation
    # time (~1 s of wall time at 5x) after the kill point, so the kill lands mid-run
    fcs, plant, tap = _start_pair(tmp_path, ports, mode)
    try:
        fcs.signal(signal.SIGKILL)
        dt = _time_to_exit(plant, 1.0)
        # detection after link_loss_timeout_s = 0.5 s, then a clean shutdown of the process
        assert dt < 1.0
        assert plant.proc is not None and plant.proc.returncode == 3
        assert "FCS dead: no actuator frame" in plant.stderr_tail()
    finally:
        plant.stop()
        fcs.stop()
        tap.close()


@pytest.mark.sil
def test_killing_the_plant_stops_the_fcs_within_1s(tmp_path, ports) -> None:
    fcs, plant, tap = _start_pair(tmp_path, ports)
    try:
        plant.signal(signal.SIGKILL)
        dt = _time_to_exit(fcs, 1.0)
        assert dt < 1.0
        assert fcs.proc is not None and fcs.proc.returncode == 3
        assert "plant dead: no own-ship state" in fcs.stderr_tail()
    finally:
        fcs.stop()
        plant.stop()
        tap.close()
