"""The campaign on a real Dask cluster: a ``dask scheduler`` and two ``dask worker``
processes on loopback (free ports: the scheduler binds port 0 and writes its address to a
scheduler file), started and stopped by PID here. A small campaign of the real closed loop
flown there equals the local engine's run for run (every result field but the run's own
wall time, and the history files byte for byte); one worker killed (SIGKILL) mid-campaign
costs nothing: every run comes back exactly once, with the same numbers. A worker whose
package differs is refused, naming both versions, and so is one without the package. A
scheduler killed mid-campaign ends it with one line, its finished runs resumable."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from plant_sim.runs import draw_run
from tools.campaign import CampaignConfig, fly_draw, run_campaign
from tools.engine import Engine, EngineError, TaskFailure, fingerprint

DASK = str(Path(sys.executable).parent / "dask")
RUNS = 5  # per controller: 10 real dockings, ~0.3 s each once a worker is warm
STARTUP_S = 90.0  # bound on a process coming up (imports on a loaded two-core machine)


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


# A real dask worker in a Python that cannot import this package: the editable install's
# finder and path hook dropped before the worker's command line runs (cwd: a temporary
# directory without the sources).
WITHOUT_PACKAGE = (
    "import sys; "
    "sys.meta_path[:] = [f for f in sys.meta_path if 'Editable' not in repr(f)]; "
    "sys.path[:] = [p for p in sys.path if 'editable' not in p]; "
    "from distributed.cli.dask_worker import main; sys.argv[0] = 'dask-worker'; main()"
)


def _start_cluster(
    tmp: Path, n_workers: int, env: dict[str, str] | None = None, without_package: bool = False
):
    """(address, scheduler process, worker processes): a scheduler and ``n_workers``
    single-thread workers without nannies (the PID is the worker), on 127.0.0.1;
    ``without_package``: workers that cannot import this package."""
    sfile = tmp / "scheduler.json"
    log = open(tmp / "cluster.log", "ab")  # noqa: SIM115  (closed with the processes)
    procs: list[subprocess.Popen] = []
    try:
        sched = subprocess.Popen(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--dashboard-address", "127.0.0.1:0", "--scheduler-file", str(sfile)],
            stdout=log, stderr=log, cwd=tmp,
        )  # fmt: skip
        procs.append(sched)
        deadline = time.monotonic() + STARTUP_S
        while not sfile.exists() and time.monotonic() < deadline:
            assert sched.poll() is None, (tmp / "cluster.log").read_text()
            time.sleep(0.1)
        address = json.loads(sfile.read_text())["address"]
        head = [sys.executable, "-c", WITHOUT_PACKAGE] if without_package else [DASK, "worker"]
        args = [address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
                "--no-dashboard", "--death-timeout", "30"]  # fmt: skip
        workers = [
            subprocess.Popen([*head, *args], stdout=log, stderr=log, cwd=tmp, env=env)
            for _ in range(n_workers)
        ]
        procs += workers
        from distributed import Client

        with Client(address, timeout=30) as c:
            c.wait_for_workers(n_workers, timeout=STARTUP_S)
        return address, sched, workers
    except BaseException:
        _stop(procs)
        raise


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, list]]:
    tmp = tmp_path_factory.mktemp("cluster")
    address, sched, workers = _start_cluster(tmp, 2)
    try:
        yield address, workers
    finally:
        _stop([*workers, sched])


@pytest.fixture(scope="module")
def local(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same campaign on the local engine (an in-process cluster of two workers)."""
    out = tmp_path_factory.mktemp("local") / "c"
    cfg = CampaignConfig(runs=RUNS, seed=5, controllers=("standard", "probe"), out=out,
                         workers=2, plots=False)  # fmt: skip
    run_campaign(cfg, progress=False)
    return out


def _results(out: Path) -> dict[str, dict]:
    """Per run: its result without the run's own wall time, and its history's digest."""
    recs = {}
    for p in sorted((out / "runs").glob("*.json")):
        doc = json.loads(p.read_text())
        rec = {k: v for k, v in doc["result"].items() if k != "wall_s"}
        recs[p.stem] = {"result": rec, "history": doc["history"]}
    return recs


def test_cluster_campaign_equals_local_run_for_run(cluster: tuple[str, list], local: Path,
                                                   tmp_path: Path) -> None:  # fmt: skip
    address, _ = cluster
    out = tmp_path / "c"
    res = subprocess.run(
        [sys.executable, "-m", "tools.cli", "campaign", "--runs", str(RUNS), "--seed", "5",
         "--scheduler", address, "--out", str(out), "--json"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    mine, theirs = _results(out), _results(local)
    assert len(mine) == 2 * RUNS
    assert mine == theirs  # bit for bit: floats compare exactly, histories by SHA-256
    for stem in mine:
        h = f"histories/{stem}.npz"
        assert (out / h).read_bytes() == (local / h).read_bytes()
    man = json.loads((out / "manifest.json").read_text())["parameters"]
    assert man["engine"] == address and man["workers"] == 2


def test_a_killed_worker_loses_nothing_and_repeats_nothing(cluster: tuple[str, list],
                                                          local: Path) -> None:  # fmt: skip
    # the campaign's own tasks: one per draw, its laws in turn (tools.campaign.fly_draw)
    laws = ("standard", "probe")
    tasks = [(i, ("tools.closed_loop:fly_docking", draw_run(5, i), laws, {}))
             for i in range(RUNS)]  # fmt: skip
    address, workers = cluster
    got: list = []
    with Engine(scheduler=address) as eng:
        for key, out in eng.map(fly_draw, tasks, progress=False):
            got.append((key, out))
            if len(got) == 1:  # both workers busy with the next draws: kill one
                os.kill(workers[0].pid, signal.SIGKILL)
                workers[0].wait(timeout=10)
    keys = [k for k, _ in got]
    assert sorted(keys) == list(range(RUNS))  # every draw, exactly once
    ref = _results(local)
    for i, outs in got:
        assert not isinstance(outs, TaskFailure), outs
        assert [c for c, _ in outs] == list(laws)
        for c, out in outs:
            assert not isinstance(out, TaskFailure), out
            rec, data = out
            rec = {k: v for k, v in rec.items() if k != "wall_s"}
            assert rec == ref[f"{c}_{i:04d}"]["result"]
            assert data == (local / "histories" / f"{c}_{i:04d}.npz").read_bytes()


def test_a_worker_with_other_sources_is_refused(tmp_path: Path) -> None:
    """A worker importing a copy of the package with one changed source file: refused
    before any task, naming both fingerprints; nothing written."""
    root = Path(__file__).resolve().parents[2]
    other = tmp_path / "other"
    for pkg in ("fcs", "plant_sim", "link", "tools"):
        shutil.copytree(root / pkg, other / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    with open(other / "tools" / "engine.py", "a") as fh:
        fh.write("\n# another version\n")
    env = dict(os.environ, PYTHONPATH=str(other))
    address, sched, workers = _start_cluster(tmp_path, 1, env=env)
    try:
        with pytest.raises(EngineError) as info:
            Engine(scheduler=address).start()
        msg = str(info.value)
        assert msg.startswith("scheduler: worker tcp://127.0.0.1:")
        assert msg.endswith(f"; this client runs {fingerprint()}")
        assert "aar-sil 0.1.0 (sources " in msg.split(";")[0]
        assert msg.split(";")[0].split("runs ")[1] != fingerprint()
        out = tmp_path / "c"
        res = subprocess.run(
            [sys.executable, "-m", "tools.cli", "campaign", "--runs", "2", "--scheduler",
             address, "--out", str(out)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert res.returncode == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and "this client runs" in lines[0], res.stderr
        assert not out.exists()
    finally:
        _stop([*workers, sched])


def test_a_worker_without_the_package_is_refused(tmp_path: Path) -> None:
    address, sched, workers = _start_cluster(tmp_path, 1, without_package=True)
    try:
        out = tmp_path / "c"
        res = subprocess.run(
            [sys.executable, "-m", "tools.cli", "campaign", "--runs", "2", "--scheduler",
             address, "--out", str(out)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert res.returncode == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1, res.stderr
        assert lines[0].startswith("aar campaign: error: scheduler: worker tcp://127.0.0.1:")
        assert f"runs no aar-sil installed; this client runs {fingerprint()}" in lines[0]
        assert not out.exists()
    finally:
        _stop([*workers, sched])


def test_a_lost_scheduler_ends_the_campaign_resumably(tmp_path: Path) -> None:
    """kill -9 of the scheduler mid-campaign: the campaign stops within seconds with one
    line and exit 1, its finished runs on disk; --resume on the local engine flies the rest."""
    here = str(Path(__file__).parent)
    env = dict(os.environ, AAR_TEST_RUN_SLEEP_S="0.3", PYTHONPATH=here)
    address, sched, workers = _start_cluster(tmp_path, 1, env=env)
    out = tmp_path / "c"
    argv = [sys.executable, "-m", "tools.cli", "campaign", "--runs", "10", "--seed", "11",
            "--out", str(out), "--runner", "test_campaign:fake_runner"]  # fmt: skip
    try:
        proc = subprocess.Popen([*argv, "--scheduler", address], env=env, text=True,
                                stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)  # fmt: skip
        deadline = time.monotonic() + 60.0
        while len(list((out / "runs").glob("*.json"))) < 2 and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()[1]
            time.sleep(0.05)
        sched.kill()
        t_kill = time.monotonic()
        _, err = proc.communicate(timeout=60)
        took = time.monotonic() - t_kill
    finally:
        _stop([*workers, sched])
    assert proc.returncode == 1, err
    assert err.strip().splitlines()[-1].startswith("aar campaign: error: lost the scheduler")
    assert took < 10.0  # measured 0.3 s
    done = len(list((out / "runs").glob("*.json")))
    assert 2 <= done < 20
    res = subprocess.run([*argv, "--workers", "1", "--resume"], env=env, capture_output=True,
                         text=True, timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert len(list((out / "runs").glob("*.json"))) == 20
