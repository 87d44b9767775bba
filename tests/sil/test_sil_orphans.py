"""No orphan after a kill -9 of the launcher (docs/FAILSAFE.md): a plant and an FCS started by a
launcher process (tools.sil_launch.Child) end within 5 s of its SIGKILL, at any point of a
run (here: the FCS waiting for its first frame, the case that had waited 300 s, and both
flying)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from tools.sil_launch import free_ports_overrides

pytestmark = pytest.mark.sil

LAUNCHER = r"""
import sys, time
from pathlib import Path
from tools.sil_launch import Child, aar_argv
sets = [a for s in sys.argv[3:] for a in ("--set", s)]
d = Path(sys.argv[1])
procs = [Child("fcs", aar_argv("fcs", "--mode", "realtime", *sets), d)]
if sys.argv[2] == "both":
    procs.append(Child("plant", aar_argv("plant", "--mode", "realtime", *sets), d))
for c in procs:
    c.start()
    time.sleep(0.5)
print(" ".join(str(c.pid) for c in procs), flush=True)
time.sleep(600)
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped by init) counts as gone
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1][0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("which", ["fcs", "both"])
def test_children_end_within_5s_of_the_launchers_sigkill(tmp_path, which) -> None:
    launcher = subprocess.Popen(
        [sys.executable, "-P", "-c", LAUNCHER, str(tmp_path), which, *free_ports_overrides()],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    pids: list[int] = []
    try:
        assert launcher.stdout is not None
        pids = [int(x) for x in launcher.stdout.readline().split()]
        assert pids and all(_alive(p) for p in pids)
        time.sleep(3.0 if which == "both" else 1.0)  # mid start-up / flying
        launcher.kill()
        launcher.wait(5.0)
        t_end = time.monotonic() + 5.0
        while any(_alive(p) for p in pids) and time.monotonic() < t_end:
            time.sleep(0.1)
        assert not any(_alive(p) for p in pids), [p for p in pids if _alive(p)]
    finally:
        for p in pids:  # only the PIDs this test's launcher started
            if _alive(p):
                os.kill(p, signal.SIGKILL)
        if launcher.poll() is None:
            launcher.kill()
