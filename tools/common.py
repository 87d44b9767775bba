"""Small helpers shared by the ``aar`` subcommands: JSON output, argument parsers,
atomic file writes."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from link.files import atomic_write_bytes as atomic_write_bytes  # re-exported
from link.files import atomic_write_text as atomic_write_text
from link.params import check_range


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (and nested containers) to plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    return obj


def print_json(obj: Any) -> None:
    json.dump(to_jsonable(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def float_in(name: str, lo: float | None, hi: float | None) -> Callable[[str], float]:
    """argparse type: a float in [lo, hi]; a bad value is a ParamError naming ``name``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
            check_range(name, value, lo, hi)
        except ValueError as exc:
            # ArgumentTypeError's message is what argparse prints: one line, exit 2.
            raise argparse.ArgumentTypeError(str(exc)) from None
        return value

    parse.__name__ = name
    return parse


def int_at_least(name: str, lo: int) -> Callable[[str], int]:
    """argparse type: an integer >= ``lo``; a bad value is one line naming ``name``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: not an integer: {text!r}") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"{name}: must be >= {lo}, got {value}")
        return value

    parse.__name__ = name
    return parse


def float_list(name: str, n: int | None = None) -> Callable[[str], list[float]]:
    """argparse type: comma-separated floats (exactly ``n`` of them if given)."""

    def parse(text: str) -> list[float]:
        try:
            values = [float(t) for t in text.split(",") if t.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: not a list of numbers: {text!r}") from None
        if n is not None and len(values) != n:
            raise argparse.ArgumentTypeError(
                f"{name}: expected {n} comma-separated numbers, got {len(values)}"
            )
        return values

    parse.__name__ = name
    return parse


def controller_list(text: str) -> tuple[str, ...]:
    """argparse type: comma-separated controller names, each known
    (``tools.closed_loop.CONTROLLERS``), none repeated."""
    from tools.closed_loop import CONTROLLERS

    names = tuple(t.strip() for t in text.split(",") if t.strip())
    if not names:
        raise argparse.ArgumentTypeError("controllers: no controller named")
    for n in names:
        if n not in CONTROLLERS:
            raise argparse.ArgumentTypeError(
                f"controllers: unknown controller {n!r} (known: {', '.join(CONTROLLERS)})"
            )
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"controllers: repeated name in {text!r}")
    return names
