"""The local cluster's workers (``tools.engine``): forked from a fork server that has the
package loaded, yet each cluster's workers see the environment its client had when it
started them, not the one the server was started with. Run in a fresh interpreter, so that
its first cluster starts the fork server with the first environment (this process may
already have one running)."""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = r"""
import json, os, sys
from tools.engine import Engine

def ask(exprs):
    with Engine(workers=1) as eng:
        return dict(eng.map(eval, [(k, (e,)) for k, e in exprs.items()], progress=False))

if __name__ == "__main__":
    os.environ["AAR_TEST_GONE"] = "first"
    os.environ.pop("AAR_TEST_NEW", None)
    exprs = {
        "gone": "__import__('os').environ.get('AAR_TEST_GONE')",
        "new": "__import__('os').environ.get('AAR_TEST_NEW')",
        "preloaded": "'plant_sim.plant' in __import__('sys').modules",
        "client": "__import__('os').getppid()",
    }
    first = ask(exprs)
    del os.environ["AAR_TEST_GONE"]
    os.environ["AAR_TEST_NEW"] = "second"
    second = ask(exprs)
    print(json.dumps({"first": first, "second": second, "pid": os.getpid()}))
"""


def test_workers_are_preloaded_and_see_the_clients_environment(tmp_path) -> None:
    script = tmp_path / "ask.py"
    script.write_text(SCRIPT)
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    first, second = out["first"], out["second"]
    assert (first["gone"], first["new"]) == ("first", None)
    # the server was started with AAR_TEST_GONE set; the second cluster's client has none
    assert (second["gone"], second["new"]) == (None, "second")
    # the task found the plant already imported: the worker came from the preloaded server,
    # whose child it is (not the client's, as a spawned worker would be)
    assert first["preloaded"] and second["preloaded"]
    assert first["client"] != out["pid"] and first["client"] == second["client"]


def test_bench_campaign_fresh_times_a_users_command() -> None:
    """``aar bench campaign --fresh``: each count is a new ``aar campaign`` process (the
    figure docs/performance.md quotes for a user's own command)."""
    proc = subprocess.run(
        [sys.executable, "-m", "tools.cli", "bench", "campaign", "--fresh", "--runs", "1",
         "--workers", "1,1", "--json"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["fresh"] is True and doc["identical"] is True and doc["runs"] == 2
    walls = [r["wall_s"] for r in doc["by_workers"]]
    # a new interpreter, its imports and the figures: more than a second, whatever the host
    assert len(walls) == 2 and min(walls) > 1.0
