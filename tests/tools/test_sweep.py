"""``aar sweep`` and the Wilson interval: a tiny real sweep (two values of the hose's bending
stiffness, the probe-aware law, two runs each, the in-process closed loop) checked file by
file against its campaigns; the variant scenarios; --resume; bad input (one line, exit 2,
nothing written). About 10 s on two cores once numba's cache is warm."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import tomllib
from pathlib import Path

import pytest

from link.params import ParamError
from plant_sim.scenario import known_scenarios, load_scenario, load_scenario_file
from tools.cli import main
from tools.stats import wilson_interval
from tools.sweep import (
    SweepConfig,
    base_scenario_file,
    campaign_config,
    prepare,
    resolve_setting,
    toml_dumps,
    unit_from_name,
)

# --------------------------------------------------------------------------- Wilson

# (successes, n, lo, hi): statsmodels 0.15.0,
# statsmodels.stats.proportion.proportion_confint(k, n, alpha=0.05, method="wilson"), which
# uses z = norm.ppf(0.975) = 1.959963984540054. The first four are also Newcombe (1998),
# Statistics in Medicine 17:857-872, Table II, method 3, to the 4 decimals printed there
# (0.2553-0.3662, 0.0624-0.1605, 0.0000-0.1611, 0.0061-0.1718).
WILSON_REFERENCE = [
    (81, 263, 0.2552885198782742, 0.36620957698280004),
    (15, 148, 0.06238639953073628, 0.16048724172330803),
    (0, 20, 0.0, 0.1611251580528194),
    (1, 29, 0.006113214292762667, 0.17175521879320294),
    (20, 20, 0.8388748419471804, 0.9999999999999999),
    (7, 20, 0.18119182410108203, 0.5671457233147638),
    (0, 1, 0.0, 0.7934506856227627),
    (1, 1, 0.2065493143772374, 1.0),
    (19, 20, 0.7638688065532577, 0.9911185511992044),
    (50, 100, 0.4038315303659956, 0.5961684696340044),
]
Z_STATSMODELS = 1.959963984540054


@pytest.mark.parametrize(("k", "n", "lo", "hi"), WILSON_REFERENCE)
def test_wilson_interval_against_statsmodels(k: int, n: int, lo: float, hi: float) -> None:
    # Same z: the same closed form, so only rounding differs (a few ulp).
    got = wilson_interval(k, n, z=Z_STATSMODELS)
    assert got == pytest.approx((lo, hi), abs=1e-14)
    # The default z = 1.959964 differs from norm.ppf(0.975) by 1.5e-8; d(bound)/dz < 0.2 for
    # these n, so the bounds move by < 3e-9.
    assert wilson_interval(k, n) == pytest.approx((lo, hi), abs=1e-8)


def test_wilson_interval_mirror_and_refusals() -> None:
    for k in range(0, 8):
        lo, hi = wilson_interval(k, 7)
        lo2, hi2 = wilson_interval(7 - k, 7)
        assert lo == pytest.approx(1.0 - hi2, abs=1e-15) and hi == pytest.approx(1.0 - lo2)
        assert 0.0 <= lo <= k / 7 <= hi <= 1.0
    for bad in [(0, 0), (3, 2), (-1, 5), (True, 3)]:
        with pytest.raises(ValueError):
            wilson_interval(*bad)
    with pytest.raises(ValueError):
        wilson_interval(1, 2, z=0.0)


# --------------------------------------------------------------------------- settings, TOML


def test_setting_types_and_units() -> None:
    s = resolve_setting("hose.ei_n_m2")
    assert (s.kind, s.unit) == (float, "N m²")  # from the field's metadata
    assert resolve_setting("wind.crosswind_kt").unit == "kt"
    assert resolve_setting("hose.n_links").kind is int
    assert resolve_setting("wind.turbulence.enabled").kind is bool
    assert resolve_setting("wind.turbulence.severity").kind is str
    assert unit_from_name("sigma_m_s") == "m/s"
    assert unit_from_name("accel_rms_m_s2") == "m/s²"
    assert unit_from_name("latency_ms") == "ms"
    assert unit_from_name("scale") == ""
    for key in ["hose.nope", "hose", "nope", "hose.ei_n_m2.x", "wind..wake", ""]:
        with pytest.raises(ParamError):
            resolve_setting(key)


@pytest.mark.parametrize("name", known_scenarios())
def test_toml_writer_round_trips_every_shipped_scenario(name: str, tmp_path: Path) -> None:
    path, _ = base_scenario_file(name)
    table = tomllib.loads(path.read_text())
    out = tmp_path / f"{name}.toml"
    out.write_text(toml_dumps(table, "a header\nof two lines"))
    assert load_scenario_file(out, name) == load_scenario(name)


def test_key_absent_from_the_file_is_added(tmp_path: Path) -> None:
    """A setting the base file leaves to the dataclass default (here the whole [wind.wake]
    table) is written into the variant; the value the loader reads is the swept one."""
    base = tmp_path / "mini.toml"
    base.write_text('description = "minimal"\n[wind]\ncrosswind_kt = 1.5\n')
    cfg = SweepConfig(scenario=str(base), key="wind.wake.scale", values=("0.5", "1.5"),
                      controllers=("probe",), runs=1, out=tmp_path / "out",
                      max_attempts=3)  # fmt: skip
    plan = prepare(cfg)
    assert not (tmp_path / "out").exists()  # prepare writes nothing
    for v, want in zip(plan.variants, (0.5, 1.5), strict=True):
        probe = tmp_path / "variant.toml"
        probe.write_text(v.toml_text)
        sc = load_scenario(str(probe))
        assert sc.wind.wake.scale == want and sc.wind.crosswind_kt == 1.5
        opts = campaign_config(plan, v).options
        assert opts["max_attempts"] == 3 and opts["scenario"] == str(v.scenario_file)
    one = prepare(SweepConfig(scenario=str(base), key="wind.wake.scale", values=("1",),
                              controllers=("probe",), runs=1, out=tmp_path / "o"))  # fmt: skip
    assert "max_attempts" not in campaign_config(one, one.variants[0]).options
    assert "servos" not in campaign_config(one, one.variants[0]).options
    sv = prepare(SweepConfig(scenario=str(base), key="wind.wake.scale", values=("1",),
                             controllers=("probe",), runs=1, out=tmp_path / "o2",
                             servos=True))  # fmt: skip
    assert campaign_config(sv, sv.variants[0]).options["servos"] is True


# --------------------------------------------------------------------------- a real sweep

KEY = "hose.ei_n_m2"
VALUES = (100.0, 400.0)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, str]:
    """(DIR, the JSON printed on stdout, sweep.json's text right after the sweep)."""
    out = tmp_path_factory.mktemp("sweep") / "s"
    argv = ["sweep", "--scenario", "paper", "--param", f"{KEY}=100,4e2",
            "--controllers", "probe", "--runs", "2", "--seed", "3", "--workers", "2",
            "--max-time-s", "30", "--out", str(out), "--json"]  # fmt: skip
    buf = io.StringIO()  # capsys is function-scoped; the sweep runs once for the module
    with contextlib.redirect_stdout(buf):
        code = main(argv)
    assert code == 0
    return out, json.loads(buf.getvalue()), (out / "sweep.json").read_text()


def test_sweep_writes_its_files(sweep: tuple[Path, dict, str]) -> None:
    out, printed, text = sweep
    assert json.loads(text) == printed
    assert printed["complete"] is True
    assert printed["key"] == KEY and printed["values"] == list(VALUES)
    assert printed["controllers"] == ["probe"] and printed["runs"] == 2 and printed["seed"] == 3
    assert printed["runs_flown"] == printed["runs_total"] == 4
    assert printed["wall_s"] > 0 and printed["runs_per_s"] == pytest.approx(
        4 / printed["wall_s"], rel=1e-2
    )
    png = (out / "figures" / "sweep_success.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert not list(out.rglob(".*.tmp"))  # atomic writes leave no temporary files
    for v in VALUES:
        camp = out / "values" / f"{KEY}={v!r}"
        assert (camp / "summary.json").is_file() and (camp / "runs.csv").is_file()
        assert not (camp / "figures").exists()  # sub-campaigns draw no figures


def test_campaigns_fly_the_same_draws_in_their_own_scenario(
    sweep: tuple[Path, dict, str],
) -> None:
    out, printed, _ = sweep
    manifests = [
        json.loads((out / e["campaign"] / "manifest.json").read_text())
        for e in printed["per_value"]
    ]
    assert manifests[0]["draws"] == manifests[1]["draws"]
    assert [d["root_seed"] for d in manifests[0]["draws"]] == [3, 3]
    errors = []
    for e, m, want in zip(printed["per_value"], manifests, VALUES, strict=True):
        variant = out / e["scenario_file"]
        assert tomllib.loads(variant.read_text())["hose"]["ei_n_m2"] == want
        params = m["parameters"]
        assert params["options"]["scenario"] == str(variant.absolute())
        assert params["options"]["max_time_s"] == 30.0
        assert "max_attempts" not in params["options"]  # K = 1: today's runner, untouched
        assert params["scenario_resolved"]["hose"]["ei_n_m2"] == want
        runs = json.loads((out / e["campaign"] / "runs" / "probe_0000.json").read_text())
        errors.append(runs["result"]["error_m"])
    # Same draws, different hose: the stiffness reached the plant (it moves the error by
    # ~0.04 mm in this scenario, measured; far above the loop's run-to-run repeatability,
    # which is exact).
    assert errors[0] != errors[1]


def test_results_csv_matches_the_campaign_summaries(sweep: tuple[Path, dict, str]) -> None:
    out, printed, _ = sweep
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(VALUES)
    for row, e, want in zip(rows, printed["per_value"], VALUES, strict=True):
        s = json.loads((out / e["campaign"] / "summary.json").read_text())["controllers"]["probe"]
        assert float(row["value"]) == want and row["controller"] == "probe"
        assert int(row["runs"]) == s["runs"] == 2
        assert float(row["success_rate"]) == s["success_rate"]
        k = round(s["success_rate"] * 2)
        lo, hi = wilson_interval(k, 2)
        assert float(row["success_rate_lo"]) == lo and float(row["success_rate_hi"]) == hi
        assert float(row["mean_error_m"]) == s["mean_error_m"]
        assert float(row["std_error_m"]) == s["std_error_m"]
        for col in ("episode_success_rate", "attempts_mean", "outside_basket"):
            # keys the campaign summary may not have yet: empty cells then
            if s.get(col) is None:
                assert row[col] == ""
            else:
                assert float(row[col]) == float(s[col])


def test_existing_sweep_needs_resume_and_resume_flies_nothing(
    sweep: tuple[Path, dict, str], capsys: pytest.CaptureFixture[str]
) -> None:
    out, printed, text = sweep

    def argv(seed: int) -> list[str]:
        return ["sweep", "--scenario", "paper", "--param", f"{KEY}=100,400", "--controllers",
                "probe", "--runs", "2", "--seed", str(seed), "--workers", "2",
                "--max-time-s", "30", "--out", str(out)]  # fmt: skip

    assert main(argv(3)) == 2
    assert "already holds a sweep" in capsys.readouterr().err
    assert (out / "sweep.json").read_text() == text  # untouched
    assert main([*argv(4), "--resume"]) == 2  # another seed than the sweep's
    assert "seed" in capsys.readouterr().err.strip().splitlines()[-1]
    assert (out / "sweep.json").read_text() == text
    assert main([*argv(3), "--resume", "--servos"]) == 2  # another plant than the sweep's
    assert "servos" in capsys.readouterr().err.strip().splitlines()[-1]
    assert (out / "sweep.json").read_text() == text
    assert main([*argv(3), "--resume"]) == 0
    again = json.loads((out / "sweep.json").read_text())
    assert again["runs_flown"] == 0
    assert [e["summary"] for e in again["per_value"]] == [
        e["summary"] for e in printed["per_value"]
    ]
    table = capsys.readouterr().out
    assert "hose.ei_n_m2 [N m²]" in table and "0 runs flown" in table


# --------------------------------------------------------------------------- bad input

BAD = [
    (["--param", "hose.nope=1,2"], "hose.nope"),
    (["--param", "hose=1"], "hose"),
    (["--param", "hose.ei_n_m2=abc"], "hose.ei_n_m2"),
    (["--param", "hose.ei_n_m2=100,-5"], "hose.ei_n_m2"),  # the second value, out of bounds
    (["--param", "hose.ei_n_m2=nan"], "hose.ei_n_m2"),
    (["--param", "hose.n_links=1.5"], "hose.n_links"),
    (["--param", "hose.ei_n_m2="], "param"),
    (["--param", "hose.ei_n_m2=1,,2"], "param"),
    (["--param", "hose.ei_n_m2"], "param"),
    (["--param", "hose.ei_n_m2=100,1e2"], "hose.ei_n_m2"),
    (["--param", "tanker.tow_point_B_m=1"], "tanker.tow_point_B_m"),
    (["--param", "wind.turbulence.severity=light,extreme"], "severity"),
    (["--param", "hose.first_link_m=30"], "hose.first_link_m"),  # the loader's cross-check
    (["--param", "hose.ei_n_m2=1", "--max-attempts", "0"], "max_attempts"),
    (["--param", "hose.ei_n_m2=1", "--controllers", "standard,foo"], "controllers"),
    (["--param", "hose.ei_n_m2=1", "--runs", "0"], "runs"),
    (["--param", "hose.ei_n_m2=1", "--scenario", "nope"], "scenario"),
    (["--param", "hose.ei_n_m2=1", "--runner", "tools.nope:fly"], "runner"),
]


@pytest.mark.parametrize(("args", "field"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_and_writes_nothing(
    args: list[str], field: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["sweep", "--scenario", "paper", "--runs", "2", "--out", str(out), *args]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own exit
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert "Traceback" not in "\n".join(err)
    assert "error:" in err[-1] and field in err[-1], err[-1]
    assert not out.exists()


# --------------------------------------------------------------------------- table and figure


def _doc_with_episode_keys() -> dict:
    """sweep.json's content as it reads once campaigns report attempts (the summary
    keys), written out by hand for the table and figure writers; values as strings."""

    def summary(k: int, k_ep: int) -> dict:
        return {"runs": 20, "success_rate": k / 20, "episode_success_rate": k_ep / 20,
                "mean_error_m": 0.1, "std_error_m": 0.01, "attempts_mean": 1.4,
                "time_to_dock_s_p50": 12.5, "closure_m_s_p95": 1.9,
                "outside_basket": 1}  # fmt: skip

    return {
        "key": "wind.turbulence.severity", "unit": "", "base_scenario": "kc130j-110kt",
        "controllers": ["standard", "probe"], "runs": 20, "seed": 0, "max_attempts": 3,
        "per_value": [
            {"value": "light", "label": "light",
             "summary": {"standard": summary(7, 12), "probe": summary(15, 19)}},
            {"value": "moderate", "label": "moderate",
             "summary": {"standard": summary(0, 3), "probe": summary(9, 16)}},
        ],
    }  # fmt: skip


def test_rows_and_figure_with_episode_rates(tmp_path: Path) -> None:
    from tools.sweep import CSV_COLUMNS, draw_sweep_figure, result_rows, write_results_csv

    doc = _doc_with_episode_keys()
    rows = result_rows(doc["per_value"])
    assert [(r["value"], r["controller"]) for r in rows] == [
        ("light", "standard"), ("light", "probe"),
        ("moderate", "standard"), ("moderate", "probe"),
    ]  # fmt: skip
    r = rows[0]
    assert (r["success_rate_lo"], r["success_rate_hi"]) == wilson_interval(7, 20)
    assert (r["episode_success_rate_lo"], r["episode_success_rate_hi"]) == wilson_interval(12, 20)
    assert r["attempts_mean"] == 1.4 and r["outside_basket"] == 1
    path = write_results_csv(tmp_path, rows)
    with open(path, newline="") as fh:
        back = list(csv.DictReader(fh))
    assert list(back[0]) == list(CSV_COLUMNS) and float(back[3]["episode_success_rate"]) == 0.8
    png = draw_sweep_figure(tmp_path, doc)
    assert png == tmp_path / "figures" / "sweep_success.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
