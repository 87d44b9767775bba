"""Strict loading of typed parameters (frozen dataclasses) from TOML tables.

Every parameter field may carry metadata ``unit``, ``min``, ``max`` and ``doc``::

    @dataclass(frozen=True)
    class HoseParams:
        length_m: float = field(default=24.4, metadata=spec("m", 0.0, None, "hose length"))

``load_dataclass(cls, table, where="hose")`` builds ``cls`` from a TOML table: an unknown key,
a missing required key, a value of the wrong type or outside [min, max] raises
:class:`ParamError` naming the field (``hose.length_m``). The ``aar`` command turns a
``ParamError`` into one line on stderr and exit status 2.
"""

from __future__ import annotations

import dataclasses
import tomllib
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


class ParamError(ValueError):
    """A parameter or argument that is wrong; ``field`` names it (dotted path)."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


def spec(
    unit: str = "", lo: float | None = None, hi: float | None = None, doc: str = ""
) -> dict[str, Any]:
    """Metadata for a dataclass field: unit, inclusive bounds and a one-line doc."""
    return {"unit": unit, "min": lo, "max": hi, "doc": doc}


def check_range(where: str, value: float, lo: float | None, hi: float | None) -> None:
    """Raise :class:`ParamError` unless lo <= value <= hi (either bound may be None)."""
    if value != value:  # NaN
        raise ParamError(where, "is NaN")
    if lo is not None and value < lo:
        raise ParamError(where, f"{value!r} is below the minimum {lo!r}")
    if hi is not None and value > hi:
        raise ParamError(where, f"{value!r} is above the maximum {hi!r}")


def _coerce(where: str, tp: Any, value: Any) -> Any:
    origin = typing.get_origin(tp)
    if tp is typing.Any:
        return value
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(where, a, value)
            except ParamError as exc:
                errors.append(exc.message)
        raise ParamError(where, "; ".join(errors))
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if not isinstance(value, Mapping):
            raise ParamError(where, f"expected a table, got {type(value).__name__}")
        return load_dataclass(tp, value, where)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise ParamError(where, f"expected a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(f"{where}[{i}]", args[0], v) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ParamError(where, f"expected {len(args)} values, got {len(value)}")
        pairs = enumerate(zip(args, value, strict=True))
        return tuple(_coerce(f"{where}[{i}]", a, v) for i, (a, v) in pairs)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParamError(where, f"expected a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(where, f"expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ParamError(where, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ParamError(where, f"expected a string, got {value!r}")
        return value
    return value


def load_dataclass(cls: type[T], table: Mapping[str, Any], where: str = "") -> T:
    """Build the frozen dataclass ``cls`` from ``table``, strictly (see module doc)."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    prefix = f"{where}." if where else ""
    for key in table:
        if key not in fields:
            raise ParamError(f"{prefix}{key}", f"unknown key (known: {', '.join(sorted(fields))})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        path = f"{prefix}{name}"
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ParamError(path, "is required")
            continue
        value = _coerce(path, hints[name], table[name])
        md = f.metadata
        if isinstance(value, int | float) and not isinstance(value, bool):
            check_range(path, float(value), md.get("min"), md.get("max"))
        elif isinstance(value, tuple):
            for i, v in enumerate(value):
                if isinstance(v, int | float) and not isinstance(v, bool):
                    check_range(f"{path}[{i}]", float(v), md.get("min"), md.get("max"))
        kwargs[name] = value
    return cls(**kwargs)


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; a missing or malformed file raises :class:`ParamError`."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ParamError(str(p), "file not found") from None
    except IsADirectoryError:
        raise ParamError(str(p), "is a directory, not a TOML file") from None
    except OSError as exc:
        raise ParamError(str(p), f"cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ParamError(str(p), "not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParamError(str(p), f"malformed TOML: {exc}") from None


def describe(cls: type[Any]) -> list[dict[str, Any]]:
    """Table of a parameter dataclass: name, default, unit, min, max, doc (for docs and GCS)."""
    rows = []
    for f in dataclasses.fields(cls):
        md = f.metadata
        rows.append(
            {
                "name": f.name,
                "default": None if f.default is dataclasses.MISSING else f.default,
                "unit": md.get("unit", ""),
                "min": md.get("min"),
                "max": md.get("max"),
                "doc": md.get("doc", ""),
            }
        )
    return rows
