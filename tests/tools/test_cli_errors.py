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
    ("campaign --max-attempts 0 --out x", "max_attempts"),
    ("sweep --scenario light --param wind.turbulence.sigma_m_s=-1 --out x", "sigma_m_s"),
    ("sweep --scenario calm --param wind.turbulence.sigma_m_s=1 --out x", "sigma_m_s"),
    ("sweep --scenario light --param telemetry.pos_noise_m=-0.1 --out x", "pos_noise_m"),
    ("drogue --stats --duration-s 1", "duration_s"),
    ("drogue --stats --seed -1", "seed"),
    ("drogue --modes 0", "modes"),
    ("sweep --scenario paper --param hose.nope=1 --out x", "hose.nope"),
    ("sweep --scenario paper --param hose.ei_n_m2=1,abc --out x", "hose.ei_n_m2"),
    ("sweep --scenario paper --param hose.ei_n_m2=1 --max-attempts 0 --out x", "max_attempts"),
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
    ("bench gcs --n 0", "--n"),
    ("fcs --signing-key /nonexistent/aar.key", "--signing-key"),
    ("fcs --set mavlink.gcs_allowed_ids=[300]", "gcs_allowed_ids"),
    ("sil --set mavlink.gcs_allowed_ids=[]", "gcs_allowed_ids"),
    ("monitor --signing-key /nonexistent/aar.key", "--signing-key"),
    ("keygen", "FILE"),
    ("keygen /nonexistent-dir/aar.key", "FILE"),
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


def test_whole_plant_bench_runs(capsys) -> None:
    """``aar bench plant --full`` flies the whole plant (a kernel-signature change broke it
    once without any test noticing)."""
    import json

    assert main(["bench", "plant", "--full", "--seconds", "0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["real_time_factor"] > 0
