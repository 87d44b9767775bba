"""Bad inputs: one line naming the input, exit status 2, nothing started
(a directory as --settings / --params, an output under a file or in /proc, NaN or negative
timeouts, an infinite time limit)."""

from __future__ import annotations

import subprocess

import pytest

from tools.sil_launch import aar_argv

CASES = [
    (["fcs", "--startup-timeout-s", "nan"], "--startup-timeout-s"),
    (["fcs", "--startup-timeout-s", "-1"], "--startup-timeout-s"),
    (["plant", "--startup-timeout-s", "nan"], "--startup-timeout-s"),
    (["fcs", "--settings", "."], "is a directory"),
    (["fcs", "--params", "."], "is a directory"),
    (["plant", "--settings", "."], "is a directory"),
    (["fcs", "--stats", "/proc/x/y"], "--stats"),
    (["fcs", "--stats", "."], "--stats"),
    (["plant", "--stats", "/proc/1/nope/x"], "--stats"),
    (["sil", "--log-dir", "/proc/1/x"], "--log-dir"),
    (["sil", "--timeout-s", "-5"], "--timeout-s"),
    (["sil", "--max-sim-s", "inf"], "--max-sim-s"),
    (["sil", "--tlog", "/proc/1/x"], "--tlog"),
    (["sil", "--settings", "."], "is a directory"),
]


@pytest.mark.parametrize(("argv", "names"), CASES, ids=[" ".join(a) for a, _ in CASES])
def test_bad_input_is_one_line_and_exit_2(tmp_path, argv, names) -> None:
    r = subprocess.run(aar_argv(*argv), cwd=tmp_path, capture_output=True, text=True, timeout=60)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and names in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []  # nothing written
