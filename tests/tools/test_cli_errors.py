"""Bad command-line input, every command (brief, "Bad input"): one line on stderr naming the
argument, exit status 2, no traceback. In-process through ``tools.cli.main``; none of these
reach the point where a command starts work (the argument is refused first)."""

from __future__ import annotations

import pytest

from tools.cli import main

CASES = [
    ("trim --speed-kt 400", "speed_kt"),
    ("trim --speed-kt abc", "--speed-kt"),
    ("linearize --speed-kt -5", "speed_kt"),
    ("bound --kp 1,2", "kp"),
    ("bound --kp 1,2,-3", "kp"),
    ("campaign --runs 0", "runs"),
    ("campaign --seed -1", "seed"),
    ("campaign --workers 0", "workers"),
    ("campaign --controllers foo", "controllers"),
    ("plant --seed -1", "seed"),
    ("plant --run x", "run"),
    ("fcs --set mavlink.fcs_port=abc", "mavlink.fcs_port"),
    ("sil --seed -2", "seed"),
    ("sil --mode fast", "--mode"),
    ("demo --controller x", "--controller"),
    ("bench plant --seconds -1", "seconds"),
    ("bench loop --index -1", "index"),
    ("bench loop --repeat 0", "repeat"),
    ("bench loop --controller x", "--controller"),
    ("bench sil --seed q", "seed"),
    ("bench link codec --n 0", "--n"),
    ("bench plant --full --wind-hold-s -1", "wind_hold_s"),
    ("bench campaign --workers 0,2", "workers"),
    ("bench campaign --runs 0", "runs"),
    ("campaign --scheduler localhost:8786", "scheduler"),
]


@pytest.mark.parametrize(("argv", "field"), CASES, ids=[c[0] for c in CASES])
def test_bad_argument_is_one_line_naming_it(argv: str, field: str, capsys) -> None:
    try:
        code = main(argv.split())
    except SystemExit as exc:  # argparse's own exit
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) >= 1 and "Traceback" not in "\n".join(err)
    last = err[-1]  # argparse prints its usage first, then the one error line
    assert "error:" in last and field in last, last
