"""Every ``aar`` subcommand (and every ``aar bench`` benchmark) prints its help and exits 0.

argparse expands ``%`` in help strings when it formats them, so a help text with a bare
``%`` ("step, % of travel") ends in a traceback only when somebody asks for ``--help``;
this walks all of them in-process (no subprocess: the help needs no flight)."""

from __future__ import annotations

import argparse

import pytest

from tools.cli import COMMANDS, main


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_subcommand_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: aar " + command)


def _bench_subcommands() -> list[str]:
    import tools.bench_cmd as bench

    p = argparse.ArgumentParser()
    bench.register(p)
    subs = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
    return sorted(subs[0].choices) if subs else []


@pytest.mark.parametrize("name", _bench_subcommands())
def test_bench_help(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["bench", name, "--help"])
    assert exc.value.code == 0
    assert "usage: aar bench " + name in capsys.readouterr().out
