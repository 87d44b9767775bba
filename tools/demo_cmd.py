"""``aar demo``: the README's main job on the embedded default — the plant and FCS as two
processes over MAVLink 2 (UDP loopback) and zenoh (peer, loopback), one docking of the paper's
scenario with the probe-aware controller, in lockstep. The same as ``aar sil`` with its
defaults (``aar sil --help`` for the options, which ``aar demo`` accepts too)."""

from __future__ import annotations

import argparse

from tools import sil_cmd

HELP = "fly one SIL docking of the paper's scenario (aar sil with its defaults)"


def register(p: argparse.ArgumentParser) -> None:
    sil_cmd.register(p)


def run(args: argparse.Namespace) -> int:
    return sil_cmd.run(args)
