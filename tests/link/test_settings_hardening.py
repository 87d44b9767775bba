"""Unsafe settings are refused unless opted in (docs/FAILSAFE.md): a wildcard or off-host HIL or
ground-station host or zenoh endpoint needs ``allow_remote = true`` of its section, and is
then warned about; the launcher runs the installed package, never a same-named folder of
the working directory."""

from __future__ import annotations

import subprocess
import sys

import pytest

from link.params import ParamError
from link.settings import is_loopback, load_settings, remote_warnings
from tools.sil_launch import aar_argv


@pytest.mark.parametrize(
    ("over", "field"),
    [
        ({"mavlink": {"host": "0.0.0.0"}}, "mavlink.host"),
        ({"mavlink": {"gcs_host": "192.0.2.7"}}, "mavlink.gcs_host"),
        ({"zenoh": {"tanker_listen": "tcp/0.0.0.0:7447"}}, "zenoh.tanker_listen"),
        ({"zenoh": {"fcs_connect": "tcp/[::]:7447"}}, "zenoh.fcs_connect"),
        ({"zenoh": {"fcs_connect": "tcp/tanker.example:7447"}}, "zenoh.fcs_connect"),
    ],
)
def test_non_loopback_endpoint_needs_opt_in_and_is_warned(over, field) -> None:
    with pytest.raises(ParamError) as exc:
        load_settings(overrides=over)
    assert exc.value.field == field and "allow_remote" in str(exc.value)
    section = field.split(".")[0]
    opted = {k: dict(v) for k, v in over.items()}
    opted[section]["allow_remote"] = True
    s = load_settings(overrides=opted)
    assert any(w.startswith(field) for w in remote_warnings(s))


def test_loopback_forms() -> None:
    assert all(is_loopback(h) for h in ("127.0.0.1", "127.1.2.3", "localhost", "::1", "[::1]"))
    assert not any(is_loopback(h) for h in ("0.0.0.0", "::", "10.0.0.1", "example.org"))
    assert remote_warnings(load_settings()) == []


def test_cli_refuses_a_wildcard_host_in_one_line() -> None:
    r = subprocess.run(
        aar_argv("fcs", "--set", "mavlink.host=0.0.0.0"),
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "mavlink.host" in lines[0], r.stderr


def test_launcher_never_runs_code_from_the_working_directory(tmp_path) -> None:
    fake = tmp_path / "tools"
    fake.mkdir()
    (fake / "__init__.py").write_text("")
    (fake / "cli.py").write_text("print('HIJACKED')\nraise SystemExit(0)\n")
    r = subprocess.run(
        aar_argv("fcs", "--help"), cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert "HIJACKED" not in r.stdout and r.returncode == 0, r.stdout + r.stderr
    # the same command without -P would have run it (what the launcher used to do)
    r = subprocess.run(
        [sys.executable, "-m", "tools.cli", "fcs", "--help"],
        cwd=tmp_path, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert "HIJACKED" in r.stdout
