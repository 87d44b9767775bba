"""``aar bench base``'s bad input: a checkout that is not one, or that lacks the scenario asked
for, is one line naming the argument and exit 2 (its worker's traceback stays aside)."""

from __future__ import annotations

from pathlib import Path

from tools.cli import main


def test_a_directory_without_the_package_is_one_line(tmp_path: Path, capsys) -> None:
    assert main(["bench", "base", "--base", str(tmp_path), "--runs", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--base" in err[0] and "no plant_sim" in err[0]


def test_a_scenario_the_checkout_lacks_is_one_line(tmp_path: Path, capsys) -> None:
    # this tree as the base, asked for a scenario nobody has: the worker's ParamError, one line
    root = Path(__file__).resolve().parents[2]
    argv = ["bench", "base", "--base", str(root), "--scenario", "no-such", "--runs", "1"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--base" in err[0] and "no-such" in err[0]
