"""The campaign's file logic: reproducible files, interruption and --resume, the summary
statistics, bad arguments. The docking itself is replaced by :func:`fake_runner` (the real
closed loop is tested with the closed loop). The runs fly on the real Dask engine (a local
cluster of worker processes forked from a fork server, which import this module by name)."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tools.campaign import CampaignConfig, CampaignError, run_campaign
from tools.cli import main
from tools.closed_loop import RunResult
from tools.results import csv_columns, read_runs_csv, summarize

HERE = f"{__name__}"  # workers import this module by name (they get the client's sys.path)
STOP_AT = 2  # the interrupting runners stop at run index 2
ONLY_ENV = "AAR_TEST_ONLY_RUNS"  # fake_runner refuses runs not listed here (when set)
SLOW_ENV = "AAR_TEST_RUN_SLEEP_S"  # fake_runner sleeps this long per run (when set)
KILL_ENV = "AAR_TEST_KILL_AT"  # fake_runner's worker dies (os._exit) at this run index


def fake_runner(draw, controller: str, **options) -> RunResult:
    """Stands in for the closed loop *only* to exercise the campaign's file logic: a
    deterministic function of (draw, controller) shaped like a RunResult with histories. It
    is no model of the docking; the real closed loop is tested elsewhere. The workers inherit
    the environment: ONLY_ENV ("standard:1,probe:4") makes any other run fail, SLOW_ENV
    makes every run take that long, KILL_ENV kills the worker (no cleanup at all) during
    that run index."""
    if os.environ.get(KILL_ENV) == str(draw.index):
        os._exit(7)
    only = os.environ.get(ONLY_ENV)
    if only and f"{controller}:{draw.index}" not in only.split(","):
        raise AssertionError(f"run {controller} #{draw.index} should have been skipped")
    if os.environ.get(SLOW_ENV):
        time.sleep(float(os.environ[SLOW_ENV]))
    gain = 1.0 if controller == "standard" else 0.5
    t = np.linspace(0.0, 4.0, 41)
    e0 = np.array(draw.delta0_m) + np.array([0.0, 0.02 * draw.crosswind_kt, 0.0])
    e = gain * e0[None, :] * np.exp(-t)[:, None]
    p = e + np.array([-5.0, 0.0, 0.0])[None, :] * (1.0 - t / 4.0)[:, None]
    err = gain * (0.05 + 0.06 * abs(draw.crosswind_kt))
    return RunResult(
        index=draw.index,
        root_seed=draw.root_seed,
        controller=controller,
        crosswind_kt=draw.crosswind_kt,
        delta0_m=draw.delta0_m,
        docked=True,
        success=err <= 0.2,
        docking_time_s=4.0,
        error_m=err,
        error_N_m=(0.0, err, 0.0),
        closure_rate_m_s=1.25,
        lateral_rel_vel_m_s=0.1 * gain,
        vertical_rel_vel_m_s=-0.05 * gain,
        inside_basket=err <= 0.3,
        delta_D_m_s2=0.1 + 0.01 * abs(draw.crosswind_kt),
        delta_R_m_s2=0.3 * gain + 0.001 * draw.index,
        e_norm_max_m=float(np.linalg.norm(e, axis=1).max()),
        wall_s=0.0,  # fixed, so that runs.csv is byte-reproducible
        history={"t_s": t, "e_m": e, "e_dot_m_s": -e, "p_PD_N_m": p, "a_D_N_m_s2": 0 * e},
    )


def _cfg(out: Path, runner: str = "fake_runner", **kw) -> CampaignConfig:
    base = dict(
        runs=5,
        seed=11,
        controllers=("standard", "probe"),
        out=out,
        workers=2,
        runner=f"{HERE}:{runner}",
        plots=False,
    )
    base.update(kw)
    return CampaignConfig(**base)  # type: ignore[arg-type]


def _tree(out: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name not in ("manifest.json", "summary.json")
    }


def _no_wall(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "wall_s"}


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """One uninterrupted campaign, shared by the tests that compare against it."""
    out = tmp_path_factory.mktemp("ref") / "c"
    return out, run_campaign(_cfg(out), progress=False)


def test_same_seed_gives_identical_files(reference: tuple[Path, dict], tmp_path: Path) -> None:
    ref_out, ref_summary = reference
    out = tmp_path / "again"
    summary = run_campaign(_cfg(out, workers=1), progress=False)  # another worker count too
    assert _tree(out) == _tree(ref_out)
    assert len(list((out / "histories").glob("*.npz"))) == 10
    assert _no_wall(summary) == _no_wall(ref_summary)
    m1 = json.loads((out / "manifest.json").read_text())
    m0 = json.loads((ref_out / "manifest.json").read_text())
    assert m1["draws"] == m0["draws"] and len(m1["draws"]) == 5
    assert set(m1["versions"]) >= {"numpy", "scipy", "numba", "pymavlink", "zenoh", "python"}
    assert m1["git_revision"]
    # a different seed is a different campaign
    other = run_campaign(_cfg(tmp_path / "other", seed=12), progress=False)
    assert other["controllers"] != summary["controllers"]


def test_csv_holds_every_scalar_field(reference: tuple[Path, dict]) -> None:
    out, _ = reference
    header = (out / "runs.csv").read_text().splitlines()[0].split(",")
    assert header == csv_columns()
    recs = read_runs_csv(out / "runs.csv")
    assert [(r["controller"], r["index"]) for r in recs] == [
        (c, i) for c in ("standard", "probe") for i in range(5)
    ]
    # floats are written with repr(), so they read back exactly
    doc = json.loads((out / "runs" / "probe_0003.json").read_text())["result"]
    assert recs[8] == doc
    with np.load(out / "histories" / "probe_0003.npz") as z:
        assert z["e_m"].shape == (41, 3)


def test_summary_against_hand_computation(reference: tuple[Path, dict]) -> None:
    out, summary = reference
    recs = read_runs_csv(out / "runs.csv")
    for c in ("standard", "probe"):
        rs = [r for r in recs if r["controller"] == c]
        err = [r["error_m"] for r in rs]
        n = len(err)
        mean = sum(err) / n
        std = math.sqrt(sum((x - mean) ** 2 for x in err) / (n - 1))  # sample std, ddof = 1
        dD = max(r["delta_D_m_s2"] for r in rs)
        dR = max(r["delta_R_m_s2"] for r in rs)
        bound = (dD + dR) / 0.37  # sigma_min(diag(0.41, 0.37, 35)) = 0.37
        s = summary["controllers"][c]
        # 1e-12: a few float roundings on numbers of order 1
        assert s["runs"] == 5
        assert s["mean_error_m"] == pytest.approx(mean, abs=1e-12)
        assert s["std_error_m"] == pytest.approx(std, abs=1e-12)
        assert s["success_rate"] == sum(r["success"] for r in rs) / n
        assert s["delta_D"] == dD and s["delta_R"] == dR
        assert s["bound_m"] == pytest.approx(bound, abs=1e-12)
        assert s["max_e_norm_m"] == max(r["e_norm_max_m"] for r in rs)
        assert s["bound_violations"] == sum(r["e_norm_max_m"] > bound for r in rs)
    assert json.loads((out / "summary.json").read_text())["controllers"] == summary["controllers"]


def test_summary_counts_bound_violations() -> None:
    rec = {
        "controller": "probe",
        "error_m": 0.1,
        "success": True,
        "delta_D_m_s2": 0.1,
        "delta_R_m_s2": 0.27,
        "e_norm_max_m": 0.5,
        "index": 0,
    }
    over = dict(rec, index=1, e_norm_max_m=1.5)  # bound = 0.37 / 0.37 = 1 m
    s = summarize([rec, over], ["probe"])["probe"]
    assert s["bound_m"] == pytest.approx(1.0, abs=1e-12)
    assert s["bound_violations"] == 1 and s["max_e_norm_m"] == 1.5
    assert s["std_error_m"] == 0.0 and s["success_rate"] == 1.0


def test_summary_counts_closures_outside_the_pilots_limits() -> None:
    base = {"controller": "probe", "error_m": 0.1, "success": True, "delta_D_m_s2": 0.1,
            "delta_R_m_s2": 0.1, "e_norm_max_m": 0.2, "docked": True}  # fmt: skip
    rates = [0.4, 0.5, 1.0, 2.6, 2.7]  # the limits (0.5, 2.6) themselves are inside
    recs = [dict(base, index=i, closure_rate_m_s=c) for i, c in enumerate(rates)]
    recs.append(dict(base, index=9, docked=False, closure_rate_m_s=0.0))  # never got there
    s = summarize(recs, ["probe"])["probe"]
    assert s["closure_outside_limits"] == 2 and s["docked"] == 5


def test_a_run_that_kills_its_workers_fails_alone_and_resumes(
    reference: tuple[Path, dict], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dask

    ref_out, ref_summary = reference
    out = tmp_path / "c"
    # Dask re-runs the tasks of a dead worker elsewhere; a run that kills every worker it
    # lands on is given up after allowed-failures (3 by default; 1 here to keep it short).
    monkeypatch.setenv(KILL_ENV, str(STOP_AT))
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 1}),
        pytest.raises(CampaignError, match="runs failed .* KilledWorker"),
    ):
        run_campaign(_cfg(out, workers=1), progress=False)
    monkeypatch.delenv(KILL_ENV)
    assert not (out / "summary.json").exists()
    recs = read_runs_csv(out / "runs.csv")  # complete and readable
    done = {(r["controller"], r["index"]) for r in recs}
    every = {(c, i) for c in ("standard", "probe") for i in range(5)}
    assert done == every - {("standard", STOP_AT), ("probe", STOP_AT)}  # the others flew
    for c, i in done:  # every listed run has its history
        assert (out / "histories" / f"{c}_{i:04d}.npz").is_file()
    failed = json.loads((out / "runs" / f"probe_{STOP_AT:04d}.json").read_text())["failed"]
    assert "KilledWorker" in failed["error"] and failed["index"] == STOP_AT
    with pytest.raises(ValueError, match="^runner: "):  # a changed runner is refused
        run_campaign(_cfg(out, "failing_runner", resume=True), progress=False)
    summary = run_campaign(_cfg(out, resume=True), progress=False)
    assert _no_wall(summary) == _no_wall(ref_summary)
    assert _tree(out) == _tree(ref_out)
    assert len(json.loads((out / "manifest.json").read_text())["resumed_utc"]) == 1


def _sigint_default() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_cancels_and_leaves_finished_runs_resumable(
    reference: tuple[Path, dict], tmp_path: Path
) -> None:
    """A real Ctrl-C: SIGINT to the whole process group of ``aar campaign`` (the client and
    its local cluster's workers), as a terminal sends it, while runs are in flight."""
    ref_out, ref_summary = reference
    out = tmp_path / "c"
    argv = [sys.executable, "-m", "tools.cli", "campaign", "--runs", "5", "--seed", "11",
            "--workers", "1", "--out", str(out), "--runner", f"{HERE}:fake_runner"]  # fmt: skip
    env = dict(os.environ, **{SLOW_ENV: "0.5"})
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parent), *sys.path])
    # SIGINT as a terminal's foreground job has it: a test runner started in the background
    # of a non-interactive shell ignores SIGINT, and an ignored signal is inherited
    proc = subprocess.Popen(argv, env=env, start_new_session=True, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True,
                            preexec_fn=_sigint_default)  # fmt: skip
    try:
        deadline = time.monotonic() + 60.0
        while len(list((out / "runs").glob("*.json"))) < 3 and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()[1]
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "aar campaign: interrupted", err
    assert not (out / "summary.json").exists()
    done = {(r["controller"], r["index"]) for r in read_runs_csv(out / "runs.csv")}
    assert 3 <= len(done) < 10
    summary = run_campaign(_cfg(out, resume=True), progress=False)
    assert _no_wall(summary) == _no_wall(ref_summary)
    assert _tree(out) == _tree(ref_out)
    assert len(json.loads((out / "manifest.json").read_text())["resumed_utc"]) == 1


def test_no_process_outlives_a_killed_campaign(
    reference: tuple[Path, dict], tmp_path: Path
) -> None:
    """kill -9 of ``aar campaign`` mid-campaign: its local cluster's workers (and the
    multiprocessing resource tracker) exit within seconds; --resume completes the rest."""
    import psutil

    ref_out, ref_summary = reference
    out = tmp_path / "c"
    argv = [sys.executable, "-m", "tools.cli", "campaign", "--runs", "5", "--seed", "11",
            "--workers", "2", "--out", str(out), "--runner", f"{HERE}:fake_runner"]  # fmt: skip
    env = dict(os.environ, **{SLOW_ENV: "0.5"})
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parent), *sys.path])
    proc = subprocess.Popen(argv, env=env, start_new_session=True, stderr=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 60.0
        while len(list((out / "runs").glob("*.json"))) < 2 and time.monotonic() < deadline:
            assert proc.poll() is None
            time.sleep(0.05)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 2  # the two workers (and a resource tracker)
        proc.kill()
        proc.wait(timeout=10)
        _, alive = psutil.wait_procs(children, timeout=15)
        assert not alive, [p.cmdline() for p in alive]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # our own session only
    summary = run_campaign(_cfg(out, resume=True), progress=False)
    assert _no_wall(summary) == _no_wall(ref_summary)
    assert _tree(out) == _tree(ref_out)


def test_resume_skips_complete_runs(
    reference: tuple[Path, dict], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import shutil

    ref_out, ref_summary = reference
    out = tmp_path / "c"
    shutil.copytree(ref_out, out)
    (out / "runs" / "probe_0004.json").unlink()  # one run lost
    (out / "histories" / "standard_0001.npz").write_bytes(b"PK")  # one history torn
    # The runner now works only for the two damaged runs: the others must be skipped.
    monkeypatch.setenv(ONLY_ENV, "probe:4,standard:1")
    summary = run_campaign(_cfg(out, resume=True), progress=False)
    assert _no_wall(summary) == _no_wall(ref_summary)
    assert _tree(out) == _tree(ref_out)


def failing_runner(draw, controller: str, **options) -> RunResult:
    """fake_runner, but run STOP_AT of the probe controller raises an ordinary error."""
    if draw.index == STOP_AT and controller == "probe":
        raise ValueError("trim did not converge")
    return fake_runner(draw, controller, **options)


def test_failed_run_stops_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "c"
    argv = ["campaign", "--runs", "4", "--seed", "11", "--workers", "1", "--out", str(out),
            "--runner", f"{HERE}:failing_runner"]  # fmt: skip
    assert main(argv) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[-1] == (
        "aar campaign: error: run probe #2 failed: ValueError: trim did not converge"
    )
    done = {(r["controller"], r["index"]) for r in read_runs_csv(out / "runs.csv")}
    assert done == {(c, i) for c in ("standard", "probe") for i in range(4)} - {("probe", 2)}
    failed = json.loads((out / "runs" / "probe_0002.json").read_text())["failed"]
    assert failed["error"] == "ValueError: trim did not converge"
    assert "in failing_runner" in failed["traceback"]  # the worker's own traceback
    assert failed["traceback"].rstrip().endswith("ValueError: trim did not converge")


def test_existing_campaign_needs_resume(reference: tuple[Path, dict]) -> None:
    out, _ = reference
    with pytest.raises(ValueError, match="^out: .*--resume"):
        run_campaign(_cfg(out), progress=False)
    with pytest.raises(ValueError, match="^seed: "):
        run_campaign(_cfg(out, seed=3, resume=True), progress=False)


def test_cli_json_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "c"
    argv = [
        "campaign",
        "--runs",
        "2",
        "--seed",
        "11",
        "--controllers",
        "probe",
        "--workers",
        "1",
        "--out",
        str(out),
        "--json",
        "--max-time-s",
        "30",
        "--runner",
        f"{HERE}:fake_runner",
    ]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert set(summary) == {"controllers", "wall_s"}
    assert set(summary["controllers"]) == {"probe"}
    assert set(summary["controllers"]["probe"]) == {
        "runs",
        "mean_error_m",
        "std_error_m",
        "success_rate",
        "delta_D",
        "delta_R",
        "bound_m",
        "max_e_norm_m",
        "bound_violations",
        "success_wilson95",
        "episode_success_rate",
        "episode_wilson95",
        "attempts_mean",
        "time_to_dock_s_p50",
        "closure_m_s_p95",
        "outside_basket",
        "closure_outside_limits",
        "docked",
    }
    man = json.loads((out / "manifest.json").read_text())
    assert man["parameters"]["options"] == {"max_time_s": 30.0}
    assert len(list((out / "figures").glob("*.png"))) == 4


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["--controllers", "standard,lqr"], "controllers"),
        (["--runs", "0"], "runs"),
        (["--runs", "many"], "runs"),
        (["--seed", "-1"], "seed"),
        (["--workers", "0"], "workers"),
        (["--scheduler", "localhost"], "scheduler"),
        (["--scheduler", "tcp://127.0.0.1:1"], "scheduler"),  # nothing listens on port 1
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "workers"),
        (["--max-time-s", "-3"], "max_time_s"),
        (["--out", "FILE"], "out"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args: list[str], field: str, tmp_path: Path) -> None:
    afile = tmp_path / "a_file"
    afile.write_text("x")
    argv = ["--out", str(tmp_path / "c"), *[str(afile) if a == "FILE" else a for a in args]]
    res = subprocess.run(
        [sys.executable, "-m", "tools.cli", "campaign", *argv],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "c").exists()


def test_manifest_holds_the_scenario_and_resume_refuses_a_changed_one(tmp_path: Path) -> None:
    import shutil

    from plant_sim.scenario import _scenario_dir

    mine = tmp_path / "mine.toml"  # a scenario file of one's own, by path
    shutil.copy(_scenario_dir() / "paper.toml", mine)
    out = tmp_path / "c"
    cfg = _cfg(out, runs=2, options={"scenario": str(mine)})
    run_campaign(cfg, progress=False)
    man = json.loads((out / "manifest.json").read_text())["parameters"]
    assert man["scenario_resolved"]["wind"]["crosswind_kt"] == 0.0
    assert man["scenario_resolved"]["tanker"]["tas_kt"] == 110.0
    text = mine.read_text().replace("crosswind_kt = 0.0", "crosswind_kt = 3.0", 1)
    assert text != mine.read_text()
    mine.write_text(text)
    with pytest.raises(ValueError, match="^scenario: .*changed"):
        run_campaign(
            _cfg(out, runs=2, options={"scenario": str(mine)}, resume=True), progress=False
        )


def test_result_files_never_follow_a_planted_link(tmp_path: Path) -> None:
    """Results and --stats files go through an O_EXCL temporary in the target directory:
    a symlink planted where a fixed temporary name would be is left alone, and so is the
    file it points to."""
    from link.files import atomic_write_text

    victim = tmp_path / "victim"
    victim.write_text("keep me\n")
    target = tmp_path / "stats.json"
    for name in ("stats.json.tmp", ".stats.json.tmp"):
        (tmp_path / name).symlink_to(victim)
    atomic_write_text(target, '{"ok": true}\n')
    assert target.read_text() == '{"ok": true}\n' and not target.is_symlink()
    assert victim.read_text() == "keep me\n"
    assert oct(target.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    leftovers = {p.name for p in tmp_path.iterdir()} - {"victim", "stats.json"}
    assert leftovers == {"stats.json.tmp", ".stats.json.tmp"}  # only the planted links


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_fly_draw_flies_a_draws_laws_in_turn() -> None:
    """One task per draw (the worker's set-up cache serves its later laws): each law's outcome
    in order, a law that raises a TaskFailure with its traceback, the others flown all the
    same and equal to the laws flown one by one."""
    from plant_sim.runs import draw_run
    from tools.campaign import fly_draw, fly_one
    from tools.engine import TaskFailure

    draw = draw_run(11, STOP_AT)
    laws = ("standard", "probe", "predictive")
    outs = fly_draw(f"{HERE}:failing_runner", draw, laws, {})
    assert [c for c, _ in outs] == list(laws)
    failed = outs[1][1]
    assert isinstance(failed, TaskFailure)
    assert str(failed) == "ValueError: trim did not converge"
    assert "in failing_runner" in failed.traceback
    for c, out in (outs[0], outs[2]):
        assert out == fly_one(f"{HERE}:failing_runner", draw, c, {})
